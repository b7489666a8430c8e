"""The closed-form climb bound (climb_bound.py): checked by hand for one car, and against the plant on
both sides of it (a car the bound says cannot climb never locks up under the shipped law; the same car
at a firm pedal does), so the robustness suite may name the cases no clutch law can pass. The bound
is necessary, not sufficient: LIGHT clears it by 408 N and still does not lock up in 12 s (issue 17)."""

from __future__ import annotations

import numpy as np
import pytest

from nodes.clutch.climb_bound import climb_surplus_n, max_drive_force_n, resisting_force_n
from nodes.clutch.params import load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness import Campaign, case_params
from nodes.clutch.robustness_cases import make_case
from nodes.plant.params import load_params as load_plant_params

NOMINAL = load_plant_params()
HEAVY = make_case("x", 0, 0.15, 0.5, 1950.0, 1.0, False, 1.0, 0.9, 12.0, 0.0)  # 15 % pedal, 12 %, -10 % engine
LIGHT = make_case("x", 1, 0.15, 0.5, 1350.0, 1.0, False, 1.0, 0.9, 12.0, 0.0)
FIRM = make_case("x", 2, 0.95, 5.0, 1950.0, 1.0, False, 1.0, 0.9, 12.0, 0.0)


def test_the_bound_by_hand_for_the_heavy_car() -> None:
    p = case_params(NOMINAL, HEAVY)
    # the idle governor's 0.6 authority is the pedal below 900 rpm; i = 3.78 x 3.24, eta 0.97, R_d 0.308 m
    assert max_drive_force_n(p, 0.15) == pytest.approx(2192.0, abs=5.0)
    grade = np.arctan(0.12)
    by_hand = 1950.0 * 9.81 * (np.sin(grade) + 0.0157 * np.cos(grade))
    assert resisting_force_n(p, grade) == pytest.approx(by_hand, rel=1e-3)
    assert climb_surplus_n(p, 0.15, grade) < 0.0 < climb_surplus_n(case_params(NOMINAL, LIGHT), 0.15, grade)
    assert climb_surplus_n(case_params(NOMINAL, FIRM), 0.95, grade) > 0.0  # a firm pedal takes the same car up


def test_the_plant_agrees_on_both_sides_of_the_bound() -> None:
    _, fig, _ = Campaign([HEAVY, FIRM], load_params(), RegulationTable.from_yaml()).regulated()
    assert not fig.locked[0], fig.engagement_time_s  # below the bound: never, whatever the law
    assert fig.locked[1], fig.engagement_time_s
