"""The pedal the engine sees: the driver's, under the engine interventions of the clutch and the shift.

The clutch intervenes with a limit (launch control until lock-up) and a floor (the idle-governor
hand-over after it, a torque-increase request); the shift controller with a limit (its torque cut).
The shift's cut wins over the clutch's floor: a gear change must find the engine unloaded whatever the
clutch asks. One function for the plant node and every simulation loop, so they agree.
"""

from __future__ import annotations

from typing import overload

import numpy as np
from numpy.typing import ArrayLike, NDArray


@overload
def engine_pedal(
    driver_pedal: float, clutch_limit: float, clutch_floor: float = ..., shift_limit: float = ...
) -> float: ...
@overload
def engine_pedal(
    driver_pedal: ArrayLike, clutch_limit: ArrayLike, clutch_floor: ArrayLike = ..., shift_limit: ArrayLike = ...
) -> NDArray[np.float64]: ...
def engine_pedal(
    driver_pedal: ArrayLike, clutch_limit: ArrayLike, clutch_floor: ArrayLike = 0.0, shift_limit: ArrayLike = 1.0
) -> float | NDArray[np.float64]:
    """min(max(min(driver, clutch limit), clutch floor), shift limit) in 0..1: floats give a float (the
    plant node's 1 kHz path, without numpy's per-call cost), arrays an array (the batch simulations)."""
    if (
        isinstance(driver_pedal, float | int)
        and isinstance(clutch_limit, float | int)
        and isinstance(clutch_floor, float | int)
        and isinstance(shift_limit, float | int)
    ):
        return min(max(min(max(min(driver_pedal, clutch_limit), clutch_floor), shift_limit), 0.0), 1.0)
    raised = np.maximum(np.minimum(driver_pedal, clutch_limit), clutch_floor)
    return np.clip(np.minimum(raised, shift_limit), 0.0, 1.0)
