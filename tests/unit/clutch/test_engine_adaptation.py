"""Engine torque adaptation: an engine weaker than the controller's map (robustness suite: full load
-10 %, which the controller is never told) is learnt from its reported torque, and the launch
intervention then gives it the pedal that yields the torque the slip law asks for. Checked against
the perturbed plant's true full-load scale, and shown to matter by the same cars with the adaptation
off (time constant 0; and the lock-up time guard's boost, which catches that car too): the heavy car on
12 % then locks up over 3 s later, if at all."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nodes.clutch.params import load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness import Campaign
from nodes.clutch.robustness_cases import make_case

# corner199 of the robustness suite (1,950 kg, 95 % at 5 /s, 12 %, engine -10 %; never locked up in 12 s
# without the adaptation) and the nominal car with the -10 % engine on the flat, 95 % at 5 /s (learning
# needs the engine clear of the idle governor in slip, so not a weak pedal)
CASES = (
    ("x", 0, 0.95, 5.0, 1950.0, 1.25, False, 0.70, 0.90, 12.0, 1.5),
    ("x", 1, 0.95, 5.0, 1531.0, 1.0, False, 1.0, 0.90, 0.0, 0.0),
)


def _run(time_constant_s: float | None = None, boost: bool = True):
    params = load_params()
    params = replace(params, control=replace(params.control, lock_guard_boost=boost))
    if time_constant_s is not None:
        params = replace(params, engine_adaptation=replace(params.engine_adaptation, time_constant_s=time_constant_s))
    cases = [make_case(*c) for c in CASES]
    _, fig, law = Campaign(cases, params, RegulationTable.from_yaml()).regulated_run()
    return fig, law, np.array([c.engine_torque_scale for c in cases])


def test_the_learnt_engine_is_the_plants_and_the_heavy_car_climbs() -> None:
    fig, law, true_scale = _run()
    assert np.allclose(law.engine_scale, true_scale, atol=0.03), (law.engine_scale, true_scale)
    assert fig.locked.all() and not fig.stalled.any(), fig.engagement_time_s
    off, law_off, _ = _run(time_constant_s=0.0, boost=False)  # the lock guard's boost rescues it too (4.6 s)
    assert np.all(law_off.engine_scale == 1.0)
    # without it the heavy car sags back (never locked in 12 s with a cold-started controller; 10.4 s
    # when the controller runs from the pre-roll on)
    late = np.nan_to_num(off.engagement_time_s[0], nan=np.inf)
    assert late > fig.engagement_time_s[0] + 3.0, (off.engagement_time_s, fig.engagement_time_s)


def test_a_firm_pedal_held_near_idle_learns_the_engine_above_the_governors_authority() -> None:
    """rand080 of the suite (1,856 kg on 4.5 %, 75 % at 0.5 /s, engine -10 %): the law holds the engine
    within 10 rad/s of idle all through the slip, so the speed rule alone never learns. A pedal above the
    idle governor's authority sets the torque itself (kernel.py: max(pedal, governor)), so it learns there;
    with that rule off (governor_max_pedal 1.0) the scale stays near the map's 1.0 (0.98: only the end of
    the lock-up runs clear of idle) and the intervention gives the engine less pedal than the driver's."""
    case = ("x", 0, 0.75, 0.5, 1856.0, 0.84, False, 0.80, 0.90, 4.5, -0.36)
    params = load_params()
    runs = {}
    for authority in (params.engine_adaptation.governor_max_pedal, 1.0):
        p = replace(params, engine_adaptation=replace(params.engine_adaptation, governor_max_pedal=authority))
        if authority == 1.0:  # the lock guard's boost takes the engine clear of idle, where it learns anyway
            p = replace(p, control=replace(p.control, lock_guard_boost=False))
        _, fig, law = Campaign([make_case(*case)], p, RegulationTable.from_yaml()).regulated_run()
        runs[authority] = (fig, law)
    (fig, law), (fig_off, law_off) = runs.values()
    assert abs(law.engine_scale[0] - 0.90) < 0.03, law.engine_scale
    assert law_off.engine_scale[0] > 0.97, law_off.engine_scale
    assert fig.locked[0] and fig.engagement_time_s[0] < fig_off.engagement_time_s[0], (
        fig.engagement_time_s,
        fig_off.engagement_time_s,
    )
