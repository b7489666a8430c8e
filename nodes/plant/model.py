"""Single-vehicle plant: fixed-step, deterministic, pure Python API over the numba kernel."""

from __future__ import annotations

import math
from operator import itemgetter

import numpy as np

from nodes.common.engine_map import EngineMap
from nodes.common.engine_pedal import engine_pedal
from nodes.plant import layout as L
from nodes.plant.kernel import step_kernel
from nodes.plant.packing import initial_state, make_tables, pack_matrices, pack_params
from nodes.plant.params import ParameterError, PlantParams
from nodes.plant.state import PlantInputs, PlantState

# PlantState field -> (state index, kind) ; kind: f = float, b = bool, i = int
_STATE_MAP: tuple[tuple[str, int, str], ...] = (
    ("time_s", L.X_TIME, "f"),
    ("step_index", L.X_STEP, "i"),
    ("engine_speed_rad_s", L.X_U0 + L.U_M, "f"),
    ("engine_torque_nm", L.X_ENGINE_TORQUE, "f"),
    ("engine_max_torque_nm", L.X_ENGINE_MAX_TORQUE, "f"),
    ("engine_running", L.X_RUNNING, "b"),
    ("engine_stalled", L.X_STALLED, "b"),
    ("fuel_rate_g_s", L.X_FUEL_RATE, "f"),
    ("fuel_used_g", L.X_FUEL_USED, "f"),
    ("accelerator_pedal", L.X_PEDAL_EFF, "f"),
    ("clutch_release_travel_mm", L.X_TRAVEL, "f"),
    ("clutch_clamp_force_n", L.X_CLAMP, "f"),
    ("clutch_capacity_nm", L.X_CAPACITY, "f"),
    ("clutch_torque_nm", L.X_CLUTCH_TORQUE, "f"),
    ("clutch_slip_speed_rad_s", -1, "slip"),
    ("clutch_locked", L.X_LOCKED, "b"),
    ("clutch_slip_energy_j", L.X_E_CLUTCH, "f"),
    ("clutch_disc_speed_rad_s", L.X_U0 + L.U_S, "f"),
    ("damper_torque_nm", L.X_DAMPER_TORQUE, "f"),
    ("gear_engaged", L.X_GEAR, "i"),
    ("gear_target", -1, "target"),
    ("synchronizer_phase", L.X_PHASE, "i"),
    ("sleeve_position_mm", L.X_SLEEVE_MM, "f"),
    ("synchronizer_slip_speed_rad_s", L.X_SYNC_SLIP, "f"),
    ("gearbox_input_speed_rad_s", L.X_U0 + L.U_IN, "f"),
    ("last_shift_time_s", L.X_LAST_SHIFT_TIME, "f"),
    ("last_sync_work_j", L.X_LAST_SYNC_WORK, "f"),
    ("drive_shaft_torque_left_nm", L.X_SHAFT_L, "f"),
    ("drive_shaft_torque_right_nm", L.X_SHAFT_R, "f"),
    ("wheel_speed_fl_rad_s", L.X_U0 + L.U_FL, "f"),
    ("wheel_speed_fr_rad_s", L.X_U0 + L.U_FR, "f"),
    ("wheel_speed_rl_rad_s", -1, "rl"),
    ("wheel_speed_rr_rad_s", -1, "rr"),
    ("wheel_slip_left", L.X_SLIP_L, "f"),
    ("wheel_slip_right", L.X_SLIP_R, "f"),
    ("vehicle_speed_m_s", L.X_U0 + L.U_V, "f"),
    ("longitudinal_accel_m_s2", L.X_ACCEL, "f"),
    ("jerk_m_s3", L.X_JERK, "f"),
    ("lateral_accel_m_s2", L.X_LAT_ACCEL, "f"),
    ("yaw_rate_rad_s", L.X_YAW_RATE, "f"),
    ("distance_m", L.X_DISTANCE, "f"),
    ("road_load_n", L.X_ROAD_LOAD, "f"),
    ("brake_pedal", L.X_BRAKE, "f"),
    ("steering_wheel_angle_rad", L.X_STEER, "f"),
)

