"""The holdout rows (robustness_report.py): the seed-17 share counts its random cars only, the holdout
share its own, and a holdout that fails shows as failing (the rows cannot read the same whatever runs)."""

from __future__ import annotations

import numpy as np

from nodes.clutch.robustness_cases import all_cases, judge, random_cases
from nodes.clutch.robustness_report import holdout_metrics


def _verdicts(cases, osc):
    n = len(cases)
    grade = np.array([c.grade_percent for c in cases])
    return judge(grade, np.zeros(n, bool), np.asarray(osc, float), np.ones(n), np.full(n, 2.0), np.full(n, 1000.0))


def test_the_seed_17_share_is_its_random_cars_and_the_holdout_its_own() -> None:
    cases = all_cases(10, 17, 1531.0)
    rand = np.array([c.kind == "rand" for c in cases])
    # grid and corners pass, half of the random cars fail: the random-only share is 0.5, not ~0.98
    osc = np.where(rand & (np.cumsum(rand) % 2 == 0), 0.0, 1.0)
    holdout_cases = random_cases(8, 1017)
    holdout = _verdicts(holdout_cases, [1.0] * 6 + [0.0] * 2)
    rows = {m.metric: m.value for m in holdout_metrics(cases, _verdicts(cases, osc), holdout_cases, holdout)}
    assert rows["holdout_cases"] == 8
    assert rows["share_oscillation_reduction_ge_0.5_random_seed_17"] == 0.5
    assert rows["share_oscillation_reduction_ge_0.5_random_holdout"] == 0.75
    assert (
        rows["share_no_stall_random_holdout"] == 1.0 and rows["share_jerk_10hz_reduction_ge_0.3_random_holdout"] == 1.0
    )


def test_both_plots_are_written_with_never_locked_cases_among_them(tmp_path) -> None:
    from nodes.clutch.robustness_plot import plot, plot_lock_reference

    cases = all_cases(6, 17, 1531.0)
    n = len(cases)
    rng = np.random.default_rng(0)
    lock = np.where(np.arange(n) % 7 == 0, np.nan, rng.uniform(1.0, 6.0, n))  # some never lock
    r = {
        "oscillation_reduction": rng.uniform(0, 1, n),
        "jerk_reduction": rng.uniform(0, 1, n),
        "engagement_time_s": lock,
        "launch_engine_speed_rpm": rng.uniform(900, 2500, n),
        "idealised_lock_time_s": np.nan_to_num(lock, nan=np.inf) - 1.0,
    }
    v = judge(np.array([c.grade_percent for c in cases]), np.zeros(n, bool), *(r[k] for k in list(r)[:4]))
    for draw, name in ((plot, "targets.png"), (plot_lock_reference, "lock.png")):
        path = draw(tmp_path / name, cases, r, v)
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000
