"""The CAN bridge node between ROS and a bus shared by processes (the embedded default)."""

from __future__ import annotations

import math
import time

import can
import pytest

pytestmark = pytest.mark.graph


@pytest.fixture
def embedded_bus():
    from can_bridge.embedded_bus import EmbeddedBusServer

    server = EmbeddedBusServer()
    url = server.start()
    yield url
    server.stop()


@pytest.mark.parametrize("receive_all_ids", [False, True])
def test_plant_state_goes_out_as_dbc_frames_and_bus_frames_come_back_decoded(
    procs, domain_id, embedded_bus, receive_all_ids
):
    from octavia_hil_interfaces.msg import CanFrame, MeasuredVehicleData, PlantState

    from can_bridge.dbc_codec import DbcCodec
    from tests.graph.probe import Probe

    codec = DbcCodec()
    probe = Probe(domain_id)
    bus = can.Bus(embedded_bus, interface="remote")
    try:
        measured = probe.subscribe(MeasuredVehicleData, "/can/measured")
        raw = probe.subscribe(CanFrame, "/can/rx")
        state_pub = probe.publisher(PlantState, "/plant/state")
        procs.node(
            "can_bridge",
            "can_bridge.node",
            {"interface": "remote", "channel": embedded_bus, "receive_all_ids": receive_all_ids},
        )
        state = PlantState(
            engine_speed_rad_s=2000 * math.pi / 30,
            accelerator_pedal=0.4,
            driver_accelerator_pedal=0.4,
            engine_running=True,
            wheel_speed_fl_rad_s=20.0,
            wheel_speed_fr_rad_s=20.5,
            wheel_speed_rl_rad_s=19.5,
            wheel_speed_rr_rad_s=19.8,
            vehicle_speed_m_s=6.2,
            gear_engaged=2,
        )
        seen: dict[str, dict[str, float]] = {}

        def frames_reflect_state() -> bool:
            state_pub.publish(state)
            message = bus.recv(0.02)
            while message is not None:
                spec = codec.spec_for_id(message.arbitration_id, message.is_extended_id)
                if spec is not None:
                    seen[spec.name] = codec.decode(
                        message.arbitration_id, message.is_extended_id, bytes(message.data)
                    ).values
                message = bus.recv(0.0)
            motor = seen.get("Motor_1")
            return motor is not None and abs(motor["Engine_Speed"] - 2000.0) < 1.0 and "Bremse_3" in seen

        probe.wait_for(frames_reflect_state, 60.0, "Motor_1 at 2000 rpm on the bus")
        assert seen["Motor_1"]["Accelerator_Pedal"] == pytest.approx(40.0, abs=0.4)
        wheel_fl_km_h = 20.0 * 0.308 * 3.6
        fl_signal = next(v for k, v in seen["Bremse_3"].items() if "FL" in k.upper() or "VL" in k.upper())
        assert fl_signal == pytest.approx(wheel_fl_km_h, abs=0.02)

        # A frame arriving on the bus (as from a replayed log) is decoded into /can/measured; a foreign
        # frame sent just before it never reaches the bridge (its ECUs' acceptance filter).
        payload = codec.encode("Motor_1", {**seen["Motor_1"], "Engine_Speed": 3100.0})
        injected = can.Message(arbitration_id=0x280, is_extended_id=False, data=payload)
        foreign = can.Message(arbitration_id=0x123, is_extended_id=False, data=b"\x01\x02")
        deadline = time.monotonic() + 30

        def decoded() -> bool:
            if time.monotonic() < deadline:
                bus.send(foreign)
                bus.send(injected)
            return any(abs(m.engine_speed_rpm - 3100.0) < 0.5 for m in measured)

        probe.wait_for(decoded, 40.0, "the injected Motor_1 on /can/measured")
        probe.wait_for(
            lambda: any(f.id == 0x280 and bytes(f.data) == payload for f in raw), 10.0, "the injected frame on /can/rx"
        )
        # in order on the bus and through the bridge's queue: the foreign frame came first or not at all
        assert any(f.id == 0x123 for f in raw) is receive_all_ids, "the acceptance filter (receive_all_ids)"
        got = next(m for m in measured if abs(m.engine_speed_rpm - 3100.0) < 0.5)
        assert got.header.stamp.sec > 0, "stamped with the frame's bus timestamp"
    finally:
        bus.shutdown()
        probe.close()


