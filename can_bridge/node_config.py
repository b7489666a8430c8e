"""The CAN bridge node's parameters and their rules: pure (no rclpy), so they test without ROS."""

from __future__ import annotations

import json
from dataclasses import dataclass, replace

from can_bridge.tp20 import Tp20ServerParams
from can_bridge.tx_faults import TxFault, TxFaultError
from nodes.common.node_params import NodeParamError


@dataclass(frozen=True)
class CanBridgeNodeConfig:
    interface: str = ""  # "" = python-can conventions: env, can.ini, vcan0, embedded default
    channel: str = ""
    bitrate: int = 500000
    listen_only: bool = False
    allow_real_bus: bool = False  # never transmit on a car's bus unless asked explicitly
    max_tx_rate_hz: float = 5000.0
    publish_raw_frames: bool = True
    # "kernel": SocketCAN's broadcast manager times the cyclic frames (socketcan only); "paced": our
    # Python loop does (any bus); "auto": kernel on socketcan, paced elsewhere.
    cyclic_tx: str = "auto"
    # with kernel cyclic sending, the IDs the kernel sends for us are filtered out of our receive socket
    # (their echoes cost more Python time than a slow host has); true: read them (a second sender on
    # them, e.g. a log replayed over the live stream, is then decoded)
    receive_own_ids: bool = False
    # false: the bus hands the bridge only what its ECUs act on (DBC frames, TP 2.0 and UDS requests), as a
    # real ECU's acceptance filter does, so foreign traffic costs it no CPU; true: every frame on the bus,
    # published on can/rx (a bus monitor)
    receive_all_ids: bool = False
    # CPython hands the GIL over every 5 ms by default: the bus thread, waking for a frame that is
    # due, could wait that long behind the publishing thread. 0 leaves the interpreter's default.
    gil_switch_interval_ms: float = 0.5
    max_rx_batch: int = 256  # frames received per cycle at most (the rest wait their turn)
    publish_queue_frames: int = 20000  # received frames waiting for ROS; beyond that dropped, counted
    # SCHED_FIFO for the bridge's threads (0 = SCHED_OTHER): on a busy host a SCHED_OTHER bus thread waits
    # its turn behind every runnable task; keep it below the controllers' 40-50 (it must not compete with the loop)
    rt_fifo_priority: int = 0
    # HIL CAN faults (can_bridge/tx_faults.py) as a JSON list of {kind, target, start_s, stop_s, params},
    # times in plant sim seconds; more at run time through the ~/inject_fault service
    tx_faults_json: str = ""
    # measuring blocks on /diagnostics for HIL checks (nodes/hiltest/diag_protocol.py): "01:001,03:001"
    # as ADDRESS:GROUP (hex address, decimal group), read as a tester reads them, every period of sim time
    measuring_blocks: str = ""
    measuring_blocks_period_s: float = 0.25
    # TP 2.0 T1 of the emulated ECUs: how long a tester has to ACK an answer before it is sent again
    # (3 times, then the channel is closed); 0.1 s as the ECUs announce it, longer for a slow tester
    tp20_ack_timeout_s: float = 0.1

    def block_groups(self) -> list[tuple[int, int]]:
        out = []
        for item in filter(None, (part.strip() for part in self.measuring_blocks.split(","))):
            address, sep, group = item.partition(":")
            try:
                if not sep:
                    raise ValueError
                out.append((int(address, 16), int(group, 10)))
            except ValueError:
                raise NodeParamError(
                    "measuring_blocks", self.measuring_blocks, "ADDR:GROUP,... e.g. 01:001,03:002"
                ) from None
        return out

    def tx_faults(self) -> list[TxFault]:
        if not self.tx_faults_json.strip():
            return []
        try:
            raw = json.loads(self.tx_faults_json)
            if not isinstance(raw, list):
                raise TxFaultError("a JSON list of faults expected")
            return [TxFault.from_dict(item if isinstance(item, dict) else {}) for item in raw]
        except (ValueError, TxFaultError) as error:
            raise NodeParamError("tx_faults_json", self.tx_faults_json[:200], str(error)) from None

    def validate(self) -> None:
        if bool(self.interface) != bool(self.channel):
            raise NodeParamError("interface/channel", (self.interface, self.channel), "both set or both empty")
        if not 10_000 <= self.bitrate <= 1_000_000:
            raise NodeParamError("bitrate", self.bitrate, "10000..1000000")
        if not 1.0 <= self.max_tx_rate_hz <= 20_000.0:
            raise NodeParamError("max_tx_rate_hz", self.max_tx_rate_hz, "1..20000")
        if self.cyclic_tx not in ("auto", "kernel", "paced"):
            raise NodeParamError("cyclic_tx", self.cyclic_tx, "'auto', 'kernel' or 'paced'")
        if not 0.0 <= self.gil_switch_interval_ms <= 5.0:
            raise NodeParamError("gil_switch_interval_ms", self.gil_switch_interval_ms, "0..5 (0 = default)")
        if not 1 <= self.max_rx_batch <= 100_000:
            raise NodeParamError("max_rx_batch", self.max_rx_batch, "1..100000")
        if not 0 <= self.rt_fifo_priority <= 39:
            raise NodeParamError(
                "rt_fifo_priority", self.rt_fifo_priority, "0..39 (0 = SCHED_OTHER; below the controllers' 40)"
            )
        if not 1 <= self.publish_queue_frames <= 1_000_000:
            raise NodeParamError("publish_queue_frames", self.publish_queue_frames, "1..1000000")
        self.tx_faults()
        self.block_groups()
        if not 0.01 <= self.measuring_blocks_period_s <= 60.0:
            raise NodeParamError("measuring_blocks_period_s", self.measuring_blocks_period_s, "0.01..60 s")
        if not 0.01 <= self.tp20_ack_timeout_s <= 6.3:
            raise NodeParamError("tp20_ack_timeout_s", self.tp20_ack_timeout_s, "0.01..6.3 s (TP 2.0 timing bytes)")

    def tp20_params(self) -> Tp20ServerParams:
        return Tp20ServerParams(timing=replace(Tp20ServerParams().timing, ack_timeout_s=self.tp20_ack_timeout_s))

    def kernel_cyclic(self, interface: str) -> bool:
        if self.cyclic_tx == "kernel" and interface != "socketcan":
            raise NodeParamError(
                "cyclic_tx",
                self.cyclic_tx,
                f"'paced' or 'auto' on interface {interface!r} (the kernel's broadcast manager is SocketCAN's)",
            )
        return self.cyclic_tx == "kernel" or (self.cyclic_tx == "auto" and interface == "socketcan")
