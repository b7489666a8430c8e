"""A recorded run, read back for the checks: topic CSVs (runs/<run>/data/*.csv, the monitor's and
the tap's), the CAN frames the tap saw (data/can_frames.csv), the diagnostics (data/diagnostics.csv)
and the runner's process record (hiltest_run.json). Signals are named ``/topic.field`` or
``DbcMessage.Signal``; each comes back as time (s, sim clock) and values.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from nodes.hiltest.errors import RecordingError
from nodes.hiltest.topics import csv_stem

CAN_FRAMES_CSV = "can_frames.csv"  # sim_s, wall_s, id, extended, dlc, data (hex)
DIAGNOSTICS_CSV = "diagnostics.csv"  # sim_s, wall_s, stamp_s, name, level, message, key, value
RUN_RECORD = "hiltest_run.json"


@dataclass(frozen=True)
class Series:
    name: str
    t_s: np.ndarray
    values: np.ndarray  # float, or object (strings) for text fields

    def window(self, t0: float | None, t1: float | None) -> Series:
        mask = np.ones(len(self.t_s), dtype=bool)
        if t0 is not None:
            mask &= self.t_s >= t0 - 1e-9
        if t1 is not None:
            mask &= self.t_s <= t1 + 1e-9
        return Series(self.name, self.t_s[mask], self.values[mask])


@dataclass(frozen=True)
class CanFrames:
    sim_s: np.ndarray
    wall_s: np.ndarray
    ids: np.ndarray
    data: list[bytes]


def split_signal(ref: str) -> tuple[str, str]:
    """'/plant/state.vehicle_speed_m_s' -> ('/plant/state', 'vehicle_speed_m_s'); 'Motor_1.Engine_Speed' likewise."""
    topic, dot, field = ref.rpartition(".")
    if not dot or not topic or not field:
        raise RecordingError(f"signal {ref!r}: expected /topic.field or DbcMessage.Signal")
    return topic, field


def _column(raw: list[str]) -> np.ndarray:
    if raw and all(x == "" for x in raw):
        return np.array(raw, dtype=object)  # an empty text field (e.g. ShiftStatus.fault), not NaN
    try:
        return np.array([float(x) if x not in ("", "nan") else math.nan for x in raw], dtype=float)
    except ValueError:
        return np.array(raw, dtype=object)


class Recording:
    """Lazy reader of one run folder."""

    def __init__(self, run_dir: Path) -> None:
        self.run_dir = Path(run_dir)
        self.data_dir = self.run_dir / "data"
        self._tables: dict[str, dict[str, np.ndarray]] = {}
        self._can_series: dict[str, Series] = {}
        self.t0_s = self._time_origin()

    def _time_origin(self) -> float:
        """0 in lockstep (sim time starts at 0); in real time the stamps are wall-clock epoch
        seconds, and times are counted from the first plant state, so windows mean the same."""
        path = self.data_dir / f"{csv_stem('/plant/state')}.csv"
        try:
            with path.open(newline="", encoding="utf-8") as handle:
                rows = csv.reader(handle)
                next(rows)
                first = float(next(rows)[0])
        except (OSError, StopIteration, ValueError, IndexError):
            return 0.0
        return first if first > 1e8 else 0.0

    # --- ROS topics -----------------------------------------------------------------------------
    def table(self, topic: str) -> dict[str, np.ndarray]:
        if topic not in self._tables:
            path = self.data_dir / f"{csv_stem(topic)}.csv"
            if not path.is_file():
                raise RecordingError(f"topic {topic}: no recording {path}")
            with path.open(newline="", encoding="utf-8") as handle:
                rows = list(csv.reader(handle))
            if not rows:
                raise RecordingError(f"topic {topic}: {path} is empty")
            header, body = rows[0], [r for r in rows[1:] if len(r) == len(rows[0])]
            table = {name: _column([r[i] for r in body]) for i, name in enumerate(header)}
            if "t_s" in table and table["t_s"].dtype != object:
                table["t_s"] = table["t_s"] - self.t0_s
            self._tables[topic] = table
        return self._tables[topic]

    def topics(self) -> list[str]:
        return sorted(p.stem for p in self.data_dir.glob("*.csv") if p.name not in (CAN_FRAMES_CSV, DIAGNOSTICS_CSV))

    def series(self, ref: str) -> Series:
        """A signal by name: a ROS topic field, or a DBC message's signal (decoded from the CAN log)."""
        topic, field = split_signal(ref)
        if topic.startswith("/"):
            table = self.table(topic)
            if field not in table:
                fields = ", ".join(k for k in table if k != "t_s")
                raise RecordingError(f"{ref}: {topic} has no field {field!r} (fields: {fields})")
            return Series(ref, table["t_s"], table[field])
        return self.can_signal(topic, field)

    # --- CAN ------------------------------------------------------------------------------------
    @cached_property
    def can_frames(self) -> CanFrames:
        path = self.data_dir / CAN_FRAMES_CSV
        if not path.is_file():
            raise RecordingError(f"no CAN recording {path} (the tap records it; was the CAN bridge in the graph?)")
        sim, wall, ids, data = [], [], [], []
        with path.open(newline="", encoding="utf-8") as handle:
            for row in csv.DictReader(handle):
                sim.append(float(row["sim_s"]) - self.t0_s)
                wall.append(float(row["wall_s"]))
                ids.append(int(row["id"]) | ((1 << 31) if row["extended"] == "1" else 0))
                data.append(bytes.fromhex(row["data"]))
        return CanFrames(np.array(sim), np.array(wall), np.array(ids, dtype=np.int64), data)

    @cached_property
    def codec(self):  # noqa: ANN201 - can_bridge's DbcCodec
        from can_bridge.dbc_codec import DbcCodec

        return DbcCodec()

    def frames_of(self, message: str) -> tuple[np.ndarray, np.ndarray, list[bytes]]:
        """(sim_s, wall_s, payloads) of one DBC message."""
        from can_bridge.dbc_codec import frame_key
        from can_bridge.errors import EncodeError

        try:
            spec = self.codec.spec(message)
        except EncodeError as error:
            raise RecordingError(f"{message}: {error}") from error
        frames = self.can_frames
        mask = frames.ids == frame_key(spec.frame_id, spec.is_extended_id)
        idx = np.nonzero(mask)[0]
        return frames.sim_s[idx], frames.wall_s[idx], [frames.data[i] for i in idx]

    def can_signal(self, message: str, signal: str) -> Series:
        key = f"{message}.{signal}"
        if key not in self._can_series:
            from can_bridge.errors import CanBridgeError, EncodeError

            try:
                spec = self.codec.spec(message)
            except EncodeError as error:
                raise RecordingError(f"{key}: {error}") from error
            if signal not in spec.signal_names:
                raise RecordingError(f"{key}: no such DBC signal ({message} has: {', '.join(spec.signal_names)})")
            sim, _, payloads = self.frames_of(message)
            t_out, v_out = [], []
            for t, payload in zip(sim, payloads):
                try:
                    decoded = self.codec.decode(spec.frame_id, spec.is_extended_id, payload)
                except CanBridgeError:
                    continue  # bad checksum / DLC: not a value (the checksum check counts these)
                t_out.append(t)
                v_out.append(decoded.values[signal])
            self._can_series[key] = Series(key, np.array(t_out), np.array(v_out, dtype=float))
        return self._can_series[key]

    # --- diagnostics and the run record -----------------------------------------------------------
    @cached_property
    def diagnostics(self) -> list[dict[str, str]]:
        path = self.data_dir / DIAGNOSTICS_CSV
        if not path.is_file():
            raise RecordingError(f"no diagnostics recording {path}")
        with path.open(newline="", encoding="utf-8") as handle:
            reader = csv.DictReader(handle)
            rows = list(reader)
        if "stamp_s" not in (reader.fieldnames or []):
            raise RecordingError(f"{path}: no stamp_s column (recorded by a tap older than the diagnostics' stamps)")
        for row in rows:
            row["sim_s"] = str(float(row["sim_s"]) - self.t0_s)
            row["stamp_s"] = str(float(row["stamp_s"]) - self.t0_s)
        return rows

    @cached_property
    def run_record(self) -> dict:
        path = self.run_dir / RUN_RECORD
        if not path.is_file():
            raise RecordingError(f"no run record {path} (written by nodes.hiltest.graph_run)")
        return json.loads(path.read_text(encoding="utf-8"))
