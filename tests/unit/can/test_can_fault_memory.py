"""Fault memory: status and frequency as VCDS shows them, KWP 0x18/0x17/0x14 and UDS 0x19/0x14,
plausibility detectors on the plant state, sensor-fault injection seen as a DTC within 1 s."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import pytest

from can_bridge.dtc import int_to_sae, load_default_dtc_tables, load_dtc_table, sae_to_int
from can_bridge.ecu_emulator import EcuEmulator
from can_bridge.errors import BridgeConfigError
from can_bridge.fault_memory import FaultMemory
from can_bridge.groups import load_default_tables
from can_bridge.kwp2000 import KwpServer, parse_dtc_answer
from can_bridge.uds_server import UdsServer
from nodes.plant.state import PlantState

DTCS = load_default_dtc_tables()
RPM = math.pi / 30


def _servers(address: int) -> tuple[FaultMemory, KwpServer, UdsServer]:
    memory = FaultMemory(DTCS[address])
    kwp = KwpServer(load_default_tables()[address], PlantState, memory)
    return memory, kwp, UdsServer(kwp)


def test_sae_codes_round_trip() -> None:
    assert sae_to_int("P0321") == 0x0321 and sae_to_int("C0035") == 0x4035 and int_to_sae(0x4035) == "C0035"
    with pytest.raises(BridgeConfigError, match="not an SAE J2012 code"):
        sae_to_int("X1234")


def test_static_intermittent_and_frequency() -> None:
    memory = FaultMemory(DTCS[3])
    memory.report(283, False, 0.0)
    assert memory.entries() == []  # never active: nothing stored
    for t, active in ((1.0, True), (1.1, True), (2.0, False), (3.0, True), (4.0, False)):
        memory.report(283, active, t)
    fault = memory.get(283)
    assert fault is not None and fault.vcds_status == "intermittent" and fault.frequency == 2
    assert fault.first_seen_s == 1.0 and fault.last_change_s == 4.0
    with pytest.raises(BridgeConfigError, match="fault code 00999 is not defined"):
        memory.report(999, True, 5.0)


def test_kwp_read_status_and_clear() -> None:
    memory, kwp, _ = _servers(3)
    assert kwp.handle(bytes([0x18, 0x02, 0xFF, 0x00])) == bytes([0x58, 0x00])
    memory.report(283, True, 1.0)
    answer = kwp.handle(bytes([0x18, 0x02, 0xFF, 0x00]))
    # 00283 = 0x011B; status: lamp 0x80 | present 0x60 | elaboration 30 (0x1E)
    assert parse_dtc_answer(answer) == [(283, 0x80 | 0x60 | 0x1E)]
    memory.report(283, False, 2.0)
    assert parse_dtc_answer(kwp.handle(bytes([0x18, 0x02, 0xFF, 0x00]))) == [(283, 0x20 | 0x1E)]  # intermittent
    assert kwp.handle(bytes([0x17, 0x01, 0x1B])) == bytes([0x57, 0x01, 0x01, 0x1B, 0x3E, 0x01])  # frequency 1
    assert kwp.handle(bytes([0x17, 0x01, 0x1D])) == bytes([0x57, 0x00])  # 00285 not stored
    assert kwp.handle(bytes([0x14, 0xFF, 0x00])) == bytes([0x54, 0xFF, 0x00])
    assert kwp.handle(bytes([0x18, 0x02, 0xFF, 0x00])) == bytes([0x58, 0x00])


def test_uds_read_dtc_information_and_clear() -> None:
    memory, _, uds = _servers(1)
    assert uds.handle(bytes([0x19, 0x01, 0xFF])) == bytes([0x59, 0x01, 0xAF, 0x01, 0x00, 0x00])
    memory.report(16705, True, 1.0)
    # P0321 + failure type 00 -> 03 21 00; status testFailed|thisCycle|pending|confirmed|sinceClear|lamp = 0xAF
    assert uds.handle(bytes([0x19, 0x02, 0xFF])) == bytes([0x59, 0x02, 0xAF, 0x03, 0x21, 0x00, 0xAF])
    assert uds.handle(bytes([0x19, 0x02, 0x01])) == bytes([0x59, 0x02, 0xAF, 0x03, 0x21, 0x00, 0xAF])
    memory.report(16705, False, 2.0)
    assert uds.handle(bytes([0x19, 0x02, 0x01])) == bytes([0x59, 0x02, 0xAF])  # not failed now
    assert uds.handle(bytes([0x19, 0x02, 0x08])) == bytes([0x59, 0x02, 0xAF, 0x03, 0x21, 0x00, 0x2A])  # confirmed
    assert uds.handle(bytes([0x19, 0x01, 0x08]))[-2:] == bytes([0x00, 0x01])
    assert uds.handle(bytes([0x19, 0x06, 0x03, 0x21, 0x00, 0x01])) == bytes(
        [0x59, 0x06, 0x03, 0x21, 0x00, 0x2A, 0x01, 0x01]
    )
    assert uds.handle(bytes([0x19, 0x06, 0x01, 0x02, 0x03, 0x01])) == bytes([0x7F, 0x19, 0x31])  # unknown DTC
    assert uds.handle(bytes([0x19, 0x0A])) == bytes([0x59, 0x0A, 0xAF, 0x03, 0x21, 0x00, 0x2A])
    assert uds.handle(bytes([0x14, 0xFF, 0xFF, 0xFF])) == bytes([0x54])
    assert uds.handle(bytes([0x19, 0x02, 0xFF])) == bytes([0x59, 0x02, 0xAF]) and memory.clears == 1


def test_dtc_table_errors_name_the_key(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(
        "address: 3\nfaults:\n  - {vag_code: 283, sae: C0035, ftb: 0x13, name: x, elaboration: 40,"
        " warning_lamp: true, source: s}\n"
    )
    with pytest.raises(BridgeConfigError, match=r"faults\[0\].elaboration=40 must be an integer in \[0, 31\]"):
        load_dtc_table(path)


# --- detectors and injection through the emulator -------------------------------------------------


def _moving(t_s: float) -> PlantState:
    w = 30.0  # rad/s at every wheel: ~33 km/h
    return PlantState(
        time_s=t_s,
        engine_speed_rad_s=2000 * RPM,
        engine_running=True,
        fuel_rate_g_s=1.0,
        clutch_locked=True,
        clutch_disc_speed_rad_s=2000 * RPM,
        gear_engaged=2,
        wheel_speed_fl_rad_s=w,
        wheel_speed_fr_rad_s=w,
        wheel_speed_rl_rad_s=w,
        wheel_speed_rr_rad_s=w,
        vehicle_speed_m_s=9.2,
    )


def _drive(emulator: EcuEmulator, start_s: float, duration_s: float, state=_moving) -> float:
    t = start_s
    while t < start_s + duration_s - 1e-9:
        t = round(t + 0.01, 6)
        emulator.update_state(state(t))
    return t


def test_healthy_drive_stores_nothing() -> None:
    emulator = EcuEmulator(lambda m: None)
    _drive(emulator, 0.0, 3.0)
    _drive(
        emulator,
        3.0,
        2.0,
        lambda t: PlantState(time_s=t, engine_speed_rad_s=900 * RPM, engine_running=True, fuel_rate_g_s=0.16),
    )  # standstill at idle
    assert all(not m.entries() for m in emulator.fault_memories.values())


@pytest.mark.parametrize(
    ("sensor", "address", "code"),
    [("wheel_speed_fl", 0x03, 283), ("wheel_speed_rr", 0x03, 287), ("engine_speed", 0x01, 16705)],
)
def test_injected_sensor_fault_is_stored_within_1_s_and_cleared_by_0x14(sensor: str, address: int, code: int) -> None:
    emulator = EcuEmulator(lambda m: None)
    t = _drive(emulator, 0.0, 1.0)
    emulator.set_sensor_fault(sensor, 0.0)  # open circuit / no signal
    injected_at = t
    kwp = emulator.kwp[address]
    while not parse_dtc_answer(kwp.handle(bytes([0x18, 0x02, 0xFF, 0x00]))):
        t = _drive(emulator, t, 0.01)
        assert t - injected_at <= 1.0, "no DTC within 1 s of the injection"
    fault = emulator.fault_memories[address].get(code)
    assert fault is not None and fault.vcds_status == "static"
    assert fault.first_seen_s - injected_at <= 1.0
    emulator.set_sensor_fault(sensor, None)
    t = _drive(emulator, t, 0.5)
    assert emulator.fault_memories[address].get(code).vcds_status == "intermittent"
    assert kwp.handle(bytes([0x14, 0xFF, 0x00]))[0] == 0x54
    _drive(emulator, t, 1.0)
    assert parse_dtc_answer(kwp.handle(bytes([0x18, 0x02, 0xFF, 0x00]))) == []


def test_wheel_stuck_at_zero_while_the_others_move_is_detected_from_the_plant_state() -> None:
    emulator = EcuEmulator(lambda m: None)
    _drive(emulator, 0.0, 1.0, lambda t: replace(_moving(t), wheel_speed_fr_rad_s=0.0))
    assert [f.definition.vag_code for f in emulator.fault_memories[3].entries()] == [285]
    # a fault still present after 0x14 is stored again at its next check, as on a real ECU
    emulator.kwp[3].handle(bytes([0x14, 0xFF, 0x00]))
    _drive(emulator, 1.0, 0.5, lambda t: replace(_moving(t), wheel_speed_fr_rad_s=0.0))
    assert emulator.fault_memories[3].get(285).frequency == 1


def test_engine_speed_implausible_against_the_locked_clutch() -> None:
    emulator = EcuEmulator(lambda m: None)
    emulator.set_sensor_fault("engine_speed", 3000 * RPM)  # reads 3000 rpm, the disc turns at 2000
    _drive(emulator, 0.0, 0.5)
    assert emulator.fault_memories[1].get(16705) is not None
    with pytest.raises(BridgeConfigError, match="unknown sensor 'oil_pressure'"):
        emulator.set_sensor_fault("oil_pressure", 0.0)


def test_a_reading_for_a_given_state_is_that_state_as_the_sensors_read_it() -> None:
    """The bridge's sim-time measuring blocks: the reading belongs to the state it is stamped with,
    not to whatever the bus thread applied last (before the first update_state: all zeros)."""
    from can_bridge import measuring_blocks as mb
    from can_bridge.kwp2000 import parse_group_answer

    emulator = EcuEmulator(lambda m: None)
    state = PlantState(time_s=0.5, engine_speed_rad_s=850 * RPM, engine_running=True, coolant_temp_c=90.0)

    def rpm(answer: bytes) -> float:
        return mb.decode(*parse_group_answer(answer)[1][0])

    assert rpm(emulator.kwp[0x01].read_group(1)) == 0.0  # the bus thread's view: no state yet
    assert rpm(emulator.read_group(0x01, 1, state)) == pytest.approx(850, abs=10)
    emulator.update_state(replace(state, engine_speed_rad_s=3000 * RPM))
    assert rpm(emulator.read_group(0x01, 1, state)) == pytest.approx(850, abs=10)  # not the applied one
    emulator.set_sensor_fault("engine_speed", 0.0)  # the ECU's sensor fails: its reading does too
    assert rpm(emulator.read_group(0x01, 1, state)) == 0.0
