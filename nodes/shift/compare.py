"""E-line shift map vs fuzzy strategy on the same drive cycle (suite "shift", issue 4).

    python -m nodes.shift.compare OUT_DIR [--cycle nedc.yaml] [--duration S]

Pure closed loop (nodes/shift/closed_loop.py): plant model + shift controller + the project's
clutch controller + the speed-tracking driver on the NEDC. Figures per strategy: fuel from the
plant's BSFC-map fuel integral in l/100 km, shift count, time share per engine-speed band, peak
jerk, speed-tracking error; a table (Markdown) and a plot in OUT_DIR.

Diesel density 0.832 kg/l at 15 degC: inside the EN 590 range 0.820-0.845 kg/l; the value of the
project brief (issue 4 task) for converting fuel mass to volume.
"""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import Callable

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from nodes.common.results import Metric, check, format_table, report  # noqa: E402
from nodes.driver.drive_cycle import NEDC_FILE, DriveCycle, load_cycle  # noqa: E402
from nodes.driver.speed_driver import SpeedDriver, load_speed_driver_params  # noqa: E402
from nodes.plant.state import PlantState  # noqa: E402
from nodes.shift.closed_loop import ClosedLoop, ClutchLike, DriverSample, RealClutch  # noqa: E402
from nodes.shift.params import load_shift_params  # noqa: E402
from nodes.shift.state_machine import ShiftController  # noqa: E402
from nodes.shift.strategy import make_strategy  # noqa: E402

SUITE = "shift"
DIESEL_DENSITY_KG_L = 0.832
RPM_BANDS = (0.0, 1000.0, 1500.0, 2000.0, 2500.0, 3000.0, 3500.0, np.inf)
R83_SPEED_TOLERANCE_KM_H = 2.0   # UN ECE R83 Annex 4a: +-2 km/h ...
R83_TIME_TOLERANCE_S = 1.0       # ... and +-1 s around the trace
STRATEGIES = ("eline", "fuzzy")


def run_cycle(strategy: str, cycle: DriveCycle, clutch_factory: Callable[[], ClutchLike] = RealClutch,
              duration_s: float | None = None) -> tuple[dict[str, np.ndarray], ShiftController, ClutchLike]:
    """One strategy on ``cycle`` from standstill in neutral; returns the trace."""
    from nodes.plant.model import PlantModel
    from nodes.plant.params import load_params
    params = load_shift_params(strategy=strategy)
    shift = ShiftController(params, make_strategy(params))
    plant = PlantModel(load_params(), 1e-3)
    clutch = clutch_factory()
    driver = SpeedDriver(load_speed_driver_params(), cycle)

    def drive(now_s: float, state: PlantState) -> DriverSample:
        pedal, brake = driver.step(now_s, state.vehicle_speed_m_s)
        return DriverSample(pedal, brake)

    trace = ClosedLoop(plant, shift, clutch, drive).run(duration_s or cycle.duration_s)
    return trace, shift, clutch


def tolerance_error_km_h(time_s: np.ndarray, speed_km_h: np.ndarray, cycle: DriveCycle) -> np.ndarray:
    """Distance of the speed from the R83 band: the trace shifted by up to +-1 s, widened by +-2 km/h."""
    shifts = np.linspace(-R83_TIME_TOLERANCE_S, R83_TIME_TOLERANCE_S, 21)
    refs = np.stack([cycle.speed_m_s_at(time_s + d) * 3.6 for d in shifts])
    upper = refs.max(axis=0) + R83_SPEED_TOLERANCE_KM_H
    lower = refs.min(axis=0) - R83_SPEED_TOLERANCE_KM_H
    return np.maximum(speed_km_h - upper, 0.0) + np.maximum(lower - speed_km_h, 0.0)


def cycle_figures(trace: dict[str, np.ndarray], cycle: DriveCycle) -> dict[str, float]:
    """Fuel, shifts, engine-speed bands, jerk and tracking error of one run."""
    t = trace["time_s"]
    v_km_h = trace["vehicle_speed_m_s"] * 3.6
    distance_km = float(trace["distance_m"][-1]) / 1e3
    fuel_l = float(trace["fuel_used_g"][-1]) / 1e3 / DIESEL_DENSITY_KG_L
    error = cycle.speed_m_s_at(t) * 3.6 - v_km_h
    rpm = trace["engine_speed_rad_s"] * 30.0 / np.pi
    jerk = np.abs(trace["jerk_m_s3"])
    shifts = np.diff(trace["shift_count"].astype(int))
    figures = {
        "fuel_l_100km": 100.0 * fuel_l / distance_km if distance_km > 0 else np.nan,
        "fuel_g": float(trace["fuel_used_g"][-1]),
        "distance_km": distance_km,
        "shift_count": float(trace["shift_count"][-1]),
        "peak_jerk_m_s3": float(jerk.max()),
        "p99_jerk_m_s3": float(np.percentile(jerk, 99.0)),
        "speed_error_rms_km_h": float(np.sqrt(np.mean(error ** 2))),
        "speed_error_max_km_h": float(np.max(np.abs(error))),
        "outside_r83_tolerance_max_km_h": float(tolerance_error_km_h(t, v_km_h, cycle).max()),
        "engine_stalls": float(np.count_nonzero(np.diff(trace["engine_stalled"].astype(int)) > 0)
                               + int(trace["engine_stalled"][0])),
        "faults": float(len({f for f in trace["fault"] if f})),
        "shift_events": float(np.count_nonzero(shifts > 0)),
    }
    for lo, hi in zip(RPM_BANDS, RPM_BANDS[1:]):
        share = float(np.mean((rpm >= lo) & (rpm < hi)))
        figures[f"time_share_{lo:.0f}_{'max' if np.isinf(hi) else f'{hi:.0f}'}_rpm"] = share
    return figures


