"""Friction adaptation: a clutch weaker or stronger than the controller believes (hot, mu0 spread)
is learnt inside the engagement, and the travel setpoint uses it. Checked against the perturbed
plant's true friction ratio (mu0 scale x hot fade, which the controller is never told), and shown to
matter by the same cars with the adaptation off (time constant 0)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nodes.clutch.params import load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness import Campaign
from nodes.clutch.robustness_cases import LOCK_TIME_MAX_S, make_case

# rand037 and rand020 of the robustness suite (hot, mu0 x0.91 / x0.75; 4.0 / 4.3 s to lock without
# adaptation) and a strong new facing on the nominal car (mu0 x1.2)
CASES = (
    ("x", 0, 0.75, 5.0, 1751.0, 0.91, True, 0.89, 1.0, 0.6, 0.57),
    ("x", 1, 0.75, 3.3, 1732.0, 0.75, True, 1.08, 1.0, 1.9, 0.87),
    ("x", 2, 0.60, 2.0, 1531.0, 1.20, False, 1.0, 1.0, 0.0, 0.0),
)


def _run(time_constant_s: float | None = None):
    params = load_params()
    if time_constant_s is not None:
        params = replace(
            params, friction_adaptation=replace(params.friction_adaptation, time_constant_s=time_constant_s)
        )
    cases = [make_case(*c) for c in CASES]
    _, fig, law = Campaign(cases, params, RegulationTable.from_yaml()).regulated_run()
    return fig, law, np.array([c.friction_scale for c in cases])


def test_the_learnt_friction_is_the_plants_and_the_weak_clutches_lock_in_time() -> None:
    fig, law, true_scale = _run()
    assert np.allclose(law.friction_scale, true_scale, rtol=0.1), (law.friction_scale, true_scale)
    assert fig.locked.all() and not fig.stalled.any()
    assert (fig.engagement_time_s <= LOCK_TIME_MAX_S).all(), fig.engagement_time_s
    off, law_off, _ = _run(time_constant_s=0.0)
    assert np.all(law_off.friction_scale == 1.0)
    # the weak ones later; rand020 misses 3 s (rand037 too before the late lock-up hand-over, 4.0 s)
    assert (off.engagement_time_s[:2] > fig.engagement_time_s[:2] + 0.2).all(), off.engagement_time_s
    assert off.engagement_time_s[1] > LOCK_TIME_MAX_S + 0.5, off.engagement_time_s
