"""CAN bridge node: plant state -> emulated engine-ECU/ABS stream on the bus; bus -> ROS.

An I/O thread owns the bus (can_bridge.health.BusSupervisor: outages are counted, the bus
reopened with back-off) and runs can_bridge.bridge_io.BridgeIo: the pure EcuEmulator's broadcast
at DBC cycle times and TP 2.0 / KWP2000 and UDS diagnostics, with receive bounded so that no
amount of bus traffic delays a transmission. Received frames are decoded (FrameDecoder) and
handed to a publishing thread (/can/measured, /can/rx with bus timestamps). The ROS thread only
hands over the newest plant state and publishes /diagnostics.
"""

from __future__ import annotations

from nodes.common.interrupts import end_quietly_on_signals

end_quietly_on_signals(__name__)  # first: a Ctrl-C during the imports below ends it quietly too

import json
import math
import sys
import threading
from typing import Any

import can
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from octavia_hil_interfaces.msg import CanFrame, MeasuredVehicleData
from octavia_hil_interfaces.msg import PlantState as PlantStateMsg
from octavia_hil_interfaces.srv import InjectFault
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from can_bridge import measuring_blocks
from can_bridge.bridge_io import BridgeIo, PublishQueue, ReceivedFrame
from can_bridge.bus_factory import acceptance_filters, choose_bus, open_bus
from can_bridge.dbc_codec import frame_key
from can_bridge.decoder import FrameDecoder
from can_bridge.ecu_emulator import EcuEmulator
from can_bridge.errors import CanBridgeError
from can_bridge.health import BusSupervisor, HealthInputs, health_report
from can_bridge.kernel_cyclic import KernelCyclic
from can_bridge.kwp2000 import parse_group_answer
from can_bridge.node_config import CanBridgeNodeConfig
from can_bridge.tx_faults import TxFaultError, make_tx_fault
from nodes.common.convert import dataclass_from_msg, fill_msg, ns_to_stamp, stamp_to_ns
from nodes.common.node_params import NodeParamError
from nodes.common.realtime import RealtimeRequest, apply_realtime
from nodes.hiltest.diag_protocol import block_key, blocks_status_suffix
from nodes.plant.state import PlantState
from nodes.ros.params import declare_and_read
from nodes.ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS
from nodes.ros.ros_main import NodeSpec, run_node


