"""Clutch-controller parameters: typed, range-checked, loaded from ``config/clutch.yaml``.

These are the controller's *belief* about the hardware (clamp characteristic, friction,
actuator, engine inertia J_M); the plant owns the true values and may differ (touch-point
drift from facing wear is one such difference the controller must adapt to).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml

from nodes.clutch.errors import ClutchConfigError
from nodes.common.typed_config import from_mapping, rng

DEFAULT_PARAMS_PATH = Path(__file__).resolve().parent / "config" / "clutch.yaml"


@dataclass(frozen=True)
class FrictionParams:
    """Seed 001: M_K = sign(ω_w)·n·F_n(α_K)·R_S·μ(ω_w), μ(ω_w) = μ0·e^(b|ω_w|)."""

    faces: int = field(metadata=rng(1, 8))  # n
    mean_radius_m: float = field(metadata=rng(0.03, 0.2))  # R_S
    mu_static: float = field(metadata=rng(0.1, 0.8))  # μ0
    mu_slip_exponent_s: float = field(metadata=rng(-0.05, 0.05))  # b [s/rad]


@dataclass(frozen=True)
class ClampForceParams:
    """Diaphragm-spring clamp force F_n over lift below the touch point, lift = touch - travel.

    Same convention as the plant's ``ClampCharacteristic`` (nodes/plant/clamp_force.py).
    """

    touch_point_mm: float = field(metadata=rng(1.0, 20.0))
    lift_mm: tuple[float, ...] = field(metadata=rng(0.0, 30.0))
    force_n: tuple[float, ...] = field(metadata=rng(0.0, 20000.0))

    def __post_init__(self) -> None:
        if len(self.lift_mm) < 2:
            raise ClutchConfigError(f"clamp_force.lift_mm: {len(self.lift_mm)} point(s); the characteristic needs >= 2")
        if len(self.lift_mm) != len(self.force_n):
            raise ClutchConfigError(f"clamp_force: lift_mm has {len(self.lift_mm)} points, force_n {len(self.force_n)}")
        if self.lift_mm[0] != 0.0 or any(b <= a for a, b in zip(self.lift_mm, self.lift_mm[1:])):
            raise ClutchConfigError("clamp_force.lift_mm must start at 0 and increase strictly")
        if self.force_n[0] != 0.0 or any(b <= a for a, b in zip(self.force_n, self.force_n[1:])):
            raise ClutchConfigError("clamp_force.force_n must start at 0 (touch point) and increase strictly")


@dataclass(frozen=True)
class ActuatorParams:
    """Release actuator: first-order lag, rate limit, end stops."""

    time_constant_s: float = field(metadata=rng(0.001, 0.5))
    max_rate_mm_s: float = field(metadata=rng(1.0, 2000.0))
    min_travel_mm: float = field(metadata=rng(0.0, 0.0))
    max_travel_mm: float = field(metadata=rng(1.0, 30.0))


@dataclass(frozen=True)
class EngineParams:
    """What the controller assumes about the engine."""

    inertia_kg_m2: float = field(metadata=rng(0.05, 1.0))  # J_M (+ flywheel)
    idle_speed_rad_s: float = field(metadata=rng(50.0, 150.0))


@dataclass(frozen=True)
class ControlParams:
    """Fixed (not optimised) thresholds and rates of the engagement logic."""

    control_period_s: float = field(metadata=rng(0.001, 0.05))
    open_travel_mm: float = field(metadata=rng(1.0, 30.0))
    open_margin_mm: float = field(metadata=rng(0.0, 3.0))
    approach_margin_mm: float = field(metadata=rng(0.0, 3.0))
    approach_rate_mm_s: float = field(metadata=rng(0.5, 100.0))
    speed_loop_time_constant_s: float = field(metadata=rng(0.01, 1.0))
    speed_integral_time_s: float = field(metadata=rng(0.05, 20.0))
    speed_integral_limit_nm: float = field(metadata=rng(0.0, 200.0))
    torque_fall_rate_factor: float = field(metadata=rng(1.0, 20.0))
    min_torque_ref_nm: float = field(metadata=rng(1.0, 200.0))
    anti_stall_speed_rad_s: float = field(metadata=rng(30.0, 120.0))
    anti_stall_recover_speed_rad_s: float = field(metadata=rng(30.0, 150.0))
    lock_min_input_speed_rad_s: float = field(metadata=rng(30.0, 150.0))
    lock_slip_epsilon_rad_s: float = field(metadata=rng(0.1, 20.0))
    locked_slip_rad_s: float = field(metadata=rng(0.01, 5.0))
    close_rate_mm_s: float = field(metadata=rng(1.0, 1000.0))
    closed_travel_mm: float = field(metadata=rng(0.0, 1.0))
    shift_close_time_constant_s: float = field(metadata=rng(0.01, 1.0))
    pedal_drive_threshold: float = field(metadata=rng(0.0, 0.2))
    pedal_rate_time_constant_s: float = field(metadata=rng(0.0, 1.0))
    speed_derivative_time_constant_s: float = field(metadata=rng(0.0, 0.5))
    creep_enabled: bool
    creep_torque_nm: float = field(metadata=rng(0.0, 60.0))
    max_engagement_time_s: float = field(metadata=rng(0.2, 10.0))
    flare_guard_speed_rad_s: float = field(metadata=rng(150.0, 480.0))
    stall_guard_speed_rad_s: float = field(metadata=rng(30.0, 150.0))  # below it M_K* may fall at once
    launch_torque_intervention: bool  # drive-away: limit the engine torque to what the law needs
    intervention_torque_margin_nm: float = field(metadata=rng(0.0, 100.0))
    intervention_release_time_s: float = field(metadata=rng(0.01, 5.0))  # hand-back to the driver's pedal
    lock_torque_floor: bool  # after lock-up: the engine's torque at lock as a fading floor (idle-governor hand-over)
    lock_floor_fade_rate_per_s: float = field(metadata=rng(0.05, 20.0))  # the floor's excess fades this fast at most
    lock_capacity_guard: bool  # after lock-up: the engine's torque at most the closed clutch's (learnt friction)
    launch_speed_ceiling_rad_s: float = field(metadata=rng(150.0, 480.0))  # engine speed the launch may not exceed
    # lock-up time guard: a drive-away whose lock-up is predicted later than the goal moves its speed target
    lock_guard_start_s: float = field(metadata=rng(0.0, 10.0))  # judged from this long after the pedal press
    lock_guard_goal_s: float = field(metadata=rng(0.2, 10.0))  # predicted lock-up later than this is late
    lock_guard_rate_rad_s2: float = field(metadata=rng(0.0, 500.0))  # the target moves at this rate while late
    lock_guard_hold_speed_rad_s: float = field(metadata=rng(30.0, 150.0))  # towards this speed, from either side
    lock_guard_max_target_rad_s: float = field(metadata=rng(30.0, 480.0))  # only targets up to this are moved
    lock_guard_max_pedal: float = field(metadata=rng(0.0, 1.0))  # and only under this pedal
    lock_guard_boost: bool  # a firm pedal's launch that barely moves the car may raise its target
    lock_guard_stuck_s: float = field(metadata=rng(0.5, 30.0))  # a firm pedal's launch predicted this late ...
    lock_guard_boost_speed_rad_s: float = field(metadata=rng(80.0, 420.0))  # ... moves its target up to this
    lock_guard_lock_slip_factor: float = field(
        metadata=rng(0.05, 1.0)
    )  # late: lock-up begins at this x the table's slip

    def __post_init__(self) -> None:
        if self.anti_stall_recover_speed_rad_s <= self.anti_stall_speed_rad_s:
            raise ClutchConfigError(
                "control.anti_stall_recover_speed_rad_s must exceed control.anti_stall_speed_rad_s "
                f"({self.anti_stall_recover_speed_rad_s} <= {self.anti_stall_speed_rad_s})"
            )
        if not self.stall_guard_speed_rad_s < self.lock_guard_hold_speed_rad_s:
            raise ClutchConfigError(
                "control.lock_guard_hold_speed_rad_s must exceed control.stall_guard_speed_rad_s "
                f"({self.lock_guard_hold_speed_rad_s} <= {self.stall_guard_speed_rad_s})"
            )
        if not self.anti_stall_speed_rad_s < self.stall_guard_speed_rad_s:
            raise ClutchConfigError(
                "control.stall_guard_speed_rad_s must exceed control.anti_stall_speed_rad_s "
                f"({self.stall_guard_speed_rad_s} <= {self.anti_stall_speed_rad_s})"
            )


@dataclass(frozen=True)
class TouchPointParams:
    """Touch-point adaptation (see ``touch_point.py``)."""

    torque_threshold_nm: float = field(metadata=rng(0.2, 30.0))
    confirm_samples: int = field(metadata=rng(1, 20))
    gain: float = field(metadata=rng(0.0, 1.0))
    max_drift_mm: float = field(metadata=rng(0.0, 5.0))


@dataclass(frozen=True)
class FrictionAdaptationParams:
    """Friction adaptation in each engagement (drive_away.py): the clutch's torque over the believed
    n·F_n(α)·R_S·μ(ω_w) at the measured travel, learnt while the clutch slips with torque on it."""

    time_constant_s: float = field(metadata=rng(0.0, 5.0))  # first-order filter of the ratio; 0 = off
    min_torque_nm: float = field(metadata=rng(1.0, 200.0))  # believed and felt torque at least this
    min_slip_rad_s: float = field(metadata=rng(0.0, 100.0))  # only while the clutch slips this fast
    min_scale: float = field(metadata=rng(0.2, 1.0))  # the learnt ratio is kept within these
    max_scale: float = field(metadata=rng(1.0, 3.0))


@dataclass(frozen=True)
class EngineAdaptationParams:
    """Engine torque adaptation (drive_away.py): the engine's torque over the believed map's at the
    pedal it was given, learnt as a scale on the believed full-load torque."""

    time_constant_s: float = field(metadata=rng(0.0, 5.0))  # first-order filter of the scale; 0 = off
    torque_lag_s: float = field(metadata=rng(0.0, 1.0))  # the believed first-order torque lag
    min_pedal: float = field(metadata=rng(0.01, 1.0))  # the ratio of a small pedal's torque is noise
    min_speed_above_idle_rad_s: float = field(metadata=rng(0.0, 100.0))  # clear of the idle governor
    governor_max_pedal: float = field(metadata=rng(0.0, 1.0))  # or a pedal above the governor's authority
    min_scale: float = field(metadata=rng(0.2, 1.0))  # the learnt scale is kept within these
    max_scale: float = field(metadata=rng(1.0, 3.0))


@dataclass(frozen=True)
class ClutchParams:
    """Everything ``ClutchController`` needs besides the regulation table."""

    friction: FrictionParams
    clamp_force: ClampForceParams
    actuator: ActuatorParams
    engine: EngineParams
    control: ControlParams
    touch_point: TouchPointParams
    friction_adaptation: FrictionAdaptationParams
    engine_adaptation: EngineAdaptationParams

    def __post_init__(self) -> None:
        if self.clamp_force.touch_point_mm >= self.actuator.max_travel_mm:
            raise ClutchConfigError(
                f"clamp_force.touch_point_mm = {self.clamp_force.touch_point_mm} out of range "
                f"[0, actuator.max_travel_mm = {self.actuator.max_travel_mm})"
            )
        if self.control.open_travel_mm > self.actuator.max_travel_mm:
            raise ClutchConfigError(
                f"control.open_travel_mm = {self.control.open_travel_mm} out of range "
                f"[0, actuator.max_travel_mm = {self.actuator.max_travel_mm}]"
            )
        if not self.control.lock_guard_hold_speed_rad_s < self.engine.idle_speed_rad_s:
            raise ClutchConfigError(
                "control.lock_guard_hold_speed_rad_s must be under engine.idle_speed_rad_s, where the idle "
                f"governor adds torque ({self.control.lock_guard_hold_speed_rad_s} >= {self.engine.idle_speed_rad_s})"
            )


def load_params(path: Path | str | None = None) -> ClutchParams:
    """Load and validate ``clutch.yaml`` (default: the packaged one)."""
    path = Path(path) if path is not None else DEFAULT_PARAMS_PATH
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ClutchConfigError(f"{path}: cannot read clutch parameters: {exc}") from exc
    if not isinstance(raw, dict) or "clutch" not in raw:
        raise ClutchConfigError(f"{path}: top-level key 'clutch' missing")
    try:
        return from_mapping(ClutchParams, raw["clutch"], "clutch", ClutchConfigError)
    except ClutchConfigError as exc:
        raise ClutchConfigError(f"{path}: {exc}") from exc
