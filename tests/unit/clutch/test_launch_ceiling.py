"""Launch engine-speed ceiling: a clutch weaker than the controller believes no longer lets the
launch flare past the maximum-power speed.

Found on robustness case rand008 (mu -31 %, touch point -1.48 mm); since the law learns the kiss
point within the engagement that case stays at 3,100 rpm without the ceiling too, so the test
uses a clutch with half its friction (hot, mu0 x 0.6), where only the ceiling holds the engine. The
friction adaptation also holds it (3,665 rpm without the ceiling, 3,548 with both), so the counter-case
switches both off (4,296 rpm); the ceiling alone gives 3,553 rpm."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nodes.clutch.params import load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness import Campaign, launch_speed_rpm
from nodes.clutch.robustness_cases import make_case

WEAK_CLUTCH = make_case("t", 0, 0.95, 1.0, 1363.0, 0.6, True, 0.75, 1.0, -3.0, 0.0)


def _launch_rpm(params) -> float:
    camp = Campaign([WEAK_CLUTCH], params, RegulationTable.from_yaml())
    traces, fig, start = camp.regulated()
    return float(launch_speed_rpm(traces, start, fig.lock_time_s)[0])


def test_ceiling_holds_the_launch_below_4000_rpm_and_without_it_the_engine_flares() -> None:
    params = load_params()
    no_adaptation = replace(params, friction_adaptation=replace(params.friction_adaptation, time_constant_s=0.0))
    off = replace(no_adaptation, control=replace(params.control, launch_speed_ceiling_rad_s=480.0))  # 4584 rpm
    with_ceiling, without = _launch_rpm(no_adaptation), _launch_rpm(off)
    assert with_ceiling <= 4000.0
    assert without > 4200.0
    assert np.isfinite(with_ceiling)
