"""Measuring-block group tables (one YAML per control-unit address) -> validated data.

Each field names its formula type and its source: a name from plant_quantities.QUANTITIES
or ``const:<value>`` for a quantity the plant does not model.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import yaml

from can_bridge import measuring_blocks
from can_bridge.errors import ConfigError
from can_bridge.plant_quantities import QUANTITIES
from nodes.plant.state import PlantState

GROUPS_DIR: Path = Path(__file__).resolve().parents[1] / "msgs_schemas" / "groups"
MAX_FIELDS_PER_GROUP = 4


@dataclass(frozen=True)
class GroupField:
    """One displayed value of a group: name and unit as VCDS shows them, formula, source."""

    name: str
    unit: str
    formula: int
    source: str
    read: Callable[[PlantState], float]


@dataclass(frozen=True)
class GroupTable:
    """All groups of one control unit, plus the identification VCDS logs in its header."""

    address: int
    part_number: str
    component: str
    groups: dict[int, tuple[GroupField, ...]]


def _source_reader(source: str, where: str) -> Callable[[PlantState], float]:
    if source.startswith("const:"):
        try:
            value = float(source[len("const:"):])
        except ValueError as exc:
            raise ConfigError(f"{where}: source {source!r} is not const:<number>") from exc
        return lambda _state: value
    if source not in QUANTITIES:
        raise ConfigError(f"{where}: source {source!r} not in {sorted(QUANTITIES)} or const:<number>")
    return QUANTITIES[source]


def _int(value: Any, where: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ConfigError(f"{where}={value!r} must be an integer in [{low}, {high}]")
    return value


def load_group_table(path: Path) -> GroupTable:
    """Parse and validate one group table."""
    try:
        doc = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"cannot read group table {path}: {exc}") from exc
    if not isinstance(doc, dict) or not isinstance(doc.get("groups"), dict):
        raise ConfigError(f"{path}: expected keys address, part_number, component, groups")
    address = _int(doc.get("address"), f"{path}: address", 1, 0x7F)
    groups: dict[int, tuple[GroupField, ...]] = {}
    for number, entries in doc["groups"].items():
        where = f"{path}: groups.{number}"
        _int(number, where, 1, 255)
        if not isinstance(entries, list) or not 1 <= len(entries) <= MAX_FIELDS_PER_GROUP:
            raise ConfigError(f"{where}: expected a list of 1..{MAX_FIELDS_PER_GROUP} fields")
        fields_: list[GroupField] = []
        for i, entry in enumerate(entries):
            field_where = f"{where}[{i}]"
            if not isinstance(entry, dict) or set(entry) - {"name", "unit", "formula", "source"}:
                raise ConfigError(f"{field_where}: expected keys name, unit, formula, source")
            formula = _int(entry.get("formula"), f"{field_where}.formula", 0, 255)
            if formula not in measuring_blocks.FORMULAS:
                raise ConfigError(f"{field_where}.formula=0x{formula:02X} not in "
                                  f"{[hex(k) for k in sorted(measuring_blocks.FORMULAS)]}")
            source = str(entry.get("source", ""))
            fields_.append(GroupField(str(entry.get("name", "")), str(entry.get("unit", "")), formula,
                                      source, _source_reader(source, f"{field_where}.source")))
        groups[number] = tuple(fields_)
    return GroupTable(address, str(doc.get("part_number", "")), str(doc.get("component", "")), groups)


def load_default_tables() -> dict[int, GroupTable]:
    """Engine (01) and ABS (03) tables shipped in msgs_schemas/groups, keyed by address."""
    tables = [load_group_table(GROUPS_DIR / name) for name in ("engine_01.yaml", "abs_03.yaml")]
    return {t.address: t for t in tables}
