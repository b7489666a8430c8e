"""The ECUs' acceptance filter: the bus hands the bridge only the frames its ECUs act on.

Foreign traffic (issue 16: 2,000-4,000 random frames/s) then costs the bridge, and the embedded
bus server sending to it, nothing; the frames the ECUs need still arrive."""

from __future__ import annotations

import json
import socket
import subprocess
import sys
import time
from pathlib import Path

import can
import pytest

from can_bridge.bus_factory import acceptance_filters
from can_bridge.dbc_codec import DbcCodec
from can_bridge.ecu_emulator import EcuEmulator
from can_bridge.embedded_bus import EmbeddedBusServer
from can_bridge.kernel_cyclic import KernelCyclic
from can_bridge.tp20 import SETUP_ID
from nodes.plant.state import PlantState

CODEC = DbcCodec()
REPO = Path(__file__).resolve().parents[3]
FOREIGN = (0x123, 0x7DF, 0x6F1, 0x000, 0x7FF)  # none is a DBC, TP 2.0 or UDS ID of ours


def _emulator(**kwargs: object) -> EcuEmulator:
    return EcuEmulator(lambda _m: None, **kwargs)  # type: ignore[arg-type]


def test_the_list_holds_every_dbc_frame_and_diagnostic_request_id_and_nothing_else() -> None:
    ids = _emulator().acceptance_ids()
    dbc = {(s.frame_id, bool(s.is_extended_id)) for s in CODEC.specs}
    assert dbc <= ids
    assert {(SETUP_ID, False), (0x740, False), (0x748, False), (0x7E0, False), (0x7E3, False)} <= ids
    assert not {(i, False) for i in FOREIGN} & ids
    # responses are ours to send, not to receive
    assert (0x201, False) not in ids and (0x300, False) not in ids and (0x7E8, False) not in ids


def test_the_embedded_bus_server_filters_for_the_client_that_asked() -> None:
    """The real path: python-can-remote builds each client's server-side bus with its filters."""
    ours = sorted(_emulator().acceptance_ids())
    with EmbeddedBusServer() as server:
        sender = can.Bus(server.url, interface="remote")
        everything = can.Bus(server.url, interface="remote")
        ecu = can.Bus(server.url, interface="remote", can_filters=acceptance_filters(ours))
        try:
            sent = [can.Message(arbitration_id=i, is_extended_id=False, data=b"\x01") for i in FOREIGN]
            sent += [can.Message(arbitration_id=i, is_extended_id=e, data=b"\x02") for i, e in ours]
            for message in sent:
                sender.send(message)

            def drain(bus: can.BusABC, until_id: int) -> list[int]:
                got, deadline = [], time.monotonic() + 30.0
                while time.monotonic() < deadline:
                    message = bus.recv(0.5)
                    if message is not None:
                        got.append(message.arbitration_id)
                        if message.arbitration_id == until_id:
                            break
                return got

            last = ours[-1][0]  # sent last: once it is here, everything before it came or was filtered
            assert drain(everything, last) == [m.arbitration_id for m in sent]  # the foreign frames were on the bus
            assert drain(ecu, last) == [i for i, _ in ours]
        finally:
            for bus in (sender, everything, ecu):
                bus.shutdown()


class _SocketBus:
    """A socketcan stand-in: records filters and socket options (as test_can_kernel_cyclic's)."""

    def __init__(self) -> None:
        self.filters: list[dict] | None = None
        self.tasks: dict[tuple[int, bool], object] = {}
        self.socket = self
        self.options: list[tuple[int, int, int]] = []

    def setsockopt(self, level: int, option: int, value: int) -> None:
        self.options.append((level, option, value))

    def set_filters(self, filters: list[dict] | None) -> None:
        self.filters = filters

    def send_periodic(self, messages: list[can.Message], period: float, **_kw: object) -> object:
        task = _Task()
        self.tasks[(messages[0].arbitration_id, messages[0].is_extended_id)] = task
        return task


class _Task:
    def modify_data(self, _messages: object) -> None:
        pass

    def stop(self) -> None:
        pass


def test_kernel_broadcaster_keeps_to_the_list_while_it_leaves_its_own_ids_out() -> None:
    now = [100.0]
    emulator = _emulator(kernel_cyclic=True, acceptance_filter=True, clock=lambda: now[0])
    kc = emulator.broadcaster
    assert isinstance(kc, KernelCyclic)
    bus = _SocketBus()
    kc.attach(bus)
    emulator.update_state(PlantState(engine_running=True, engine_speed_rad_s=90.0))
    for _ in range(20):  # past every frame's phase offset
        now[0] += 0.011
        kc.poll()
    assert bus.tasks, "the kernel cycles our frames"
    cycled = set(bus.tasks)
    assert bus.filters is not None
    received = {(f["can_id"], f["extended"]) for f in bus.filters}
    assert received == emulator.acceptance_ids() - cycled  # positive filters only: no echo, no foreign frame
    assert (socket.SOL_CAN_RAW, socket.CAN_RAW_JOIN_FILTERS, 1) not in bus.options
    assert (SETUP_ID, False) in received


@pytest.mark.parametrize("receive_all", [False, True])
def test_node_config_names_the_choice(receive_all: bool) -> None:
    from can_bridge.node_config import CanBridgeNodeConfig

    cfg = CanBridgeNodeConfig(receive_all_ids=receive_all)
    cfg.validate()
    assert cfg.receive_all_ids is receive_all


@pytest.mark.parametrize("receive_all", [False, True])
def test_the_standalone_emulator_reads_only_its_ids_unless_told(receive_all: bool, tmp_path: Path) -> None:
    """``python -m can_bridge.ecu_emulator`` opens its bus with the same list as the node: of 200
    foreign frames and one TP 2.0 channel setup it reads the setup alone (``--receive-all-ids``: all)."""
    health = tmp_path / "health.json"
    with EmbeddedBusServer() as server:
        cmd = [sys.executable, "-m", "can_bridge.ecu_emulator", "-i", "remote", "-c", server.url, "--scenario"]
        cmd += ["constant", "--health-file", str(health)] + (["--receive-all-ids"] if receive_all else [])
        emulator = subprocess.Popen(cmd, cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        tester = can.Bus(server.url, interface="remote", can_filters=acceptance_filters([(SETUP_ID + 1, False)]))
        try:
            assert emulator.stdout is not None and emulator.stdout.readline().strip() == "ecu_emulator: ready"
            for i in range(200):
                tester.send(can.Message(arbitration_id=FOREIGN[i % len(FOREIGN)], is_extended_id=False, data=b"\x01"))
            setup = bytes((0x01, 0xC0, 0x00, 0x10, 0x00, 0x03, 0x01))  # engine ECU, tester's RX ID 0x300
            tester.send(can.Message(arbitration_id=SETUP_ID, is_extended_id=False, data=setup))
            answer = tester.recv(30.0)  # the frames before the setup were read (or filtered) by now
            assert answer is not None and answer.arbitration_id == SETUP_ID + 1
        finally:
            tester.shutdown()
            emulator.terminate()
            _out, err = emulator.communicate(timeout=30)
    assert emulator.returncode == 0, err
    received = json.loads(health.read_text(encoding="utf-8"))["received"]
    assert received == (201 if receive_all else 1)
