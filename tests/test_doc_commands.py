"""The commands the docs show against the command line they name, so that neither drifts unseen.

In README.md, docs/*.md (fenced blocks and inline code) and the Makefile's recipes: every
`abs-hil SUBCOMMAND ... --option` (or `python -m abs_hil ...`) exists in `abs-hil`'s parser, built
in-process from abs_hil/cli/; every `python -m <node>_node --option` in that node's parser; every
`--set key=value` is a scenario key the value fits; every `make TARGET` is a Makefile target. And
every subcommand of `abs-hil` is shown in the README. Other commands (candump, cantools, pip, git)
are not ours and are skipped.
"""

from __future__ import annotations

import argparse
import re
import shlex
from pathlib import Path

import pytest

from abs_hil.cli import build_parser
from abs_hil.config.scenario import from_mapping
from abs_hil.node.link import build_parser as node_parser
from abs_hil.params import ScenarioError

ROOT = Path(__file__).resolve().parent.parent
NODES = ("plant", "controller", "actuator")
# Stand-ins in the docs' synopses, not keys: `--set dotted.key=value`, `--set KEY=VALUE`.
PLACEHOLDER_SETS = frozenset({"dotted.key=value", "KEY=VALUE"})
WORD = re.compile(r"[a-z][a-z0-9_-]*")


# -- the code in a page --------------------------------------------------------------------------
def code_texts(markdown: str) -> list[str]:
    """The lines of every fenced block (a trailing backslash joins the next line) and every inline
    code span (on one line), CommonMark-wise: a span closes at the next run of as many backticks."""
    texts = []
    fence = re.compile(r"^(```|~~~)[^\n]*\n(.*?)^\1[ \t]*$", re.M | re.S)
    for m in fence.finditer(markdown):
        texts += m.group(2).replace("\\\n", " ").splitlines()
    prose = fence.sub("", markdown)
    i = 0
    while (m := re.compile(r"`+").search(prose, i)) is not None:
        ticks = m.group()
        close = re.compile(rf"(?<!`){ticks}(?!`)").search(prose, m.end())
        if close is None:          # no closing run: the backticks are text
            i = m.end()
            continue
        texts.append(" ".join(prose[m.end():close.start()].split()))
        i = close.end()
    return texts


def recipe_lines(makefile: str) -> list[str]:
    return [line.strip() for line in makefile.replace("\\\n", " ").splitlines() if line.startswith("\t")]


def make_targets(makefile: str) -> set[str]:
    return {m.group(1) for m in re.finditer(r"^([A-Za-z0-9_.-]+)\s*:(?!=)", makefile, re.M)}


# -- the commands in a line ----------------------------------------------------------------------
def segments(line: str) -> list[list[str]]:
    """The simple commands of a shell line, as words: split at ;, &&, ||, a pipe, &, and a comment."""
    out = []
    for part in re.split(r";|(?:^|\s)(?:&&|\|\||\||&)(?=\s|$)|(?:^|\s)#.*$", line):
        try:
            words = shlex.split(part)
        except ValueError:           # an unclosed quote in prose: words as they stand
            words = part.split()
        if words:
            out.append(words)
    return out


def option_name(word: str) -> str | None:
    """`--out`, `[--set`, `--n=3]`, `-vv` -> the option as its parser knows it; None if not one."""
    word = word.strip("[](),")
    if not word.startswith("-") or word in ("-", "--") or not re.match(r"-{1,2}[A-Za-z]", word):
        return None
    name = word.split("=", 1)[0]
    if re.fullmatch(r"-([A-Za-z])\1+", name):      # -vv: a counted flag, given twice
        name = name[:2]
    return name


def options_of(parser: argparse.ArgumentParser) -> set[str]:
    return set(parser._option_string_actions)


