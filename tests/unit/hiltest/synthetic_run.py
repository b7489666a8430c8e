"""A synthetic run folder (made here, labelled so) for the check engine's unit tests: the same
files the monitor and the tap write, with signals whose answers are known by construction."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from can_bridge.dbc_codec import DbcCodec
from can_bridge.params import BridgeParams
from can_bridge.signals import SignalMapper
from nodes.plant.state import PlantState

DT_S = 0.01


def write_csv(path: Path, header: list[str], rows) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        writer.writerows(rows)


def make_run(
    run_dir: Path,
    *,
    torque_peak_nm: float = 800.0,
    gears=(1, 2, 3),
    counter_jump_at: int | None = None,
    motor1_gap_after_s: float | None = None,
    dtc_at_s: float | None = None,
    nan_at_s: float | None = None,
    died: str | None = None,
) -> Path:
    t = np.arange(0, 10 + 1e-9, DT_S)
    pedal = np.where(t >= 2.0, 0.5, 0.0)
    speed = np.clip((t - 2.0) * 2.0, 0, None)  # m/s
    engine = 80.0 + 10.0 * t  # rad/s
    torque = torque_peak_nm * np.exp(-(((t - 4.0) / 0.3) ** 2))  # a bump at 4 s
    if nan_at_s is not None:
        speed = speed.copy()
        speed[int(round(nan_at_s / DT_S))] = np.nan
    write_csv(
        run_dir / "data" / "plant_state.csv",
        ["t_s", "vehicle_speed_m_s", "engine_speed_rad_s", "drive_shaft_torque_left_nm"],
        [(f"{a:.3f}", b, c, d) for a, b, c, d in zip(t, speed, engine, torque)],
    )
    write_csv(
        run_dir / "data" / "driver_input.csv", ["t_s", "accelerator_pedal"], [(f"{a:.3f}", b) for a, b in zip(t, pedal)]
    )
    # gear: first gear at 3 s, then one gear every 2 s
    gear = np.zeros_like(t, dtype=int)
    for i, g in enumerate(gears):
        gear[t >= 3.0 + 2.0 * i] = g
    state = np.where((t > 5) & (t < 5.5), "UPSHIFT", "DRIVING")
    write_csv(
        run_dir / "data" / "shift_status.csv",
        ["t_s", "current_gear", "state"],
        [(f"{a:.3f}", b, c) for a, b, c in zip(t, gear, state)],
    )
    # CAN: Motor_1 every 10 ms (wall = 100 + sim), Bremse_1 with its counter, from the plant values
    codec = DbcCodec()
    rows = []
    motor1 = codec.spec("Motor_1")
    bremse1 = codec.spec("Bremse_1")
    # every Bremse_1 signal as the bridge sends it at standstill (flags, lamps, torque requests ...)
    standstill = SignalMapper(codec, BridgeParams.load()).map(PlantState())["Bremse_1"]
    sequence = codec.encode_sequence("Bremse_1", {**standstill, "Vehicle_Speed": 0.0})
    counter = 0
    for i, ts in enumerate(t):
        if motor1_gap_after_s is None or ts < motor1_gap_after_s:
            data = codec.encode(
                "Motor_1",
                {
                    "Engine_Speed": engine[i] * 60 / (2 * np.pi),
                    "Inner_Torque": 0,
                    "Torque_Without_Intervention": 0,
                    "Accelerator_Pedal": pedal[i] * 100,
                    "Mech_Loss_Torque": 0,
                    "Driver_Demand_Torque": 0,
                    "Idle_Switch": 0,
                    "Kickdown_Switch": 0,
                    "Clutch_Switch": 0,
                },
            )
            rows.append((f"{ts:.6f}", f"{100 + ts:.6f}", motor1.frame_id, 0, 8, data.hex()))
        if i % 2 == 0:
            if counter_jump_at is not None and i // 2 == counter_jump_at:
                counter = (counter + 3) % 16
            data = sequence[counter]
            counter = (counter + 1) % 16
            rows.append((f"{ts:.6f}", f"{100 + ts + 0.001:.6f}", bremse1.frame_id, 0, 8, data.hex()))
    write_csv(run_dir / "data" / "can_frames.csv", ["sim_s", "wall_s", "id", "extended", "dlc", "data"], rows)
    # arrived 0.4 s after their stamps (a lagging tap): the checks judge the stamps
    diag = [("1.4", "101", "1.0", "can_bridge: measuring blocks", 0, "ok", "001.1", "850")]
    if dtc_at_s is not None:
        diag.append(
            (f"{dtc_at_s + 0.4}", "0", f"{dtc_at_s}", "can_bridge: fault memory", 1, "1 DTC", "DTC 00283", "active")
        )
    else:
        diag.append(("1.4", "0", "1.0", "can_bridge: fault memory", 0, "no DTC", "count", "0"))
    write_csv(
        run_dir / "data" / "diagnostics.csv",
        ["sim_s", "wall_s", "stamp_s", "name", "level", "message", "key", "value"],
        diag,
    )
    children = [
        {
            "name": n,
            "returncode": 0,
            "expected_exit": n == "driver",
            "died_during_run": n == died,
            "fault_killed": False,
        }
        for n in ("plant", "clutch", "shift", "driver")
    ]
    (run_dir / "hiltest_run.json").write_text(json.dumps({"children": children}), encoding="utf-8")
    return run_dir
