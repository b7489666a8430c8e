"""Engine ECU (01) + ABS (03) emulation on one bus: DBC broadcast and TP 2.0/KWP2000 diagnostics.

``EcuEmulator`` is the pure glue the ROS node wraps: feed it PlantStates and received frames,
call ``poll`` regularly. The CLI feeds it from a synthetic trajectory (no ROS), for
multi-process tests and demos: ``python -m can_bridge.ecu_emulator -i remote -c ws://...``.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
import time
from collections.abc import Callable
from types import FrameType

import can

from can_bridge.broadcaster import Broadcaster
from can_bridge.bus_factory import acceptance_filters, add_bus_arguments, choose_bus, open_bus
from can_bridge.dbc_codec import DbcCodec, frame_key
from can_bridge.diag_model import DiagModelParams
from can_bridge.dtc import DtcDefinition, load_default_dtc_tables
from can_bridge.errors import BridgeConfigError, CanBridgeError, SafetyError
from can_bridge.fault_detectors import FaultMonitor, SensorFaults
from can_bridge.fault_memory import FaultMemory
from can_bridge.groups import GroupTable, load_default_tables
from can_bridge.kernel_cyclic import KernelCyclic
from can_bridge.kwp2000 import KwpServer
from can_bridge.params import BridgeParams
from can_bridge.safety import TxGuard
from can_bridge.signals import SignalMapper
from can_bridge.synthetic import SCENARIOS
from can_bridge.tp20 import Frame, Tp20Server, Tp20ServerParams
from can_bridge.tx_faults import TxFault, TxFaultError, TxFaults
from can_bridge.uds_server import UDS_IDS, UdsIsoTpEndpoint, UdsServer
from nodes.plant.params import PlantParams, load_params
from nodes.plant.state import PlantState


class EcuEmulator:
    """Broadcaster + KWP2000 servers for each group table + one TP 2.0 server, sharing one bus.

    ``send`` is the raw bus send; every frame goes through a TxGuard (our IDs only, rate
    limit, listen-only), diagnostic frames first through a second one whose allow-list holds the
    diagnostic IDs only, never a broadcast (DBC) ID. ``clock`` is monotonic seconds.
    Each control unit has a fault memory (``fault_memories``), fed by plausibility checks on
    what its sensors read; ``set_sensor_fault`` is the fault-injection hook.
    """

    def __init__(
        self,
        send: Callable[[can.Message], None],
        clock: Callable[[], float] = time.monotonic,
        codec: DbcCodec | None = None,
        params: BridgeParams | None = None,
        tables: dict[int, GroupTable] | None = None,
        tp20_params: Tp20ServerParams = Tp20ServerParams(),
        listen_only: bool = False,
        max_tx_rate_hz: float = 5000.0,
        lateness_sink: Callable[[str, float], None] | None = None,
        kernel_cyclic: bool = False,
        receive_own_ids: bool = False,
        acceptance_filter: bool = False,
        vehicle: PlantParams | None = None,
        diag_model: DiagModelParams | None = None,
        dtc_tables: dict[int, dict[int, DtcDefinition]] | None = None,
    ) -> None:
        """``kernel_cyclic``: the broadcast is a :class:`KernelCyclic` (SocketCAN BCM; the owner
        attaches it to each bus it opens) instead of the paced :class:`Broadcaster`;
        ``receive_own_ids``: its socket still reads frames on the IDs the kernel sends for us;
        ``acceptance_filter``: the owner opens the bus with :meth:`acceptance_ids` as its filters (the
        kernel broadcaster keeps to them when it leaves its own IDs out)."""
        self.codec = codec or DbcCodec()
        self._clock = clock
        self._state = PlantState()
        self.mapper = SignalMapper(self.codec, params or BridgeParams.load())
        tables = tables if tables is not None else load_default_tables()
        dtc_tables = dtc_tables if dtc_tables is not None else load_default_dtc_tables()
        self.fault_memories = {a: FaultMemory(dtc_tables.get(a, {})) for a in tables}
        self.sensor_faults = SensorFaults()
        self.fault_monitor = FaultMonitor(
            self.fault_memories,
            vehicle or load_params(),
            (diag_model or DiagModelParams.load()).detectors,
            self.sensor_faults,
        )
        self.kwp = {
            address: KwpServer(table, lambda: self._state, self.fault_memories[address])
            for address, table in tables.items()
        }
        broadcast_ids = frozenset(s.frame_id for s in self.codec.specs if not s.is_extended_id)
        self.tp20 = Tp20Server({a: s.handle for a, s in self.kwp.items()}, tp20_params, reserved_ids=broadcast_ids)
        broadcast_keys = {frame_key(s.frame_id, s.is_extended_id) for s in self.codec.specs}
        diagnostic_keys = {frame_key(i, False) for i in self.tp20.response_ids()}
        diagnostic_keys |= {frame_key(UDS_IDS[a][1], False) for a in self.kwp if a in UDS_IDS}
        if diagnostic_keys & broadcast_keys:
            raise BridgeConfigError(
                f"diagnostic transmit IDs overlap the broadcast IDs: "
                f"{sorted(hex(k) for k in diagnostic_keys & broadcast_keys)}"
            )
        self.guard = TxGuard(
            send, broadcast_keys | diagnostic_keys, max_rate_hz=max_tx_rate_hz, listen_only=listen_only, clock=clock
        )
        self.diagnostic_guard = TxGuard(self.guard, diagnostic_keys, max_rate_hz=max_tx_rate_hz, clock=clock)
        self.uds = {
            UDS_IDS[a][0]: UdsIsoTpEndpoint(UdsServer(k), *UDS_IDS[a], send=self._guarded_send, clock=clock)
            for a, k in self.kwp.items()
            if a in UDS_IDS
        }
        # nothing is broadcast before the first update_state: no plant, no frames
        self.broadcaster: Broadcaster | KernelCyclic
        self.tx_faults = TxFaults(self.codec)
        self.received = 0  # frames handed to on_message: what the acceptance filter let through
        if kernel_cyclic:
            self.broadcaster = KernelCyclic(
                self.codec,
                self.guard,
                clock,
                exclude_own_ids=not receive_own_ids,
                accept=self.acceptance_ids() if acceptance_filter else None,
            )
        else:
            self.broadcaster = Broadcaster(self.codec, clock, self.guard, lateness_sink=lateness_sink)
            self.broadcaster.faults = self.tx_faults

    def acceptance_ids(self) -> frozenset[tuple[int, bool]]:
        """(ID, extended) of every frame these ECUs act on: the DBC frames (decoded) and the TP 2.0 and
        UDS request IDs. A real ECU's CAN controller filters to such a list in hardware, so foreign
        traffic never costs it CPU; :func:`acceptance_filters` makes it a python-can filter list."""
        ids = {(s.frame_id, bool(s.is_extended_id)) for s in self.codec.specs}
        ids |= {(i, False) for i in self.tp20.receive_ids()}
        ids |= {(i, False) for i in self.uds}
        return frozenset(ids)

    def update_state(self, state: PlantState) -> None:
        """The newest plant state, as the ECUs' sensors read it (injected sensor faults applied):
        broadcast values, measuring blocks and the plausibility checks come from it."""
        seen = self.sensor_faults.apply(state)
        self._state = seen
        self.fault_monitor.update(seen)
        self.tx_faults.set_time(state.time_s)
        self.broadcaster.update(self.tx_faults.delayed(self.mapper.map(seen)))

    def read_group(self, address: int, group: int, state: PlantState) -> bytes:
        """The KWP ``21 <group>`` answer of the unit at ``address`` for ``state`` as its sensors read
        it: a tester's reading tied to one plant state, whichever state the bus thread has applied."""
        return self.kwp[address].read_group(group, self.sensor_faults.apply(state))

    def add_tx_fault(self, fault: TxFault) -> None:
        """Fault injection on the transmit side (can_bridge/tx_faults.py): validated, then applied from
        the plant sim time ``fault.start_s`` on. The kernel's BCM cycles frames without us: refused there."""
        if isinstance(self.broadcaster, KernelCyclic):
            raise TxFaultError(
                f"{fault.kind}: CAN faults need the paced broadcaster (cyclic_tx:=paced); the kernel's BCM "
                "sends the frames by itself"
            )
        self.tx_faults.add(fault)

    def set_sensor_fault(self, sensor: str, reading: float | None) -> None:
        """Fault injection: ``sensor`` (fault_detectors.SENSORS) reads ``reading`` from the next
        plant state on (0.0 = open circuit); None heals it. The DTC follows within the debounce."""
        self.sensor_faults.set(sensor, reading)

    def on_message(self, message: can.Message) -> None:
        """A received frame: diagnostic requests are answered, the rest is not ours to handle."""
        self.received += 1
        if message.is_extended_id or message.is_error_frame or message.is_remote_frame:
            return
        if self.tp20.listens_to(message.arbitration_id):
            self._send_frames(self.tp20.feed(self._clock(), Frame(message.arbitration_id, bytes(message.data))))
        endpoint = self.uds.get(message.arbitration_id)
        if endpoint is not None:
            endpoint.feed(message)
            endpoint.process()

    def poll(self) -> float:
        """Send due broadcast frames and TP 2.0 retransmissions; returns the next due time."""
        self._send_frames(self.tp20.poll(self._clock()))
        for endpoint in self.uds.values():
            endpoint.process()
        return self.broadcaster.poll()

    def _guarded_send(self, message: can.Message) -> None:
        """Diagnostic frames only (TP 2.0, UDS): the diagnostic allow-list, then the bus guard."""
        if self.tx_faults.bus_off:  # an injected bus-off: a bus-off controller sends nothing
            self.tx_faults.suppressed["diagnostic"] = self.tx_faults.suppressed.get("diagnostic", 0) + 1
            return
        try:
            self.diagnostic_guard(message)
        except SafetyError:
            pass  # not a diagnostic ID: never sent, counted in diagnostic_guard.counters.refused_ids
        except can.CanError:
            pass  # a lost diagnostic frame is recovered by the transport (TP 2.0 ACK / ISO-TP timeout)

    def _send_frames(self, frames: list[Frame]) -> None:
        for frame in frames:
            self._guarded_send(can.Message(arbitration_id=frame.arbitration_id, is_extended_id=False, data=frame.data))

    def health(self) -> dict[str, object]:
        """Counters for diagnostics (see health.py)."""
        return {
            "received": self.received,
            "tx": dict(self.broadcaster.counters.tx),
            "late": dict(self.broadcaster.counters.late),
            "skipped_cycles": dict(self.broadcaster.counters.skipped_cycles),
            "tx_faults": {"scheduled": len(self.tx_faults), "bus_off": self.tx_faults.bus_off},
            "tx_fault_suppressed": dict(self.tx_faults.suppressed),
            "clamped": dict(self.mapper.clamp_counts),
            "tp20": vars(self.tp20.counters).copy(),
            "tp20_open_channels": self.tp20.open_channels,
            "guard": vars(self.guard.counters).copy(),
            "diagnostic_guard": vars(self.diagnostic_guard.counters).copy(),
            "stored_faults": {
                f"{a:02X}": [f"{x.definition.vag_code:05d} {x.vcds_status} x{x.frequency}" for x in m.entries()]
                for a, m in self.fault_memories.items()
            },
        }


