"""Drive-away engagement law, vectorised over a batch of independent clutches.

Phases (per element): OPEN (waiting just short of the touch point) → TO_TOUCH_POINT (fast to
touch point + margin, then slowly onto it) → SLIP_CONTROL → LOCK_UP → CLOSED, with
ANTI_STALL and CREEP. The same code drives one clutch in :class:`ClutchController` and
hundreds of candidates in the optimiser, so optimised parameters mean the same in both.

Control, in terms of the engine equation J_M·dω_M/dt = M_nap - M_K (seed 001):
* SLIP_CONTROL holds the engine on a reference ω_r rising from its speed at first touch to the
  pedal-dependent target ω_t with time constant T_speed:
  M_K* = M_nap - J_M·dω_r/dt + J_M·(ω_M - ω_r)/τ_speed + I, the speed error decays with τ_speed;
  the bounded integral I (time τ_I, frozen while the command is rate-limited) absorbs errors
  of the believed F_n(α) and μ.
  M_K* may rise by at most max(M_nap, M_ref)/T_rise per second (engagement speed grows with
  the engine torque, seed 001 conclusion 4) and fall ``torque_fall_rate_factor`` times faster.
* LOCK_UP makes the slip ω_w = ω_M - ω_S track a reference with dω_r/dt = -(ω_r + ε)/τ_lock
  (reaches 0 in finite time): M_K* = M_nap - J_M·(dω_S/dt + dω_r/dt) + J_M·(ω_w - ω_r)/τ_speed + I.
  At ω_w → 0 the commanded torque equals the torque the locked driveline carries, so locking
  adds no torque step (no shuffle excitation).
* Travel setpoint α = F_n⁻¹(M_K*/(n·R_S·μ(ω_w))) through the controller's actuator model.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nodes.clutch.actuator import ActuatorModel
from nodes.clutch.filters import SpeedFilter, lowpass_gain
from nodes.clutch.params import ClutchParams
from nodes.clutch.phases import ClutchPhase
from nodes.clutch.regulation import RegulationTable

FloatArray = NDArray[np.float64]


@dataclass
class DriveAwayMeasurements:
    """One control sample per element (arrays of equal shape), named as the PlantState fields."""

    accelerator_pedal: FloatArray
    engine_speed_rad_s: FloatArray
    engine_torque_nm: FloatArray
    gearbox_input_speed_rad_s: FloatArray
    clutch_release_travel_mm: FloatArray


class DriveAwayLaw:
    """State and step of the drive-away law for ``n`` independent clutches."""

    def __init__(self, params: ClutchParams, table: RegulationTable | None, n: int,
                 actuator: ActuatorModel | None = None,
                 fixed_regulation: dict[str, FloatArray] | None = None) -> None:
        """``fixed_regulation`` (per-element arrays keyed by ``PARAM_NAMES``) replaces the table
        lookup, so the optimiser can run one candidate per element."""
        if (table is None) == (fixed_regulation is None):
            raise ValueError("give exactly one of a regulation table or fixed per-element parameters")
        self.params = params
        self.table = table
        self.fixed_regulation = ({k: np.broadcast_to(np.asarray(v, dtype=float), (n,)) for k, v in fixed_regulation.items()}
                                 if fixed_regulation is not None else None)
        self.n = n
        self.actuator = actuator or ActuatorModel(params.clamp_force, params.friction, params.actuator)
        self.reset()

    def reset(self) -> None:
        """Everything waiting open, no history."""
        n = self.n
        self.phase = np.full(n, int(ClutchPhase.OPEN), dtype=np.int64)
        self.torque_cmd_nm = np.zeros(n)
        self.integral_nm = np.zeros(n)
        self.slip_ref_rad_s = np.zeros(n)
        self._rate_limited = np.zeros(n, dtype=bool)
        self.travel_cmd_mm = np.full(n, self._wait_travel_mm())
        self.locked = np.zeros(n, dtype=bool)
        self.start_time_s = np.full(n, np.nan)
        self.lock_time_s = np.full(n, np.nan)
        self.engagement_time_s = np.zeros(n)
        self.peak_pedal_rate_per_s = np.zeros(n)
        self.pedal_rate_per_s = np.zeros(n)
        self.target_speed_rad_s = np.zeros(n)
        self.clutch_torque_estimate_nm = np.zeros(n)
        self.anti_stall_count = np.zeros(n, dtype=np.int64)
        self._input = SpeedFilter(self.params.control.speed_derivative_time_constant_s,
                                  self.params.control.control_period_s)
        self.speed_ref_rad_s = np.zeros(n)
        self._prev: DriveAwayMeasurements | None = None

    def _wait_travel_mm(self) -> float:
        c = self.params.control
        return self.actuator.touch_point_mm + c.approach_margin_mm

    def step(self, now_s: float, m: DriveAwayMeasurements, enable: NDArray[np.bool_] | None = None) -> FloatArray:
        """Advance one control period; returns the release-travel setpoint [mm] per element.

        ``enable`` False forces an element to OPEN (e.g. the shift controller holds the clutch).
        """
        p, c = self.params, self.params.control
        dt = c.control_period_s
        j_m = p.engine.inertia_kg_m2
        prev = self._prev if self._prev is not None else m
        self._prev = DriveAwayMeasurements(*(np.array(v, dtype=float) for v in
                                             (m.accelerator_pedal, m.engine_speed_rad_s, m.engine_torque_nm,
                                              m.gearbox_input_speed_rad_s, m.clutch_release_travel_mm)))
        # filtered derivatives (first-order low-pass of the finite difference)
        k_pedal = lowpass_gain(dt, c.pedal_rate_time_constant_s)
        self.pedal_rate_per_s += k_pedal * ((m.accelerator_pedal - prev.accelerator_pedal) / dt - self.pedal_rate_per_s)
        engine_accel = (m.engine_speed_rad_s - prev.engine_speed_rad_s) / dt
        # the input shaft carries the disc/damper mode, aliased at 100 Hz: control on a low-passed copy
        self._input.update(m.gearbox_input_speed_rad_s)
        input_speed_f, input_accel = self._input.speed, self._input.accel
        # M_K estimate from the engine's response over the last period (mean torque, mean accel)
        self.clutch_torque_estimate_nm = 0.5 * (m.engine_torque_nm + prev.engine_torque_nm) - j_m * engine_accel

        slip = m.engine_speed_rad_s - m.gearbox_input_speed_rad_s
        slip_f = m.engine_speed_rad_s - input_speed_f
        pedal_on = m.accelerator_pedal > c.pedal_drive_threshold
        phase = self.phase
        P = ClutchPhase

        # anti-stall: open whatever the phase (the engine is what matters)
        stalling = (m.engine_speed_rad_s < c.anti_stall_speed_rad_s) & (phase != P.ANTI_STALL) & (phase != P.OPEN)
        self.anti_stall_count += stalling
        phase[stalling] = P.ANTI_STALL
        recovered = (phase == P.ANTI_STALL) & (m.engine_speed_rad_s >= c.anti_stall_recover_speed_rad_s)
        phase[recovered] = P.OPEN
        if enable is not None:
            phase[~enable & (phase != P.ANTI_STALL)] = P.OPEN

        # start / abort an engagement on the pedal
        waiting = phase == P.OPEN
        if enable is not None:
            waiting &= enable
        start = waiting & pedal_on
        phase[start] = P.TO_TOUCH_POINT
        self.start_time_s[start] = now_s
        self.lock_time_s[start] = np.nan
        self.peak_pedal_rate_per_s[start] = 0.0
        self.torque_cmd_nm[start] = 0.0
        self.integral_nm[start] = 0.0
        self.locked[start] = False
        creep_ok = np.full(self.n, c.creep_enabled) & (enable if enable is not None else True)
        lift = np.isin(phase, (P.TO_TOUCH_POINT, P.SLIP_CONTROL)) & ~pedal_on
        phase[lift & creep_ok] = P.CREEP
        phase[lift & ~creep_ok] = P.OPEN
        creep_start = waiting & ~pedal_on & creep_ok
        phase[creep_start] = P.CREEP
        phase[(phase == P.CREEP) & pedal_on] = P.SLIP_CONTROL

        engaging = np.isin(phase, (P.TO_TOUCH_POINT, P.SLIP_CONTROL))
        self.peak_pedal_rate_per_s = np.where(engaging, np.maximum(self.peak_pedal_rate_per_s, self.pedal_rate_per_s),
                                              self.peak_pedal_rate_per_s)
        reg = (self.fixed_regulation if self.fixed_regulation is not None
               else self.table.lookup(m.accelerator_pedal, self.peak_pedal_rate_per_s))
        self.target_speed_rad_s = np.where(np.isin(phase, (P.SLIP_CONTROL, P.TO_TOUCH_POINT, P.CREEP)),
                                           reg["target_speed_rad_s"], 0.0)

        touch = self.actuator.touch_point_mm
        wait_travel = touch + c.approach_margin_mm
        travel = self.travel_cmd_mm

        # TO_TOUCH_POINT: jump to touch + margin (the actuator rate-limits), then creep onto it
        ttp = phase == P.TO_TOUCH_POINT
        travel = np.where(ttp, np.maximum(np.minimum(travel, wait_travel) - c.approach_rate_mm_s * dt, touch), travel)
        touching = self.clutch_torque_estimate_nm > p.touch_point.torque_threshold_nm
        reached = ttp & ((m.clutch_release_travel_mm <= touch + 0.05) | touching)
        phase[reached] = P.SLIP_CONTROL
        self.torque_cmd_nm[reached] = np.maximum(self.clutch_torque_estimate_nm[reached], 0.0)
        self.speed_ref_rad_s[reached] = m.engine_speed_rad_s[reached]

        # SLIP_CONTROL / CREEP / LOCK_UP: torque law, then travel from the inverse characteristic
        rise = np.maximum(m.engine_torque_nm, c.min_torque_ref_nm) / reg["torque_rise_time_s"] * dt
        slip_ctl = (phase == P.SLIP_CONTROL) & ~reached
        lock_begin = slip_ctl & (slip_f <= reg["lock_slip_rad_s"]) & (input_speed_f >= c.lock_min_input_speed_rad_s)
        phase[lock_begin] = P.LOCK_UP
        self.slip_ref_rad_s[lock_begin] = slip_f[lock_begin]
        # SLIP_CONTROL follows a reference rising from the engine speed at first touch to the
        # target with time constant T_speed, so torque flows from the start instead of after a flare
        holding_speed = phase == P.SLIP_CONTROL
        speed_ref_rate = (reg["target_speed_rad_s"] - self.speed_ref_rad_s) / reg["speed_rise_time_s"]
        self.speed_ref_rad_s = np.where(holding_speed, self.speed_ref_rad_s + speed_ref_rate * dt, self.speed_ref_rad_s)
        # LOCK_UP tracks the reference slip ω_w,ref' = -(ω_w,ref + ε)/τ_lock from the slip at lock start
        locking = phase == P.LOCK_UP
        slip_ref_rate = -(np.maximum(self.slip_ref_rad_s, 0.0) + c.lock_slip_epsilon_rad_s) / reg["lock_time_constant_s"]
        self.slip_ref_rad_s = np.where(locking, np.maximum(self.slip_ref_rad_s + slip_ref_rate * dt, 0.0),
                                       self.slip_ref_rad_s)
        slip_rate_wanted = np.where(self.slip_ref_rad_s > 0.0, slip_ref_rate, 0.0)
        speed_error = np.where(locking, slip_f - self.slip_ref_rad_s,
                               m.engine_speed_rad_s - self.speed_ref_rad_s) * j_m / c.speed_loop_time_constant_s
        # conditional integration (anti-windup): only while the last command was not rate-limited
        holding = ((phase == P.SLIP_CONTROL) | locking) & ~self._rate_limited
        self.integral_nm = np.where(holding, np.clip(self.integral_nm + speed_error * dt / c.speed_integral_time_s,
                                                     -c.speed_integral_limit_nm, c.speed_integral_limit_nm),
                                    self.integral_nm)
        speed_hold = m.engine_torque_nm - j_m * speed_ref_rate + speed_error + self.integral_nm
        lock_law = m.engine_torque_nm - j_m * (input_accel + slip_rate_wanted) + speed_error + self.integral_nm
        creep_law = np.minimum(c.creep_torque_nm, m.engine_torque_nm + j_m * (m.engine_speed_rad_s - c.anti_stall_recover_speed_rad_s)
                               / c.speed_loop_time_constant_s)
        wanted = np.select([phase == P.SLIP_CONTROL, phase == P.LOCK_UP, phase == P.CREEP],
                           [speed_hold, lock_law, creep_law], self.torque_cmd_nm)
        modulating = np.isin(phase, (P.SLIP_CONTROL, P.LOCK_UP, P.CREEP)) & ~self.locked
        limited = np.clip(wanted, self.torque_cmd_nm - c.torque_fall_rate_factor * rise, self.torque_cmd_nm + rise)
        self._rate_limited = (limited != wanted) | (limited < 0.0)
        self.torque_cmd_nm = np.where(modulating, np.maximum(limited, 0.0), self.torque_cmd_nm)
        travel = np.where(modulating, self.actuator.travel_for_torque_mm(self.torque_cmd_nm, slip_f), travel)

        # lock detection, then ramp to closed (the clamp force no longer changes the torque)
        just_locked = (phase == P.LOCK_UP) & ~self.locked & (np.abs(slip) < c.locked_slip_rad_s)
        self.locked |= just_locked
        self.lock_time_s[just_locked] = now_s
        self.engagement_time_s[just_locked] = now_s - self.start_time_s[just_locked]
        closing = (phase == P.LOCK_UP) & self.locked
        travel = np.where(closing, np.maximum(np.minimum(travel, m.clutch_release_travel_mm) - c.close_rate_mm_s * dt, 0.0),
                          travel)
        done = closing & (travel <= 0.0) & (m.clutch_release_travel_mm <= c.closed_travel_mm)
        phase[done] = P.CLOSED

        travel = np.where(phase == P.CLOSED, 0.0, travel)
        travel = np.where(phase == P.OPEN, wait_travel, travel)
        travel = np.where(phase == P.ANTI_STALL, c.open_travel_mm, travel)
        self.travel_cmd_mm = np.clip(travel, self.params.actuator.min_travel_mm, self.params.actuator.max_travel_mm)
        return self.travel_cmd_mm