ENERGY_TERMS: tuple[tuple[str, int], ...] = (
    ("engine_work_j", L.X_E_ENGINE),
    ("clutch_slip_j", L.X_E_CLUTCH),
    ("sync_work_j", L.X_E_SYNC),
    ("damping_j", L.X_E_DAMPING),
    ("gearbox_loss_j", L.X_E_GEAR_LOSS),
    ("tyre_slip_j", L.X_E_TYRE),
    ("rolling_j", L.X_E_ROLLING),
    ("air_j", L.X_E_AIR),
    ("grade_j", L.X_E_GRADE),
    ("brake_j", L.X_E_BRAKE),
)


_FLOAT_FIELDS = tuple(name for name, _, kind in _STATE_MAP if kind == "f")
_FLOAT_INDEX = itemgetter(*(index for _, index, kind in _STATE_MAP if kind == "f"))
_BOOL_FIELDS = tuple((name, index) for name, index, kind in _STATE_MAP if kind == "b")
_INT_FIELDS = tuple((name, index) for name, index, kind in _STATE_MAP if kind == "i")
_INPUT_SLOTS = (
    L.I_PEDAL,
    L.I_BRAKE,
    L.I_STEER,
    L.I_GRADE,
    L.I_KICKDOWN,
    L.I_SETPOINT,
    L.I_TARGET_GEAR,
    L.I_SHIFT_FORCE,
)


def inputs_values(inputs: PlantInputs) -> list[float]:
    """The inputs in kernel order (see _INPUT_SLOTS); ValueError if any is NaN/inf. The engine
    sees the driver's pedal under the interventions' ``accelerator_pedal_limit`` and ``_floor``
    (``engine_pedal``; the floor is already under the shift's cut)."""
    values = [
        engine_pedal(
            float(inputs.accelerator_pedal),
            float(inputs.accelerator_pedal_limit),
            float(inputs.accelerator_pedal_floor),
        ),
        float(inputs.brake_pedal),
        float(inputs.steering_wheel_angle_rad),
        float(inputs.road_grade_rad),
        1.0 if inputs.kickdown else 0.0,
        float(inputs.release_travel_setpoint_mm),
        float(inputs.target_gear),
        float(inputs.shift_force_n),
    ]
    for value in values:
        if not math.isfinite(value):
            raise ValueError(f"plant inputs must be finite: {inputs}")
    return values


