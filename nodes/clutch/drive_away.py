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
* LOCK_UP makes the slip ω_w = ω_M - ω_S track a reference with dω_wr/dt = -(ω_wr + ε)/τ_lock
  (reaches 0 in finite time): M_K* = M_nap - J_M·(dω_S/dt + dω_wr/dt) + J_M·(ω_w - ω_wr)/τ_speed + I.
  At ω_w → 0 the commanded torque equals the torque the locked driveline carries, so locking
  adds no torque step (no shuffle excitation).
* Travel setpoint α = F_n⁻¹(M_K*/(n·R_S·μ(ω_w))) through the controller's actuator model.
* Launch torque intervention (``control.launch_torque_intervention``, as AMT/DCT launch control
  does over CAN): until lock-up the engine gets only the torque the engine equation needs to
  follow the same reference, M_nap* = M_K* + J_M·dω_r/dt - J_M·(ω_M - ω_r)/τ_speed (LOCK_UP: with
  dω_S/dt + dω_wr/dt), as an accelerator-pedal limit through the believed engine map,
  p = (M_nap* + margin - M_mot(ω))/(M_full(ω) - M_mot(ω)). Without it a fast full pedal drives
  the engine far above the hold speed while M_K* may still only rise at its limited rate, and
  the slip energy grows with the slip speed. After lock-up the limit is handed back to the driver's
  pedal along a raised cosine over ``intervention_release_time_s``, two periods of the 2.7 Hz shuffle
  mode: a torque ramp excites the driveline mode by its changes of slope, and a raised cosine that lasts
  two periods leaves about a fifteenth of the oscillation a step leaves. It rose at 1 /s until the
  robustness suite showed the rest of a full pedal (0.87 to 0.95) handed back within 0.1 s of lock-up,
  downhill: most of the 50-80 Nm of oscillation after it.
* Idle-governor hand-over (``control.lock_torque_floor``, a torque-increase request as a TCU's or the
  ABS's engine drag-torque control makes): from lock-up the engine gets at least the pedal that gave
  the torque it delivered at lock (believed map, at most the believed idle-governor authority). A weak
  pedal locks up just under idle, where the idle governor gives most of the torque; a car that then
  drags the engine over idle (downhill, or a light car on the flat) lost that torque within ~0.25 s, a
  step into the shuffle mode: 80-170 Nm of oscillation under either law at 15-35 % pedal (robustness
  suite). The floor's excess over the pedal the engine would get fades along a raised cosine whose
  steepest rate is ``lock_floor_fade_rate_per_s``: a large excess slowly, a small one fast. (Fading the
  floor itself to none over the hand-back's 0.75 s ended its excess mid-cosine, at its steepest: a kink
  that rang at 77-92 Nm on six 35 % launches on the flat and downhill.)
* Kiss point learnt in the engagement (per element): the belief may be off by the facing wear the
  long-term estimator (``touch_point.py``) has not seen yet, or a clutch just fitted. While OPEN
  or approaching, the first travel at which the M_K estimate stays above the threshold for
  ``confirm_samples`` samples, plus the believed lift that gives the torque felt there (the
  threshold on the way in, more when the clutch already drags while open), is where the clutch
  really touches; from then on every travel of this engagement is shifted by that error.
  Without it a touch point 1.5 mm later than believed gave the slip law about four times the torque it
  asked for (anti-stall, over and over, in the robustness suite), and one 1.5 mm earlier stopped
  the approach short of the clutch. The approach therefore creeps on past the believed touch
  point, to nominal - max drift at most, until the engine feels the clutch.
* Launch engine-speed ceiling ω_c (``launch_speed_ceiling_rad_s``, under the maximum-power speed):
  above it, until lock-up, the engine gets at most the clutch torque it feels minus
  J_M·(ω_M - ω_c)/τ_speed, whatever the law above asks. A clutch weaker than believed (hot,
  worn, touch point off) then slips at the ceiling until the car catches up, instead of the
  engine racing towards the governor.
* Stall guard: below ``stall_guard_speed_rad_s`` (above the anti-stall speed) the commanded M_K*
  falls to what the slip law wants at once, and the engine gets the driver's pedal (no intervention);
  the fall-rate limit is for comfort, and a weak pedal makes it too slow to save the engine on a
  steep grade.
* Friction adaptation (``friction_adaptation``): while the clutch slips with torque on it, the M_K
  estimate over the believed torque at the measured travel is filtered into ``friction_scale``, and
  F_n⁻¹ asks for M_K*/scale. A hot or glazed facing (robustness suite: mu0 ±25 %, hot −20 %) gave the
  slip law about 0.7 of the torque it asked for, and the engine, held by the intervention to what
  the asked torque needs, ran up while the slip would not close: lock-up 4.0-4.3 s instead of ~2.5 s.
* Engine torque adaptation (``engine_adaptation``): clear of the idle governor, the engine's reported
  torque at the pedal it got is inverted through the believed law into a scale ``engine_scale`` on the
  believed full-load torque, which the intervention and the torque reference then use. An engine
  10 % weaker than believed gave the intervention 0.9 of what it asked: the engine sagged under the
  reference, the slip law lowered M_K*, the intervention the engine's torque after it, and a heavy
  car on 12 % at 95 % pedal rolled back (robustness suite, corner199).
* Lock-up time guard: from ``lock_guard_start_s`` after the pedal press, SLIP_CONTROL predicts the
  lock-up from the slip and the input shaft's acceleration, t + ω_w/(dω_S/dt); later than
  ``lock_guard_goal_s`` (or no acceleration at all) the speed target moves at
  ``lock_guard_rate_rad_s2`` towards ``lock_guard_hold_speed_rad_s``, from above or below, for a target
  near idle (up to ``lock_guard_max_target_rad_s``) and a pedal under the idle governor's believed
  authority (``lock_guard_max_pedal``). Just under the idle speed the idle governor adds torque whatever
  the pedal, and the engine's full-load torque there is near its value at idle: the most a weak pedal can
  put on the clutch. Without it a weak pedal held the engine at the table's ~900 rpm
  target with the little torque that pedal gives there: the nominal car took 4.4 s at 35 % pedal
  and 1 /s, and on a steep grade a car never got moving (robustness suite). Any late launch, whatever
  its pedal, also begins LOCK_UP at ``lock_guard_lock_slip_factor`` of the table's lock-up slip: at 95 %
  pedal the table's 40-45 rad/s gave a lock-up phase of 0.7-1.3 s, the engine following the input shaft up.
  With ``lock_guard_boost``, a firm pedal's launch predicted later than ``lock_guard_stuck_s`` (the car
  barely moves) moves its target up towards ``lock_guard_boost_speed_rad_s``, where the turbo diesel's
  torque at that pedal is near its best, if the clutch (learnt friction) carries that torque closed: at
  55 % pedal on 11-12 % the table's ~860 rpm target gives the engine 57 Nm (the governor's 0.6), at
  1,600 rpm the pedal gives 103 Nm, and three cars that can climb never locked up in 12 s. A hot clutch
  too weak for it (mu0 x0.6 at 95 %) locked at the higher speed, slipped again as the pedal came back
  and raced the engine to 3,450 rpm.

