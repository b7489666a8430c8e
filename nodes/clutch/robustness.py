"""Validation suite "robustness": the frozen drive-away law on drivers and cars it was not tuned on.

    scripts/validate.sh robustness            (python -m nodes.clutch.robustness --out DIR)

The shipped regulation table and clutch parameters run unchanged on the cases of
``robustness_cases.py`` (off-grid pedal levels and rates; perturbed cars: mass, mu0, hot clutch,
drive-shaft stiffness, engine torque, grade, touch point), every case beside the naive
constant-rate law on the same perturbed car, its rate chosen per case (log bisection) so that it
locks up when the regulated law does, as in suite "clutch". All cases run together in one
:class:`VariedBatchPlant` (numba threads over the vehicles). On a grade the car is held by a
hill-hold brake from before the pedal press until the drive shafts carry the grade force (at
most ``HILL_HOLD_MAX_S``; ``hill_hold.py``), the same for both laws.

Figures per case (``metrics.py``): oscillation reduction, jerk reduction (ride-comfort jerk,
acceleration low-passed at 10 Hz; the raw 100 Hz difference is reported beside), stall,
engagement (lock-up) time and the launch engine speed: the largest engine speed from the pedal
press to lock-up (after lock-up the engine speed is the car's speed in 1st gear, which the batch
plant never shifts out of; that figure, ``max_engine_speed_rpm``, is written too).
"""

from __future__ import annotations

import csv
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from nodes.clutch.batch_sim import Controller, Scenario, constant_rate, regulated, simulate
from nodes.clutch.drive_away import DriveAwayLaw
from nodes.clutch.hill_hold import HillHoldPlant
from nodes.clutch.launch_reference import physics_references
from nodes.clutch.metrics import EngagementFigures, Traces, figures
from nodes.clutch.params import ClutchParams, load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness_cases import (
    LAUNCH_SPEED_MAX_RPM,
    LOCK_GRADE_MAX_PERCENT,
    LOCK_TIME_MAX_S,
    OFF_GRID_PEDAL_LEVELS,
    SHARE_MIN,
    Case,
    Verdicts,
    all_cases,
    judge,
)
from nodes.common.results import VALIDATION, Metric, check, report
from nodes.plant.batch_varied import VariedBatchPlant, perturbed
from nodes.plant.params import PlantParams
from nodes.plant.params import load_params as load_plant_params

SUITE = "robustness"
N_RANDOM = 220
SEED = 17
WINDOW_S = 1.5
BISECTION_ITERATIONS = 11
RAD_S_TO_RPM = 30.0 / np.pi
# every case runs this long from the pedal press: a slow launch on a steep grade locks up after 5-12 s,
# and its figures (and any anti-stall on the way) belong in the verdicts. The 5.5 s of the first
# campaigns (3 s lock-up limit + window + 1 s) left 110 cases unjudged (NaN) and hid 14 anti-stall
# openings at 7-8 s on 12 % grades.
SCENARIO_S = 12.0


def case_params(nominal: PlantParams, case: Case) -> PlantParams:
    return perturbed(
        nominal,
        mass_kg=case.mass_kg,
        mu0_scale=case.friction_scale,
        shaft_stiffness_scale=case.shaft_stiffness_scale,
        engine_torque_scale=case.engine_torque_scale,
        touch_point_offset_mm=case.touch_point_offset_mm,
    )


