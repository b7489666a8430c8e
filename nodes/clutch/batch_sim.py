"""Drive-away scenarios on the plant's batch mode: many clutches (candidates, pedal levels) at once.

The controllers run at the control period (100 Hz) on the latest batch state, the plant
integrates ``dt_s`` steps in between, as in the node graph. Before t = 0 every element waits
``pre_roll_s`` with the pedal released and the clutch just open, so the engine settles at idle.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from nodes.clutch.drive_away import DriveAwayLaw, DriveAwayMeasurements
from nodes.clutch.metrics import Traces
from nodes.clutch.naive import ConstantRateEngagement
from nodes.clutch.params import ClutchParams
from nodes.clutch.regulation import RegulationLookup
from nodes.common.engine_pedal import engine_pedal

FloatArray = NDArray[np.float64]


class BatchPlantLike(Protocol):
    def step(
        self, accelerator_pedal: FloatArray, release_travel_setpoint_mm: FloatArray, n_steps: int
    ) -> dict[str, FloatArray]: ...


PlantFactory = Callable[[int], BatchPlantLike]


def default_plant_factory(dt_s: float = 1e-3) -> PlantFactory:
    """n cars in 1st gear from the plant's own parameters (``nodes.plant.batch.BatchPlant``)."""
    from nodes.plant.batch import BatchPlant
    from nodes.plant.params import load_params as load_plant_params

    plant_params = load_plant_params()
    return lambda n: BatchPlant(plant_params, n, dt_s, gear=1)


@dataclass(frozen=True)
class Scenario:
    """Pedal ramps from 0 at ``pedal_rate_per_s`` to ``pedal_level`` and is held (per element)."""

    pedal_level: FloatArray
    pedal_rate_per_s: FloatArray
    duration_s: float
    pre_roll_s: float = 0.5

    @property
    def n(self) -> int:
        return int(np.size(self.pedal_level))

    def pedal(self, t_s: float) -> FloatArray:
        return np.clip(self.pedal_rate_per_s * max(t_s, 0.0), 0.0, self.pedal_level) if t_s >= 0 else np.zeros(self.n)


class Controller(Protocol):
    """Returns (release-travel setpoint [mm], accelerator-pedal limit, accelerator-pedal floor [0..1]) per
    element; the engine sees ``engine_pedal`` of the driver's pedal under them."""

    def __call__(
        self, now_s: float, state: dict[str, FloatArray], pedal: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]: ...


def regulated(params: ClutchParams, table: RegulationLookup, n: int) -> tuple[Controller, DriveAwayLaw]:
    """The drive-away law as a batch controller (also returns the law, for its start times)."""
    law = DriveAwayLaw(params, table, n)

    def control(
        now_s: float, state: dict[str, FloatArray], pedal: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        m = DriveAwayMeasurements(
            pedal,
            state["engine_speed_rad_s"],
            state["engine_torque_nm"],
            state["gearbox_input_speed_rad_s"],
            state["clutch_release_travel_mm"],
        )
        return law.step(now_s, m), law.pedal_limit, law.pedal_floor

    return control, law


def constant_rate(params: ClutchParams, rate_mm_s: FloatArray) -> tuple[Controller, ConstantRateEngagement]:
    naive = ConstantRateEngagement(params, rate_mm_s)

    def control(
        now_s: float, state: dict[str, FloatArray], pedal: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        return naive.step(now_s, pedal), np.ones_like(pedal), np.zeros_like(pedal)

    return control, naive


def simulate(
    params: ClutchParams,
    control: Controller,
    scenario: Scenario,
    plant: BatchPlantLike,
    plant_dt_s: float = 1e-3,
    controlled_pre_roll: bool = False,
) -> Traces:
    """Run the scenario; returns the 100 Hz traces from t = 0 on. ``controlled_pre_roll``: the
    controllers already run in the pre-roll (pedal released), as on a car, where a law that watches
    the clutch while it waits sees one that drags there; otherwise the clutch waits at the nominal
    touch point + margin without them (the optimiser's and suite "clutch"'s rig)."""
    period = params.control.control_period_s
    sub = max(1, int(round(period / plant_dt_s)))
    n = scenario.n
    wait = np.full(n, params.clamp_force.touch_point_mm + params.control.approach_margin_mm)
    if controlled_pre_roll:
        state = plant.step(np.zeros(n), wait, sub)  # a first state for the controllers to read
        for k in range(1, max(1, int(round(scenario.pre_roll_s / period)))):
            setpoint, _, _ = control(-scenario.pre_roll_s + k * period, state, np.zeros(n))
            state = plant.step(np.zeros(n), setpoint, sub)
    else:
        state = plant.step(np.zeros(n), wait, max(1, int(round(scenario.pre_roll_s / plant_dt_s))))
    rows: dict[str, list[NDArray[Any]]] = {  # float traces, and the bool ones (clutch_locked, engine_stalled)
        k: []
        for k in (
            "engine_speed_rad_s",
            "clutch_locked",
            "drive_shaft_torque_nm",
            "longitudinal_accel_m_s2",
            "clutch_slip_energy_j",
            "engine_stalled",
            "release_travel_mm",
        )
    }
    times = []
    for k in range(int(round(scenario.duration_s / period))):
        t = k * period
        pedal = scenario.pedal(t)
        setpoint, pedal_limit, pedal_floor = control(t, state, pedal)
        state = plant.step(engine_pedal(pedal, pedal_limit, pedal_floor), setpoint, sub)
        times.append(t + period)
        rows["engine_speed_rad_s"].append(state["engine_speed_rad_s"])
        rows["clutch_locked"].append(np.asarray(state["clutch_locked"], dtype=bool))
        rows["drive_shaft_torque_nm"].append(
            0.5 * (state["drive_shaft_torque_left_nm"] + state["drive_shaft_torque_right_nm"])
        )
        rows["longitudinal_accel_m_s2"].append(state["longitudinal_accel_m_s2"])
        rows["clutch_slip_energy_j"].append(state["clutch_slip_energy_j"])
        rows["engine_stalled"].append(np.asarray(state["engine_stalled"], dtype=bool))
        rows["release_travel_mm"].append(state["clutch_release_travel_mm"])
    return Traces(time_s=np.asarray(times), **{k: np.asarray(v) for k, v in rows.items()})
