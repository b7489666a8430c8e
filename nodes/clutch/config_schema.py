"""Build validated frozen dataclasses from YAML mappings.

Each dataclass field declares its allowed range in ``metadata={"range": (lo, hi)}``; a
missing or unknown key, a wrong type or an out-of-range value raises
:class:`ClutchConfigError` naming the dotted key and the allowed range, so a bad
``clutch.yaml`` fails at load time instead of misbehaving at run time.
"""
from __future__ import annotations

import math
from dataclasses import fields, is_dataclass
from typing import Any, Mapping, TypeVar, get_type_hints

from nodes.clutch.errors import ClutchConfigError

T = TypeVar("T")


def build(cls: type[T], mapping: Any, where: str) -> T:
    """Instantiate dataclass ``cls`` from ``mapping``; ``where`` is the dotted key for messages."""
    if not isinstance(mapping, Mapping):
        raise ClutchConfigError(f"{where}: expected a mapping, got {type(mapping).__name__}")
    hints = get_type_hints(cls)
    names = {f.name for f in fields(cls)}
    unknown = sorted(set(mapping) - names)
    if unknown:
        raise ClutchConfigError(f"{where}: unknown key(s) {unknown}; allowed: {sorted(names)}")
    values: dict[str, Any] = {}
    for f in fields(cls):
        key = f"{where}.{f.name}"
        if f.name not in mapping:
            raise ClutchConfigError(f"{key}: missing")
        values[f.name] = _convert(hints[f.name], mapping[f.name], key, f.metadata.get("range"))
    try:
        return cls(**values)
    except ClutchConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise ClutchConfigError(f"{where}: {exc}") from exc


def _convert(hint: Any, raw: Any, key: str, bounds: tuple[float, float] | None) -> Any:
    if is_dataclass(hint):
        return build(hint, raw, key)
    if hint is bool:
        if not isinstance(raw, bool):
            raise ClutchConfigError(f"{key}: expected true/false, got {raw!r}")
        return raw
    if hint is int:
        if isinstance(raw, bool) or not isinstance(raw, int):
            raise ClutchConfigError(f"{key}: expected an integer, got {raw!r}")
        _check_range(key, raw, bounds)
        return raw
    if hint is float:
        value = _as_float(raw, key)
        _check_range(key, value, bounds)
        return value
    if getattr(hint, "__origin__", None) is tuple:
        if not isinstance(raw, (list, tuple)) or len(raw) < 2:
            raise ClutchConfigError(f"{key}: expected a list of at least 2 numbers, got {raw!r}")
        values = tuple(_as_float(v, f"{key}[{i}]") for i, v in enumerate(raw))
        for i, v in enumerate(values):
            _check_range(f"{key}[{i}]", v, bounds)
        return values
    raise ClutchConfigError(f"{key}: unsupported field type {hint!r}")


def _as_float(raw: Any, key: str) -> float:
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        raise ClutchConfigError(f"{key}: expected a number, got {raw!r}")
    value = float(raw)
    if not math.isfinite(value):
        raise ClutchConfigError(f"{key}: must be finite, got {raw!r}")
    return value


def _check_range(key: str, value: float, bounds: tuple[float, float] | None) -> None:
    if bounds is not None and not bounds[0] <= value <= bounds[1]:
        raise ClutchConfigError(f"{key} = {value!r} out of range [{bounds[0]:g}, {bounds[1]:g}]")


def rng(lo: float, hi: float) -> dict[str, tuple[float, float]]:
    """Field metadata for an allowed closed range ``[lo, hi]``."""
    return {"range": (lo, hi)}
