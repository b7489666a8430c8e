"""The results contract of scripts/validate.sh and scripts/bench.sh.

One figure = one JSON object per line:
``{"suite": ..., "metric": ..., "value": number, "unit": ..., "target": ..., "ok": bool}``.
Suites return lists of :class:`Metric`; the runner prints the table and writes the lines.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from typing import IO, Iterable


@dataclass(frozen=True)
class Metric:
    suite: str
    metric: str
    value: float
    unit: str
    target: str   # human-readable target, e.g. "<= 0.5" or "report"
    ok: bool

    def to_json(self) -> str:
        record = asdict(self)
        value = float(self.value)
        # JSON has no NaN/inf: a non-finite figure is written as null and can never be ok.
        record["value"] = value if math.isfinite(value) else None
        record["ok"] = bool(self.ok) and math.isfinite(value)
        return json.dumps(record)

    @classmethod
    def from_json(cls, line: str) -> "Metric":
        """The inverse of ``to_json`` (null is read back as NaN)."""
        record = json.loads(line)
        return cls(**{**record, "value": float("nan") if record["value"] is None else float(record["value"])})


def check(suite: str, metric: str, value: float, unit: str, *, le: float | None = None,
          ge: float | None = None) -> Metric:
    """A metric with a numeric bound: ``le`` (value <= le) and/or ``ge`` (value >= ge)."""
    value = float(value)
    ok = math.isfinite(value)
    parts = []
    if le is not None:
        ok = ok and value <= le
        parts.append(f"<= {le:g}")
    if ge is not None:
        ok = ok and value >= ge
        parts.append(f">= {ge:g}")
    return Metric(suite, metric, value, unit, " and ".join(parts) or "report", ok)


def report(suite: str, metric: str, value: float, unit: str) -> Metric:
    """A figure that is reported, not judged (ok whenever it is finite)."""
    value = float(value)
    return Metric(suite, metric, value, unit, "report", math.isfinite(value))


def format_table(metrics: Iterable[Metric]) -> str:
    rows = [("suite", "metric", "value", "unit", "target", "ok")]
    for m in metrics:
        rows.append((m.suite, m.metric, f"{m.value:.6g}", m.unit, m.target, "PASS" if m.to_json().endswith("true}") else "FAIL"))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)) for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def write_jsonl(metrics: Iterable[Metric], stream: IO[str]) -> None:
    for m in metrics:
        stream.write(m.to_json() + "\n")