class CanBridgeNode(Node):
    def __init__(self) -> None:
        super().__init__("can_bridge")
        self.cfg = declare_and_read(self, CanBridgeNodeConfig)
        self.cfg.validate()
        self.choice = choose_bus(self.cfg.interface or None, self.cfg.channel or None, self.cfg.bitrate)
        kernel = self.cfg.kernel_cyclic(self.choice.interface)  # refused before any bus is opened
        self.emulator = EcuEmulator(
            lambda message: self.supervisor.send(message),
            listen_only=self.cfg.listen_only,
            max_tx_rate_hz=self.cfg.max_tx_rate_hz,
            kernel_cyclic=kernel,
            receive_own_ids=self.cfg.receive_own_ids,
            acceptance_filter=not self.cfg.receive_all_ids,
            tp20_params=self.cfg.tp20_params(),
        )
        # the ECUs' acceptance list, applied where the bus filters (kernel, embedded bus server)
        filters = None if self.cfg.receive_all_ids else acceptance_filters(self.emulator.acceptance_ids())
        self.supervisor = BusSupervisor(
            lambda: open_bus(self.choice, allow_real_bus=self.cfg.allow_real_bus, can_filters=filters)
        )
        if not self.supervisor.is_up:
            raise CanBridgeError(
                f"cannot open the CAN bus {self.choice.interface} {self.choice.channel}: "
                f"{self.supervisor.counters.last_error}"
            )
        try:
            self._start()
        except BaseException:  # a constructor that raises leaves no open bus behind (nor its thread)
            self.shutdown()
            raise

    def _start(self) -> None:
        if isinstance(self.emulator.broadcaster, KernelCyclic):
            self.supervisor.set_on_open(self.emulator.broadcaster.attach)
        for fault in self.cfg.tx_faults():
            try:
                self.emulator.add_tx_fault(fault)
            except TxFaultError as error:
                raise NodeParamError("tx_faults_json", fault.kind, str(error)) from None
        self.create_service(InjectFault, "~/inject_fault", self._on_inject)
        self._blocks = self.cfg.block_groups()
        for address, group in self._blocks:
            server = self.emulator.kwp.get(address)
            if server is None or group not in server.table.groups:
                known = {f"{a:02X}": sorted(k.table.groups) for a, k in self.emulator.kwp.items()}
                raise NodeParamError("measuring_blocks", f"{address:02X}:{group:03d}", f"a known group ({known})")
        self._blocks_due_s = -math.inf
        diagnostic_ids = {frame_key(i, False) for i in self.emulator.tp20.response_ids()}
        self.decoder = FrameDecoder(self.emulator.codec, diagnostic_ids)
        if self.cfg.gil_switch_interval_ms > 0:
            sys.setswitchinterval(self.cfg.gil_switch_interval_ms * 1e-3)
        if self.cfg.rt_fifo_priority > 0:  # before the bus and publishing threads start: they inherit it
            for note in apply_realtime(
                RealtimeRequest(
                    fifo_priority=self.cfg.rt_fifo_priority,
                    lock_memory=False,
                    freeze_gc=False,
                    gil_switch_interval_s=0.0,
                    cpu_dma_latency_us=-1,
                )
            ):
                self.get_logger().info(note)
        self.measured_pub = self.create_publisher(MeasuredVehicleData, "can/measured", COMMAND_QOS)
        self.rx_pub = self.create_publisher(CanFrame, "can/rx", COMMAND_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", DIAGNOSTICS_QOS)
        steady = Clock(clock_type=ClockType.STEADY_TIME)  # these timers run before /clock does (lockstep)
        self._subscribe_timer = self.create_timer(0.0, self._subscribe_when_spinning, clock=steady)
        self.create_timer(1.0, self._publish_health, clock=steady)
        self._latest_state: PlantState | None = None
        self.publisher = PublishQueue(self._publish_frame, capacity=self.cfg.publish_queue_frames)
        self.io = BridgeIo(
            self.emulator,
            self.decoder,
            self.supervisor,
            lambda: self._latest_state,
            self.publisher.put,
            max_rx_batch=self.cfg.max_rx_batch,
        )
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self.io.run, args=(self._stop,), name="can-io", daemon=True)
        self.publisher.start()
        self._thread.start()
        self.get_logger().info(
            f"CAN on {self.choice.interface} {self.choice.channel} (from {self.choice.source})"
            + (", listen-only" if self.cfg.listen_only else "")
            + (
                ", cyclic frames timed by the kernel (BCM)"
                if isinstance(self.emulator.broadcaster, KernelCyclic)
                else ", cyclic frames paced"
            )
        )

    def _subscribe_when_spinning(self) -> None:
        """plant/state is subscribed from the executor's first callback, not in the constructor: a
        lockstep plant starts stepping once its readers are matched, so it cannot run ahead of a
        bridge that has not spun yet (its measuring blocks follow sim time; states queued beyond
        COMMAND_QOS's 50, which keeps the broadcast at most 0.5 s behind, would be lost)."""
        self._subscribe_timer.cancel()  # once (destroyed with the node, not inside its own callback)
        self.create_subscription(PlantStateMsg, "plant/state", self._on_state, COMMAND_QOS)

    def _on_inject(self, request: InjectFault.Request, response: InjectFault.Response) -> InjectFault.Response:
        """A CAN fault by hand (python -m nodes.ros.inject_fault can_stop Motor_1 --stop-s 12)."""
        faults = self.emulator.tx_faults
        if request.clear:
            response.accepted, response.message = (
                True,
                f"cleared {faults.clear(request.target)} fault(s) on {request.target}",
            )
        else:
            try:
                params = json.loads(request.params_json) if request.params_json.strip() else {}
                if not isinstance(params, dict):
                    raise TxFaultError("params_json must be a JSON object")
                start_s = max(request.start_s, faults.t_s)
                stop_s = request.stop_s if request.stop_s > 0 else None
                fault = make_tx_fault(request.kind, request.target, start_s, stop_s, params, self.emulator.codec)
                self.emulator.add_tx_fault(fault)
                response.accepted = True
                response.message = f"{fault.kind} on {fault.target} from {fault.start_s:.3f} s (sim) {fault.params}"
            except (ValueError, TxFaultError) as error:
                response.accepted, response.message = False, str(error)
        response.active_faults = len(faults)
        self.get_logger().warning(f"inject_fault: {'accepted' if response.accepted else 'refused'}: {response.message}")
        return response

    def _on_state(self, msg: PlantStateMsg) -> None:
        # handed to the I/O thread; the state's time is its stamp (sim time in lockstep): the ECUs'
        # fault debounce runs on it (PlantState.msg has no time_s field)
        state = dataclass_from_msg(PlantState, msg, time_s=stamp_to_ns(msg.header.stamp) * 1e-9)
        self._latest_state = state
        self._publish_fault_memory_if_changed(msg.header.stamp)
        if self._blocks and state.time_s >= self._blocks_due_s:
            self._blocks_due_s = state.time_s + self.cfg.measuring_blocks_period_s
            self._publish_measuring_blocks(state, msg.header.stamp)

    def _publish_measuring_blocks(self, state: PlantState, stamp: Any) -> None:
        """The configured groups as a tester reads them (KWP 21 answer, decoded with its quantisation),
        one status per control unit, ``001.1`` -> value: the ECUs' view of ``state``, stamped with its
        time. Read here, not from the bus thread's latest state: a CI run read 0 rpm at 0.53 s (the
        bus thread had not applied a state yet)."""
        array = DiagnosticArray()
        array.header.stamp = stamp
        for address in sorted({a for a, _ in self._blocks}):
            values = []
            for _, group in (b for b in self._blocks if b[0] == address):
                _, entries = parse_group_answer(self.emulator.read_group(address, group, state))
                for field, entry in enumerate(entries, start=1):
                    value = measuring_blocks.decode(*entry)
                    values.append(KeyValue(key=block_key(group, field), value=f"{value:.6g}"))
            name = f"{self.get_name()}: {blocks_status_suffix(address)}"
            status = DiagnosticStatus(name=name, hardware_id="can_bridge", message=f"{len(values)} values")
            status.values = values
            array.status.append(status)
        self.diag_pub.publish(array)

    # --- fault memory on /diagnostics (nodes/hiltest/diag_protocol.py) --------------------------
    def _fault_memory_signature(self) -> tuple:
        return tuple(
            (a, f.definition.vag_code, f.active, f.frequency)
            for a, m in sorted(self.emulator.fault_memories.items())
            for f in m.entries()
        )

    def _publish_fault_memory_if_changed(self, stamp: Any) -> None:
        """One status per ECU, ``DTC <VAG code>`` -> active / intermittent, published when a DTC is
        stored, changes or is cleared: at plant-state pace, so a check sees it at the sim time it
        happened (the 1 s health timer alone would lag by up to a wall second)."""
        signature = self._fault_memory_signature()
        if signature == getattr(self, "_fault_signature", ()):
            return
        self._fault_signature = signature
        array = DiagnosticArray()
        array.header.stamp = stamp  # the plant state at which the change was seen
        for address, memory in sorted(self.emulator.fault_memories.items()):
            entries = memory.entries()
            status = DiagnosticStatus(
                name=f"{self.get_name()}: {address:02X} fault memory",
                hardware_id="can_bridge",
                message=f"{len(entries)} fault(s) stored",
            )
            status.level = bytes([1 if any(f.active for f in entries) else 0])
            status.values = [
                KeyValue(key=f"DTC {f.definition.vag_code:05d}", value="active" if f.active else "intermittent")
                for f in entries
            ]
            array.status.append(status)
        self.diag_pub.publish(array)

    # --- publishing thread ----------------------------------------------------------------------
    def _publish_frame(self, item: ReceivedFrame) -> None:
        if not self.context.ok():  # SIGINT/SIGTERM: rclpy shut the context down, the node is ending
            return
        message = item.message
        if item.record is not None:
            out = fill_msg(MeasuredVehicleData(), item.record)
            ns_to_stamp(int(message.timestamp * 1e9), out.header.stamp)
            self.measured_pub.publish(out)
        if self.cfg.publish_raw_frames:
            frame = CanFrame(
                channel=self.choice.channel,
                id=message.arbitration_id,
                is_extended_id=message.is_extended_id,
                is_remote_frame=message.is_remote_frame,
                is_error_frame=message.is_error_frame,
                dlc=message.dlc,
                data=bytes(message.data[:8]),
            )
            frame.header.stamp = self.get_clock().now().to_msg()
            ns_to_stamp(int(message.timestamp * 1e9), frame.bus_timestamp)
            self.rx_pub.publish(frame)

    # --- health ------------------------------------------------------------------------------
    def _publish_health(self) -> None:
        report = health_report(
            HealthInputs(
                channel=self.choice.channel,
                broadcast=self.emulator.broadcaster.counters,
                decoder=self.decoder.counters,
                outage=self.supervisor.counters,
                bus_up=self.supervisor.is_up,
                extra={
                    "diagnostic_frames_rx": float(self.io.counters.diagnostic_frames),
                    "rx_frames": float(self.io.counters.rx_frames),
                    "rx_batches_cut": float(self.io.counters.rx_batches_cut),
                    "ros_publish_dropped": float(self.publisher.counters.dropped),
                    "ros_publish_failed": float(self.publisher.counters.failed),
                    "ros_publish_backlog": float(self.publisher.backlog),
                    "own_broadcast_echoes": float(getattr(self.emulator.broadcaster, "own_echoes", 0)),
                    "tp20_setups": float(self.emulator.tp20.counters.setups),
                    "tp20_refused": float(self.emulator.tp20.counters.refused),
                    "tp20_open_channels": float(self.emulator.tp20.open_channels),
                    "tp20_channel_timeouts": float(self.emulator.tp20.counters.channel_timeouts),
                    "tp20_link_failures": float(self.emulator.tp20.counters.link_failures),
                    "tp20_ack_timeouts": float(self.emulator.tp20.counters.ack_timeouts),
                    "diagnostic_frames_sent": float(self.emulator.diagnostic_guard.counters.sent),
                    "tx_faults_scheduled": float(len(self.emulator.tx_faults)),
                    "tx_fault_suppressed_frames": float(sum(self.emulator.tx_faults.suppressed.values())),
                },
            )
        )
        array = DiagnosticArray()
        array.header.stamp = self.get_clock().now().to_msg()
        for item in report:
            status = DiagnosticStatus(name=str(item["name"]), message=str(item["message"]), hardware_id="can_bridge")
            status.level = bytes([int(item["level"])])  # 0 OK, 1 WARN, 2 ERROR
            status.values = [KeyValue(key=str(k), value=str(v)) for k, v in dict(item["values"]).items()]
            array.status.append(status)
        self.diag_pub.publish(array)

    def shutdown(self) -> None:
        """Stop the bus thread, then the publishing thread, then close the bus (each if started)."""
        if hasattr(self, "_thread"):
            self._stop.set()
            self._thread.join(timeout=2.0)
            if self._thread.is_alive():  # it holds the emulator and the bus: say so, it outlives the node
                print("can_bridge: the bus thread did not stop within 2 s", file=sys.stderr, flush=True)
        if hasattr(self, "publisher"):
            if not self.publisher.stop():
                print("can_bridge: the publishing thread did not stop within 2 s", file=sys.stderr, flush=True)
        if hasattr(self, "io"):  # one line a bench or a user can read after the run
            c = self.emulator.broadcaster.counters
            # printed, not logged: after a signal rcl's /rosout publisher is gone with the context
            print(
                "can_bridge: broadcast at exit: "
                + json.dumps(
                    {
                        "tx": c.tx,
                        "long_gaps": c.long_gaps,
                        "max_gap_ms": {k: round(v * 1e3, 3) for k, v in c.max_gap_s.items()},
                        "skipped_cycles": c.skipped_cycles,
                        "rx_frames": self.io.counters.rx_frames,
                        "ros_publish_dropped": self.publisher.counters.dropped,
                    }
                ),
                flush=True,
            )
        try:
            self.supervisor.shutdown()
        except (can.CanError, OSError) as error:  # the bus (server) is already gone: nothing to close
            self.get_logger().warning(f"closing the CAN bus: {error}")


def _exit(node: Any) -> None:
    node.shutdown()


SPEC = NodeSpec("can_bridge", CanBridgeNode, (NodeParamError, CanBridgeError), on_exit=_exit)


def main(args: list[str] | None = None) -> None:
    run_node(SPEC, args)


if __name__ == "__main__":
    main()
