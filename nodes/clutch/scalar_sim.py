"""One ClutchController in lockstep with one scalar plant (``nodes.plant.model.PlantModel``).

The controller runs at the control period on the latest plant state, the plant integrates its
own fixed steps in between, as the node graph does in lockstep mode. The shift side is a
callable giving the ShiftStatus fields for each instant (the tests and the validation script
stand in for the shift controller this way).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

from nodes.clutch.engagement import ClutchController, ClutchInputs, ClutchOutputs
from nodes.common.engine_pedal import engine_pedal
from nodes.plant.state import PlantInputs, PlantState

DRIVE_AWAY_STATUS: dict[str, Any] = {
    "state": "DRIVE_AWAY",
    "phase": "NONE",
    "request_clutch_open": False,
    "allow_clutch_close": True,
}
DRIVING_STATUS: dict[str, Any] = {
    "state": "DRIVING",
    "phase": "NONE",
    "request_clutch_open": False,
    "allow_clutch_close": False,
}


@dataclass
class ScalarTrace:
    time_s: list[float] = field(default_factory=list)
    outputs: list[ClutchOutputs] = field(default_factory=list)
    states: list[PlantState] = field(default_factory=list)

    @property
    def phases(self) -> list[str]:
        return [o.phase for o in self.outputs]

    def series(self, name: str) -> list[float]:
        return [float(getattr(s, name)) for s in self.states]


def run(
    controller: ClutchController,
    plant: Any,
    duration_s: float,
    pedal: Callable[[float], float],
    shift: Callable[[float], dict[str, Any]],
    brake: Callable[[float], float] = lambda t: 0.0,
    gear: int = 1,
    start_s: float = 0.0,
) -> ScalarTrace:
    """Step ``controller`` and ``plant`` together for ``duration_s`` from sim time ``start_s``."""
    period = controller.params.control.control_period_s
    sub = max(1, int(round(period / plant.dt_s)))
    state = plant.state
    trace = ScalarTrace()
    for k in range(int(round(duration_s / period))):
        t = start_s + k * period
        driver = SimpleNamespace(accelerator_pedal=pedal(t))
        out = controller.step(t, ClutchInputs.from_sources(state, driver, SimpleNamespace(**shift(t))))
        state = plant.step(
            PlantInputs(  # the engine interventions, as the plant node applies them
                accelerator_pedal=float(
                    engine_pedal(pedal(t), out.accelerator_pedal_limit, out.accelerator_pedal_floor)
                ),
                brake_pedal=brake(t),
                release_travel_setpoint_mm=out.release_travel_setpoint_mm,
                target_gear=gear,
            ),
            sub,
        )
        trace.time_s.append(t)
        trace.outputs.append(out)
        trace.states.append(state)
    return trace
