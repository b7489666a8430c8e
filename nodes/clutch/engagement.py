"""The automatic clutch controller: drive-away, shift support, anti-stall, touch-point adaptation.

Pure and clocked by the caller (``step(now_s, inputs)``), deterministic, no ROS. It implements
the clutch side of the shift ↔ clutch protocol:

* ``request_clutch_open`` → open fast (SHIFT_OPEN during a shift, else OPEN); ``is_open`` once
  the measured travel is past the touch-point estimate + margin.
* ``allow_clutch_close`` → close, the way chosen when closing begins:
  neutral → straight to CLOSED; a gear in and the input shaft (nearly) at rest → drive-away
  (``drive_away.py``); a gear in and the input shaft turning → SHIFT_CLOSE, torque-matched:
  fast to the touch point, then the slip ω_w = ω_M - ω_S is driven to zero along
  dω_w/dt = -sign(ω_w)(|ω_w| + ε)/τ_shift with M_K* = M_nap - J_M(dω_S/dt + dω_w/dt), lock, close.
* neither → keep the present state (closed stays closed, open stays open).
* anti-stall overrides everything: engine speed below the threshold with a gear in opens the
  clutch until the engine has recovered.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from nodes.clutch.actuator import ActuatorModel
from nodes.clutch.drive_away import DriveAwayLaw, DriveAwayMeasurements
from nodes.clutch.filters import SpeedFilter
from nodes.clutch.params import ClutchParams
from nodes.clutch.phases import ClutchPhase
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.touch_point import TouchPointEstimator

SHIFTING_STATES = ("UPSHIFT", "DOWNSHIFT")


@dataclass
class ClutchInputs:
    """What the controller reads each period. Plant and driver fields keep their message names;
    ShiftStatus ``state``/``phase`` become ``shift_state``/``shift_phase`` (they clash with ours)."""

    engine_speed_rad_s: float = 0.0
    engine_torque_nm: float = 0.0
    engine_running: bool = True
    gearbox_input_speed_rad_s: float = 0.0
    clutch_release_travel_mm: float = 0.0
    gear_engaged: int = 0
    synchronizer_phase: int = 0
    accelerator_pedal: float = 0.0
    shift_state: str = "NEUTRAL"
    shift_phase: str = "NONE"
    request_clutch_open: bool = False
    allow_clutch_close: bool = False

    @classmethod
    def from_sources(cls, plant_state: Any, driver_input: Any, shift_status: Any) -> ClutchInputs:
        """Build from PlantState, DriverInput and ShiftStatus (messages or dataclasses), by name."""
        return cls(
            engine_speed_rad_s=float(plant_state.engine_speed_rad_s),
            engine_torque_nm=float(plant_state.engine_torque_nm),
            engine_running=bool(plant_state.engine_running),
            gearbox_input_speed_rad_s=float(plant_state.gearbox_input_speed_rad_s),
            clutch_release_travel_mm=float(plant_state.clutch_release_travel_mm),
            gear_engaged=int(plant_state.gear_engaged),
            synchronizer_phase=int(plant_state.synchronizer_phase),
            accelerator_pedal=float(driver_input.accelerator_pedal),
            shift_state=str(shift_status.state),
            shift_phase=str(shift_status.phase),
            request_clutch_open=bool(shift_status.request_clutch_open),
            allow_clutch_close=bool(shift_status.allow_clutch_close),
        )


@dataclass
class ClutchOutputs:
    """ClutchCommand + ClutchStatus fields, with the message field names."""

    release_travel_setpoint_mm: float
    engine_intervention: bool  # launch torque intervention active (drive-away until released)
    accelerator_pedal_limit: float  # the engine sees min(driver pedal, this) ...
    accelerator_pedal_floor: float  # ... and at least this (idle-governor hand-over after lock-up)
    phase: str
    touch_point_estimate_mm: float
    target_engine_speed_rad_s: float
    is_open: bool
    is_closed: bool
    engagement_time_s: float


class ClutchController:
    """One automatic clutch; see the module docstring for the protocol."""

    def __init__(self, params: ClutchParams, regulation_table: RegulationTable) -> None:
        self.params = params
        self.table = regulation_table
        self.actuator = ActuatorModel(params.clamp_force, params.friction, params.actuator)
        self.drive_away = DriveAwayLaw(params, regulation_table, 1, self.actuator)
        self.touch_point = TouchPointEstimator(params.touch_point, params.engine, self.actuator)
        self.phase = ClutchPhase.OPEN
        self._mode: str | None = None  # "neutral" | "drive_away" | "shift" while closing
        self._travel_cmd_mm = params.control.open_travel_mm
        self._torque_cmd_nm = 0.0
        self._locked = False
        self._last_now_s: float | None = None
        self._input = SpeedFilter(params.control.speed_derivative_time_constant_s, params.control.control_period_s)
        self.engagement_time_s = 0.0
        self.anti_stall_count = 0

    # -- helpers ------------------------------------------------------------------------------
    def _update_input_accel(self, now_s: float, inputs: ClutchInputs) -> None:
        self._input.update(inputs.gearbox_input_speed_rad_s)
        self._last_now_s = now_s

    def _open(self, phase: ClutchPhase) -> None:
        self.phase = phase
        self._mode = None
        self._locked = False
        self._torque_cmd_nm = 0.0
        self._travel_cmd_mm = self.params.control.open_travel_mm
        self.touch_point.disarm()

    def _adopt_touch_point(self) -> None:
        """Take the adapted touch point into the actuator belief (only between engagements)."""
        self.actuator.set_touch_point_mm(self.touch_point.estimate_mm)

    def _begin_closing(self, inputs: ClutchInputs) -> None:
        c = self.params.control
        self._adopt_touch_point()
        self._locked = False
        self._torque_cmd_nm = 0.0
        if inputs.gear_engaged == 0:
            self._mode = "neutral"
        elif abs(inputs.gearbox_input_speed_rad_s) < c.lock_min_input_speed_rad_s:
            self._mode = "drive_away"
            self.drive_away.reset()
        else:
            self._mode = "shift"
            self.phase = ClutchPhase.SHIFT_CLOSE
            self._travel_cmd_mm = self.actuator.touch_point_mm

    # -- closing strategies -------------------------------------------------------------------
    def _step_drive_away(self, now_s: float, inputs: ClutchInputs) -> None:
        law = self.drive_away
        before = ClutchPhase(int(law.phase[0]))
        m = DriveAwayMeasurements(
            *(
                np.array([v], dtype=float)
                for v in (
                    inputs.accelerator_pedal,
                    inputs.engine_speed_rad_s,
                    inputs.engine_torque_nm,
                    inputs.gearbox_input_speed_rad_s,
                    inputs.clutch_release_travel_mm,
                )
            )
        )
        self._travel_cmd_mm = float(law.step(now_s, m)[0])
        after = ClutchPhase(int(law.phase[0]))
        if after == ClutchPhase.TO_TOUCH_POINT and before != ClutchPhase.TO_TOUCH_POINT:
            if inputs.clutch_release_travel_mm >= self.actuator.touch_point_mm + self.params.control.open_margin_mm:
                self.touch_point.arm()
        if after in (ClutchPhase.TO_TOUCH_POINT, ClutchPhase.SLIP_CONTROL, ClutchPhase.CREEP):
            if self.touch_point.update(
                now_s,
                inputs.clutch_release_travel_mm,
                inputs.engine_speed_rad_s,
                inputs.engine_torque_nm,
                inputs.engine_speed_rad_s - inputs.gearbox_input_speed_rad_s,
            ):
                # the clutch grabbed where it did: correct the belief now, not next time
                self._adopt_touch_point()
        else:
            self.touch_point.disarm()
        if law.locked[0] and not self._locked:
            self._locked = True
            self.engagement_time_s = float(law.engagement_time_s[0])
        if after == ClutchPhase.ANTI_STALL:
            self.anti_stall_count += 1
            self._open(ClutchPhase.ANTI_STALL)
            return
        self.phase = after

    def _step_shift_close(self, inputs: ClutchInputs) -> None:
        p, c = self.params, self.params.control
        dt = c.control_period_s
        slip = inputs.engine_speed_rad_s - inputs.gearbox_input_speed_rad_s
        slip_f = inputs.engine_speed_rad_s - float(self._input.filtered_speed())
        if not self._locked and abs(slip) < c.locked_slip_rad_s:
            self._locked = True
        if self._locked:
            self._close_ramp(inputs)
            return
        j_m = p.engine.inertia_kg_m2
        direction = 1.0 if slip_f > 0 else -1.0
        slip_rate = -direction * (abs(slip_f) + c.lock_slip_epsilon_rad_s) / c.shift_close_time_constant_s
        wanted = inputs.engine_torque_nm - j_m * (float(self._input.accel) + slip_rate)  # signed M_K*
        magnitude = max(direction * wanted, 0.0)
        rise = max(abs(inputs.engine_torque_nm), c.min_torque_ref_nm) / c.shift_close_time_constant_s * dt
        self._torque_cmd_nm = min(magnitude, self._torque_cmd_nm + rise)
        self._travel_cmd_mm = float(self.actuator.travel_for_torque_mm(self._torque_cmd_nm, slip_f))
        self.phase = ClutchPhase.SHIFT_CLOSE

    def _close_ramp(self, inputs: ClutchInputs) -> None:
        c = self.params.control
        self._travel_cmd_mm = max(
            min(self._travel_cmd_mm, inputs.clutch_release_travel_mm) - c.close_rate_mm_s * c.control_period_s, 0.0
        )
        if self._travel_cmd_mm <= 0.0 and inputs.clutch_release_travel_mm <= c.closed_travel_mm:
            self.phase = ClutchPhase.CLOSED
            self._mode = None

    # -- the step -----------------------------------------------------------------------------
    def step(self, now_s: float, inputs: ClutchInputs) -> ClutchOutputs:
        """One control period (call at ``control.control_period_s``)."""
        c = self.params.control
        first = self._last_now_s is None
        self._update_input_accel(now_s, inputs)
        open_phases = (ClutchPhase.OPEN, ClutchPhase.SHIFT_OPEN, ClutchPhase.ANTI_STALL)
        if first and inputs.clutch_release_travel_mm <= c.closed_travel_mm and not inputs.request_clutch_open:
            # start-up on a closed clutch (plant reset while driving): stay closed, don't drop the load
            self.phase = ClutchPhase.CLOSED
            self._travel_cmd_mm = 0.0

        if not inputs.engine_running:
            if self.phase != ClutchPhase.OPEN:
                self._open(ClutchPhase.OPEN)
        elif self.phase == ClutchPhase.ANTI_STALL:
            if inputs.engine_speed_rad_s >= c.anti_stall_recover_speed_rad_s:
                self._open(ClutchPhase.OPEN)
        elif (
            inputs.gear_engaged != 0
            and inputs.engine_speed_rad_s < c.anti_stall_speed_rad_s
            and self.phase not in open_phases
        ):
            self.anti_stall_count += 1
            self._open(ClutchPhase.ANTI_STALL)
        elif inputs.request_clutch_open:
            wanted = ClutchPhase.SHIFT_OPEN if inputs.shift_state in SHIFTING_STATES else ClutchPhase.OPEN
            if self.phase != wanted or self._mode is not None:
                self._open(wanted)
        elif inputs.allow_clutch_close or self.phase not in open_phases:
            if self.phase in open_phases and self._mode is None:
                if inputs.allow_clutch_close:
                    self._begin_closing(inputs)
            if self._mode == "neutral":
                self.phase = ClutchPhase.LOCK_UP
                self._close_ramp(inputs)
            elif self._mode == "drive_away":
                self._step_drive_away(now_s, inputs)
            elif self._mode == "shift":
                self._step_shift_close(inputs)
            elif self.phase == ClutchPhase.CLOSED:
                self._travel_cmd_mm = 0.0

        travel = float(
            np.clip(self._travel_cmd_mm, self.params.actuator.min_travel_mm, self.params.actuator.max_travel_mm)
        )
        target = float(self.drive_away.target_speed_rad_s[0]) if self._mode == "drive_away" else 0.0
        # the launch intervention lives only in a drive-away; anything else (open, shift) gives it up
        pedal_limit = float(self.drive_away.pedal_limit[0]) if self._mode == "drive_away" else 1.0
        pedal_floor = float(self.drive_away.pedal_floor[0]) if self._mode == "drive_away" else 0.0
        return ClutchOutputs(
            release_travel_setpoint_mm=travel,
            engine_intervention=pedal_limit < 1.0 or pedal_floor > 0.0,
            accelerator_pedal_limit=pedal_limit,
            accelerator_pedal_floor=pedal_floor,
            phase=self.phase.name,
            touch_point_estimate_mm=float(self.touch_point.estimate_mm),
            target_engine_speed_rad_s=target,
            is_open=bool(inputs.clutch_release_travel_mm >= self.actuator.touch_point_mm + c.open_margin_mm),
            is_closed=bool(self.phase == ClutchPhase.CLOSED),
            engagement_time_s=float(self.engagement_time_s),
        )