def subparsers_of(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _unwrapped(value: str) -> str:
    """A --set value without the prose around it ("(`--set a=1`)", "[--set a=1]"), its own list
    brackets kept (`clock.cpus.plant=[1]`)."""
    value = value.strip("(),")
    while value.endswith("]") and value.count("]") > value.count("["):
        value = value[:-1]
    while value.startswith("[") and value.count("[") > value.count("]"):
        value = value[1:]
    return value


def check_sets(values: list[str]) -> str | None:
    """What is wrong with a command's `--set` values, taken together as the command takes them
    (a Make variable is not ours to check)."""
    values = [_unwrapped(v) for v in values]
    values = [v for v in values if v not in PLACEHOLDER_SETS and "$" not in v]
    try:
        from_mapping({}, values)
    except ScenarioError as exc:
        return str(exc)
    return None


def check_options(words: list[str], parser: argparse.ArgumentParser, what: str) -> list[str]:
    problems, sets = [], []
    known = options_of(parser)
    for i, word in enumerate(words):
        name = option_name(word)
        if name is None:
            continue
        if name not in known:
            problems.append(f"{what} has no option {name}")
        elif name == "--set" and i + 1 < len(words):
            sets.append(words[i + 1])
    wrong = check_sets(sets) if sets else None
    if wrong:
        problems.append(f"{what} --set: {wrong}")
    return problems


def check_abs_hil(words: list[str], shown: set[str]) -> list[str]:
    """`words` follow `abs-hil`: global options, the subcommand (a|b: either), its arguments."""
    top = build_parser()
    subs = subparsers_of(top)
    i = 0
    while i < len(words) and option_name(words[i]) is not None:
        if option_name(words[i]) not in options_of(top):
            return [f"abs-hil has no option {option_name(words[i])} before its subcommand"]
        i += 1
    if i == len(words) or not all(WORD.fullmatch(w) for w in words[i].split("|")):
        return []                 # `abs-hil` alone, `abs-hil ...`, `abs-hil SUBCOMMAND`: no command to check
    problems = []
    for name in words[i].split("|"):
        if name not in subs:
            problems.append(f"abs-hil has no subcommand {name} (it has {', '.join(subs)})")
            continue
        shown.add(name)
        problems += check_options(words[i + 1:], subs[name], f"abs-hil {name}")   # (-v goes before it)
    return problems


def all_options() -> set[str]:
    """Every option of ours: `abs-hil`'s and its subcommands', the nodes', and our pytest's (conftest)."""
    top = build_parser()
    known = options_of(top).union(*(options_of(p) for p in subparsers_of(top).values()))
    known |= set().union(*(options_of(node_parser(n)) for n in NODES))
    return known | set(re.findall(r"addoption\(\"(--[a-z-]+)\"", (ROOT / "tests/conftest.py").read_text()))


def is_command_word(before: list[str]) -> bool:
    """`abs-hil` is the command, not an argument (`pip install abs-hil`): first, or after one of our
    wrappers (scripts/*.sh), a `--`, or an environment setting."""
    if not before:
        return True
    last = before[-1]
    return last == "--" or last.endswith(".sh") or re.fullmatch(r"[A-Z_]+=\S*", last) is not None


def command_problems(lines: list[str], targets: set[str], shown: set[str] | None = None) -> list[str]:
    """What is wrong with the commands of ours in `lines`; the subcommands shown go into `shown`.
    A line that starts with an option (`--replay K` in prose) names an option of some command of ours."""
    shown = set() if shown is None else shown
    problems, ours = [], all_options()
    for line in lines:
        first = option_name(line.split()[0]) if line.split() else None
        if first is not None:
            if first not in ours:
                problems.append(f"`{line}`: no command of ours has an option {first}")
            elif first == "--set":
                wrong = check_sets(line.split()[1:2])
                problems += [f"`{line}`: --set: {wrong}"] if wrong else []
        for words in segments(line):
            for i, word in enumerate(words):
                rest = words[i + 1:]
                if (word == "abs-hil" and is_command_word(words[:i])) or (word == "-m" and rest[:1] == ["abs_hil"]):
                    found = check_abs_hil(rest[1:] if word == "-m" else rest, shown)
                elif word == "-m" and rest[:1] and rest[0] in {f"{n}_node" for n in NODES}:
                    found = check_options(rest[1:], node_parser(rest[0][:-len("_node")]), f"python -m {rest[0]}")
                elif word == "make" and i == 0:
                    found = [f"the Makefile has no target {t}" for t in rest
                             if not t.startswith("-") and "=" not in t and WORD.fullmatch(t) and t not in targets]
                else:
                    continue
                problems += [f"`{' '.join(line.split())}`: {p}" for p in found]
                break
    return problems


def page_problems(path: Path, targets: set[str], shown: set[str] | None = None) -> list[str]:
    lines = recipe_lines(path.read_text()) if path.name == "Makefile" else code_texts(path.read_text())
    return [f"{path.relative_to(ROOT)}: {p}" for p in command_problems(lines, targets, shown)]


TARGETS = make_targets((ROOT / "Makefile").read_text())
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "Makefile"]