def test_kernel_cyclic_on_a_bus_without_bcm_exits_2_naming_it(procs, embedded_bus):
    proc = procs.node(
        "can_bridge", "can_bridge.node", {"interface": "remote", "channel": embedded_bus, "cyclic_tx": "kernel"}
    )
    assert proc.wait(timeout=60) == 2
    log = procs.log("can_bridge")
    assert "cyclic_tx" in log and "SocketCAN" in log


@pytest.mark.slow
def test_ctrl_c_to_the_process_group_of_a_running_graph_ends_every_node_with_0_and_no_traceback(procs, tmp_path):
    """As under ``ros2 launch``: every node in one process group; the terminal's Ctrl-C reaches the
    whole group, then the launcher forwards a second SIGINT to each node during its clean-up."""
    import argparse
    import os
    import signal
    import sys

    from nodes.launch.graph_plan import CanChoice
    from nodes.launch.run_hil import available_nodes, write_params

    run_dir = tmp_path / "run"
    (run_dir / "logs").mkdir(parents=True)
    port_file = run_dir / "can_bus.port"
    leader = procs.start(
        "can_bus",
        [
            sys.executable,
            "-m",
            "can_bridge.embedded_bus",
            "--port-file",
            str(port_file),
            "--log",
            str(run_dir / "logs" / "can_remote.log"),
        ],
        process_group=0,
    )
    deadline = time.monotonic() + 120
    while not (port_file.exists() and port_file.read_text().strip()):
        assert leader.poll() is None and time.monotonic() < deadline, procs.log("can_bus")
        time.sleep(0.1)
    url = f"ws://127.0.0.1:{port_file.read_text().strip()}/"
    nodes = available_nodes()
    args = argparse.Namespace(clock_mode="lockstep", scenario="default", set=[], namespace="")
    params = write_params(run_dir, args, nodes, CanChoice("remote", url, embedded=True))
    children = {
        name: procs.start(
            name, [sys.executable, "-m", module, "--ros-args", "--params-file", str(params)], process_group=leader.pid
        )
        for name, module in nodes.items()
    }
    state_csv = run_dir / "data" / "plant_state.csv"
    while not (state_csv.exists() and len(state_csv.read_bytes().splitlines()) > 100):  # the graph runs
        assert time.monotonic() < deadline + 300, "the graph did not start"
        for name, proc in children.items():
            assert proc.poll() is None, f"{name} ended early:\n{procs.log(name)[-2000:]}"
        time.sleep(0.2)
    assert "CAN on remote" in procs.log("can_bridge")
    os.killpg(leader.pid, signal.SIGINT)  # the terminal's Ctrl-C: the whole group
    time.sleep(0.3)
    for proc in children.values():  # the launcher's own SIGINT to each node, mid clean-up
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGINT)
    codes = {name: proc.wait(timeout=90) for name, proc in {"can_bus": leader, **children}.items()}
    assert codes == {name: 0 for name in codes}, "\n".join(
        [str(codes)] + [f"--- {name}:\n{procs.log(name)[-4000:]}" for name, code in codes.items() if code != 0]
    )
    for name in codes:
        assert "Traceback" not in procs.log(name), f"{name}:\n{procs.log(name)[-3000:]}"
    remote_log = run_dir / "logs" / "can_remote.log"
    assert not remote_log.exists() or "Traceback" not in remote_log.read_text(errors="replace")
    assert (run_dir / "summary.json").exists(), "the monitor finished its clean-up: the summary is written"
