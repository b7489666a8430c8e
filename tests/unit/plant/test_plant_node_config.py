"""The plant node's parameters are checked before anything starts (nodes/common/node_params.read_config)."""

from __future__ import annotations

import pytest

from nodes.common.node_params import NodeParamError, read_config
from nodes.plant.node_config import PlantNodeConfig


@pytest.mark.parametrize(
    "field, value", [("rt_fifo_priority", 100), ("rt_fifo_priority", -1), ("rt_spin_s", 0.002), ("physics_rate_hz", 50)]
)
def test_settings_out_of_range_are_named(field: str, value: float) -> None:
    read_config(PlantNodeConfig, {}, "plant")[0].validate()
    with pytest.raises(NodeParamError, match=f"parameter '{field}' = .* outside the allowed range"):
        read_config(PlantNodeConfig, {field: value}, "plant")


def test_rules_across_parameters_are_checked_by_validate() -> None:
    cfg, _ = read_config(PlantNodeConfig, {"physics_rate_hz": 1000, "publish_rate_hz": 300}, "plant")
    with pytest.raises(NodeParamError, match="publish_rate_hz"):
        cfg.validate()


def test_every_plant_parameter_describes_itself() -> None:
    _, specs = read_config(PlantNodeConfig, {}, "plant")
    for spec in specs:
        assert spec.description and not spec.description.startswith("PlantNodeConfig."), spec.name
        assert spec.read_only
    by_name = {s.name: s for s in specs}
    assert by_name["physics_rate_hz"].range == (100, 20000) and "Hz" in by_name["physics_rate_hz"].description
    assert by_name["clock_mode"].choices == ("lockstep", "realtime")


def test_safe_inputs_replace_each_stale_stream_and_ignore_a_dead_peers_pedal_limit() -> None:
    from nodes.plant.node_config import safe_inputs
    from nodes.plant.state import PlantInputs

    cfg = PlantNodeConfig()
    live = PlantInputs(accelerator_pedal=0.6, brake_pedal=0.0, release_travel_setpoint_mm=2.0, target_gear=3)
    limits = {"shift": 0.2, "clutch": 0.5}
    assert safe_inputs(live, limits, set(), cfg, 3).accelerator_pedal_limit == 0.2
    out = safe_inputs(live, limits, {"shift"}, cfg, 2)
    assert out.accelerator_pedal_limit == 0.5  # the dead shift controller's torque cut no longer holds
    assert (out.target_gear, out.shift_force_n) == (2, 0.0)
    out = safe_inputs(live, limits, {"driver", "clutch"}, cfg, 3)
    assert (out.accelerator_pedal, out.brake_pedal) == (0.0, cfg.stale_brake_pedal)
    assert out.release_travel_setpoint_mm == cfg.stale_release_travel_mm
    assert out.accelerator_pedal == 0.0 and safe_inputs(live, {}, set(), cfg, 3) == live


def test_safe_inputs_keep_the_clutch_floor_under_the_shift_cut_and_drop_a_dead_clutch_nodes() -> None:
    from nodes.plant.node_config import safe_inputs
    from nodes.plant.state import PlantInputs

    cfg = PlantNodeConfig()
    live = PlantInputs(accelerator_pedal=0.15, target_gear=1)
    assert safe_inputs(live, {"shift": 1.0, "clutch": 1.0}, set(), cfg, 1, 0.6).accelerator_pedal_floor == 0.6
    assert safe_inputs(live, {"shift": 0.0, "clutch": 1.0}, set(), cfg, 1, 0.6).accelerator_pedal_floor == 0.0
    assert safe_inputs(live, {"shift": 0.0, "clutch": 1.0}, {"shift"}, cfg, 1, 0.6).accelerator_pedal_floor == 0.6
    assert safe_inputs(live, {"shift": 1.0, "clutch": 1.0}, {"clutch"}, cfg, 1, 0.6).accelerator_pedal_floor == 0.0


def test_the_model_gives_the_engine_the_pedal_under_the_interventions() -> None:
    from nodes.plant.model import inputs_values
    from nodes.plant.state import PlantInputs

    assert inputs_values(PlantInputs(accelerator_pedal=0.8, accelerator_pedal_limit=0.3))[0] == 0.3
    assert inputs_values(PlantInputs(accelerator_pedal=0.15, accelerator_pedal_floor=0.6))[0] == 0.6


def test_the_lockstep_pace_limit_holds_each_step_for_its_period_and_is_off_at_zero() -> None:
    from nodes.common.lockstep import pace_allows

    period_ns = 10_000_000  # 10 ms
    assert pace_allows(period_ns, None, 5.0, 1.0)  # the first step goes at once
    assert not pace_allows(period_ns, 5.0, 5.009, 1.0) and pace_allows(period_ns, 5.0, 5.0101, 1.0)
    assert pace_allows(period_ns, 5.0, 5.0051, 2.0)  # twice real time
    assert pace_allows(period_ns, 5.0, 5.0, 0.0)  # 0: as fast as the participants answer
