"""The stall guard's engine side: an engine pulled under ``stall_guard_speed_rad_s`` gets the driver's
pedal at once. Found with the campaign's 12 s: a 1,950 kg car at 95 % pedal on 12 % (engine -10 %,
mu0 x0.75) in LOCK_UP followed its decelerating input shaft with the engine held at 0.57 of a full
pedal, down to the anti-stall speed (599 rpm) at 7.8 s. Shown to matter by the same car with the guard
moved down to just above the anti-stall speed and the engine torque adaptation off: that adaptation
(the engine's -10 % learnt) removes the sag this car had, so alone it keeps the engine up too.
Since the rig's hill-start assist eases the brake as the drive takes the grade force (``hill_hold.py``)
that car no longer stalls without either; the same car with a nominal clutch (mu0 x1.0, touch point as
believed) does: 599 rpm, 693 with the guard alone, 899 shipped."""

from __future__ import annotations

from dataclasses import replace

from nodes.clutch.params import load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness import Campaign
from nodes.clutch.robustness_cases import make_case

STEEP = make_case("x", 0, 0.95, 5.0, 1950.0, 1.0, False, 0.70, 0.9, 12.0, 0.0)


def _figures(stall_guard_rad_s: float | None = None, engine_adaptation: bool = True):
    params = load_params()
    if stall_guard_rad_s is not None:
        params = replace(params, control=replace(params.control, stall_guard_speed_rad_s=stall_guard_rad_s))
    if not engine_adaptation:  # and the lock guard's boost off, which keeps this engine up as well
        params = replace(params, engine_adaptation=replace(params.engine_adaptation, time_constant_s=0.0))
        params = replace(params, control=replace(params.control, lock_guard_boost=False))
    _, fig, _ = Campaign([STEEP], params, RegulationTable.from_yaml()).regulated()
    return fig, params


def test_a_heavy_steep_launch_keeps_its_engine_above_the_anti_stall_speed() -> None:
    fig, params = _figures()
    assert not fig.stalled[0] and fig.locked[0], fig.engagement_time_s
    assert fig.min_engine_speed_rad_s[0] > params.control.anti_stall_speed_rad_s + 5.0
    low_guard = params.control.anti_stall_speed_rad_s + 1.0
    guard_alone, _ = _figures(engine_adaptation=False)
    assert not guard_alone.stalled[0], guard_alone.min_engine_speed_rad_s  # 693 rpm at the lowest
    neither, _ = _figures(stall_guard_rad_s=low_guard, engine_adaptation=False)
    assert neither.stalled[0], neither.min_engine_speed_rad_s