# -- the docs as they are ------------------------------------------------------------------------
@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_the_commands_shown_exist(page):
    problems = page_problems(page, TARGETS)
    assert not problems, "commands the docs show that are not there:\n" + "\n".join(problems)


def test_the_readme_shows_every_subcommand():
    shown: set[str] = set()
    page_problems(ROOT / "README.md", TARGETS, shown)
    missing = sorted(set(subparsers_of(build_parser())) - shown)
    assert missing == [], f"README.md shows no `abs-hil {' / '.join(missing)}`"


def test_the_readme_shows_commands_at_all():
    """A parser that found nothing would pass the checks above: the README's commands are found."""
    shown: set[str] = set()
    texts = code_texts((ROOT / "README.md").read_text())
    assert "scripts/up_vcan.sh && make hil     # one paper landing with ABLF over a real vcan0" in texts
    assert command_problems(texts, TARGETS, shown) == [] and len(shown) == len(subparsers_of(build_parser()))


# -- the checks fail on docs that name what is not there ------------------------------------------
README = """# rig

```sh
scripts/up_vcan.sh && make hil SET="--set clock.mode=lockstep"   # make nothing: a comment
make test {make}
.venv/bin/python -m abs_hil run --only plant \\
    --set clock.mode=lockstep {cont} &
candump -ta vcan0 | cantools decode --single-line dbc/abs_hil.dbc
pip install 'abs-hil[dask]' && git log --oneline --no-such-git-option; pip install abs-hil --no-deps
ABS_HIL_UML_TIMEOUT_S=60 scripts/vcan_exec.sh abs-hil run {wrapped}
```

`abs-hil sim|run [SCENARIO] [--set dotted.key=value ...] [--out DIR]` and `abs-hil -vv {prose}`, `{alone}`,
then `python -m controller_node --interface socketcan {node}`; `abs-hil: error: a line` is output.
"""
GOOD = {"make": "", "cont": "--quiet", "prose": "plot RUN_DIR", "node": "--channel vcan0", "alone": "--replay K",
        "wrapped": "--quiet"}


def test_good_docs_pass():
    assert command_problems(code_texts(README.format(**GOOD)), TARGETS) == []


@pytest.mark.parametrize("part,text,problem", [
    ("prose", "sim --no-such-option", "abs-hil sim has no option --no-such-option"),
    ("prose", "simulate --out x", "abs-hil has no subcommand simulate"),
    ("prose", "--debug sim", "abs-hil has no option --debug before its subcommand"),
    ("cont", "--quiet --lockstep", "abs-hil run has no option --lockstep"),          # after a line break
    ("cont", "--set clock.mode=lock-step", "abs-hil run --set: clock.mode: 'lock-step' is not one of"),
    ("cont", "--set clock.warp=2", "abs-hil run --set: clock.warp: unknown key"),
    ("node", "--chanel vcan0", "python -m controller_node has no option --chanel"),
    ("make", "deploy", "the Makefile has no target deploy"),
    ("wrapped", "--quieter", "abs-hil run has no option --quieter"),
    ("alone", "--replay-worst K", "no command of ours has an option --replay-worst"),
    ("alone", "--set plant.dt=1", "--set: plant.dt: unknown key"),
])
def test_a_command_that_is_not_there_is_named(part, text, problem):
    readme = README.format(**{**GOOD, part: text})
    problems = command_problems(code_texts(readme), TARGETS)
    assert len(problems) == 1 and problem in problems[0], problems


def test_a_readme_without_a_subcommand_is_caught():
    shown: set[str] = set()
    command_problems(code_texts(README.format(**GOOD)), TARGETS, shown)
    assert shown == {"sim", "run", "plot"}      # so `surfaces`, `bench`, ... would be reported missing
