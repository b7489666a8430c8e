"""The check engine: evaluates parsed checks (nodes/hiltest/sentences.py) on a recorded run.

Every check gives a verdict (pass / fail / error), its measured value, the limit and the sim time
of the first violation. An error is a check that could not be judged (a missing signal, a trigger
that never came): never counted as a pass.

Over 400 lines: the catalogue of check kinds, one function each, and the evaluate() that dispatches
to them; one place to read what a sentence means.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from nodes.hiltest import diag_protocol as dp
from nodes.hiltest.errors import RecordingError
from nodes.hiltest.recording import Recording, Series
from nodes.hiltest.sentences import CheckSpec, Condition
from nodes.hiltest.verdict import ERROR, FAIL, PASS, CheckResult

OPS: dict[str, Callable] = {
    "<": np.less,
    "<=": np.less_equal,
    ">": np.greater,
    ">=": np.greater_equal,
    "==": np.equal,
    "!=": np.not_equal,
}


def _first(t: np.ndarray, mask: np.ndarray) -> float | None:
    idx = np.nonzero(mask)[0]
    return float(t[idx[0]]) if len(idx) else None


def _holds(values: np.ndarray, cond: Condition) -> np.ndarray:
    if isinstance(cond.value, str):
        if values.dtype != object or cond.op not in ("==", "!="):
            raise RecordingError(f"{cond.text()}: a text value compares only with == or != on a text field")
        equal = np.array([v == cond.value for v in values], dtype=bool)
        return equal if cond.op == "==" else ~equal
    if values.dtype == object:
        raise RecordingError(f"{cond.text()}: {cond.signal} is a text field; compare it with == 'TEXT'")
    values = np.abs(values) if cond.absolute else values
    with np.errstate(invalid="ignore"):
        return OPS[cond.op](values, cond.value)


def _series(rec: Recording, name: str, spec: CheckSpec, absolute: bool = False) -> Series:
    series = rec.series(name).window(spec.t0_s, spec.t1_s)
    if len(series.t_s) == 0:
        raise RecordingError(f"{name}: no samples in the window {spec.t0_s} .. {spec.t1_s} s")
    if absolute and series.values.dtype != object:
        series = Series(series.name, series.t_s, np.abs(series.values))
    return series


def _result(spec: CheckSpec, name: str, verdict: str, value: float, limit: str, **kw) -> CheckResult:
    return CheckResult(name, spec.text, verdict, float(value), limit, window_s=(spec.t0_s, spec.t1_s), **kw)


def check_bounds(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    cond: Condition = spec.parts["cond"]
    s = _series(rec, cond.signal, spec)
    holds = _holds(s.values, cond)
    numeric = s.values.dtype != object
    vals = np.abs(s.values) if (numeric and cond.absolute) else s.values
    limit = f"{cond.op} {cond.value:g}" if isinstance(cond.value, float) else f"{cond.op} {cond.value}"
    mode = spec.parts["mode"]
    upper = cond.op in ("<", "<=")
    if mode == "always":
        bad = ~holds
    elif mode == "never":
        bad = holds
    else:  # at least once / eventually
        ok = bool(holds.any())
        t_hit = _first(s.t_s, holds)
        value = (float(np.nanmin(vals)) if upper else float(np.nanmax(vals))) if numeric else float(holds.sum())
        return _result(
            spec,
            name,
            PASS if ok else FAIL,
            value,
            f"{mode}: {limit}",
            signals=(cond.signal,),
            detail=f"first true at {t_hit:.3f} s" if ok else "never true in the window",
            first_violation_s=None if ok else float(s.t_s[-1]),
        )
    first = _first(s.t_s, bad)
    if numeric:
        worst_upper = (mode == "always") == upper
        value = float(np.nanmax(vals)) if worst_upper else float(np.nanmin(vals))
        if np.isnan(vals).any():
            bad = bad | np.isnan(vals)
            first = _first(s.t_s, bad)
    else:
        value = float(bad.sum())
    count = int(bad.sum())
    return _result(
        spec,
        name,
        FAIL if count else PASS,
        value,
        f"{mode}: {limit}",
        signals=(cond.signal,),
        first_violation_s=first,
        detail=f"{count} of {len(bad)} samples violate" if count else f"{len(bad)} samples",
    )


def _first_true_after(rec: Recording, cond: Condition, t_from: float, spec: CheckSpec) -> float | None:
    s = rec.series(cond.signal).window(t_from, spec.t1_s)
    return _first(s.t_s, _holds(s.values, cond)) if len(s.t_s) else None


def check_within(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    event: Condition = spec.parts["event"]
    within = spec.parts["within_s"]
    trigger: Condition | None = spec.parts["trigger"]
    signals = (event.signal,) + ((trigger.signal,) if trigger else ())
    if trigger is None:
        t_trigger = spec.parts["at_s"]
        what = f"t = {t_trigger:g} s"
    else:
        t_trigger = _first_true_after(rec, trigger, spec.t0_s or 0.0, spec)
        what = trigger.text()
        if t_trigger is None:
            return _result(
                spec,
                name,
                ERROR,
                math.nan,
                f"<= {within:g} s",
                unit="s",
                signals=signals,
                detail=f"the trigger ({what}) never happened: nothing to judge",
            )
    t_event = _first_true_after(rec, event, t_trigger, spec)
    delay = math.nan if t_event is None else t_event - t_trigger
    ok = t_event is not None and delay <= within + 1e-9
    detail = (
        f"{event.text()} {delay:.3f} s after {what}" if t_event is not None else f"{event.text()} never after {what}"
    )
    return _result(
        spec,
        name,
        PASS if ok else FAIL,
        delay,
        f"<= {within:g} s",
        unit="s",
        signals=signals,
        first_violation_s=None if ok else t_trigger + within,
        detail=detail,
        markers_s=(t_trigger,),
    )


def check_sequence(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    s = _series(rec, spec.parts["signal"], spec, spec.parts["absolute"])
    changes = [s.values[0]] + [v for prev, v in zip(s.values[:-1], s.values[1:]) if v != prev]
    times = [s.t_s[0]] + [t for prev, v, t in zip(s.values[:-1], s.values[1:], s.t_s[1:]) if v != prev]
    wanted = spec.parts["values"]
    matched, at = 0, []
    for v, t in zip(changes, times):
        if matched < len(wanted) and v == wanted[matched]:
            matched += 1
            at.append(float(t))
    seen = " -> ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in changes[:20])
    ok = matched == len(wanted)
    return _result(
        spec,
        name,
        PASS if ok else FAIL,
        matched,
        f"{len(wanted)} of {len(wanted)} in order",
        signals=(spec.parts["signal"],),
        markers_s=tuple(at),
        first_violation_s=None if ok else float(s.t_s[-1]),
        detail=f"seen {seen}",
    )


def statistic(values: np.ndarray, stat: str) -> float:
    if stat == "max":
        return float(np.max(values))
    if stat == "min":
        return float(np.min(values))
    if stat == "mean":
        return float(np.mean(values))
    if stat == "rms":
        return float(np.sqrt(np.mean(values**2)))
    if stat == "std":
        return float(np.std(values))
    if stat == "max_abs":
        return float(np.max(np.abs(values)))
    return float(np.percentile(values, float(stat[1:])))


def check_statistic(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    p = spec.parts
    s = _series(rec, p["signal"], spec, p["absolute"])
    if s.values.dtype == object or np.isnan(s.values).any():
        return _result(
            spec,
            name,
            ERROR,
            math.nan,
            f"{p['op']} {p['limit']:g}",
            signals=(p["signal"],),
            detail="not a number in every sample (text field or NaN)",
        )
    value = statistic(s.values, p["stat"])
    ok = bool(OPS[p["op"]](value, p["limit"]))
    first = None if ok else _first(s.t_s, ~OPS[p["op"]](s.values, p["limit"]))
    return _result(
        spec,
        name,
        PASS if ok else FAIL,
        value,
        f"{p['stat']} {p['op']} {p['limit']:g}",
        signals=(p["signal"],),
        first_violation_s=first,
        detail=f"{p['stat']} over {len(s.values)} samples",
    )


def _frames(rec: Recording, spec: CheckSpec) -> tuple[np.ndarray, np.ndarray, list[bytes]]:
    sim, wall, payloads = rec.frames_of(spec.parts["message"])
    mask = np.ones(len(sim), dtype=bool)
    if spec.t0_s is not None:
        mask &= sim >= spec.t0_s
    if spec.t1_s is not None:
        mask &= sim <= spec.t1_s
    idx = np.nonzero(mask)[0]
    return sim[idx], wall[idx], [payloads[i] for i in idx]


def _bus_in_window(rec: Recording, spec: CheckSpec) -> np.ndarray:
    """Which recorded frames (of any message) lie in the check's sim-time window."""
    sim = rec.can_frames.sim_s
    return (sim >= (spec.t0_s if spec.t0_s is not None else -math.inf)) & (
        sim <= (spec.t1_s if spec.t1_s is not None else math.inf)
    )


