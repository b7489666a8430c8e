"""Writer and reader of the VCDS measuring-block log layout (facts: can_vw_pq.md).

Line 1 date, line 2 ``part no,,component``, blank, group line, field names, TIME line,
units line, then rows ``,t,v1,v2,v3,v4,t,...``: each group has its own time column (s).
"""
from __future__ import annotations

import csv
import datetime as dt
from dataclasses import dataclass
from typing import IO, Sequence

FIELDS_PER_GROUP = 4
GROUP_LETTERS = "ABC"


@dataclass(frozen=True)
class GroupColumns:
    """Header data of one logged group."""

    number: int
    names: tuple[str, ...]
    units: tuple[str, ...]


def format_value(value: float) -> str:
    """Plain decimal, up to 4 decimals, no exponent (VCDS shows display values)."""
    text = f"{value:.4f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _pad(items: Sequence[str]) -> list[str]:
    return list(items) + [""] * (FIELDS_PER_GROUP - len(items))


class VcdsCsvWriter:
    """Writes the header at construction and one row per polling round."""

    def __init__(self, stream: IO[str], part_number: str, component: str, groups: Sequence[GroupColumns],
                 started: dt.datetime | None = None) -> None:
        if not 1 <= len(groups) <= len(GROUP_LETTERS):
            raise ValueError(f"VCDS logs 1..3 groups, got {len(groups)}")
        self._stream = stream
        self._groups = list(groups)
        started = started or dt.datetime.now()
        stream.write(started.strftime("%A,%d,%B,%Y,%H:%M:%S") + "\n")
        stream.write(f"{part_number},,{component}\n\n")
        writer = csv.writer(stream, lineterminator="\n")
        group_line, names, time_line, units = [""], [""], [""], ["Marker"]
        for letter, group in zip(GROUP_LETTERS, self._groups):
            group_line += [f"Group {letter}:", f"'{group.number:03d}", "", "", ""]
            names += [""] + _pad(group.names)
            time_line += ["TIME"] + [""] * FIELDS_PER_GROUP
            units += ["STAMP"] + [f" {u}" for u in _pad(group.units)]
        for line in (group_line, names, time_line, units):
            writer.writerow(line)
        self._writer = writer

    def write_row(self, samples: Sequence[tuple[float, Sequence[float]]]) -> None:
        """One (time s, values) per group, in header order."""
        row = [""]
        for time_s, values in samples:
            row += [f"{time_s:.2f}"] + _pad([format_value(v) for v in values])
        self._writer.writerow(row)
        self._stream.flush()


@dataclass
class VcdsLog:
    """A parsed log: header fields and, per group, the list of (time, values)."""

    date_line: str
    part_number: str
    component: str
    groups: list[int]
    names: list[list[str]]
    samples: list[list[tuple[float, list[float]]]]


def read_vcds_csv(text: str) -> VcdsLog:
    """Parse a log written in the VCDS layout (ours or VCDS's own)."""
    lines = text.splitlines()
    rows = list(csv.reader(lines[3:]))
    part = lines[1].split(",")
    group_line, names_line, units_index = rows[0], rows[1], 3
    groups = [int(group_line[i + 1].lstrip("'")) for i in range(1, len(group_line), 5) if group_line[i].startswith("Group")]
    names = [[n for n in names_line[2 + 5 * g: 6 + 5 * g] if n] for g in range(len(groups))]
    samples: list[list[tuple[float, list[float]]]] = [[] for _ in groups]
    for row in rows[units_index + 1:]:
        for g in range(len(groups)):
            cells = row[1 + 5 * g: 6 + 5 * g]
            if cells and cells[0]:
                samples[g].append((float(cells[0]), [float(c) for c in cells[1:] if c != ""]))
    return VcdsLog(lines[0], part[0], part[-1], groups, names, samples)