def run(
    bus: can.BusABC,
    emulator: EcuEmulator,
    scenario: Callable[[float], PlantState],
    stop: threading.Event,
    state_period_s: float = 0.01,
) -> None:
    """Single-threaded loop: receive until the next frame is due, poll, refresh the state."""
    start = time.monotonic()
    next_state = start
    while not stop.is_set():
        now = time.monotonic()
        if now >= next_state:
            emulator.update_state(scenario(now - start))
            next_state += state_period_s
        next_due = min(emulator.poll(), next_state)
        timeout = max(0.0, next_due - time.monotonic())
        message = bus.recv(timeout)
        while message is not None:
            emulator.on_message(message)
            message = bus.recv(0.0)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m can_bridge.ecu_emulator", description=__doc__.splitlines()[0])
    add_bus_arguments(parser)
    parser.add_argument("--scenario", choices=sorted(SCENARIOS), default="drive")
    parser.add_argument("--duration", type=float, default=0.0, help="seconds to run (0 = until SIGTERM)")
    parser.add_argument("--listen-only", action="store_true")
    parser.add_argument("--allow-real-bus", action="store_true", help="permit a non-virtual interface")
    parser.add_argument("--health-file", default=None, help="write the health counters as JSON at exit")
    parser.add_argument(
        "--receive-all-ids",
        action="store_true",
        help="read every frame on the bus (a bus monitor); default: only the IDs these ECUs act on",
    )
    args = parser.parse_args(argv)
    stop = threading.Event()

    def on_signal(_signum: int, _frame: FrameType | None) -> None:
        stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    bus: can.BusABC | None = None

    def send(message: can.Message) -> None:
        assert bus is not None  # nothing is sent before the first poll, after the bus is open
        bus.send(message)

    emulator = EcuEmulator(send, listen_only=args.listen_only)
    # the ECUs' acceptance list, applied where the bus filters, as the node does (issue 16)
    filters = None if args.receive_all_ids else acceptance_filters(emulator.acceptance_ids())
    try:
        bus = open_bus(
            choose_bus(args.interface, args.channel, args.bitrate),
            allow_real_bus=args.allow_real_bus,
            can_filters=filters,
        )
    except CanBridgeError as exc:
        print(f"ecu_emulator: {exc}", file=sys.stderr)
        raise SystemExit(2) from exc
    if args.duration > 0:
        timer = threading.Timer(args.duration, stop.set)
        timer.daemon = True
        timer.start()
    with bus:
        print("ecu_emulator: ready", flush=True)
        run(bus, emulator, SCENARIOS[args.scenario], stop)
        if args.health_file:
            with open(args.health_file, "w", encoding="utf-8") as f:
                json.dump(emulator.health(), f, indent=1)


if __name__ == "__main__":
    main()
