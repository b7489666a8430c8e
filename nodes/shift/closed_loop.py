"""Pure (no ROS) closed loop: plant + shift controller + clutch controller + a driver, in lockstep.

Each control period (10 ms) the driver, the shift controller and the clutch controller read the
latest plant state; the shift controller sees the clutch status of the previous period and the
clutch the shift status of this one (the lockstep order of nodes/common/lockstep.py); the plant
then integrates ``control_period_s / plant_dt_s`` fixed steps with those commands held.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from nodes.common.engine_pedal import engine_pedal
from nodes.plant.state import PlantInputs, PlantState
from nodes.shift.state_machine import ShiftController, ShiftInputs, ShiftStatusOut


@dataclass(frozen=True)
class DriverSample:
    """Driver input for one period (DriverInput field names)."""

    accelerator_pedal: float
    brake_pedal: float = 0.0
    kickdown: bool = False
    steering_wheel_angle_rad: float = 0.0


DriverFn = Callable[[float, PlantState], DriverSample]


class ClutchLike(Protocol):
    """The clutch side: ``step`` returns an object with ClutchCommand/ClutchStatus field names."""

    def step(self, now_s: float, plant: PlantState, driver: DriverSample, shift: ShiftStatusOut) -> Any: ...


class RealClutch:
    """Adapter to ``nodes.clutch.engagement.ClutchController`` (the project's clutch controller).

    Uses the optimiser's regulation table when ``nodes/clutch/data/regulation_table.yaml`` exists,
    else a uniform table (``fallback``), which the report of a run must then say.
    """

    def __init__(self) -> None:
        from nodes.clutch.engagement import ClutchController, ClutchInputs
        from nodes.clutch.params import load_params
        from nodes.clutch.regulation import (
            DEFAULT_TABLE_PATH,
            PARAM_BOUNDS,
            PARAM_NAMES,
            RegulationParams,
            RegulationTable,
        )

        if DEFAULT_TABLE_PATH.exists():
            table, self.table_source = RegulationTable.from_yaml(DEFAULT_TABLE_PATH), str(DEFAULT_TABLE_PATH)
        else:
            # our pick where we have one (hold ~1430 rpm, 0.6 s torque rise, lock at 20 rad/s in 0.15 s),
            # else the middle of the clutch's own allowed range
            chosen = {
                "target_speed_rad_s": 150.0,
                "torque_rise_time_s": 0.6,
                "lock_slip_rad_s": 20.0,
                "lock_time_constant_s": 0.15,
            }
            values = {n: chosen.get(n, 0.5 * sum(PARAM_BOUNDS[n])) for n in PARAM_NAMES}
            table = RegulationTable.uniform(RegulationParams(**values))
            self.table_source = "fallback uniform table " + ", ".join(f"{n}={v:g}" for n, v in values.items())
        self._inputs = ClutchInputs
        self.controller = ClutchController(load_params(), table)

    def step(self, now_s: float, plant: PlantState, driver: DriverSample, shift: ShiftStatusOut) -> Any:
        return self.controller.step(now_s, self._inputs.from_sources(plant, driver, shift))


@dataclass
class Trace:
    """Per-period samples of a run (arrays after :meth:`finish`)."""

    columns: dict[str, list[Any]] = field(default_factory=dict)

    def add(self, **values: Any) -> None:
        for key, value in values.items():
            self.columns.setdefault(key, []).append(value)

    def finish(self) -> dict[str, np.ndarray]:
        return {key: np.asarray(values) for key, values in self.columns.items()}


class ClosedLoop:
    """Wires the parts; ``run`` returns the trace as arrays keyed by field name."""

    def __init__(
        self, plant: Any, shift: ShiftController, clutch: ClutchLike, driver: DriverFn, control_period_s: float = 0.01
    ) -> None:
        self.plant = plant
        self.shift = shift
        self.clutch = clutch
        self.driver = driver
        self.control_period_s = control_period_s
        self.substeps = int(round(control_period_s / plant.dt_s))
        if abs(self.substeps * plant.dt_s - control_period_s) > 1e-12:
            raise ValueError(f"control period {control_period_s} s is not a multiple of the plant step {plant.dt_s} s")

    def run(self, duration_s: float, stop: Callable[[PlantState], bool] | None = None) -> dict[str, np.ndarray]:
        trace = Trace()
        state = self.plant.state
        clutch_out = None
        n_periods = int(round(duration_s / self.control_period_s))
        for _ in range(n_periods):
            now = state.time_s
            drv = self.driver(now, state)
            inputs = ShiftInputs(
                vehicle_speed_m_s=state.vehicle_speed_m_s,
                engine_speed_rad_s=state.engine_speed_rad_s,
                engine_running=state.engine_running,
                gear_engaged=state.gear_engaged,
                synchronizer_phase=state.synchronizer_phase,
                longitudinal_accel_m_s2=state.longitudinal_accel_m_s2,
                lateral_accel_m_s2=state.lateral_accel_m_s2,
                accelerator_pedal=drv.accelerator_pedal,
                brake_pedal=drv.brake_pedal,
                kickdown=drv.kickdown,
                is_open=bool(clutch_out.is_open) if clutch_out else False,
                is_closed=bool(clutch_out.is_closed) if clutch_out else True,
            )
            shift_out = self.shift.step(now, inputs)
            clutch_out = self.clutch.step(now, state, drv, shift_out.status)
            trace.add(
                time_s=now,
                vehicle_speed_m_s=state.vehicle_speed_m_s,
                engine_speed_rad_s=state.engine_speed_rad_s,
                gear_engaged=state.gear_engaged,
                longitudinal_accel_m_s2=state.longitudinal_accel_m_s2,
                jerk_m_s3=state.jerk_m_s3,
                fuel_used_g=state.fuel_used_g,
                distance_m=state.distance_m,
                engine_torque_nm=state.engine_torque_nm,
                engine_stalled=state.engine_stalled,
                clutch_locked=state.clutch_locked,
                accelerator_pedal=drv.accelerator_pedal,
                brake_pedal=drv.brake_pedal,
                pedal_limit=min(shift_out.engine_request.accelerator_pedal_limit, clutch_out.accelerator_pedal_limit),
                shift_state=shift_out.status.state,
                shift_phase=shift_out.status.phase,
                command_gear=shift_out.gear_command.target_gear,
                shift_count=shift_out.status.shift_count,
                fault=shift_out.status.fault,
                clutch_phase=str(clutch_out.phase),
                release_travel_setpoint_mm=float(clutch_out.release_travel_setpoint_mm),
            )
            pedal = float(
                engine_pedal(
                    drv.accelerator_pedal,
                    clutch_out.accelerator_pedal_limit,
                    clutch_out.accelerator_pedal_floor,
                    shift_out.engine_request.accelerator_pedal_limit,
                )
            )
            state = self.plant.step(
                PlantInputs(
                    accelerator_pedal=pedal,
                    brake_pedal=drv.brake_pedal,
                    steering_wheel_angle_rad=drv.steering_wheel_angle_rad,
                    kickdown=drv.kickdown,
                    release_travel_setpoint_mm=float(clutch_out.release_travel_setpoint_mm),
                    target_gear=int(shift_out.gear_command.target_gear),
                    shift_force_n=float(shift_out.gear_command.shift_force_n),
                ),
                self.substeps,
            )
            if stop is not None and stop(state):
                break
        return trace.finish()
