"""docs/scenario-keys.md and docs/exit-statuses.md against the code they are generated from
(abs_hil/generated_docs.py, `make keys`), value by value: a default, a meaning or a status changed
on one side only fails here with a line naming it. Also: the code returns the named statuses."""

from __future__ import annotations

import ast
import re
from pathlib import Path
from typing import Any

import pytest
import yaml

from abs_hil.config.scenario import Scenario, from_mapping
from abs_hil.exit_status import ExitStatus, NodeExit, WrapperExit
from abs_hil.generated_docs import EXIT_SECTIONS, MODEL_COPY, exit_statuses_md, scenario_keys_md
from abs_hil.params import describe, to_dict

ROOT = Path(__file__).resolve().parent.parent
KEYS_PAGE = ROOT / "docs/scenario-keys.md"
STATUS_PAGE = ROOT / "docs/exit-statuses.md"
WRAPPERS = ("scripts/vcan_exec.sh", "scripts/netns_exec.sh", "scripts/vcan_tests.sh")


# -- reading a page back -------------------------------------------------------------------------
def table_rows(markdown: str) -> list[list[str]]:
    """The body rows of every table, cells unescaped (a \\| is a | inside a cell)."""
    rows = []
    for line in markdown.splitlines():
        if not line.startswith("|") or re.fullmatch(r"\|(\s*:?-+:?\s*\|)+", line):
            continue
        cells = [c.strip().replace("\\|", "|") for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
        rows.append(cells)
    return [r for r in rows if r[0] not in ("key", "status")]       # not the header rows


def unquote(text: str) -> str:
    return text[1:-1] if len(text) >= 2 and text[0] == text[-1] == "`" else text


def plain(value: Any) -> Any:
    return to_dict(value)       # tuples as lists, dataclasses as mappings: as YAML reads them back


def read_back(text: str, like: Any) -> Any:
    """A default cell as a value of the kind of the code's default, so that 0.04 and 0.040 agree
    and 0.04 and 0.08 do not."""
    if isinstance(like, str):
        return "" if text == '""' else text
    if isinstance(like, (int, float)) and not isinstance(like, bool):
        try:
            return type(like)(text)
        except ValueError:
            return text
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def key_mismatches(page: str) -> list[str]:
    documented = {unquote(r[0]): (unquote(r[1]), r[2]) for r in table_rows(page) if len(r) == 3}
    code = {k: (plain(d), doc) for k, d, doc in describe(Scenario) if not k.startswith(MODEL_COPY)}
    out = [f"{k}: not on the page (the code's default: {d!r})" for k, (d, _) in code.items() if k not in documented]
    out += [f"{k}: on the page, but the code has no such key" for k in documented
            if k not in code and not k.startswith(MODEL_COPY)]
    for k, (default, doc) in code.items():
        if k not in documented:
            continue
        text, meaning = documented[k]
        if read_back(text, default) != default:
            out.append(f"{k}: default {text} on the page, {default!r} in the code")
        if meaning != doc:
            out.append(f"{k}: meaning on the page {meaning!r}, in the code {doc!r}")
    if not any(k.startswith(MODEL_COPY) for k in documented):
        out.append(f"{MODEL_COPY}*: the row for the controller's model copy is not on the page")
    return out


def status_mismatches(page: str) -> list[str]:
    sections = {m.group(1): m.group(2) for m in re.finditer(r"^## ([^\n]+)\n(.*?)(?=^## |\Z)", page, re.M | re.S)}
    out = []
    for title, enum in EXIT_SECTIONS:
        if title not in sections:
            out.append(f"{enum.__name__}: no section '## {title}' on the page")
            continue
        rows = {int(r[0]): (unquote(r[1]), r[2]) for r in table_rows(sections[title]) if len(r) == 3}
        for m in enum:
            if int(m) not in rows:
                out.append(f"{enum.__name__}.{m.name} = {int(m)}: not on the page")
            elif rows[int(m)] != (m.name, m.doc):
                out.append(f"{enum.__name__} {int(m)}: on the page {rows[int(m)]!r}, in the code {(m.name, m.doc)!r}")
        values = {int(m) for m in enum}
        out += [f"{enum.__name__}: {v} on the page, not in the code" for v in rows if v not in values]
    return out


# -- the committed pages -------------------------------------------------------------------------
def test_scenario_keys_page_matches_the_code():
    problems = key_mismatches(KEYS_PAGE.read_text())
    assert not problems, "docs/scenario-keys.md is stale; run `make keys`:\n" + "\n".join(problems)
    assert KEYS_PAGE.read_text() == scenario_keys_md(), \
        "docs/scenario-keys.md: its values agree, its text not (layout, order, intro); run `make keys`"


def test_exit_statuses_page_matches_the_enums():
    problems = status_mismatches(STATUS_PAGE.read_text())
    assert not problems, "docs/exit-statuses.md is stale; run `make keys`:\n" + "\n".join(problems)
    assert STATUS_PAGE.read_text() == exit_statuses_md(), \
        "docs/exit-statuses.md: its values agree, its text not (layout, order, intro); run `make keys`"


def test_the_pages_say_they_are_generated_and_how():
    for page in (KEYS_PAGE, STATUS_PAGE):
        first = page.read_text().splitlines()[0]
        assert "Generated" in first and "`make keys`" in first, page


def test_a_key_default_is_what_a_scenario_without_it_gets():
    """The page's defaults are the fields' (describe); a section built with other values for its
    sub-section would make them wrong."""
    built = to_dict(from_mapping({}))
    wrong = []
    for key, default, _ in describe(Scenario):
        value: Any = built
        for part in key.split("."):
            value = value[part]
        if value != plain(default):
            wrong.append(f"{key}: the field says {default!r}, a scenario without it gets {value!r}")
    assert wrong == []


# -- the checks fail on a stale page (what the committed pages must not do) -------------------------
def _with(page: str, old: str, new: str) -> str:
    assert page.count(old) == 1, old
    return page.replace(old, new)


def test_a_stale_default_or_meaning_is_named():
    page = scenario_keys_md()
    assert key_mismatches(page) == []
    settle = next(d for k, d, _ in describe(Scenario) if k == "controller.estimator.settle_s")
    row = "| `controller.estimator.settle_s` |"
    stale = _with(page, f"{row} `{settle}` |", f"{row} `0.08` |")      # the README's stale value
    assert key_mismatches(stale) == [f"controller.estimator.settle_s: default 0.08 on the page, {settle!r} in the code"]
    assert key_mismatches(_with(page, "| `can.dbc_path` | `\"\"` |", "| `can.dbc_path` | `dbc/x.dbc` |")) == \
        ["can.dbc_path: default dbc/x.dbc on the page, '' in the code"]
    assert key_mismatches(_with(page, "| `can.log_formats` | `[log]` |", "| `can.log_formats` | `[log, blf]` |")) == \
        ["can.log_formats: default [log, blf] on the page, ['log'] in the code"]
    reworded = _with(page, "| d(mu)/d(lambda) sought", "| d(mu)/d(lambda) wanted")
    assert [p.split(":")[0] for p in key_mismatches(reworded)] == ["controller.estimator.target_slope"]
    dropped = re.sub(r"^\| `plant.dt_s` .*\n", "", page, flags=re.M)
    assert key_mismatches(dropped) == ["plant.dt_s: not on the page (the code's default: 2e-05)"]
    added = page + "| `plant.warp_factor` | `9` | engage |\n"
    assert key_mismatches(added) == ["plant.warp_factor: on the page, but the code has no such key"]


def test_a_stale_exit_status_is_named():
    page = exit_statuses_md()
    assert status_mismatches(page) == []
    renumbered = _with(page, "| 7 | `LATE_START` |", "| 8 | `LATE_START` |")
    assert status_mismatches(renumbered) == ["ExitStatus.LATE_START = 7: not on the page",
                                             "ExitStatus: 8 on the page, not in the code"]
    reworded = _with(page, f"| {NodeExit.PEER_LOST.doc} |", "| a peer was rude |")
    assert [p.split(":")[0] for p in status_mismatches(reworded)] == ["NodeExit 3"]
    dropped = re.sub(r"^\| 125 \|.*\n", "", page, flags=re.M)
    assert status_mismatches(dropped) == ["WrapperExit.NOT_RUN = 125: not on the page"]


# -- the code uses the statuses ------------------------------------------------------------------
def test_the_enums_keep_their_values():
    """Scripts, CI and the lead's tools read these numbers: a renumbering is a change of interface."""
    assert {m.name: int(m) for m in ExitStatus} == {
        "OK": 0, "RESULT_FAILED": 1, "BAD_INPUT": 2, "NODE_DIED": 3, "WALL_TIME_EXCEEDED": 4,
        "REALTIME_NOT_HELD": 5, "RECORDER_LOST_FRAMES": 6, "LATE_START": 7, "SIGINT": 130, "SIGTERM": 143}
    assert {m.name: int(m) for m in NodeExit} == {
        "OK": 0, "UNPLANNED_END": 1, "BAD_INPUT": 2, "PEER_LOST": 3, "REALTIME_NOT_HELD": 4, "LATE_START": 6}
    assert str(ExitStatus.SIGINT) == "130" and f"{NodeExit.LATE_START}" == "6"   # the number in messages


def script_statuses(script: str) -> set[int]:
    """The statuses a shell script gives of its own: `exit N`, `die "..." N`, `${2:-N}`, and
    128 + N for a trap's `on_signal NAME N`; comments aside."""
    script = re.sub(r"(^|\s)#.*$", "", script, flags=re.M)
    found = {int(n) for n in re.findall(r"\bexit (\d+)\b", script)}
    found |= {int(n) for n in re.findall(r"\bdie \"[^\"]*\" (\d+)", script)}
    found |= {int(n) for n in re.findall(r"\$\{2:-(\d+)\}", script)}
    found |= {128 + int(n) for n in re.findall(r"on_signal [A-Z]+ (\d+)", script)}
    return found - {0}


def test_the_wrapper_scripts_exit_with_listed_statuses():
    used = set().union(*(script_statuses((ROOT / s).read_text()) for s in WRAPPERS))
    listed = {int(m) for m in WrapperExit}
    assert used - listed == set(), "a wrapper's own exit status is not in WrapperExit"
    assert listed - used == set(), "WrapperExit lists a status no wrapper gives"
    assert script_statuses('die "no guest" 126\ntrap \'on_signal QUIT 3\' QUIT\n# (exit 9)\n') == {126, 131}


# Where an exit status is made: every function of the CLI, and the run's, the node's and sim's code.
STATUS_CODE = ("abs_hil/cli/*.py", "abs_hil/rig/orchestrator.py", "abs_hil/rig/sim.py", "abs_hil/rig/calibration.py",
               "abs_hil/node/link.py", "abs_hil/analysis/runways.py", "abs_hil/campaign/replay.py")


def bare_statuses(source: str) -> list[int]:
    """Lines that return an exit status as a bare number: `return 2`, `return x, 1`, `... else 1`, or
    give one to a name `code`/`rc`/`exit_code` (also in a tuple, a comparison or a default)."""
    def ints(node: ast.AST | None) -> list[ast.Constant]:
        if isinstance(node, ast.Constant) and type(node.value) is int:
            return [node]
        if isinstance(node, (ast.Tuple, ast.List)):
            return [c for e in node.elts for c in ints(e)]
        if isinstance(node, ast.IfExp):
            return ints(node.body) + ints(node.orelse)
        return []

    def names(node: ast.AST) -> set[str]:
        return {n.id for n in ast.walk(node) if isinstance(n, ast.Name)} | \
            {n.attr for n in ast.walk(node) if isinstance(n, ast.Attribute)}

    status_names = {"code", "rc", "exit_code", "accept"}
    lines = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Return):
            value = node.value.elts[-1] if isinstance(node.value, ast.Tuple) else node.value   # (summary, code)
            if isinstance(value, ast.Call) and isinstance(value.func, ast.Name) and value.func.id == "next":
                value = value.args[-1]        # next((first failure ...), default)
            lines += [c.lineno for c in ints(value)]
        elif isinstance(node, ast.keyword) and node.arg in status_names:
            lines += [c.lineno for c in ints(node.value)]
        elif isinstance(node, ast.Assign) and any(names(t) & status_names for t in node.targets):
            lines += [c.lineno for c in ints(node.value)]
        elif isinstance(node, ast.Compare) and names(node.left) & status_names:
            lines += [c.lineno for comp in node.comparators for c in ints(comp)]
        elif isinstance(node, ast.arguments):
            for arg, default in zip(node.args[len(node.args) - len(node.defaults):], node.defaults):
                if arg.arg in status_names:
                    lines += [c.lineno for c in ints(default)]
    return sorted(lines)


