"""Friction tables from CSV files: `tire.table.csv_path`, wherever a tire is (tire, a runway
segment's, the controller's model copy), read into the table's points when a scenario is loaded.

A scenario file's relative path is taken from the file's folder (`anchor_csv_paths`); one given
on the command line, from the working directory. The loaded scenario holds the points inline
(and the file's absolute path in `source`), so a run folder's scenario.yaml lands again without
the file. The points' rules are plant_node.params.table_problem's, named here by file and line.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any, Iterator

from abs_hil.params import ScenarioError, build
from plant_node.params import TireParams, table_problem

COLUMNS = ("slip", "mu")


def _tables(data: Any, path: str = "") -> Iterator[tuple[str, dict]]:
    """(dotted key, mapping) of every `tire.table` mapping in raw scenario data."""
    if isinstance(data, dict):
        for key, value in data.items():
            dotted = f"{path}.{key}" if path else str(key)
            if key == "tire" and isinstance(value, dict) and isinstance(value.get("table"), dict):
                yield f"{dotted}.table", value["table"]
            elif key != "tire":
                yield from _tables(value, dotted)
    elif isinstance(data, list):
        for i, value in enumerate(data):
            yield from _tables(value, f"{path}[{i}]")


def anchor_csv_paths(data: dict, folder: Path) -> None:
    """Make every relative `csv_path` in a scenario file's data relative to the file's folder."""
    for _, table in _tables(data):
        csv_path = table.get("csv_path")
        if isinstance(csv_path, str) and csv_path and not Path(csv_path).is_absolute():
            table["csv_path"] = str(folder / csv_path)


def inline_csv_tables(data: dict) -> None:
    """Read every table's `csv_path` into its `slip` and `mu`, in place; `source` keeps the file."""
    for key, table in _tables(data):
        csv_path = table.get("csv_path")
        if csv_path in (None, ""):
            continue
        if not isinstance(csv_path, str):
            raise ScenarioError(f"{key}.csv_path: expected a file name, got {csv_path!r}")
        if "slip" in table or "mu" in table:
            raise ScenarioError(f"{key}.csv_path: give the points inline (slip, mu) or in a file, not both")
        path = Path(csv_path).resolve()
        slip, mu = read_table_csv(path, f"{key}.csv_path")
        table.pop("csv_path")
        table.update(slip=slip, mu=mu, source=str(path))


def read_table_csv(path: Path, key: str) -> tuple[list[float], list[float]]:
    """The points of a CSV file: a header row naming the columns slip and mu (in either order),
    then one point a row; '#' lines and blank lines are skipped, and a spreadsheet's byte-order
    mark. Refused in one line naming `key`, the file and the line."""
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise ScenarioError(f"{key}: {path}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise ScenarioError(f"{key}: {path}: cannot read (not a UTF-8 text file)") from None
    rows = [(n, row) for n, row in enumerate(csv.reader(text.splitlines()), start=1)
            if row and "".join(row).strip() and not row[0].lstrip().startswith("#")]
    if not rows:
        raise ScenarioError(f"{key}: {path}: no header row (expected the columns {', '.join(COLUMNS)})")
    header_line, header = rows[0]
    names = [h.strip().lower() for h in header]
    if sorted(names) != sorted(COLUMNS):
        raise ScenarioError(f"{key}: {path}, line {header_line}: the header is {', '.join(header)}; expected "
                            f"the columns {', '.join(COLUMNS)}")
    at = {name: names.index(name) for name in COLUMNS}
    lines: list[int] = []
    columns: dict[str, list[float]] = {name: [] for name in COLUMNS}
    for n, row in rows[1:]:
        if len(row) != len(COLUMNS):
            raise ScenarioError(f"{key}: {path}, line {n}: {len(row)} values; expected {len(COLUMNS)} "
                                f"({', '.join(names)})")
        for name in COLUMNS:
            cell = row[at[name]].strip()
            try:
                columns[name].append(float(cell))
            except ValueError:
                raise ScenarioError(f"{key}: {path}, line {n}: {name} {cell!r} is not a number") from None
        lines.append(n)
    problem = table_problem(columns["slip"], columns["mu"])
    if problem is not None:
        column, i, what = problem
        where = "" if i is None else f", line {lines[i]}, {column}"
        raise ScenarioError(f"{key}: {path}{where}: {what}")
    return columns["slip"], columns["mu"]


def table_tire(path: Path) -> TireParams:
    """The table model on a CSV file's points (abs-hil surfaces and its figure)."""
    slip, mu = read_table_csv(path, "tire.table.csv_path")
    return build(TireParams, {"model": "table", "table": {"slip": slip, "mu": mu, "source": str(path)}}, "tire")
