"""Plain-data contract between the plant model and everything that reads it.

Field names equal those of ``octavia_hil_interfaces/msg/PlantState`` and
``DriverInput``/``ClutchCommand``/``GearCommand`` so the ROS nodes convert by name,
and pure code (CAN bridge, shift and clutch logic) never needs rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from enum import IntEnum


class SyncPhase(IntEnum):
    """Synchronizer phases, equal to the PlantState.SYNC_* constants."""

    IDLE = 0
    DISENGAGING = 1
    SYNCHRONIZING = 2
    ENGAGING = 3
    ENGAGED = 4
    BLOCKED = 5


@dataclass
class PlantInputs:
    """Everything the plant consumes in one step (driver, clutch node, shift node)."""

    accelerator_pedal: float = 0.0  # [0..1]
    brake_pedal: float = 0.0  # [0..1]
    steering_wheel_angle_rad: float = 0.0
    road_grade_rad: float = 0.0
    kickdown: bool = False
    release_travel_setpoint_mm: float = 0.0  # clutch actuator setpoint, 0 = closed
    target_gear: int = 0  # 0 = neutral, 1..5
    shift_force_n: float = 0.0
    accelerator_pedal_limit: float = 1.0  # engine interventions (GearCommand, ClutchCommand): the lower one
    accelerator_pedal_floor: float = 0.0  # ClutchCommand's floor, already under the shift's cut (engine_pedal)


@dataclass
class PlantState:
    """Plant outputs; see PlantState.msg for the meaning of every field."""

    time_s: float = 0.0
    step_index: int = 0
    engine_speed_rad_s: float = 0.0
    engine_torque_nm: float = 0.0
    engine_max_torque_nm: float = 0.0
    engine_running: bool = False
    engine_stalled: bool = False
    fuel_rate_g_s: float = 0.0
    fuel_used_g: float = 0.0
    accelerator_pedal: float = 0.0
    driver_accelerator_pedal: float = 0.0
    clutch_release_travel_mm: float = 0.0
    clutch_clamp_force_n: float = 0.0
    clutch_capacity_nm: float = 0.0
    clutch_torque_nm: float = 0.0
    clutch_slip_speed_rad_s: float = 0.0
    clutch_locked: bool = False
    clutch_slip_energy_j: float = 0.0
    clutch_disc_speed_rad_s: float = 0.0
    damper_torque_nm: float = 0.0
    gear_engaged: int = 0
    gear_target: int = 0
    synchronizer_phase: int = int(SyncPhase.IDLE)
    sleeve_position_mm: float = 0.0
    synchronizer_slip_speed_rad_s: float = 0.0
    gearbox_input_speed_rad_s: float = 0.0
    last_shift_time_s: float = 0.0
    last_sync_work_j: float = 0.0
    drive_shaft_torque_left_nm: float = 0.0
    drive_shaft_torque_right_nm: float = 0.0
    wheel_speed_fl_rad_s: float = 0.0
    wheel_speed_fr_rad_s: float = 0.0
    wheel_speed_rl_rad_s: float = 0.0
    wheel_speed_rr_rad_s: float = 0.0
    wheel_slip_left: float = 0.0
    wheel_slip_right: float = 0.0
    vehicle_speed_m_s: float = 0.0
    longitudinal_accel_m_s2: float = 0.0
    jerk_m_s3: float = 0.0
    lateral_accel_m_s2: float = 0.0
    yaw_rate_rad_s: float = 0.0
    distance_m: float = 0.0
    road_load_n: float = 0.0
    brake_pedal: float = 0.0
    steering_wheel_angle_rad: float = 0.0
    coolant_temp_c: float = 90.0


PLANT_STATE_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(PlantState))
PLANT_INPUT_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(PlantInputs))
