"""SLIP_CONTROL starts on torque really felt (``confirm_samples`` in a row), not on one sample over
the threshold. One sample (the idle governor's torque step as the pedal comes in) sent a hot clutch
past its believed kiss point into SLIP_CONTROL untouched; the believed F_n⁻¹ then pulled the travel
back, away from the clutch, and the car never locked up (robustness rand002); the slow light-pedal
corners stalled (now: lock-up after 11 s). Shown on the same cars with the old single-sample rule (confirm_samples = 1).
The blip comes with a controller that starts cold at the pedal press (a clutch node started or restarted
with the engine running): the campaign's rig with the controllers already running in the pre-roll
gives the estimator time to settle, and there the single-sample rule locks these cars up as fast.
So these cars run cold-started."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nodes.clutch.params import load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness import Campaign
from nodes.clutch.robustness_cases import LOCK_TIME_MAX_S, make_case

# rand002 (55 % pedal at 0.5 /s, 1,849 kg, mu0 x0.77 and hot, +4.2 %, touch point -1.48 mm) and
# corner064 (15 % at 0.5 /s, 1,350 kg, mu0 x1.25, stiffness x0.7, torque x0.9, -8 %, -1.5 mm)
CASES = (
    ("x", 0, 0.55, 0.5, 1849.0, 0.77, True, 1.04, 1.0, 4.2, -1.48),
    ("x", 1, 0.15, 0.5, 1350.0, 1.25, False, 0.70, 0.9, -8.0, -1.5),
)


def _run(confirm_samples: int | None = None):
    params = load_params()
    if confirm_samples is not None:
        params = replace(params, touch_point=replace(params.touch_point, confirm_samples=confirm_samples))
    cases = [make_case(*c) for c in CASES]
    _, fig, _ = Campaign(cases, params, RegulationTable.from_yaml(), controlled_pre_roll=False).regulated()
    return fig, params


def test_slip_control_waits_for_torque_felt_and_the_cars_lock_up() -> None:
    fig, params = _run()
    assert params.touch_point.confirm_samples >= 2
    assert fig.locked.all() and not fig.stalled.any(), fig.engagement_time_s
    assert fig.engagement_time_s[1] <= LOCK_TIME_MAX_S
    assert (fig.min_engine_speed_rad_s > params.control.stall_guard_speed_rad_s).all()
    single, _ = _run(confirm_samples=1)
    # the old rule: rand002 never locks in the campaign's 12 s, the corner only after 11 s
    late = np.nan_to_num(single.engagement_time_s, nan=np.inf)
    assert (late > fig.engagement_time_s + 5.0).all(), single.engagement_time_s
