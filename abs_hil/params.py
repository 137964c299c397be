"""Typed parameter dataclasses built from plain mappings (YAML), with range checks.

Every parameter section of the rig is a frozen dataclass whose fields carry their unit in the
name and their valid range in the field metadata (`param(...)`). `build(cls, mapping, path)`
turns a mapping into such a dataclass, refusing unknown keys, wrong types and out-of-range
values with a `ScenarioError` that names the dotted key.
"""

from __future__ import annotations

import dataclasses
import functools
import typing
from typing import Any, Mapping


class ScenarioError(ValueError):
    """A scenario or parameter value is malformed; the message names the dotted key."""


def param(default: Any = dataclasses.MISSING, *, gt: float | None = None, ge: float | None = None,
          lt: float | None = None, le: float | None = None, choices: tuple | None = None,
          doc: str = "", default_factory: Any = dataclasses.MISSING) -> Any:
    """A dataclass field with a documented valid range."""
    metadata = {"gt": gt, "ge": ge, "lt": lt, "le": le, "choices": choices, "doc": doc}
    if default_factory is not dataclasses.MISSING:
        return dataclasses.field(default_factory=default_factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def _check_range(value: Any, meta: Mapping[str, Any], key: str) -> None:
    choices = meta.get("choices")
    if choices is not None and value not in choices:
        raise ScenarioError(f"{key}: {value!r} is not one of {', '.join(map(str, choices))}")
    if not isinstance(value, (int, float)) or isinstance(value, bool):
        return
    if value != value:  # NaN
        raise ScenarioError(f"{key}: NaN is not a valid value")
    for bound, test, word in (("gt", lambda v, b: v > b, ">"), ("ge", lambda v, b: v >= b, ">="),
                              ("lt", lambda v, b: v < b, "<"), ("le", lambda v, b: v <= b, "<=")):
        b = meta.get(bound)
        if b is not None and not test(value, b):
            raise ScenarioError(f"{key}: {value!r} is out of range (must be {word} {b})")


def _coerce(value: Any, hint: Any, key: str) -> Any:
    origin = typing.get_origin(hint)
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        if isinstance(value, hint):
            return value
        if not isinstance(value, Mapping):
            raise ScenarioError(f"{key}: expected a mapping, got {type(value).__name__}")
        return build(hint, value, key)
    if origin is typing.Union or (origin is not None and str(origin) == "<class 'types.UnionType'>"):
        args = typing.get_args(hint)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(value, arg, key)
            except ScenarioError as exc:
                errors.append(str(exc))
        raise ScenarioError(errors[0] if errors else f"{key}: invalid value {value!r}")
    if origin is dict:
        if not isinstance(value, Mapping):
            raise ScenarioError(f"{key}: expected a mapping, got {type(value).__name__}")
        return dict(value)
    if origin in (tuple, list):
        if not isinstance(value, (list, tuple)):
            raise ScenarioError(f"{key}: expected a list, got {type(value).__name__}")
        (item,) = typing.get_args(hint)[:1] or (Any,)
        items = [_coerce(v, item, f"{key}[{i}]") for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if hint is Any:
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ScenarioError(f"{key}: expected a number, got {value!r}")
        return float(value)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ScenarioError(f"{key}: expected an integer, got {value!r}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ScenarioError(f"{key}: expected true or false, got {value!r}")
        return value
    if hint is str:
        if isinstance(value, bool):     # YAML 1.1: off, on, yes, no
            raise ScenarioError(f"{key}: expected a string, got {value!r} (YAML reads off, on, yes and no as "
                                "true or false: quote it, e.g. 'off')")
        if not isinstance(value, str):
            raise ScenarioError(f"{key}: expected a string, got {value!r}")
        return value
    raise ScenarioError(f"{key}: unsupported parameter type {hint!r}")


@functools.cache
def field_hints(cls: type) -> Mapping[str, Any]:
    """The resolved field types of dataclass `cls`, once per class: typing.get_type_hints compiles
    every string annotation (`from __future__ import annotations`) anew on each call, and a scenario
    builds some twenty dataclasses per load."""
    return typing.get_type_hints(cls)


def build(cls: type, mapping: Mapping[str, Any] | None, path: str = "") -> Any:
    """Build dataclass `cls` from `mapping`; missing keys take their defaults."""
    mapping = {} if mapping is None else mapping
    if not isinstance(mapping, Mapping):
        raise ScenarioError(f"{path or 'scenario'}: expected a mapping, got {type(mapping).__name__}")
    hints = field_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key in mapping:
        if key not in fields:
            dotted = f"{path}.{key}" if path else str(key)
            known = ", ".join(sorted(fields))
            raise ScenarioError(f"{dotted}: unknown key (known here: {known})")
    kwargs = {}
    for name, f in fields.items():
        dotted = f"{path}.{name}" if path else name
        if name in mapping:
            value = _coerce(mapping[name], hints[name], dotted)
        elif dataclasses.is_dataclass(hints[name]) and f.default is dataclasses.MISSING \
                and f.default_factory is dataclasses.MISSING:
            value = build(hints[name], {}, dotted)
        else:
            continue
        _check_range(value, f.metadata, dotted)
        kwargs[name] = value
    try:
        obj = cls(**kwargs)
    except TypeError as exc:
        raise ScenarioError(f"{path or 'scenario'}: {exc}") from None
    check = getattr(obj, "check", None)
    if check is not None:
        check(path)  # cross-field rules; raises ScenarioError naming the key
    return obj


def to_dict(obj: Any) -> Any:
    """A dataclass tree as plain data (for summary.json and YAML)."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_dict(v) for k, v in obj.items()}
    return obj


def describe(cls: type, path: str = "") -> list[tuple[str, Any, str]]:
    """(dotted key, default, doc) for every leaf parameter, for docs/scenario-keys.md (`make keys`)."""
    rows = []
    hints = field_hints(cls)
    for f in dataclasses.fields(cls):
        dotted = f"{path}.{f.name}" if path else f.name
        hint = hints[f.name]
        if isinstance(hint, type) and dataclasses.is_dataclass(hint):
            rows.extend(describe(hint, dotted))
            continue
        default = f.default if f.default is not dataclasses.MISSING else (
            f.default_factory() if f.default_factory is not dataclasses.MISSING else None)
        rows.append((dotted, default, f.metadata.get("doc", "")))
    return rows
