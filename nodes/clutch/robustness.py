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
plant never shifts out of; that figure, ``max_engine_speed_rpm``, is written too). The rows, the
per-case CSV and the holdout campaign on cars of a seed never used to write the law's rules:
``robustness_report.py``.
"""

from __future__ import annotations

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
from nodes.clutch.robustness_cases import Case, Verdicts, all_cases, judge, random_cases
from nodes.clutch.robustness_report import HOLDOUT_SEED, SUITE, campaign_metrics, holdout_metrics, write_table
from nodes.common.results import Metric, report
from nodes.plant.batch_varied import VariedBatchPlant, perturbed
from nodes.plant.params import PlantParams
from nodes.plant.params import load_params as load_plant_params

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


def run(out_dir: Path | str, n_random: int = N_RANDOM, seed: int = SEED, show_progress: bool = True) -> list[Metric]:
    """The suite: every case, the shares, worst cases, a CSV and the plot in ``out_dir``; then the
    holdout's random cars (``robustness_report.py``)."""
    from nodes.clutch.robustness_plot import plot, plot_lock_reference

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    params = load_params()  # shipped clutch parameters ...
    table = RegulationTable.from_yaml()  # ... and shipped regulation table: frozen, no per-case tuning
    nominal = load_plant_params()
    cases = all_cases(n_random, seed, nominal.vehicle.mass_kg)
    r, verdicts = judged(cases, params, table, nominal, show_progress)
    write_table(out_dir / "robustness_cases.csv", cases, r, verdicts)
    plot(out_dir / "robustness_targets.png", cases, r, verdicts)
    plot_lock_reference(out_dir / "robustness_lock_reference.png", cases, r, verdicts)
    metrics = campaign_metrics(cases, r, verdicts)
    holdout_cases = random_cases(n_random, HOLDOUT_SEED)
    r_holdout, holdout = judged(holdout_cases, params, table, nominal, show_progress)
    write_table(out_dir / "robustness_holdout_cases.csv", holdout_cases, r_holdout, holdout)
    metrics += holdout_metrics(cases, verdicts, holdout_cases, holdout)
    metrics.append(report(SUITE, "campaign_wall_time", time.monotonic() - start, "s"))
    return metrics


def judged(
    cases: Sequence[Case], params: ClutchParams, table: RegulationTable, nominal: PlantParams, show_progress: bool
) -> tuple[dict[str, np.ndarray], Verdicts]:
    r = evaluate(cases, params, table, nominal, show_progress)
    grade = np.array([c.grade_percent for c in cases])
    targets = ("stalled", "oscillation_reduction", "jerk_reduction", "engagement_time_s", "launch_engine_speed_rpm")
    return r, judge(grade, *(r[k] for k in targets))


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
