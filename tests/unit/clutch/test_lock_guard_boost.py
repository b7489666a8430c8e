"""The lock-up time guard's boost: a firm pedal's launch that barely moves the car moves its speed target
up to where the turbo diesel's torque at that pedal is near its best, if the clutch carries that torque
closed. Shown on rand168 of the robustness suite (55 % pedal at 1 /s, 1,648 kg, 11.9 %), which never
locked up in 12 s at the table's ~860 rpm, and the clutch check on corner189 (95 %, 1,950 kg, hot clutch
at mu0 x0.6, 12 %), whose launch raced to 3,450 rpm without it."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from nodes.clutch.drive_away import DriveAwayLaw
from nodes.clutch.params import load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness import N_RANDOM, SEED, Campaign, launch_speed_rpm
from nodes.clutch.robustness_cases import make_case, random_cases

PARAMS = load_params()
RAND168 = next(c for c in random_cases(N_RANDOM, SEED) if c.name.startswith("rand168_"))
CORNER189 = make_case("corner", 189, 0.95, 5.0, 1950.0, 0.75, True, 1.30, 1.0, 12.0, -1.5)


def _run(case, params=PARAMS):
    traces, fig, start_s = Campaign([case], params, RegulationTable.from_yaml()).regulated()
    assert not fig.stalled[0]
    return fig, float(launch_speed_rpm(traces, start_s, fig.lock_time_s)[0])


def test_a_stuck_firm_pedal_launch_locks_up_with_the_boost_and_not_without() -> None:
    fig, launch_rpm = _run(RAND168)
    assert fig.locked[0] and launch_rpm < 2000.0, (fig.engagement_time_s, launch_rpm)  # measured: 7.95 s, 1,703 rpm
    fig_off, _ = _run(RAND168, replace(PARAMS, control=replace(PARAMS.control, lock_guard_boost=False)))
    assert not fig_off.locked[0], fig_off.engagement_time_s


def test_no_boost_where_the_clutch_would_slip_again(monkeypatch: pytest.MonkeyPatch) -> None:
    _, launch_rpm = _run(CORNER189)
    assert launch_rpm < 2000.0, launch_rpm
    # the counter-case: boosted whatever the clutch carries, the engine races
    monkeypatch.setattr(DriveAwayLaw, "_clutch_carries_boost", lambda self, pedal: np.ones(self.n, dtype=bool))
    _, raced_rpm = _run(CORNER189)
    assert raced_rpm > 3000.0, raced_rpm