class Campaign:
    """The cases' cars (built once) and the two laws run on them."""

    def __init__(
        self,
        cases: Sequence[Case],
        params: ClutchParams,
        table: RegulationTable,
        nominal: PlantParams | None = None,
        duration_s: float = SCENARIO_S,
        controlled_pre_roll: bool = True,
    ) -> None:
        """``controlled_pre_roll`` False: the controllers start cold at the pedal press (a clutch node
        that starts or restarts with the engine running)."""
        self.controlled_pre_roll = controlled_pre_roll
        self.cases = list(cases)
        self.params = params
        self.table = table
        self.nominal = nominal or load_plant_params()
        self.plant_params = [case_params(self.nominal, c) for c in self.cases]
        self.grade_rad = np.array([c.grade_rad for c in self.cases])
        self.mass_kg = np.array([c.mass_kg for c in self.cases])
        self.scenario = Scenario(
            np.array([c.pedal_level for c in self.cases]),
            np.array([c.pedal_rate_per_s for c in self.cases]),
            duration_s,
        )
        self.runs = 0

    def _plant(self) -> HillHoldPlant:
        plant = VariedBatchPlant(self.plant_params, 1e-3, gear=1, grade_rad=self.grade_rad, parallel=True)
        return HillHoldPlant(plant, self.scenario, self.mass_kg, self.params.control.pedal_drive_threshold)

    def simulate(self, control: Controller) -> Traces:
        """One batch run on fresh cars, the controllers running from the pre-roll on (unless the
        campaign was made with ``controlled_pre_roll=False``): a law that
        watches the clutch while it waits sees one that drags there (touch point offset > 0), as on a
        car. Without them a dragging clutch pulled against the hill-hold brake, which let go at once at
        the pedal press: 17.9 and 20.2 m/s3 at t = 0.04 s on the two cars traced, under both laws (47 of
        the 59 jerk failures then were cars whose clutch bites early)."""
        return simulate(
            self.params, control, self.scenario, self._plant(), controlled_pre_roll=self.controlled_pre_roll
        )

    def _figures(self, traces: Traces, start_s: np.ndarray) -> EngagementFigures:
        self.runs += 1
        return figures(traces, start_s, WINDOW_S, self.params.control.anti_stall_speed_rad_s)

    def regulated(self) -> tuple[Traces, EngagementFigures, np.ndarray]:
        """Traces, figures and the pedal-press (engagement start) times of the frozen law."""
        traces, fig, law = self.regulated_run()
        return traces, fig, law.start_time_s.copy()

    def regulated_run(self) -> tuple[Traces, EngagementFigures, DriveAwayLaw]:
        """The same with the law itself, for what it learnt (touch point, friction, engine)."""
        control, law = regulated(self.params, self.table, len(self.cases))
        traces = self.simulate(control)
        return traces, self._figures(traces, law.start_time_s), law

    def naive(self, rates_mm_s: np.ndarray) -> tuple[Traces, EngagementFigures]:
        control, naive = constant_rate(self.params, rates_mm_s)
        traces = self.simulate(control)
        return traces, self._figures(traces, naive.start_time_s)

    def equal_time_rates(self, target_s: np.ndarray, progress=None) -> np.ndarray:
        """Per case the constant rate [mm/s] locking up at ``target_s`` (bisection on log rate)."""
        lo, hi = np.full(len(self.cases), np.log(0.1)), np.full(len(self.cases), np.log(60.0))
        for _ in range(BISECTION_ITERATIONS):
            mid = 0.5 * (lo + hi)
            _, fig = self.naive(np.exp(mid))
            too_slow = ~fig.locked | (np.nan_to_num(fig.engagement_time_s, nan=np.inf) > target_s)
            lo, hi = np.where(too_slow, mid, lo), np.where(too_slow, hi, mid)
            if progress is not None:
                progress.update(1)
        return np.exp(0.5 * (lo + hi))


def launch_speed_rpm(traces: Traces, start_s: np.ndarray, lock_s: np.ndarray) -> np.ndarray:
    """Largest engine speed from the pedal press to lock-up (to the end when never locked)."""
    t = traces.time_s[:, None]
    end = np.where(np.isfinite(lock_s), lock_s, np.inf)[None, :]
    during = (t >= np.nan_to_num(start_s, nan=0.0)[None, :]) & (t <= end)
    return np.where(during, traces.engine_speed_rad_s, -np.inf).max(axis=0) * RAD_S_TO_RPM


