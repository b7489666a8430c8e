"""The plant node's real-time parameters are checked before anything starts."""
from __future__ import annotations

import pytest

from nodes.common.node_params import NodeParamError
from nodes.plant.node import PlantNodeConfig


@pytest.mark.parametrize("field, value", [("rt_fifo_priority", 100), ("rt_fifo_priority", -1),
                                          ("rt_spin_s", 0.002)])
def test_real_time_settings_out_of_range_are_named(field: str, value: float) -> None:
    PlantNodeConfig().validate()
    with pytest.raises(NodeParamError, match=field):
        PlantNodeConfig(**{field: value}).validate()
