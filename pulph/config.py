"""Declared case parameters: units, defaults, ranges; parsing and checking of --set.

A case declares a frozen dataclass whose fields are made with :func:`param`. Only
those fields can be overridden, and every value is parsed and range-checked before
any work starts. The same checks run on every rank, so every rank fails alike.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any


class ConfigError(ValueError):
    """Bad user input; the message is one line naming the problem and the choices."""


class CaseFileError(ConfigError):
    """A user's case file failed to load or build. Unlike other bad input it may have
    happened on some ranks only (the others may then wait in a collective), so the command
    line reports it from the failing rank and aborts every rank (exit 2)."""


def param(default, unit: str = "", help: str = "", lo=None, hi=None, lo_open=False,
          hi_open=False, choices=None, allow_inf=False):
    """A case parameter with its unit, description and valid range.

    ``lo``/``hi`` bound numbers (open bounds with ``lo_open``/``hi_open``), ``choices``
    lists the valid strings, ``allow_inf`` accepts ``inf`` for a float.
    """
    meta = dict(unit=unit, help=help, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open,
                choices=tuple(choices) if choices else None, allow_inf=allow_inf)
    return dataclasses.field(default=default, metadata=meta)


def describe(params_cls) -> list[tuple[str, Any, str, str, str]]:
    """(name, default, unit, range text, help) per declared parameter."""
    rows = []
    for f in dataclasses.fields(params_cls):
        m = f.metadata
        rows.append((f.name, f.default, m.get("unit", ""), _range_text(m), m.get("help", "")))
    return rows


def _range_text(m) -> str:
    if m.get("choices"):
        return "one of " + ", ".join(m["choices"])
    lo, hi = m.get("lo"), m.get("hi")
    if lo is None and hi is None:
        return ""
    left = "(" if m.get("lo_open") else "["
    right = ")" if m.get("hi_open") else "]"
    return f"{left}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{right}"


def _parse(f: dataclasses.Field, text: str):
    kind = type(f.default)
    name = f.name
    try:
        if kind is bool:
            low = text.strip().lower()
            if low in ("1", "true", "yes", "on"):
                return True
            if low in ("0", "false", "no", "off"):
                return False
            raise ValueError
        if kind is int:
            return int(text)
        if kind is float:
            return float(text)
        return str(text)
    except ValueError:
        raise ConfigError(f"parameter {name}={text!r} is not a valid {kind.__name__}") from None


def check(f: dataclasses.Field, value) -> None:
    """Raise ConfigError if ``value`` is outside the declared range of field ``f``."""
    m, name = f.metadata, f.name
    if m.get("choices") and value not in m["choices"]:
        raise ConfigError(f"parameter {name}={value!r} is not valid; choose one of "
                          + ", ".join(m["choices"]))
    if isinstance(value, bool) or not isinstance(value, int | float):
        return
    if isinstance(value, float) and math.isnan(value):
        raise ConfigError(f"parameter {name}=nan is not a number")
    if isinstance(value, float) and math.isinf(value) and not m.get("allow_inf"):
        raise ConfigError(f"parameter {name}={value} must be finite")
    lo, hi = m.get("lo"), m.get("hi")
    bad = (lo is not None and (value < lo or (m.get("lo_open") and value == lo))) or (
        hi is not None and (value > hi or (m.get("hi_open") and value == hi)))
    if bad:
        raise ConfigError(f"parameter {name}={value} is out of range; valid: {_range_text(m)}")


def resolve(params_cls, overrides: list[str] | dict[str, Any]):
    """Build the parameters from KEY=VALUE strings (or a dict), checking each.

    Raises ConfigError for an unknown key (listing the valid ones), a value that does not
    parse, or one out of range.
    """
    fields = {f.name: f for f in dataclasses.fields(params_cls)}
    values: dict[str, Any] = {}
    items = overrides.items() if isinstance(overrides, dict) else split_pairs(overrides)
    for key, raw in items:
        if key not in fields:
            raise ConfigError(f"unknown parameter {key!r}; valid: " + ", ".join(fields))
        f = fields[key]
        v = _parse(f, raw) if isinstance(raw, str) else raw
        if type(f.default) is float and isinstance(v, int) and not isinstance(v, bool):
            v = float(v)
        check(f, v)
        values[key] = v
    for f in fields.values():
        if f.name not in values:
            check(f, f.default)
    return params_cls(**values)


def split_pairs(pairs: list[str]):
    """(key, value) for each KEY=VALUE string, stripped; ConfigError on a missing '=' or a
    key given twice (the command line would otherwise keep one of them silently)."""
    seen = {}
    for item in pairs:
        if "=" not in item:
            raise ConfigError(f"expected KEY=VALUE, got {item!r}")
        key, value = item.split("=", 1)
        key, value = key.strip(), value.strip()
        if key in seen:
            raise ConfigError(f"{key} is given twice ({key}={seen[key]} and {key}={value}); "
                              "give it once")
        seen[key] = value
        yield key, value