def plot(traces: dict[str, dict[str, np.ndarray]], cycle: DriveCycle, path: Path) -> None:
    """Speed vs trace, gear and engine speed of both strategies over the cycle."""
    fig, axes = plt.subplots(3, 1, figsize=(12, 9), sharex=True)
    t_ref = np.linspace(0.0, cycle.duration_s, 4000)
    axes[0].plot(t_ref, cycle.speed_m_s_at(t_ref) * 3.6, "k-", lw=1, label=f"{cycle.name} trace")
    for name, tr in traces.items():
        axes[0].plot(tr["time_s"], tr["vehicle_speed_m_s"] * 3.6, lw=0.8, label=name)
        axes[1].step(tr["time_s"], tr["gear_engaged"], where="post", lw=0.8, label=name)
        axes[2].plot(tr["time_s"], tr["engine_speed_rad_s"] * 30 / np.pi, lw=0.6, label=name)
    axes[0].set(ylabel="speed [km/h]")
    axes[1].set(ylabel="gear engaged")
    axes[2].set(ylabel="engine speed [rpm]", xlabel="time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def markdown_table(figures: dict[str, dict[str, float]]) -> str:
    names = list(figures)
    keys = list(next(iter(figures.values())))
    lines = ["| figure | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
    lines += [f"| {k} | " + " | ".join(f"{figures[n][k]:.4g}" for n in names) + " |" for k in keys]
    return "\n".join(lines) + "\n"


def run(out_dir: Path | str, cycle_file: Path = NEDC_FILE, duration_s: float | None = None,
        clutch_factory: Callable[[], ClutchLike] = RealClutch) -> list[Metric]:
    """Suite "shift": both strategies on the cycle; writes the table and the plot into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cycle = load_cycle(cycle_file)
    traces, figures, notes = {}, {}, []
    for name in STRATEGIES:
        trace, _, clutch = run_cycle(name, cycle, clutch_factory, duration_s)
        traces[name], figures[name] = trace, cycle_figures(trace, cycle)
        notes.append(f"{name}: clutch regulation table = {getattr(clutch, 'table_source', type(clutch).__name__)}")
    (out / "shift_compare.md").write_text(
        f"# Shift strategies on {cycle.name} ({cycle.source})\n\n" + markdown_table(figures) + "\n"
        + "\n".join(f"- {n}" for n in notes) + "\n", encoding="utf-8")
    plot(traces, cycle, out / "shift_compare.png")
    metrics: list[Metric] = []
    for name, fig in figures.items():
        metrics.append(report(SUITE, f"{name}.fuel", fig["fuel_l_100km"], "l/100km"))
        metrics.append(report(SUITE, f"{name}.shift_count", fig["shift_count"], "-"))
        metrics.append(report(SUITE, f"{name}.peak_jerk", fig["peak_jerk_m_s3"], "m/s^3"))
        metrics.append(report(SUITE, f"{name}.p99_jerk", fig["p99_jerk_m_s3"], "m/s^3"))
        metrics.append(report(SUITE, f"{name}.speed_error_rms", fig["speed_error_rms_km_h"], "km/h"))
        metrics.append(report(SUITE, f"{name}.speed_error_max", fig["speed_error_max_km_h"], "km/h"))
        metrics.append(check(SUITE, f"{name}.outside_r83_speed_tolerance", fig["outside_r83_tolerance_max_km_h"],
                             "km/h", le=0.0))
        metrics.append(check(SUITE, f"{name}.engine_stalls", fig["engine_stalls"], "-", le=0.0))
        metrics.append(check(SUITE, f"{name}.faults", fig["faults"], "-", le=0.0))
        for key, value in fig.items():
            if key.startswith("time_share_"):
                metrics.append(report(SUITE, f"{name}.{key}", 100.0 * value, "%"))
    return metrics


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out_dir", type=Path)
    parser.add_argument("--cycle", type=Path, default=NEDC_FILE)
    parser.add_argument("--duration", type=float, default=None, help="simulate only this many seconds")
    args = parser.parse_args(argv)
    metrics = run(args.out_dir, args.cycle, args.duration)
    print(format_table(metrics))


if __name__ == "__main__":
    main()
