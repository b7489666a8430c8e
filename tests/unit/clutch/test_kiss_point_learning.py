"""The drive-away law learns the kiss point inside one engagement (no earlier engagements to learn
from): on cars whose touch point is off by -1.5..+1.5 mm, the learnt value is the plant's true one."""

from __future__ import annotations

import numpy as np

from nodes.clutch.batch_sim import regulated
from nodes.clutch.params import load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness import Campaign
from nodes.clutch.robustness_cases import make_case

OFFSETS_MM = (-1.5, -0.7, 0.0, 0.7, 1.5)


def test_learnt_kiss_point_is_the_plants_and_the_engine_stays_above_anti_stall() -> None:
    params, table = load_params(), RegulationTable.from_yaml()
    cases = [make_case("t", i, 0.35, 1.0, 1531.0, 1.0, False, 1.0, 1.0, 0.0, tp) for i, tp in enumerate(OFFSETS_MM)]
    camp = Campaign(cases, params, table)
    control, law = regulated(params, table, len(cases))
    traces = camp.simulate(control)
    truth = np.array([p.clutch.touch_point_mm for p in camp.plant_params])
    assert np.allclose(truth - truth[2], OFFSETS_MM)  # the cars really differ as named
    assert law.touch_point_learnt.all()
    np.testing.assert_allclose(law.touch_point_mm, truth, atol=0.15)
    assert traces.engine_speed_rad_s.min() > params.control.anti_stall_speed_rad_s
    assert np.isfinite(law.start_time_s).all()  # every car did start a drive-away


def test_without_a_felt_clutch_the_approach_stops_at_the_earliest_plausible_kiss_point() -> None:
    """A checker that can fail: a clutch that never grabs (the plant's touch point far below the
    law's search range) is not 'learnt', and the approach ends at nominal - max drift."""
    params, table = load_params(), RegulationTable.from_yaml()
    case = make_case("t", 0, 0.35, 1.0, 1531.0, 1.0, False, 1.0, 1.0, 0.0, -6.0)
    camp = Campaign([case], params, table, duration_s=5.5)  # the approach, not the slip control after it
    control, law = regulated(params, table, 1)
    camp.simulate(control)
    assert not law.touch_point_learnt[0]
    assert law.touch_point_mm[0] == params.clamp_force.touch_point_mm
