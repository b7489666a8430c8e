"""PlantState -> bus values, checked against closed forms (v = omega*r_dyn, % of max torque)."""
from __future__ import annotations

import math
from pathlib import Path

import pytest

from can_bridge.dbc_codec import DbcCodec
from can_bridge.errors import ConfigError
from can_bridge.params import BridgeParams
from can_bridge.signals import SignalMapper
from nodes.plant.state import PlantState

CODEC = DbcCodec()
PARAMS = BridgeParams.load()


def _on_bus(values: dict[str, dict[str, float]], name: str) -> dict[str, float]:
    spec = CODEC.spec(name)
    return CODEC.decode(spec.frame_id, spec.is_extended_id, CODEC.encode(name, values[name])).values


def test_default_params_are_the_seed_car() -> None:
    assert PARAMS.dynamic_wheel_radius_m == 0.308  # seed 000
    assert PARAMS.motor2_max_torque_nm >= 217.0    # ORNL 1.9 TDI peak


def test_wheel_speeds_are_omega_times_r_dyn_in_km_h() -> None:
    state = PlantState(wheel_speed_fl_rad_s=50.0, wheel_speed_fr_rad_s=51.0,
                       wheel_speed_rl_rad_s=-20.0, wheel_speed_rr_rad_s=0.0)
    bus = _on_bus(SignalMapper(CODEC, PARAMS).map(state), "Bremse_3")
    assert bus["Wheel_Speed_FL"] == pytest.approx(50.0 * 0.308 * 3.6, abs=0.005)  # 55.44 km/h
    assert bus["Wheel_Speed_FR"] == pytest.approx(51.0 * 0.308 * 3.6, abs=0.005)
    assert bus["Wheel_Speed_RL"] == pytest.approx(20.0 * 0.308 * 3.6, abs=0.005)
    assert bus["Wheel_Speed_RR"] == 0.0


def test_engine_speed_and_torque_percent_of_motor_2_max() -> None:
    state = PlantState(engine_speed_rad_s=2000.0 * math.pi / 30.0, engine_torque_nm=110.0,
                       engine_max_torque_nm=200.0, accelerator_pedal=0.5)
    values = SignalMapper(CODEC, PARAMS).map(state)
    bus = _on_bus(values, "Motor_1")
    assert bus["Engine_Speed"] == pytest.approx(2000.0, abs=0.125)
    assert bus["Inner_Torque"] == pytest.approx(110.0 / 220.0 * 100.0, abs=0.195)
    assert bus["Mech_Loss_Torque"] == 0.0
    assert bus["Driver_Demand_Torque"] == pytest.approx(0.5 * 200.0 / 220.0 * 100.0, abs=0.195)
    assert bus["Accelerator_Pedal"] == pytest.approx(50.0, abs=0.2)
    assert _on_bus(values, "Motor_2")["Max_Torque"] == 220.0


def test_drag_torque_goes_to_the_loss_field() -> None:
    bus = _on_bus(SignalMapper(CODEC, PARAMS).map(PlantState(engine_torque_nm=-33.0)), "Motor_1")
    assert bus["Inner_Torque"] == 0.0
    assert bus["Mech_Loss_Torque"] == pytest.approx(15.0, abs=0.195)


def test_steering_sign_bit_and_rate() -> None:
    mapper = SignalMapper(CODEC, PARAMS)
    mapper.map(PlantState(time_s=1.00, steering_wheel_angle_rad=0.0))
    bus = _on_bus(mapper.map(PlantState(time_s=1.01, steering_wheel_angle_rad=-0.01)), "Lenkwinkel_1")
    assert bus["Steering_Angle_Sign"] == 1.0  # right / negative
    assert bus["Steering_Angle"] == pytest.approx(math.degrees(0.01), abs=0.022)
    assert bus["Steering_Rate_Sign"] == 1.0
    assert bus["Steering_Rate"] == pytest.approx(math.degrees(0.01) / 0.01, abs=0.022)


def test_yaw_and_lateral_accel_units() -> None:
    values = SignalMapper(CODEC, PARAMS).map(PlantState(yaw_rate_rad_s=0.2, lateral_accel_m_s2=-4.9))
    assert _on_bus(values, "Bremse_5")["Yaw_Rate"] == pytest.approx(math.degrees(0.2), abs=0.005)
    assert _on_bus(values, "Bremse_5")["Yaw_Rate_Sign"] == 0.0
    assert _on_bus(values, "Bremse_2")["Lateral_Acceleration"] == pytest.approx(-4.9 / 9.80665, abs=0.005)


def test_out_of_range_values_are_clamped_and_counted() -> None:
    mapper = SignalMapper(CODEC, PARAMS)
    values = mapper.map(PlantState(vehicle_speed_m_s=200.0, coolant_temp_c=float("nan")))
    assert values["Bremse_1"]["Vehicle_Speed"] == 327.67
    assert values["Motor_2"]["Coolant_Temperature"] == -48.0
    mapper.map(PlantState(vehicle_speed_m_s=200.0))
    assert mapper.clamp_counts["Bremse_1.Vehicle_Speed"] == 2
    assert mapper.clamp_counts["Kombi_1.Vehicle_Speed"] == 2
    assert mapper.clamp_counts["Motor_2.Coolant_Temperature"] == 1


def test_gearbox_frame_carries_gear_and_clutch_state() -> None:
    state = PlantState(gear_engaged=3, gear_target=4, clutch_release_travel_mm=7.25,
                       synchronizer_phase=2, clutch_locked=True, sleeve_position_mm=-4.5)
    bus = _on_bus(SignalMapper(CODEC, PARAMS).map(state), "HIL_Gearbox_1")
    assert (bus["Gear_Engaged"], bus["Gear_Target"], bus["Sync_Phase"], bus["Clutch_Locked"]) == (3, 4, 2, 1)
    assert bus["Release_Travel"] == pytest.approx(7.25, abs=0.005)
    assert bus["Sleeve_Position"] == pytest.approx(-4.5, abs=0.05)


def test_bad_parameter_names_key_and_range(tmp_path: Path) -> None:
    path = tmp_path / "bridge.yaml"
    path.write_text("dynamic_wheel_radius_m: 3.08\n")
    with pytest.raises(ConfigError, match=r"dynamic_wheel_radius_m=3.08 outside the allowed range \[0.2, 0.5\]"):
        BridgeParams.load(path)
    with pytest.raises(ConfigError, match="multiple of 10"):
        BridgeParams.from_mapping({"motor2_max_torque_nm": 215})
    with pytest.raises(ConfigError, match="unknown keys"):
        BridgeParams.from_mapping({"wheel_radius": 0.3})
