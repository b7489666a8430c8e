"""Closed-form climb bound of a drive-away case: can any clutch law get this car moving up its grade?

A clutch passes at most the engine's torque once it is locked (and the engine can only speed the car up
while the clutch slips if it delivers more than it passes). So the largest force the engine can put on
the road in 1st gear, at the driver's pedal, bounds every law:

    F_max = max over speed of M(ω)·i_1·i_0·η / R_d,
    M(ω) = M_mot(ω) + p_eff(ω)·(s·M_full(ω) - M_mot(ω)),  p_eff = max(p, governor authority) below idle, p above,

the plant's own torque law (``kernel.py``: the idle governor adds torque up to its authority below the
idle speed whatever the pedal; ``s`` the case's full-load scale). Against it stands the grade and
rolling force at walking pace, m·g·(sin θ + f_t·cos θ) (air drag is nil there). Where F_max does not
exceed it the car cannot climb at that pedal with any clutch: a case whose lock-up target is then
missed is the driver's pedal, not the controller (issue 17 asks to show such limits with numbers).
"""

from __future__ import annotations

import numpy as np

from nodes.common.engine_map import EngineMap
from nodes.plant.params import PlantParams

RPM_TO_RAD_S = np.pi / 30.0
SPEED_GRID_POINTS = 400


def steady_torque_nm(
    params: PlantParams, emap: EngineMap, speed_rad_s: np.ndarray, pedal: np.ndarray | float
) -> np.ndarray:
    """M(ω, p) above, broadcast over speeds and pedals: the plant's steady torque at that pedal."""
    e = params.engine
    t_mot = emap.motoring_torque_nm_at(speed_rad_s)
    t_full = e.full_load_scale * emap.full_load_torque_nm_at(speed_rad_s)
    p_eff = np.where(speed_rad_s < e.idle_speed_rpm * RPM_TO_RAD_S, np.maximum(pedal, e.idle_max_pedal), pedal)
    return np.asarray(t_mot + p_eff * np.maximum(t_full - t_mot, 0.0))


def max_drive_force_n(params: PlantParams, pedal: float, engine_map: EngineMap | None = None) -> float:
    """F_max in 1st gear at ``pedal`` (0..1): the largest steady engine torque at the wheels / R_d."""
    emap = engine_map or EngineMap.from_yaml(params.engine.map_file)
    w = np.linspace(emap.speed_rpm[0], emap.speed_rpm[-1], SPEED_GRID_POINTS) * RPM_TO_RAD_S
    torque = steady_torque_nm(params, emap, w, pedal)
    g = params.gearbox
    ratio = g.ratios[0] * g.final_drive
    return float(torque.max() * ratio * g.mesh_efficiency / params.wheels.dynamic_radius_m)


def resisting_force_n(params: PlantParams, grade_rad: float) -> float:
    """Grade and rolling force at walking pace: m·g·(sin θ + f_t·cos θ)."""
    v = params.vehicle
    return float(v.mass_kg * v.gravity_m_s2 * (np.sin(grade_rad) + v.rolling_coefficient * np.cos(grade_rad)))


def climb_surplus_n(params: PlantParams, pedal: float, grade_rad: float, engine_map: EngineMap | None = None) -> float:
    """F_max minus the resisting force: <= 0 means no clutch law can pull this car away."""
    return max_drive_force_n(params, pedal, engine_map) - resisting_force_n(params, grade_rad)
