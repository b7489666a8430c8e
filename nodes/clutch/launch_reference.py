"""Idealised launch of a drive-away case: how soon could the clutch lock up without a comfort limit?

A reference for the lock-up target (issue 17 asks to show with numbers where physics, not the
controller, sets a limit). The idealised launch holds the engine at one speed ω_h from the pedal press
and puts all its torque at the driver's pedal on the clutch at once: no approach to the kiss point, no
torque ramp, no lock-up phase. The car moves while that torque exceeds the road's, M_r = F_r·R_d/(i·η)
(``climb_bound.py``: grade and rolling force at walking pace), and the clutch locks when the input
shaft reaches ω_h. By the engine equation the clutch then carried ∫M(ω_h, p(t)) dt minus the engine's
momentum change J_M·(ω_h - ω_idle), and the car took J_v·ω_h of it, J_v = m·R_d²/(i²·η) (the car's mass
seen at the clutch; rotating parts left out, which makes the reference faster). So the lock-up time
t(ω_h) is the first t with

    ∫_0^t max(M(ω_h, p(τ)) - M_r, 0) dτ >= J_v·ω_h + J_M·(ω_h - ω_idle),

M the plant's torque law (``kernel.py``: the idle governor's authority below idle, the case's
full-load scale) at the pedal p(τ) = min(level, rate·τ). The reference is the least t over hold speeds
from the anti-stall speed (lower and the case counts as a stall) to the launch target's 4,000 rpm.

It is optimistic beyond the missing comfort limits: it has the idle governor's full authority at once
below idle (in the plant its integral takes ~1 s to wind up). It is not a strict bound: a law that revs
the engine and dumps its flywheel into the clutch can lock sooner, which is the shuffle excitation the
oscillation and jerk targets forbid. ``robustness_report.py`` reports how many cases beat it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from nodes.clutch.climb_bound import RPM_TO_RAD_S, climb_surplus_n, resisting_force_n, steady_torque_nm
from nodes.clutch.robustness_cases import LAUNCH_SPEED_MAX_RPM, Case
from nodes.common.engine_map import EngineMap
from nodes.plant.params import PlantParams

HOLD_SPEED_POINTS = 160
TIME_STEP_S = 0.01
HORIZON_S = 30.0


def idealised_lock_time_s(
    params: PlantParams,
    pedal_level: float,
    pedal_rate_per_s: float,
    grade_rad: float,
    min_speed_rad_s: float,
    engine_map: EngineMap | None = None,
) -> float:
    """The idealised launch's lock-up time from the pedal press [s]; inf if none within HORIZON_S."""
    e, g = params.engine, params.gearbox
    emap = engine_map or EngineMap.from_yaml(e.map_file)
    ratio = g.ratios[0] * g.final_drive
    radius, eta = params.wheels.dynamic_radius_m, g.mesh_efficiency
    road_nm = resisting_force_n(params, grade_rad) * radius / (ratio * eta)
    car_inertia = params.vehicle.mass_kg * radius**2 / (ratio**2 * eta)
    idle = e.idle_speed_rpm * RPM_TO_RAD_S
    hold = np.linspace(min_speed_rad_s, LAUNCH_SPEED_MAX_RPM * RPM_TO_RAD_S, HOLD_SPEED_POINTS)
    t = np.arange(0.0, HORIZON_S, TIME_STEP_S)
    pedal = np.minimum(pedal_level, pedal_rate_per_s * t)[:, None]
    surplus = steady_torque_nm(params, emap, hold[None, :], pedal) - road_nm
    impulse = np.cumsum(np.maximum(surplus, 0.0), axis=0) * TIME_STEP_S
    needed = car_inertia * hold + e.inertia_kg_m2 * (hold - idle)
    reached = impulse >= needed[None, :]
    first = np.where(reached.any(axis=0), reached.argmax(axis=0), -1)
    times = np.where(first >= 0, t[np.maximum(first, 0)] + TIME_STEP_S, np.inf)
    return float(times.min())


def physics_references(
    plant_params: Sequence[PlantParams], cases: Sequence[Case], min_speed_rad_s: float
) -> dict[str, np.ndarray]:
    """Per case the closed-form climb surplus (``climb_bound.py``: <= 0, no clutch law pulls it away) and
    the idealised launch's lock-up time: columns of the campaign's results."""
    engine_map = EngineMap.from_yaml(plant_params[0].engine.map_file)
    pairs = list(zip(plant_params, cases))
    return {
        "climb_surplus_n": np.array([climb_surplus_n(p, c.pedal_level, c.grade_rad, engine_map) for p, c in pairs]),
        "idealised_lock_time_s": np.array(
            [
                idealised_lock_time_s(p, c.pedal_level, c.pedal_rate_per_s, c.grade_rad, min_speed_rad_s, engine_map)
                for p, c in pairs
            ]
        ),
    }
