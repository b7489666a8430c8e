"""The idealised launch (launch_reference.py), the robustness suite's reference for the lock-up target:
its time integration against the closed form of a step pedal, its trends, and the plant: the shipped law
never locks up before it (it is not a strict bound; a flywheel dump could)."""

from __future__ import annotations

import numpy as np
import pytest

from nodes.clutch.climb_bound import RPM_TO_RAD_S, climb_surplus_n, resisting_force_n
from nodes.clutch.launch_reference import idealised_lock_time_s
from nodes.clutch.params import load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness import Campaign, case_params
from nodes.clutch.robustness_cases import LAUNCH_SPEED_MAX_RPM, make_case
from nodes.common.engine_map import EngineMap
from nodes.plant.params import load_params as load_plant_params

NOMINAL = load_plant_params()
LOW = load_params().control.anti_stall_speed_rad_s
GRADE = float(np.arctan(0.045))


def test_a_step_pedal_gives_the_closed_form() -> None:
    """Pedal at once: t(ω) = (J_v·ω + J_M·(ω - ω_idle)) / (M(ω) - M_r), least over hold speeds (no integral)."""
    e, g = NOMINAL.engine, NOMINAL.gearbox
    emap = EngineMap.from_yaml(e.map_file)
    ratio, radius, eta = g.ratios[0] * g.final_drive, NOMINAL.wheels.dynamic_radius_m, g.mesh_efficiency
    road = resisting_force_n(NOMINAL, GRADE) * radius / (ratio * eta)
    w = np.linspace(LOW, LAUNCH_SPEED_MAX_RPM * RPM_TO_RAD_S, 2000)
    t_mot, t_full = emap.motoring_torque_nm_at(w), emap.full_load_torque_nm_at(w)
    pedal = np.where(w < e.idle_speed_rpm * RPM_TO_RAD_S, max(0.35, e.idle_max_pedal), 0.35)
    surplus = t_mot + pedal * (t_full - t_mot) - road
    needed = NOMINAL.vehicle.mass_kg * radius**2 / (ratio**2 * eta) * w + e.inertia_kg_m2 * (
        w - e.idle_speed_rpm * RPM_TO_RAD_S
    )
    closed = np.min(np.where(surplus > 0, needed / surplus, np.inf))
    assert idealised_lock_time_s(NOMINAL, 0.35, 1e6, GRADE, LOW) == pytest.approx(closed, abs=0.03)


def test_it_grows_with_load_and_a_slow_pedal_and_is_endless_where_the_car_cannot_climb() -> None:
    base = idealised_lock_time_s(NOMINAL, 0.55, 1.0, GRADE, LOW)
    heavy = case_params(NOMINAL, make_case("x", 0, 0.55, 1.0, 1950.0, 1.0, False, 1.0, 0.9, 4.5, 0.0))
    assert idealised_lock_time_s(heavy, 0.55, 1.0, GRADE, LOW) > base
    assert idealised_lock_time_s(NOMINAL, 0.55, 1.0, float(np.arctan(0.08)), LOW) > base
    # a firm pedal pressed slowly (a weak one gets the idle governor's 0.6 below idle at once)
    assert idealised_lock_time_s(NOMINAL, 0.95, 0.5, GRADE, LOW) > idealised_lock_time_s(NOMINAL, 0.95, 5.0, GRADE, LOW)
    stuck = case_params(NOMINAL, make_case("x", 0, 0.15, 0.5, 1950.0, 1.0, False, 1.0, 0.9, 12.0, 0.0))
    steep = float(np.arctan(0.12))
    assert climb_surplus_n(stuck, 0.15, steep) < 0.0
    assert idealised_lock_time_s(stuck, 0.15, 0.5, steep, LOW) == np.inf


def test_the_shipped_law_never_locks_before_it() -> None:
    cases = [
        make_case("x", 0, 0.35, 1.0, 1531.0, 1.0, False, 1.0, 1.0, 0.0, 0.0),  # nominal car on the flat
        make_case("x", 1, 0.75, 0.5, 1856.0, 0.84, False, 0.80, 0.90, 4.5, -0.36),  # rand080, 3.8 s
        make_case("x", 2, 0.95, 5.0, 1350.0, 1.25, False, 1.3, 1.0, -8.0, 1.5),  # downhill, fast pedal
    ]
    _, fig, _ = Campaign(cases, load_params(), RegulationTable.from_yaml()).regulated()
    ideal = np.array(
        [
            idealised_lock_time_s(case_params(NOMINAL, c), c.pedal_level, c.pedal_rate_per_s, c.grade_rad, LOW)
            for c in cases
        ]
    )
    assert fig.locked.all() and np.all(fig.engagement_time_s >= ideal), (fig.engagement_time_s, ideal)