def evaluate(
    cases: Sequence[Case],
    params: ClutchParams,
    table: RegulationTable,
    nominal: PlantParams | None = None,
    show_progress: bool = True,
) -> dict[str, np.ndarray]:
    """Run the campaign; per-case figures as arrays keyed by name."""
    from tqdm import tqdm

    camp = Campaign(cases, params, table, nominal)
    with tqdm(
        total=BISECTION_ITERATIONS + 2,
        desc=f"robustness ({len(cases)} cases)",
        unit="batch run",
        disable=not show_progress,
    ) as bar:
        reg_tr, reg, start_s = camp.regulated()
        bar.update(1)
        t_max = params.control.max_engagement_time_s
        target = np.nan_to_num(reg.engagement_time_s, nan=t_max)
        rates = camp.equal_time_rates(target, bar)
        _, naive = camp.naive(rates)
        bar.update(1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return {
            "oscillation_reduction": 1.0 - reg.oscillation_p2p_nm / naive.oscillation_p2p_nm,
            "jerk_reduction": 1.0 - reg.peak_jerk_10hz_m_s3 / naive.peak_jerk_10hz_m_s3,
            "jerk_reduction_raw": 1.0 - reg.peak_jerk_m_s3 / naive.peak_jerk_m_s3,
            "stalled": reg.stalled,
            "naive_stalled": naive.stalled,
            "engagement_time_s": reg.engagement_time_s,
            "naive_engagement_time_s": naive.engagement_time_s,
            "naive_rate_mm_s": rates,
            "launch_engine_speed_rpm": launch_speed_rpm(reg_tr, start_s, reg.lock_time_s),
            "max_engine_speed_rpm": reg.max_engine_speed_rad_s * RAD_S_TO_RPM,
            "min_engine_speed_rpm": reg.min_engine_speed_rad_s * RAD_S_TO_RPM,
            "oscillation_p2p_nm": reg.oscillation_p2p_nm,
            "naive_oscillation_p2p_nm": naive.oscillation_p2p_nm,
            "peak_jerk_10hz_m_s3": reg.peak_jerk_10hz_m_s3,
            "naive_peak_jerk_10hz_m_s3": naive.peak_jerk_10hz_m_s3,
            "slip_energy_j": reg.slip_energy_j,
            "naive_slip_energy_j": naive.slip_energy_j,
            "batch_runs": np.full(len(cases), camp.runs),
            **physics_references(camp.plant_params, camp.cases, params.control.anti_stall_speed_rad_s),
        }


def _worst(values: np.ndarray, mask: np.ndarray, largest: bool) -> int | None:
    """Index of the worst case among ``mask`` (NaN counts as worst)."""
    idx = np.flatnonzero(mask)
    if idx.size == 0:
        return None
    v = values[idx]
    v = np.where(np.isnan(v), np.inf if largest else -np.inf, v)
    return int(idx[np.argmax(v) if largest else np.argmin(v)])


def campaign_metrics(cases: Sequence[Case], r: dict[str, np.ndarray], verdicts: Verdicts) -> list[Metric]:
    """Shares against the targets, the worst case of each target by name, per-level launch speeds."""
    shares, ok = verdicts.shares(), verdicts.campaign_ok()
    grade = np.array([c.grade_percent for c in cases])
    metrics = [report(SUITE, "cases", len(cases), "-")]
    for kind in ("grid", "rand", "corner"):
        metrics.append(report(SUITE, f"cases_{kind}", sum(c.name.startswith(kind) for c in cases), "-"))
    metrics += [
        check(SUITE, "share_no_stall", shares["no_stall"], "-", ge=1.0),
        check(SUITE, "share_oscillation_reduction_ge_0.5", shares["oscillation_reduction"], "-", ge=SHARE_MIN),
        check(SUITE, "share_jerk_10hz_reduction_ge_0.3", shares["jerk_reduction"], "-", ge=SHARE_MIN),
        report(
            SUITE,
            "share_jerk_raw_reduction_ge_0.3",
            float(np.mean(np.nan_to_num(r["jerk_reduction_raw"], nan=-1) >= 0.3)),
            "-",
        ),
        check(
            SUITE, f"share_lock_up_le_3s_grade_le_{LOCK_GRADE_MAX_PERCENT:g}pct", shares["lock_up_time"], "-", ge=1.0
        ),
        check(SUITE, "share_launch_engine_speed_le_4000rpm", shares["launch_engine_speed"], "-", ge=1.0),
        report(SUITE, "share_naive_stalled", float(np.mean(r["naive_stalled"])), "-"),
    ]
    # the closed-form climb bound: where the engine cannot hold the car on its grade at that pedal, no
    # clutch law locks up; the shares among the rest say what is left to the controller (reports only:
    # the targets above stay as the issue set them)
    climbs = r["climb_surplus_n"] > 0.0
    never = ~np.isfinite(r["engagement_time_s"])
    metrics += [
        report(SUITE, "cases_no_clutch_law_can_climb", int(np.count_nonzero(~climbs)), "-"),
        report(SUITE, "cases_never_locked_12s", int(np.count_nonzero(never)), "-"),
        check(SUITE, "cases_climb_bound_violated", int(np.count_nonzero(~climbs & ~never)), "-", le=0, kind=VALIDATION),
    ]
    for label, flags in (
        ("oscillation_reduction_ge_0.5", verdicts.oscillation_ok),
        ("jerk_10hz_reduction_ge_0.3", verdicts.jerk_ok),
    ):
        metrics.append(report(SUITE, f"share_{label}_of_climbable", float(np.mean(flags[climbs])), "-"))
    lock_climbable = verdicts.lock_applies & climbs
    metrics.append(
        report(
            SUITE,
            f"share_lock_up_le_3s_grade_le_{LOCK_GRADE_MAX_PERCENT:g}pct_of_climbable",
            float(np.mean(verdicts.lock_ok[lock_climbable])) if lock_climbable.any() else float("nan"),
            "-",
        )
    )
    # the idealised launch (no comfort limit): where even it locks up after 3 s the target is physics'
    ideal, t_lock = r["idealised_lock_time_s"], np.nan_to_num(r["engagement_time_s"], nan=np.inf)
    within = verdicts.lock_applies & (ideal <= LOCK_TIME_MAX_S)
    excess = (t_lock - ideal)[np.isfinite(t_lock)]
    metrics += [
        report(
            SUITE,
            "cases_lock_target_beyond_idealised_launch",
            int(np.count_nonzero(verdicts.lock_applies & ~within)),
            "-",
        ),
        report(SUITE, "share_lock_up_le_3s_of_idealised_within", float(np.mean(verdicts.lock_ok[within])), "-"),
        report(SUITE, "cases_locked_before_idealised_launch", int(np.count_nonzero(t_lock < ideal)), "-"),
        report(SUITE, "lock_up_time_over_idealised_median", float(np.median(excess)), "s"),
        report(SUITE, "lock_up_time_over_idealised_p95", float(np.percentile(excess, 95)), "s"),
    ]
    names = [c.name for c in cases]
    everywhere = np.ones(len(cases), dtype=bool)
    for label, key, mask, largest, unit in (
        ("oscillation_reduction", "oscillation_reduction", everywhere, False, "-"),
        ("jerk_10hz_reduction", "jerk_reduction", everywhere, False, "-"),
        ("lock_up_time", "engagement_time_s", grade <= LOCK_GRADE_MAX_PERCENT, True, "s"),
        ("launch_engine_speed", "launch_engine_speed_rpm", everywhere, True, "rpm"),
        ("min_engine_speed", "min_engine_speed_rpm", everywhere, False, "rpm"),
    ):
        i = _worst(r[key], mask, largest)
        if i is not None:
            value = r[key][i]
            metrics.append(
                Metric(
                    SUITE,
                    f"worst_{label}[{names[i]}]",
                    float(value) if np.isfinite(value) else float("nan"),
                    unit,
                    "report",
                    bool(np.isfinite(value)),
                )
            )
    levels = np.array([c.pedal_level for c in cases])
    for level in OFF_GRID_PEDAL_LEVELS:
        sel = np.isclose(levels, level)
        if np.any(sel):
            metrics.append(
                check(
                    SUITE,
                    f"launch_engine_speed_max_pedal_{level * 100:03.0f}",
                    float(np.nan_to_num(r["launch_engine_speed_rpm"][sel], nan=np.inf).max()),
                    "rpm",
                    le=LAUNCH_SPEED_MAX_RPM,
                )
            )
            metrics.append(
                report(
                    SUITE,
                    f"max_engine_speed_incl_after_lock_pedal_{level * 100:03.0f}",
                    float(np.nanmax(r["max_engine_speed_rpm"][sel])),
                    "rpm",
                )
            )
    assert set(ok) == set(shares)
    return metrics


def write_table(out_dir: Path, cases: Sequence[Case], r: dict[str, np.ndarray], verdicts: Verdicts) -> Path:
    path = out_dir / "robustness_cases.csv"
    per_case = {k: v for k, v in r.items() if np.ndim(v) == 1 and len(v) == len(cases)}
    flags = {
        "ok_no_stall": verdicts.no_stall,
        "ok_oscillation": verdicts.oscillation_ok,
        "ok_jerk": verdicts.jerk_ok,
        "lock_target_applies": verdicts.lock_applies,
        "ok_lock": verdicts.lock_ok,
        "ok_launch_speed": verdicts.launch_speed_ok,
    }
    with path.open("w", newline="", encoding="utf-8") as fh:
        rows = [
            {**c.as_row(), **{k: v[i] for k, v in per_case.items()}, **{k: bool(v[i]) for k, v in flags.items()}}
            for i, c in enumerate(cases)
        ]
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


def run(out_dir: Path | str, n_random: int = N_RANDOM, seed: int = SEED, show_progress: bool = True) -> list[Metric]:
    """The suite: every case, the shares, worst cases, a CSV and the plot in ``out_dir``."""
    from nodes.clutch.robustness_plot import plot

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    params = load_params()  # shipped clutch parameters ...
    table = RegulationTable.from_yaml()  # ... and shipped regulation table: frozen, no per-case tuning
    nominal = load_plant_params()
    cases = all_cases(n_random, seed, nominal.vehicle.mass_kg)
    r = evaluate(cases, params, table, nominal, show_progress)
    grade = np.array([c.grade_percent for c in cases])
    verdicts = judge(
        grade,
        r["stalled"],
        r["oscillation_reduction"],
        r["jerk_reduction"],
        r["engagement_time_s"],
        r["launch_engine_speed_rpm"],
    )
    write_table(out_dir, cases, r, verdicts)
    plot(out_dir / "robustness_targets.png", cases, r, verdicts)
    metrics = campaign_metrics(cases, r, verdicts)
    metrics.append(report(SUITE, "campaign_wall_time", time.monotonic() - start, "s"))
    return metrics


def main() -> None:
    import argparse
    import sys

    from nodes.common.results import format_table, write_jsonl

    parser = argparse.ArgumentParser(prog="python -m nodes.clutch.robustness")
    parser.add_argument("--out", type=Path, default=Path("robustness_out"))
    parser.add_argument("--random", type=int, default=N_RANDOM, help="random cases (default %(default)s)")
    parser.add_argument("--seed", type=int, default=SEED)
    args = parser.parse_args()
    if args.random < 0:
        parser.error(f"--random {args.random}: must be >= 0")
    metrics = run(args.out, args.random, args.seed)
    print(format_table(metrics))
    write_jsonl(metrics, sys.stdout)


if __name__ == "__main__":
    main()
