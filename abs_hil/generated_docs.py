"""The reference pages generated from the code, so that they cannot go stale unseen:
docs/scenario-keys.md from the parameter dataclasses (`param(..., doc=...)`, `describe`) and
docs/exit-statuses.md from abs_hil/exit_status.py. `make keys` (`python -m abs_hil.generated_docs`)
writes both; tests/test_generated_docs.py compares the committed pages with the code, key by key.
"""

from __future__ import annotations

import argparse
import inspect
import sys
from pathlib import Path
from typing import Any, Callable

import yaml

from abs_hil.config.scenario import Scenario
from abs_hil.exit_status import DocumentedStatus, ExitStatus, NodeExit, WrapperExit
from abs_hil.params import describe, to_dict

REGENERATE = "make keys"
MODEL_COPY = "controller.model."   # the controller's model copy: the plant's keys again, in one row


def generated_line(source: str) -> str:
    return (f"_Generated from {source} by `{REGENERATE}`; edit the code, not this page "
            "(tests/test_generated_docs.py compares the two)._")


def default_cell(value: Any) -> str:
    """A default as one would write it in a scenario file: lists and mappings in YAML's flow
    style, the empty string as "" (an empty code span would not render), None as null."""
    if isinstance(value, str):
        return value if value else '""'
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (tuple, list, dict)):
        return yaml.safe_dump(to_dict(value), default_flow_style=True, width=10_000).strip()
    return str(value)


def cell(text: str) -> str:
    """Text for a table cell: a | would end the cell."""
    return text.replace("|", "\\|")


def key_rows() -> list[tuple[str, str, str]]:
    """(key, default, meaning) for every scenario key, in the dataclasses' order."""
    rows = [(key, default_cell(default), doc) for key, default, doc in describe(Scenario)
            if not key.startswith(MODEL_COPY)]
    rows.append((f"{MODEL_COPY}<aircraft, aero, wheel, tire>.*", "the plant's values",
                 "the controller's own model copy; override any key to study mismatch"))
    return rows


def scenario_keys_md() -> str:
    lines = [generated_line("the parameter dataclasses (their `param(..., doc=...)`)"), "",
             "# Scenario keys", "",
             "Every key can be set in a scenario file or with `--set dotted.key=value` (docs/model.md, Scenarios "
             "and keys). The default is what a scenario that does not set the key gets; "
             "`scenarios/paper.yaml` sets some to the paper's values.", "",
             "| key | default | meaning |", "|---|---|---|"]
    for key, default, doc in key_rows():
        code_default = default if key.startswith(MODEL_COPY) else f"`{default}`"
        lines.append(f"| `{key}` | {cell(code_default)} | {cell(doc)} |")
    return "\n".join(lines) + "\n"


def one_line(doc: str | None) -> str:
    return " ".join(inspect.cleandoc(doc or "").split())


EXIT_SECTIONS: tuple[tuple[str, type[DocumentedStatus]], ...] = (
    ("`abs-hil`", ExitStatus),
    ("The node processes", NodeExit),
    ("The wrapper scripts", WrapperExit),
)


def exit_statuses_md() -> str:
    lines = [generated_line("abs_hil/exit_status.py"), "", "# Exit statuses"]
    for title, enum in EXIT_SECTIONS:
        lines += ["", f"## {title}", "", one_line(enum.__doc__), "",
                  "| status | name | meaning |", "|---|---|---|"]
        lines += [f"| {int(m)} | `{m.name}` | {cell(m.doc)} |" for m in enum]
    return "\n".join(lines) + "\n"


PAGES: dict[str, Callable[[], str]] = {
    "docs/scenario-keys.md": scenario_keys_md,
    "docs/exit-statuses.md": exit_statuses_md,
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m abs_hil.generated_docs", description=__doc__)
    parser.add_argument("root", nargs="?", default=".", help="the checkout to write into (default: .)")
    args = parser.parse_args(argv)
    root = Path(args.root)
    if not (root / "docs").is_dir():
        print(f"generated_docs: error: {root}: no docs/ folder here (run it in the checkout)", file=sys.stderr)
        return ExitStatus.BAD_INPUT
    for rel, render in PAGES.items():
        (root / rel).write_text(render())
        print(rel)
    return ExitStatus.OK


if __name__ == "__main__":
    sys.exit(main())