def test_exit_statuses_are_named_not_numbers():
    bare = [f"{path.relative_to(ROOT)}:{line}" for pattern in STATUS_CODE for path in sorted(ROOT.glob(pattern))
            for line in bare_statuses(path.read_text())]
    assert bare == [], "use abs_hil/exit_status.py's ExitStatus / NodeExit there"


@pytest.mark.parametrize("source", [
    "def _do(args):\n    return 2\n",
    "def _do(args):\n    return ExitStatus.OK if ok else 1\n",
    "def land(s):\n    return summary, 1\n",
    "reason, code = 'stopped', 0\n",
    "if rc == 4:\n    pass\n",
    "def burst(accept=(0, 1)):\n    pass\n",
    "burst(scn, accept=(0, 6))\n",
    "def land(s):\n    return summary, 0 if stopped else 1\n",
    "def _do(args):\n    return next((c for c in codes if c), 1)\n",
])
def test_a_bare_status_is_found(source):
    assert bare_statuses(source) != []


def test_named_statuses_and_other_numbers_pass():
    assert bare_statuses("def f():\n    return ExitStatus.OK\n\ndef g():\n    return 0.0, n + 1\n"
                         "x = [1, 2]\nreason, code = 'stopped', ExitStatus.OK\n") == []


# -- docs/results.md (abs_hil/rig/results_page.py, `make docs`) ----------------------------------
def test_the_results_page_is_what_the_committed_runs_give():
    from abs_hil.rig.results_page import PAGE, render
    page = (ROOT / PAGE).read_text()
    assert page == render(ROOT), ("docs/results.md differs from the committed runs it is made from: "
                                  "python -m abs_hil.rig.results_page")


def test_the_results_pages_sim_landings_are_todays(paper_summary):
    """docs/sim/sim.json's paper landing is today's `sim`: a change that moves the landing fails here
    until the page's landings are landed again (python -m abs_hil.rig.results_page --sim)."""
    import json

    from abs_hil.rig.results_page import SIM_JSON, SIM_LANDINGS
    sim = json.loads((ROOT / SIM_JSON).read_text())
    assert sorted(sim["landings"]) == sorted(key for key, *_ in SIM_LANDINGS)
    bldc = sim["landings"]["bldc"]
    assert bldc["stop_time_s"] == paper_summary["stop_time_s"]
    assert bldc["stop_distance_m"] == paper_summary["stop_distance_m"]
    assert bldc["max_slip_after_1s"] == paper_summary["max_slip_after_1s"]