Over 400 lines: one control law. Its phases share the per-element state arrays and are advanced in
one step(); split across files they would have to pass that state back and forth.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from nodes.clutch.actuator import ActuatorModel
from nodes.clutch.filters import SpeedFilter, lowpass_gain
from nodes.clutch.params import ClutchParams
from nodes.clutch.phases import ClutchPhase
from nodes.clutch.regulation import RegulationLookup
from nodes.common.engine_map import EngineMap
from nodes.common.engine_pedal import engine_pedal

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

    def __init__(
        self, params: ClutchParams, table: RegulationLookup, n: int, actuator: ActuatorModel | None = None
    ) -> None:
        """``table``: a :class:`RegulationTable`, or per-element tables (``CandidateTables``)."""
        self.params = params
        self.table = table
        self.n = n
        self.actuator = actuator or ActuatorModel(params.clamp_force, params.friction, params.actuator)
        # the controller's belief of the engine (the nominal map the plant is built from)
        self.engine_map = EngineMap.default() if params.control.launch_torque_intervention else None
        self.reset()

    def reset(self) -> None:
        """Everything waiting open, no history."""
        n = self.n
        self.phase = np.full(n, int(ClutchPhase.OPEN), dtype=np.int64)
        self.torque_cmd_nm = np.zeros(n)
        self.integral_nm = np.zeros(n)
        self.slip_ref_rad_s = np.zeros(n)
        self._rate_limited = np.zeros(n, dtype=bool)
        self._just_reached = np.zeros(n, dtype=bool)
        self.travel_cmd_mm = np.full(n, self._wait_travel_mm())
        self.locked = np.zeros(n, dtype=bool)
        self.start_time_s = np.full(n, np.nan)
        self.lock_time_s = np.full(n, np.nan)
        self.engagement_time_s = np.zeros(n)
        self.peak_pedal_rate_per_s = np.zeros(n)
        self.pedal_rate_per_s = np.zeros(n)
        self.target_speed_rad_s = np.zeros(n)
        self.target_shift_rad_s = np.zeros(n)  # lock-up time guard: how far the speed target may have moved
        self._late = np.zeros(n, dtype=bool)  # lock-up time guard: lock-up predicted later than the goal
        self.clutch_torque_estimate_nm = np.zeros(n)
        self.anti_stall_count = np.zeros(n, dtype=np.int64)
        self._input = SpeedFilter(
            self.params.control.speed_derivative_time_constant_s, self.params.control.control_period_s
        )
        self.speed_ref_rad_s = np.zeros(n)
        self.pedal_limit = np.ones(n)  # engine intervention: the engine sees min(pedal, this)
        self._release_from = np.ones(n)  # the limit when its hand-back to the driver began
        self._release_elapsed_s = np.zeros(n)  # time since then (0 while the intervention is active)
        self.pedal_floor = np.zeros(n)  # idle-governor hand-over: the engine sees at least this
        self._floor_from = np.zeros(n)  # the floor at lock-up
        self._floor_elapsed_s = np.full(n, np.inf)  # time since lock-up (inf: none to hand over)
        self._floor_fade_s = np.ones(n)  # how long its excess takes to fade
        self._just_locked = np.zeros(n, dtype=bool)
        self._prev: DriveAwayMeasurements | None = None
        # kiss point of this engagement (module docstring): the belief until the engine feels the clutch
        self.touch_point_mm = np.full(n, self.actuator.touch_point_mm)
        self.touch_point_learnt = np.zeros(n, dtype=bool)
        self.friction_scale = np.ones(n)  # this engagement's felt / believed clutch torque (module docstring)
        self.engine_scale = np.ones(n)  # the engine's full load / the believed map's (module docstring)
        self._applied_pedal = np.zeros(n)  # what the engine got last period (``engine_pedal``)
        self._lagged_motoring_nm = np.zeros(n)  # the believed torque at that pedal through the torque lag,
        self._lagged_full_load_nm = np.zeros(n)  # as M_mot·(1 - p) and p·M_full (s factors out of the filter)
        self._felt_samples = np.zeros(n, dtype=int)
        self._touch_samples = np.zeros(n, dtype=np.int64)
        self._touch_first_travel_mm = np.zeros(n)
        self._touch_first_torque_nm = np.zeros(n)
        self._prev_travel_mm: FloatArray | None = None
        self._touch_armed = np.zeros(n, dtype=bool)

    def _wait_travel_mm(self) -> float:
        c = self.params.control
        return self.actuator.touch_point_mm + c.approach_margin_mm

    def step(self, now_s: float, m: DriveAwayMeasurements, enable: NDArray[np.bool_] | None = None) -> FloatArray:
        """Advance one control period; returns the release-travel setpoint [mm] per element.

        ``enable`` False forces an element to OPEN (e.g. the shift controller holds the clutch).
        """
        c = self.params.control
        slip, slip_f = self._update_estimates(m)
        pedal_on = m.accelerator_pedal > c.pedal_drive_threshold
        self._phase_transitions(now_s, m, pedal_on, enable)
        self._learn_touch_point(m, slip)
        self._adapt_friction(m, slip)
        self._adapt_engine(m)
        reg = self.table.lookup(m.accelerator_pedal, self.peak_pedal_rate_per_s)
        reg["target_speed_rad_s"] = self._guard_lock_time(now_s, m, reg["target_speed_rad_s"])
        P = ClutchPhase
        self.target_speed_rad_s = np.where(
            np.isin(self.phase, (P.SLIP_CONTROL, P.TO_TOUCH_POINT, P.CREEP)), reg["target_speed_rad_s"], 0.0
        )
        travel = self._approach_touch_point(m)
        travel = self._modulate(m, reg, slip_f, travel)
        travel = self._lock_and_close(now_s, m, slip, travel)
        self._hand_over_governor(m, pedal_on)
        wait_travel = self.touch_point_mm + c.approach_margin_mm
        travel = np.where(self.phase == P.CLOSED, 0.0, travel)
        travel = np.where(self.phase == P.OPEN, wait_travel, travel)
        travel = np.where(self.phase == P.ANTI_STALL, c.open_travel_mm, travel)
        self.travel_cmd_mm = np.clip(travel, self.params.actuator.min_travel_mm, self.params.actuator.max_travel_mm)
        return self.travel_cmd_mm

    def _guard_lock_time(self, now_s: float, m: DriveAwayMeasurements, target_rad_s: FloatArray) -> FloatArray:
        """The table's speed target, moved towards the hold speed while the lock-up is predicted late
        (module docstring)."""
        c = self.params.control
        elapsed_s = now_s - np.nan_to_num(self.start_time_s, nan=now_s)
        slip = m.engine_speed_rad_s - self._input.filtered_speed()
        accel = self._input.accel
        with np.errstate(divide="ignore", invalid="ignore"):
            remaining_s = np.where(accel > 0.0, np.maximum(slip, 0.0) / accel, np.inf)
        self._late = (
            (self.phase == ClutchPhase.SLIP_CONTROL)
            & (elapsed_s >= c.lock_guard_start_s)
            & (elapsed_s + remaining_s > c.lock_guard_goal_s)
        )
        weak = m.accelerator_pedal < c.lock_guard_max_pedal
        stuck = (
            (self.phase == ClutchPhase.SLIP_CONTROL)
            & (elapsed_s >= c.lock_guard_start_s)
            & (elapsed_s + remaining_s > c.lock_guard_stuck_s)
            & ~weak
            & self._clutch_carries_boost(m.accelerator_pedal)
        )
        moving = (self._late & (target_rad_s <= c.lock_guard_max_target_rad_s) & weak) | stuck
        self.target_shift_rad_s += np.where(moving, c.lock_guard_rate_rad_s2 * c.control_period_s, 0.0)
        # a weak pedal towards the hold speed from either side, a firm one only up to the boost speed
        goal = np.where(weak, c.lock_guard_hold_speed_rad_s, c.lock_guard_boost_speed_rad_s)
        lowest = np.where(weak, -self.target_shift_rad_s, 0.0)
        return target_rad_s + np.clip(goal - target_rad_s, lowest, self.target_shift_rad_s)

    def _clutch_carries_boost(self, pedal: FloatArray) -> NDArray[np.bool_]:
        """Whether this clutch, closed, carries the engine's torque at ``pedal`` and the boost speed (believed
        map, learnt friction): a weaker one would slip again after lock-up, the engine racing. No boost
        without the believed map (``launch_torque_intervention`` off)."""
        if not self.params.control.lock_guard_boost or self.engine_map is None:
            return np.zeros(self.n, dtype=bool)
        boost = np.full(self.n, self.params.control.lock_guard_boost_speed_rad_s)
        return self._engine_torque_for_pedal(pedal, boost) <= self._closed_capacity_nm()

    def _closed_capacity_nm(self) -> FloatArray:
        """What this clutch carries closed: the believed capacity at zero travel x the learnt friction."""
        return self.friction_scale * self.actuator.capacity_nm(np.zeros(self.n))

    def _update_estimates(self, m: DriveAwayMeasurements) -> tuple[FloatArray, FloatArray]:
        """Pedal rate, filtered input speed/acceleration, M_K estimate; returns (raw, filtered) slip."""
        c = self.params.control
        dt = c.control_period_s
        prev = self._prev if self._prev is not None else m
        self._prev = DriveAwayMeasurements(
            *(
                np.array(v, dtype=float)
                for v in (
                    m.accelerator_pedal,
                    m.engine_speed_rad_s,
                    m.engine_torque_nm,
                    m.gearbox_input_speed_rad_s,
                    m.clutch_release_travel_mm,
                )
            )
        )
        k_pedal = lowpass_gain(dt, c.pedal_rate_time_constant_s)
        self.pedal_rate_per_s += k_pedal * ((m.accelerator_pedal - prev.accelerator_pedal) / dt - self.pedal_rate_per_s)
        # the input shaft carries the disc/damper mode, aliased at 100 Hz: control on a low-passed copy
        self._input.update(m.gearbox_input_speed_rad_s)
        # M_K estimate from the engine's response over the last period (mean torque, mean accel)
        engine_accel = (m.engine_speed_rad_s - prev.engine_speed_rad_s) / dt
        self.clutch_torque_estimate_nm = (
            0.5 * (m.engine_torque_nm + prev.engine_torque_nm) - self.params.engine.inertia_kg_m2 * engine_accel
        )
        return m.engine_speed_rad_s - m.gearbox_input_speed_rad_s, m.engine_speed_rad_s - self._input.filtered_speed()

    def _phase_transitions(
        self, now_s: float, m: DriveAwayMeasurements, pedal_on: NDArray[np.bool_], enable: NDArray[np.bool_] | None
    ) -> None:
        """Anti-stall, enable, pedal start/abort and creep transitions."""
        c = self.params.control
        P = ClutchPhase
        phase = self.phase
        # anti-stall: open whatever the phase (the engine is what matters)
        stalling = (m.engine_speed_rad_s < c.anti_stall_speed_rad_s) & (phase != P.ANTI_STALL) & (phase != P.OPEN)
        self.anti_stall_count += stalling
        phase[stalling] = P.ANTI_STALL
        phase[(phase == P.ANTI_STALL) & (m.engine_speed_rad_s >= c.anti_stall_recover_speed_rad_s)] = P.OPEN
        enabled = np.ones(self.n, dtype=bool) if enable is None else np.asarray(enable, dtype=bool)
        phase[~enabled & (phase != P.ANTI_STALL)] = P.OPEN

        waiting = (phase == P.OPEN) & enabled
        start = waiting & pedal_on
        phase[start] = P.TO_TOUCH_POINT
        self.start_time_s[start] = now_s
        self.lock_time_s[start] = np.nan
        self.peak_pedal_rate_per_s[start] = 0.0
        self.target_shift_rad_s[start] = 0.0
        self.torque_cmd_nm[start] = 0.0
        self.integral_nm[start] = 0.0
        self.locked[start] = False
        self._floor_elapsed_s[start] = np.inf
        creep_ok = np.full(self.n, c.creep_enabled) & enabled
        lift = np.isin(phase, (P.TO_TOUCH_POINT, P.SLIP_CONTROL)) & ~pedal_on
        phase[lift & creep_ok] = P.CREEP
        phase[lift & ~creep_ok] = P.OPEN
        phase[waiting & ~pedal_on & creep_ok] = P.CREEP
        creep_to_slip = (phase == P.CREEP) & pedal_on
        phase[creep_to_slip] = P.SLIP_CONTROL
        self.speed_ref_rad_s[creep_to_slip] = m.engine_speed_rad_s[creep_to_slip]
        self.integral_nm[creep_to_slip] = 0.0

        engaging = np.isin(phase, (P.TO_TOUCH_POINT, P.SLIP_CONTROL))
        self.peak_pedal_rate_per_s = np.where(
            engaging, np.maximum(self.peak_pedal_rate_per_s, self.pedal_rate_per_s), self.peak_pedal_rate_per_s
        )

    def _approach_touch_point(self, m: DriveAwayMeasurements) -> FloatArray:
        """TO_TOUCH_POINT: jump to touch + margin (the actuator rate-limits), then creep onto it;
        leave for SLIP_CONTROL at the floor or once the engine feels torque (confirm_samples in a row)."""
        c = self.params.control
        P = ClutchPhase
        touch = self.touch_point_mm
        # not yet felt: creep on past the believed kiss point, down to the earliest one it can be
        floor = np.where(
            self.touch_point_learnt,
            touch,
            self.actuator.clamp.nominal_touch_point_mm - self.params.touch_point.max_drift_mm,
        )
        ttp = self.phase == P.TO_TOUCH_POINT
        # felt for confirm_samples in a row: one sample over the threshold (the idle governor's torque
        # step) sent a hot clutch 1.5 mm past its believed kiss point into SLIP_CONTROL untouched, whose
        # F_n⁻¹ then pulled the travel back up, away from the clutch, for 2.2 s (rand002). While it
        # confirms, the travel stops: creeping on would press deeper into a clutch really met.
        tp = self.params.touch_point
        self._felt_samples = np.where(
            self.clutch_torque_estimate_nm > tp.torque_threshold_nm, self._felt_samples + 1, 0
        )
        confirming = ttp & (self._felt_samples > 0)
        travel = np.where(
            ttp,
            np.maximum(
                np.minimum(self.travel_cmd_mm, touch + c.approach_margin_mm)
                - c.approach_rate_mm_s * c.control_period_s,
                floor,
            ),
            self.travel_cmd_mm,
        )
        # where the actuator is now, not the command it lags behind
        travel = np.where(confirming, np.maximum(travel, m.clutch_release_travel_mm), travel)
        touching = self._felt_samples >= tp.confirm_samples
        reached = ttp & ((m.clutch_release_travel_mm <= floor + 0.05) | touching)
        self.phase[reached] = P.SLIP_CONTROL
        self.torque_cmd_nm[reached] = np.maximum(self.clutch_torque_estimate_nm[reached], 0.0)
        self.speed_ref_rad_s[reached] = m.engine_speed_rad_s[reached]
        self._just_reached = reached
        return travel

    def _modulate(
        self, m: DriveAwayMeasurements, reg: dict[str, FloatArray], slip_f: FloatArray, travel: FloatArray
    ) -> FloatArray:
        """SLIP_CONTROL / LOCK_UP / CREEP torque laws (module docstring), then travel via F_n⁻¹."""
        c = self.params.control
        P = ClutchPhase
        phase = self.phase
        dt = c.control_period_s
        j_m = self.params.engine.inertia_kg_m2
        # the rise rate scales with the engine torque (seed 001); under the launch intervention with
        # the torque the driver's pedal asks for, not the limited torque the engine delivers
        torque_ref = (
            m.engine_torque_nm
            if self.engine_map is None
            else np.maximum(
                m.engine_torque_nm, self._engine_torque_for_pedal(m.accelerator_pedal, m.engine_speed_rad_s)
            )
        )
        rise = np.maximum(torque_ref, c.min_torque_ref_nm) / reg["torque_rise_time_s"] * dt
        slip_ctl = (phase == P.SLIP_CONTROL) & ~self._just_reached
        # a late launch (lock-up time guard) hands over at a smaller slip: until then the input shaft
        # closes the slip on the held engine faster than the lock-up law's decaying reference would
        lock_slip = np.where(self._late, c.lock_guard_lock_slip_factor, 1.0) * reg["lock_slip_rad_s"]
        lock_begin = slip_ctl & (slip_f <= lock_slip) & (self._input.filtered_speed() >= c.lock_min_input_speed_rad_s)
        phase[lock_begin] = P.LOCK_UP
        self.slip_ref_rad_s[lock_begin] = slip_f[lock_begin]
        # SLIP_CONTROL: reference from the engine speed at first touch towards the target (T_speed)
        holding_speed = phase == P.SLIP_CONTROL
        speed_ref_rate = (reg["target_speed_rad_s"] - self.speed_ref_rad_s) / reg["speed_rise_time_s"]
        self.speed_ref_rad_s = np.where(holding_speed, self.speed_ref_rad_s + speed_ref_rate * dt, self.speed_ref_rad_s)
        # LOCK_UP: reference slip ω_wr' = -(ω_wr + ε)/τ_lock from the slip at lock start
        locking = phase == P.LOCK_UP
        slip_ref_rate = (
            -(np.maximum(self.slip_ref_rad_s, 0.0) + c.lock_slip_epsilon_rad_s) / reg["lock_time_constant_s"]
        )
        self.slip_ref_rad_s = np.where(
            locking, np.maximum(self.slip_ref_rad_s + slip_ref_rate * dt, 0.0), self.slip_ref_rad_s
        )
        slip_rate_wanted = np.where(self.slip_ref_rad_s > 0.0, slip_ref_rate, 0.0)
        speed_error = (
            np.where(locking, slip_f - self.slip_ref_rad_s, m.engine_speed_rad_s - self.speed_ref_rad_s)
            * j_m
            / c.speed_loop_time_constant_s
        )
        # conditional integration (anti-windup): only while the last command was not rate-limited
        integrating = (holding_speed | locking) & ~self._rate_limited
        self.integral_nm = np.where(
            integrating,
            np.clip(
                self.integral_nm + speed_error * dt / c.speed_integral_time_s,
                -c.speed_integral_limit_nm,
                c.speed_integral_limit_nm,
            ),
            self.integral_nm,
        )
        # under the intervention the engine delivers what this law asks of it: the clutch follows
        # the torque the driver asks for, the engine is held on the reference by its own torque
        speed_hold = torque_ref - j_m * speed_ref_rate + speed_error + self.integral_nm
        lock_law = torque_ref - j_m * (self._input.accel + slip_rate_wanted) + speed_error + self.integral_nm
        creep_law = np.minimum(
            c.creep_torque_nm,
            m.engine_torque_nm
            + j_m * (m.engine_speed_rad_s - c.anti_stall_recover_speed_rad_s) / c.speed_loop_time_constant_s,
        )
        wanted = np.select(
            [phase == P.SLIP_CONTROL, phase == P.LOCK_UP, phase == P.CREEP],
            [speed_hold, lock_law, creep_law],
            self.torque_cmd_nm,
        )
        modulating = np.isin(phase, (P.SLIP_CONTROL, P.LOCK_UP, P.CREEP)) & ~self.locked
        limited = np.clip(wanted, self.torque_cmd_nm - c.torque_fall_rate_factor * rise, self.torque_cmd_nm + rise)
        # flare guard: an engine racing past flare_guard_speed gets the full wanted torque at once
        flaring = (m.engine_speed_rad_s > c.flare_guard_speed_rad_s) & (wanted > limited)
        limited = np.where(flaring, wanted, limited)
        # stall guard: an engine sagging under stall_guard_speed gets the lower wanted torque at once
        sagging = (m.engine_speed_rad_s < c.stall_guard_speed_rad_s) & (wanted < limited)
        limited = np.where(sagging, wanted, limited)
        self._rate_limited = (limited != wanted) | (limited < 0.0)
        self.torque_cmd_nm = np.where(modulating, np.maximum(limited, 0.0), self.torque_cmd_nm)
        if self.engine_map is not None:
            engine_wanted = np.select(
                [phase == P.SLIP_CONTROL, phase == P.LOCK_UP, phase == P.TO_TOUCH_POINT],
                [
                    self.torque_cmd_nm
                    + j_m * speed_ref_rate
                    - j_m * (m.engine_speed_rad_s - self.speed_ref_rad_s) / c.speed_loop_time_constant_s,
                    self.torque_cmd_nm
                    + j_m * (self._input.accel + slip_rate_wanted)
                    - j_m * (slip_f - self.slip_ref_rad_s) / c.speed_loop_time_constant_s,
                    np.maximum(self.clutch_torque_estimate_nm, 0.0)
                    + j_m * (reg["target_speed_rad_s"] - m.engine_speed_rad_s) / reg["speed_rise_time_s"],
                ],
                np.inf,
            )
            over = m.engine_speed_rad_s - c.launch_speed_ceiling_rad_s
            ceiling = np.maximum(self.clutch_torque_estimate_nm, 0.0) - j_m * over / c.speed_loop_time_constant_s
            engine_wanted = np.where(over > 0.0, np.minimum(engine_wanted, ceiling), engine_wanted)
            self._intervene(
                m, engine_wanted, np.isin(phase, (P.TO_TOUCH_POINT, P.SLIP_CONTROL, P.LOCK_UP)) & ~self.locked
            )
        return np.where(modulating, self._travel_for_torque_mm(self.torque_cmd_nm, slip_f), travel)

    def _travel_for_torque_mm(self, torque_nm: FloatArray, slip_rad_s: FloatArray) -> FloatArray:
        """The believed F_n⁻¹, scaled by this engagement's friction and shifted along the travel axis
        to its kiss point."""
        return self.actuator.travel_for_torque_mm(torque_nm / self.friction_scale, slip_rad_s) + (
            self.touch_point_mm - self.actuator.touch_point_mm
        )

    def _adapt_friction(self, m: DriveAwayMeasurements, slip: FloatArray) -> None:
        """SLIP_CONTROL / LOCK_UP while slipping: filter M_K estimate / believed M_K(measured travel)."""
        fa = self.params.friction_adaptation
        if fa.time_constant_s <= 0.0:
            return
        P = ClutchPhase
        self.friction_scale[self.phase == P.TO_TOUCH_POINT] = 1.0  # each engagement learns its own
        shift = self.touch_point_mm - self.actuator.touch_point_mm
        believed = self.actuator.capacity_nm(m.clutch_release_travel_mm - shift, slip)
        adapting = (
            np.isin(self.phase, (P.SLIP_CONTROL, P.LOCK_UP))
            & ~self.locked
            & (slip > fa.min_slip_rad_s)
            & (believed > fa.min_torque_nm)
            & (self.clutch_torque_estimate_nm > fa.min_torque_nm)
        )
        if not adapting.any():
            return
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.clip(self.clutch_torque_estimate_nm / believed, fa.min_scale, fa.max_scale)
        k = lowpass_gain(self.params.control.control_period_s, fa.time_constant_s)
        self.friction_scale = np.where(
            adapting, self.friction_scale + k * (ratio - self.friction_scale), self.friction_scale
        )

    def _adapt_engine(self, m: DriveAwayMeasurements) -> None:
        """In the drive-away, clear of the idle governor: the reported torque at the pedals the engine got, inverted
        through the believed law M_mot + p·(s·M_full - M_mot) and torque lag into s, filtered (without
        the lag a rising torque read as a 2-5 % weaker engine)."""
        ea = self.params.engine_adaptation
        if ea.time_constant_s <= 0.0 or self.engine_map is None:
            return
        w = m.engine_speed_rad_s
        pedal = self._applied_pedal
        dt = self.params.control.control_period_s
        lag = lowpass_gain(dt, ea.torque_lag_s) if ea.torque_lag_s > 0.0 else 1.0
        t_mot = self.engine_map.motoring_torque_nm_at(w)
        self._lagged_motoring_nm += lag * (t_mot * (1.0 - pedal) - self._lagged_motoring_nm)
        self._lagged_full_load_nm += lag * (
            pedal * self.engine_map.full_load_torque_nm_at(w) - self._lagged_full_load_nm
        )
        # in the drive-away only: there this law's limit is the only one on the pedal (in the graph the
        # shift controller's torque cut during a shift would read as a weaker engine)
        adapting = (
            np.isin(self.phase, (ClutchPhase.SLIP_CONTROL, ClutchPhase.LOCK_UP))
            & (pedal >= ea.min_pedal)
            & (
                (w > self.params.engine.idle_speed_rad_s + ea.min_speed_above_idle_rad_s)
                | (pedal > ea.governor_max_pedal)
            )
            & (self._lagged_full_load_nm > 1.0)
        )
        if not adapting.any():
            return
        with np.errstate(divide="ignore", invalid="ignore"):
            seen = (m.engine_torque_nm - self._lagged_motoring_nm) / self._lagged_full_load_nm
        seen = np.clip(np.nan_to_num(seen, nan=1.0), ea.min_scale, ea.max_scale)
        k = lowpass_gain(dt, ea.time_constant_s)
        self.engine_scale = np.where(adapting, self.engine_scale + k * (seen - self.engine_scale), self.engine_scale)

    def _learn_touch_point(self, m: DriveAwayMeasurements, slip: FloatArray) -> None:
        """OPEN (a clutch that drags while waiting), TO_TOUCH_POINT and the first samples of
        SLIP_CONTROL: the kiss point where the M_K estimate first stays above the threshold."""
        tp = self.params.touch_point
        P = ClutchPhase
        # armed only while really open: an engagement out of CREEP starts with torque on the clutch
        really_open = (self.phase == P.OPEN) & (
            m.clutch_release_travel_mm >= self.touch_point_mm + self.params.control.open_margin_mm
        )
        self._touch_armed = (self._touch_armed | really_open) & (self.phase != P.CREEP)
        watching = (
            self._touch_armed
            & np.isin(self.phase, (P.OPEN, P.TO_TOUCH_POINT, P.SLIP_CONTROL))
            & ~self.touch_point_learnt
        )
        above = watching & (self.clutch_torque_estimate_nm > tp.torque_threshold_nm) & (slip > 0.0)
        prev_travel = m.clutch_release_travel_mm if self._prev_travel_mm is None else self._prev_travel_mm
        first = above & (self._touch_samples == 0)
        self._touch_first_travel_mm[first] = 0.5 * (m.clutch_release_travel_mm + prev_travel)[first]
        self._touch_first_torque_nm[first] = self.clutch_torque_estimate_nm[first]
        self._touch_samples = np.where(above, self._touch_samples + 1, 0)
        self._prev_travel_mm = np.array(m.clutch_release_travel_mm, dtype=float)
        found = self._touch_samples >= tp.confirm_samples
        if not found.any():
            return
        clamp, friction = self.actuator.clamp, self.actuator.friction
        # believed lift that gives the torque felt first at this slip: the threshold when the clutch is
        # met on the way in (the estimator's offset, vectorised), more when it already drags while open
        force = friction.force_for_torque_n(self._touch_first_torque_nm, slip)
        lift = self.actuator.touch_point_mm - clamp.travel_mm(force)
        nominal = clamp.nominal_touch_point_mm
        measured = np.clip(self._touch_first_travel_mm + lift, nominal - tp.max_drift_mm, nominal + tp.max_drift_mm)
        self.touch_point_mm = np.where(found, measured, self.touch_point_mm)
        self.touch_point_learnt |= found
        self._touch_samples[found] = 0

    def _engine_torque_for_pedal(self, pedal: FloatArray, speed_rad_s: FloatArray) -> FloatArray:
        """Steady engine torque at ``pedal`` (believed map: M_mot + pedal·(M_full - M_mot))."""
        engine_map = self._believed_engine_map()
        t_mot = engine_map.motoring_torque_nm_at(speed_rad_s)
        return t_mot + pedal * (self.engine_scale * engine_map.full_load_torque_nm_at(speed_rad_s) - t_mot)

    def _believed_engine_map(self) -> EngineMap:
        if self.engine_map is None:
            raise RuntimeError("DriveAwayLaw: no engine map (launch_torque_intervention is off)")
        return self.engine_map

    def _pedal_for_torque(self, torque_nm: FloatArray, speed_rad_s: FloatArray) -> FloatArray:
        """The pedal that gives ``torque_nm`` at ``speed_rad_s`` (believed map, learnt scale), unclipped:
        the inverse of ``_engine_torque_for_pedal``."""
        engine_map = self._believed_engine_map()
        t_mot = engine_map.motoring_torque_nm_at(speed_rad_s)
        span = np.maximum(self.engine_scale * engine_map.full_load_torque_nm_at(speed_rad_s) - t_mot, 1.0)
        return (torque_nm - t_mot) / span

    def _intervene(self, m: DriveAwayMeasurements, engine_wanted_nm: FloatArray, active: NDArray[np.bool_]) -> None:
        """Pedal limit that gives the engine ``engine_wanted_nm`` (+ margin) where ``active``;
        elsewhere it is handed back to the driver's pedal (module docstring)."""
        c = self.params.control
        wanted_nm = np.nan_to_num(engine_wanted_nm, posinf=1e6) + c.intervention_torque_margin_nm
        wanted = np.clip(self._pedal_for_torque(wanted_nm, m.engine_speed_rad_s), 0.0, 1.0)
        # hand-back: a raised cosine from the limit at the last active sample to the driver's pedal
        starting = ~active & (self._release_elapsed_s == 0.0)
        self._release_from = np.where(starting, self.pedal_limit, self._release_from)
        self._release_elapsed_s = np.where(active, 0.0, self._release_elapsed_s + c.control_period_s)
        progress = np.clip(self._release_elapsed_s / c.intervention_release_time_s, 0.0, 1.0)
        towards = np.maximum(m.accelerator_pedal, self._release_from) - self._release_from
        released = np.where(progress >= 1.0, 1.0, self._release_from + towards * 0.5 * (1.0 - np.cos(np.pi * progress)))
        # the engine side of the stall guard: an engine pulled under it gets the driver's pedal at once
        # (a heavy car on 12 %: the lock-up law, following the decelerating input shaft, held the engine
        # at 0.57 of a full pedal down to the anti-stall speed)
        sagging = m.engine_speed_rad_s < c.stall_guard_speed_rad_s
        self.pedal_limit = np.where(sagging, 1.0, np.where(active, wanted, released))
        if c.lock_capacity_guard:  # after lock-up no more engine torque than the closed clutch carries
            cap = np.clip(self._pedal_for_torque(self._closed_capacity_nm(), m.engine_speed_rad_s), 0.0, 1.0)
            guarding = self.locked & np.isin(self.phase, (ClutchPhase.LOCK_UP, ClutchPhase.CLOSED)) & ~sagging
            self.pedal_limit = np.where(guarding, np.minimum(self.pedal_limit, cap), self.pedal_limit)
        self._applied_pedal = np.minimum(m.accelerator_pedal, self.pedal_limit)

    def _hand_over_governor(self, m: DriveAwayMeasurements, pedal_on: NDArray[np.bool_]) -> None:
        """The pedal floor after lock-up (module docstring): set at the lock, then its excess over the
        engine's pedal along a raised cosine to none; none once the driver lifts off or the clutch opens."""
        c = self.params.control
        if not c.lock_torque_floor or self.engine_map is None:
            return
        just_locked = self._just_locked
        base = np.minimum(m.accelerator_pedal, self.pedal_limit)  # what the engine gets without the floor
        if just_locked.any():
            delivered = np.clip(
                self._pedal_for_torque(m.engine_torque_nm, m.engine_speed_rad_s),
                0.0,
                self.params.engine_adaptation.governor_max_pedal,
            )
            self._floor_from = np.where(just_locked, delivered, self._floor_from)
            self._floor_elapsed_s = np.where(just_locked, 0.0, self._floor_elapsed_s)
            # a raised cosine of height h over T is steepest at pi·h / (2·T)
            fade_s = np.maximum(np.pi * np.maximum(delivered - base, 0.0) / (2.0 * c.lock_floor_fade_rate_per_s), 1e-3)
            self._floor_fade_s = np.where(just_locked, fade_s, self._floor_fade_s)
        progress = np.clip(self._floor_elapsed_s / self._floor_fade_s, 0.0, 1.0)
        holding = pedal_on & np.isin(self.phase, (ClutchPhase.LOCK_UP, ClutchPhase.CLOSED)) & (progress < 1.0)
        excess = np.maximum(self._floor_from - base, 0.0)
        self.pedal_floor = np.where(holding, base + excess * 0.5 * (1.0 + np.cos(np.pi * progress)), 0.0)
        self._floor_elapsed_s += c.control_period_s
        self._applied_pedal = engine_pedal(m.accelerator_pedal, self.pedal_limit, self.pedal_floor)

    def _lock_and_close(
        self, now_s: float, m: DriveAwayMeasurements, slip: FloatArray, travel: FloatArray
    ) -> FloatArray:
        """Detect lock-up, then ramp to closed (the clamp force no longer changes the torque)."""
        c = self.params.control
        P = ClutchPhase
        just_locked = (self.phase == P.LOCK_UP) & ~self.locked & (np.abs(slip) < c.locked_slip_rad_s)
        self.locked |= just_locked
        self._just_locked = just_locked
        self.lock_time_s[just_locked] = now_s
        self.engagement_time_s[just_locked] = now_s - self.start_time_s[just_locked]
        closing = (self.phase == P.LOCK_UP) & self.locked
        travel = np.where(
            closing,
            np.maximum(np.minimum(travel, m.clutch_release_travel_mm) - c.close_rate_mm_s * c.control_period_s, 0.0),
            travel,
        )
        self.phase[closing & (travel <= 0.0) & (m.clutch_release_travel_mm <= c.closed_travel_mm)] = P.CLOSED
        return travel
