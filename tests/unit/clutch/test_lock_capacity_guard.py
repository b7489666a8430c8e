"""The capacity guard after lock-up: the engine gets no more torque than the closed clutch carries
(believed capacity x learnt friction), as an AMT limits the engine to its clutch. Shown on corner045
of the robustness suite (95 % pedal at 5 /s, 1,350 kg, hot clutch at mu0 x0.6, 12 %): without the guard
the clutch slipped again 0.2 s after lock-up as the pedal's torque rose with speed, the engine raced to
~3,000 rpm and locked a second time, ringing at 30 Nm peak to peak (the naive law: 60)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from nodes.clutch.params import load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness import WINDOW_S, Campaign
from nodes.clutch.robustness_cases import make_case

PARAMS = load_params()
CORNER045 = make_case("corner", 45, 0.95, 5.0, 1350.0, 0.75, True, 0.70, 1.0, 12.0, -1.5)


def _run(guard: bool):
    params = replace(PARAMS, control=replace(PARAMS.control, lock_capacity_guard=guard))
    traces, fig, _ = Campaign([CORNER045], params, RegulationTable.from_yaml()).regulated()
    assert fig.locked[0] and not fig.stalled[0]
    t = traces.time_s
    after = (t >= fig.lock_time_s[0]) & (t <= fig.lock_time_s[0] + WINDOW_S)
    energy = traces.clutch_slip_energy_j[after, 0]
    return fig, float(traces.clutch_locked[after, 0].mean()), float(energy[-1] - energy[0])


@pytest.mark.slow
def test_a_weak_hot_clutch_stays_locked_under_the_guard_and_slips_again_without() -> None:
    fig, locked_share, slip_j = _run(True)
    assert locked_share == 1.0 and slip_j < 1.0, (locked_share, slip_j)
    fig_off, locked_off, slip_off_j = _run(False)
    assert locked_off < 0.5 and slip_off_j > 500.0, (locked_off, slip_off_j)  # slips again: the clutch heats
    assert fig.oscillation_p2p_nm[0] < 0.75 * fig_off.oscillation_p2p_nm[0], (
        fig.oscillation_p2p_nm,
        fig_off.oscillation_p2p_nm,
    )
    assert fig.engagement_time_s[0] == fig_off.engagement_time_s[0]  # nothing changes before the lock-up
