"""The pedal the engine sees under the interventions: the clutch's floor raises it over the clutch's own
limit, never over the shift's torque cut; floats and arrays give the same numbers."""

from __future__ import annotations

import numpy as np

from nodes.common.engine_pedal import engine_pedal


def test_limits_cap_the_driver_and_the_floor_raises_him() -> None:
    assert engine_pedal(0.8, 0.3) == 0.3
    assert engine_pedal(0.15, 1.0, 0.6) == 0.6  # the idle-governor hand-over
    assert engine_pedal(0.15, 0.4, 0.6) == 0.6  # the clutch's floor is over its own limit
    assert engine_pedal(0.9, 1.0, 0.0) == 0.9


def test_the_shift_cut_wins_over_the_clutch_floor() -> None:
    assert engine_pedal(0.15, 1.0, 0.6, 0.0) == 0.0
    assert engine_pedal(0.8, 1.0, 0.6, 0.5) == 0.5


def test_floats_and_arrays_agree() -> None:
    rng = np.random.default_rng(3)
    values = rng.uniform(-0.1, 1.1, size=(4, 200))
    arrays = engine_pedal(*values)
    scalars = [engine_pedal(*(float(v) for v in column)) for column in values.T]
    assert isinstance(scalars[0], float) and isinstance(arrays, np.ndarray)
    np.testing.assert_array_equal(arrays, scalars)
    assert arrays.min() >= 0.0 and arrays.max() <= 1.0