class PlantModel:
    """The Octavia powertrain and vehicle, stepped at a fixed ``dt_s`` (1 kHz default)."""

    def __init__(self, params: PlantParams, dt_s: float = 1e-3) -> None:
        if not 1e-5 <= dt_s <= 5e-3:
            raise ParameterError(f"'dt_s' = {dt_s:g} outside the allowed range [1e-05, 0.005] s")
        self.params = params
        self.dt_s = float(dt_s)
        self.engine_map = EngineMap.from_yaml(params.engine.map_file)
        self._p = pack_params(params, self.engine_map)[None]
        self._steps, self._projs, self._mdiag = pack_matrices(params, self.dt_s)
        self._mat_id = np.zeros(1, dtype=np.int64)
        self._tables = make_tables(params, self.engine_map).as_args()
        self._inp = np.zeros((1, L.NI))
        self._input_slots = np.array(_INPUT_SLOTS)
        self._target_gear = 0
        self._x = np.zeros((1, L.NX))
        self._state = PlantState()
        self.reset()

    def reset(
        self, *, vehicle_speed_m_s: float = 0.0, gear: int = 0, engine_speed_rad_s: float | None = None
    ) -> PlantState:
        """Start over at a consistent state: gear engaged (or neutral), twists zero, clutch
        closed when engine and input shaft speeds agree, else open."""
        if gear not in range(6):
            raise ValueError(f"gear {gear} not in 0..5")
        if not np.isfinite(vehicle_speed_m_s) or vehicle_speed_m_s < 0.0:
            raise ValueError(f"vehicle_speed_m_s = {vehicle_speed_m_s} must be finite and >= 0")
        self._x[0] = initial_state(
            self._p[0], vehicle_speed_m_s=vehicle_speed_m_s, gear=gear, engine_speed_rad_s=engine_speed_rad_s
        )
        self._target_gear = gear
        self._driver_pedal = 0.0
        self._inp[0, :] = 0.0
        self._inp[0, L.I_TARGET_GEAR] = gear
        self._inp[0, L.I_SETPOINT] = self._x[0, L.X_TRAVEL]
        self._state = self._make_state()
        return self._state

    def step(self, inputs: PlantInputs, n_steps: int = 1) -> PlantState:
        """Advance ``n_steps`` fixed steps with these inputs held; returns the new state."""
        if n_steps < 1:
            raise ValueError(f"n_steps = {n_steps} must be >= 1")
        self._inp[0, self._input_slots] = inputs_values(inputs)  # in place: no per-call allocation
        self._driver_pedal = float(inputs.accelerator_pedal)
        self._target_gear = int(min(max(inputs.target_gear, 0), 5))
        step_kernel(
            self._x,
            self._p,
            self._inp,
            self._steps,
            self._projs,
            self._mdiag,
            self._mat_id,
            self.dt_s,
            int(n_steps),
            *self._tables,
        )
        self._state = self._make_state()
        return self._state

    @property
    def state(self) -> PlantState:
        return self._state

    def energy(self) -> dict[str, float]:
        """Accumulated energy flows [J] since reset (engine work in, every loss out)."""
        return {name: float(self._x[0, i]) for name, i in ENERGY_TERMS}

    def stored_energy_j(self) -> float:
        """Kinetic + spring energy from the state: sum 0.5 J w^2 + sum 0.5 c q^2."""
        from nodes.plant.linear import stiffness_damping

        k, _ = stiffness_damping(self.params)
        u = self._x[0, L.X_U0 : L.X_U0 + L.NU]
        q = self._x[0, L.X_Q0 : L.X_Q0 + L.NQ]
        return float(0.5 * np.sum(self._mdiag[0] * u**2) + 0.5 * np.sum(k * q**2))

    @property
    def transitions(self) -> tuple[int, int]:
        """(clutch stick/slip transitions, synchronizer lock events) since reset."""
        return int(self._x[0, L.X_CLUTCH_TRANSITIONS]), int(self._x[0, L.X_SYNC_LOCKS])

    def raw_state(self) -> np.ndarray:
        return self._x[0].copy()

    def _make_state(self) -> PlantState:
        row = self._x[0].tolist()
        rd = self._p[0, L.P_R_D]
        half_track_yaw = 0.5 * self._p[0, L.P_TRACK] * row[L.X_YAW_RATE]
        v = row[L.X_U0 + L.U_V]
        values = dict(zip(_FLOAT_FIELDS, _FLOAT_INDEX(row)))
        for name, index in _BOOL_FIELDS:
            values[name] = row[index] > 0.5
        for name, index in _INT_FIELDS:
            values[name] = int(row[index])
        values["clutch_slip_speed_rad_s"] = row[L.X_U0 + L.U_M] - row[L.X_U0 + L.U_S]
        values["gear_target"] = self._target_gear
        values["wheel_speed_rl_rad_s"] = (v - half_track_yaw) / rd
        values["wheel_speed_rr_rad_s"] = (v + half_track_yaw) / rd
        values["coolant_temp_c"] = 90.0
        values["driver_accelerator_pedal"] = min(max(self._driver_pedal, 0.0), 1.0)
        state = object.__new__(PlantState)  # skip dataclass __init__: all fields set here
        state.__dict__.update(values)
        return state