def check_cycle(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    p = spec.parts
    period, tol, agg = p["period_s"], p["tolerance"], p["aggregate"]
    limit = f"{period * 1e3:g} ms ± {tol * 100:g} % ({agg})"
    sim, wall, _ = _frames(rec, spec)
    all_frames = rec.can_frames
    in_window = _bus_in_window(rec, spec)
    if len(sim) < 2:
        return _result(
            spec,
            name,
            FAIL,
            math.nan,
            limit,
            unit="ms",
            detail=f"{len(sim)} frames in the window: the message is missing",
            first_violation_s=spec.t0_s or 0.0,
        )
    intervals = np.diff(wall)
    t_of = sim[1:]
    bus_end = float(all_frames.wall_s[in_window].max())  # the bus was alive until here
    if bus_end - wall[-1] > period * (1 + tol):  # the message stopped before the others
        intervals = np.append(intervals, bus_end - wall[-1])
        t_of = np.append(t_of, sim[-1])
    bad = np.abs(intervals - period) > tol * period
    if agg == "every":
        value = float(intervals[np.argmax(np.abs(intervals - period))])
        ok = not bad.any()
    else:
        value = float(np.mean(intervals)) if agg == "mean" else float(np.percentile(intervals, float(agg[1:])))
        ok = abs(value - period) <= tol * period
    return _result(
        spec,
        name,
        PASS if ok else FAIL,
        value * 1e3,
        limit,
        unit="ms",
        first_violation_s=None if ok else _first(t_of, bad),
        detail=f"{int(bad.sum())} of {len(intervals)} intervals outside; max {intervals.max() * 1e3:.2f} ms",
    )


def check_counter(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    from can_bridge.errors import CanBridgeError

    spec_msg = rec.codec.spec(spec.parts["message"])
    counter_signal = spec_msg.integrity.counter_signal
    sim, _, payloads = _frames(rec, spec)
    checksum_mode = spec.kind == "checksum"
    if not checksum_mode and counter_signal is None:
        return _result(
            spec, name, ERROR, math.nan, "0 jumps", detail=f"{spec_msg.name} has no alive counter in the DBC"
        )
    if checksum_mode and spec_msg.integrity.checksum_byte is None:
        return _result(spec, name, ERROR, math.nan, "0 bad", detail=f"{spec_msg.name} has no checksum in the DBC")
    if len(sim) < 2:
        return _result(spec, name, FAIL, math.nan, "0 jumps", detail=f"{len(sim)} frames: the message is missing")
    bad_t, counters, t_counters = [], [], []
    for t, payload in zip(sim, payloads):
        try:
            decoded = rec.codec.decode(spec_msg.frame_id, spec_msg.is_extended_id, payload)
        except CanBridgeError:
            bad_t.append(float(t))
            continue
        if decoded.counter is not None:
            counters.append(decoded.counter)
            t_counters.append(float(t))
    op, limit = spec.parts.get("op", "=="), spec.parts.get("limit", 0.0)
    if checksum_mode:
        return _result(
            spec,
            name,
            PASS if OPS[op](len(bad_t), limit) else FAIL,
            len(bad_t),
            f"bad checksums {op} {limit:g}",
            first_violation_s=bad_t[0] if bad_t else None,
            detail=f"{len(bad_t)} of {len(sim)} frames",
        )
    modulo = 16
    jumps = [t for prev, c, t in zip(counters[:-1], counters[1:], t_counters[1:]) if c != (prev + 1) % modulo]
    return _result(
        spec,
        name,
        PASS if OPS[op](len(jumps), limit) else FAIL,
        len(jumps),
        f"jumps {op} {limit:g}",
        first_violation_s=jumps[0] if jumps else None,
        detail=f"{len(jumps)} jumps in {len(counters)} frames ({len(bad_t)} with a bad checksum not counted)",
    )


def check_timeouts(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    """Silences of a message longer than ``timeout_s`` on the bus clock, as a receiver's timeout
    monitor counts them: between its frames, and from its last frame to the end of the bus traffic
    in the window (a message that stopped for good is one timeout)."""
    p = spec.parts
    timeout_s, op, limit = p["timeout_s"], p["op"], p["limit"]
    text = f"timeouts ({timeout_s * 1e3:g} ms) {op} {limit:g}"
    sim, wall, _ = _frames(rec, spec)
    frames = rec.can_frames
    in_window = _bus_in_window(rec, spec)
    if not in_window.any():
        raise RecordingError(f"no CAN frames at all in the window {spec.t0_s} .. {spec.t1_s} s")
    bus_wall = frames.wall_s[in_window]
    edges_wall = np.concatenate(([bus_wall.min()], wall, [bus_wall.max()]))
    edges_sim = np.concatenate(([frames.sim_s[in_window].min()], sim, [frames.sim_s[in_window].max()]))
    silences = np.diff(edges_wall)
    over = silences > timeout_s
    count = int(over.sum())
    return _result(
        spec,
        name,
        PASS if OPS[op](count, limit) else FAIL,
        count,
        text,
        first_violation_s=_first(edges_sim[:-1], over),
        detail=f"{len(sim)} frames; longest silence {silences.max() * 1e3:.0f} ms",
    )


def check_can_matches(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    p = spec.parts
    message, signal = p["can"].split(".", 1)
    can = rec.can_signal(message, signal).window(spec.t0_s, spec.t1_s)
    plant = rec.series(p["signal"])
    tol = p["tolerance"] if p["tolerance"] is not None else rec.codec.signal_resolution(message, signal)
    lo_range, hi_range = rec.codec.signal_range(message, signal)
    if len(can.t_s) == 0:
        return _result(spec, name, FAIL, math.nan, f"<= {tol:g}", detail="no decoded frames in the window")
    values = plant.values * p["scale"]
    values = np.abs(values) if p["absolute"] else values
    values = np.clip(values, lo_range, hi_range)
    lag = p["lag_s"]
    lo_idx = np.searchsorted(plant.t_s, can.t_s - lag, side="left")
    hi_idx = np.searchsorted(plant.t_s, can.t_s + lag, side="right")
    # A frame is judged only where its whole band was recorded: the monitor's recording can end
    # before the tap's, and a frame's sim stamp (the tap's latest sim time) can trail the state it
    # encodes by up to the lag (a CI run: plant states to 5.57 s, frames to 6.00 s, 78 "mismatches"
    # against an incomplete band, 10 of them stamped before 5.57 s). The rest is counted.
    end_s = float(plant.t_s[-1]) - lag if len(plant.t_s) else -math.inf
    after_end = can.t_s > end_s + 1e-9
    excess = np.full(len(can.t_s), math.nan)
    for i, (a, b) in enumerate(zip(lo_idx, hi_idx)):
        if b > a and not after_end[i]:
            band = values[a:b]
            excess[i] = max(0.0, float(band.min()) - can.values[i], can.values[i] - float(band.max()))
    judged = ~np.isnan(excess)
    if not judged.any():
        return _result(spec, name, ERROR, math.nan, f"<= {tol:g}", detail="no plant samples near the frames")
    bad = judged & (excess > tol + 1e-9)
    value = float(np.nanmax(excess))
    return _result(
        spec,
        name,
        FAIL if bad.any() else PASS,
        value,
        f"<= {tol:g} beyond the plant's band (±{lag:g} s)",
        signals=(p["can"], p["signal"]),
        first_violation_s=_first(can.t_s, bad),
        detail=f"{int(bad.sum())} of {int(judged.sum())} frames off by more than {tol:g}"
        + (
            f"; {int(after_end.sum())} after {end_s:.2f} s (the last plant state - the lag) not judged"
            if after_end.any()
            else ""
        ),
    )


def _diag_rows(rec: Recording, suffix: str) -> list[dict[str, str]]:
    rows = [r for r in rec.diagnostics if r["name"].endswith(suffix)]
    if not rows:
        raise RecordingError(
            f"the run published no '{suffix}' diagnostics (protocol: nodes/hiltest/diag_protocol.py; "
            f"the CAN bridge publishes its fault memory and the measuring blocks a case's checks name)"
        )
    return rows


def check_measuring_block(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    p = spec.parts
    key = dp.block_key(p["group"], p["field"])
    suffix = dp.MEASURING_BLOCKS_SUFFIX if p.get("address") is None else dp.blocks_status_suffix(p["address"])
    try:
        rows = [r for r in _diag_rows(rec, suffix) if r["key"] == key]
    except RecordingError as error:
        return _result(spec, name, ERROR, math.nan, f"{p['op']} {p['limit']:g}", detail=str(error))
    rows = [
        r
        for r in rows
        if (spec.t0_s is None or float(r["stamp_s"]) >= spec.t0_s)
        and (spec.t1_s is None or float(r["stamp_s"]) <= spec.t1_s)
    ]
    if not rows:
        return _result(
            spec, name, ERROR, math.nan, f"{p['op']} {p['limit']:g}", detail=f"block {key} never read in the window"
        )
    t = np.array([float(r["stamp_s"]) for r in rows])
    v = np.array([float(r["value"]) for r in rows])
    bad = ~OPS[p["op"]](v, p["limit"])
    if bad.any():
        worst = float(v[bad][0])
    else:
        worst = float(v.max()) if p["op"] in ("<", "<=") else float(v.min()) if p["op"] in (">", ">=") else float(v[0])
    return _result(
        spec,
        name,
        FAIL if bad.any() else PASS,
        worst,
        f"{p['op']} {p['limit']:g}",
        first_violation_s=_first(t, bad),
        detail=f"{int(bad.sum())} of {len(v)} readings violate",
    )


def check_dtc(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    p = spec.parts
    rows = _diag_rows(rec, dp.FAULT_MEMORY_SUFFIX)
    stored = sorted(
        float(r["stamp_s"])
        for r in rows
        if r["key"] == dp.dtc_key(p["code"]) and r["value"].strip().lower() in dp.DTC_PRESENT_STATES
    )
    at = p["at_s"] or 0.0
    stored = [t for t in stored if t >= at - 1e-9]
    if not p["present"]:
        return _result(
            spec,
            name,
            FAIL if stored else PASS,
            len(stored),
            "absent",
            first_violation_s=stored[0] if stored else None,
            detail=f"DTC {p['code']} reported {len(stored)} times",
        )
    if not stored:
        return _result(
            spec,
            name,
            FAIL,
            math.nan,
            "present",
            first_violation_s=at + (p["within_s"] or 0.0),
            detail=f"DTC {p['code']} never stored",
        )
    delay = stored[0] - at
    ok = p["within_s"] is None or delay <= p["within_s"] + 1e-9
    return _result(
        spec,
        name,
        PASS if ok else FAIL,
        delay,
        f"present within {p['within_s']:g} s" if p["within_s"] else "present",
        unit="s",
        first_violation_s=None if ok else at + p["within_s"],
        detail=f"stored {delay:.3f} s after {at:g} s",
    )


def check_health_nodes(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    died = [c for c in rec.run_record["children"] if c.get("died_during_run") and not c.get("fault_killed")]
    detail = (
        ", ".join(f"{c['name']} (exit {c['returncode']})" for c in died)
        or f"{len(rec.run_record['children'])} processes, none died"
    )
    return _result(
        spec,
        name,
        FAIL if died else PASS,
        len(died),
        "0 died",
        detail=detail,
        first_violation_s=min((c.get("died_at_sim_s") or 0.0 for c in died), default=None) if died else None,
    )


def check_health_nan(rec: Recording, spec: CheckSpec, name: str) -> CheckResult:
    count, first, where = 0, None, ""
    if not rec.topics():
        raise RecordingError(f"no topic recordings in {rec.data_dir}: nothing to judge")
    for stem in rec.topics():
        table = rec.table("/" + stem)  # csv_stem is injective enough for the lookup by path
        t = table["t_s"]
        for field, values in table.items():
            if values.dtype == object:
                continue
            nan = ~np.isfinite(values)
            if nan.any():
                count += int(nan.sum())
                t_nan = float(t[np.argmax(nan)])
                if first is None or t_nan < first:
                    first, where = t_nan, f"{stem}.{field}"
    return _result(
        spec,
        name,
        FAIL if count else PASS,
        count,
        "0 NaN/inf",
        first_violation_s=first,
        detail=f"first in {where}" if count else f"{len(rec.topics())} topics clean",
    )


EVALUATORS = {
    "bounds": check_bounds,
    "within": check_within,
    "sequence": check_sequence,
    "statistic": check_statistic,
    "cycle": check_cycle,
    "counter": check_counter,
    "checksum": check_counter,
    "timeouts": check_timeouts,
    "can_matches": check_can_matches,
    "measuring_block": check_measuring_block,
    "dtc": check_dtc,
    "health_nodes": check_health_nodes,
    "health_nan": check_health_nan,
}


def evaluate(rec: Recording, spec: CheckSpec, name: str = "") -> CheckResult:
    """One check on one run; a missing signal or recording becomes an ``error`` verdict with the reason."""
    name = name or spec.text
    try:
        return EVALUATORS[spec.kind](rec, spec, name)
    except (RecordingError, KeyError, ValueError) as error:
        return CheckResult(
            name,
            spec.text,
            ERROR,
            math.nan,
            "",
            detail=f"{type(error).__name__}: {error}",
            window_s=(spec.t0_s, spec.t1_s),
        )
