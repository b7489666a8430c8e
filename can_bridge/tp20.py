"""ECU side of VW TP 2.0: channel setup on 0x200, parameters, keep-alive, disconnect, timeouts.

A pure state machine for several control units on one bus and several tester channels at
once: ``feed(now, frame)`` and ``poll(now)`` return the frames to transmit. Application
messages are handed to one handler per address (the KWP2000 server).
Facts: shared/reference/can_vw_pq.md. Setup request on 0x200:
``dest C0 rxLo rxV|hi txLo txV|hi 01`` (IDs from the ECU's view, V = 1: invalid, ECU chooses);
answer on 0x200+dest: ``00 D0 txLo txHi rxLo rxHi 01`` (D6-D8 = refused).
Channel IDs: the ECU transmits only on IDs of its own diagnostic range, 0x300-0x31F by default
(the capture's ECU answers on 0x300, and testers count up from there for further channels; no
PQ broadcast message lives there: neither our DBC's nor the real cars' of shared/data/real_can,
whose IDs nearest are 0x288 and 0x320). A setup asking the ECU to transmit on any other ID, a
broadcast ID such as Motor_1's 0x280 above all, is refused with D8; the ECU picks its receive ID
from 0x740 + 4 x (address - 1) onwards. ``reserved_ids`` (the broadcast IDs) must not overlap
either range: the diagnostic side never sends on a broadcast ID.
A channel the tester leaves silent beyond ``channel_timeout_s`` (no A3 keep-alive) is closed with
an A8 disconnect, as is one whose message failed after T1 x retries.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import NamedTuple

from can_bridge.errors import BridgeConfigError
from can_bridge.tp20_link import Tp20Link, Tp20Timing, parse_parameters

SETUP_ID = 0x200
OPCODE_SETUP = 0xC0
OPCODE_SETUP_OK = 0xD0
OPCODE_REFUSED_APPLICATION = 0xD6  # ~ "D6-D8 = refused": the exact meanings are not in the facts
OPCODE_REFUSED_NO_RESOURCES = 0xD7
OPCODE_REFUSED_ID = 0xD8  # ours, within D6-D8: the requested transmit ID is not ours to use
APPLICATION_KWP = 0x01
OP_PARAMS_REQUEST = 0xA0
OP_PARAMS_RESPONSE = 0xA1
OP_KEEP_ALIVE = 0xA3
OP_BREAK = 0xA4
OP_DISCONNECT = 0xA8


class Frame(NamedTuple):
    """An 11-bit CAN frame as the protocol layers see it."""

    arbitration_id: int
    data: bytes


def encode_id_pair(can_id: int | None) -> bytes:
    """Two setup bytes for an 11-bit ID (None -> the invalid flag)."""
    if can_id is None:
        return bytes((0x00, 0x10))
    return bytes((can_id & 0xFF, (can_id >> 8) & 0x07))


def decode_id_pair(low: int, high: int) -> int | None:
    """The ID of two setup bytes, None when the validity nibble says invalid."""
    return None if high & 0x10 else ((high & 0x07) << 8) | low


@dataclass(frozen=True)
class Tp20ServerParams:
    """ECU-side settings; each address owns a range of receive IDs and transmit IDs.

    ``channel_timeout_s``: a channel with no frame from the tester for this long is closed
    (testers send A3 keep-alives, VCDS about once per second).
    """

    timing: Tp20Timing = field(default_factory=lambda: Tp20Timing(15, 0.1, 0.005, 3))
    channels_per_address: int = 4
    rx_id_base: int = 0x740
    tx_id_base: int = 0x300
    tx_id_count: int = 0x20
    channel_timeout_s: float = 5.0

    def __post_init__(self) -> None:
        if not 1 <= self.channels_per_address <= 8:
            raise BridgeConfigError(f"channels_per_address={self.channels_per_address} outside [1, 8]")
        if not 1 <= self.tx_id_count <= 0x100 or not 0 <= self.tx_id_base <= 0x7FF - self.tx_id_count:
            raise BridgeConfigError(
                f"tx_id_base=0x{self.tx_id_base:X}, tx_id_count={self.tx_id_count}: "
                "the range must lie inside the 11-bit IDs and hold 1..256 IDs"
            )

    @property
    def tx_ids(self) -> range:
        """The ECU's own transmit range: the only IDs a channel may be set up to transmit on."""
        return range(self.tx_id_base, self.tx_id_base + self.tx_id_count)
        if not 0.05 <= self.channel_timeout_s <= 60.0:
            raise BridgeConfigError(f"channel_timeout_s={self.channel_timeout_s} outside [0.05, 60]")


@dataclass
class ServerCounters:
    setups: int = 0
    refused: int = 0
    disconnects: int = 0
    channel_timeouts: int = 0
    link_failures: int = 0
    ack_timeouts: int = 0  # an answer's frames sent again: the tester's ACK was later than T1
    ignored_frames: int = 0
    refused_ids: int = 0


@dataclass
class _Channel:
    address: int
    rx_id: int
    tx_id: int
    link: Tp20Link
    last_rx_s: float
    handler: Callable[[bytes], bytes | None]


class Tp20Server:
    """TP 2.0 for the control units in ``handlers`` (address -> request handler)."""

    def __init__(
        self,
        handlers: dict[int, Callable[[bytes], bytes | None]],
        params: Tp20ServerParams = Tp20ServerParams(),
        reserved_ids: frozenset[int] = frozenset(),
    ) -> None:
        self._handlers = dict(handlers)
        self._params = params
        self._rx_ids = frozenset(
            params.rx_id_base + (a - 1) * params.channels_per_address + k
            for a in self._handlers
            for k in range(params.channels_per_address)
        )
        clash = sorted((set(params.tx_ids) | self._rx_ids | {SETUP_ID + a for a in self._handlers}) & set(reserved_ids))
        if clash:
            raise BridgeConfigError(
                f"TP 2.0 IDs {[hex(i) for i in clash]} are reserved (broadcast IDs): move tx_id_base / rx_id_base"
            )
        self._channels: dict[int, _Channel] = {}  # by ECU receive ID
        self.counters = ServerCounters()

    @property
    def open_channels(self) -> int:
        return len(self._channels)

    def channel_ids(self) -> list[tuple[int, int, int]]:
        """(address, ECU rx ID, ECU tx ID) of every open channel."""
        return [(c.address, c.rx_id, c.tx_id) for c in self._channels.values()]

    def response_ids(self) -> set[int]:
        """Every ID this server may transmit on (for the safety allow-list)."""
        return {SETUP_ID + a for a in self._handlers} | set(self._params.tx_ids)

    def receive_ids(self) -> frozenset[int]:
        """Every ID a tester may send to this server on: the setup ID and each address's channel range."""
        return self._rx_ids | {SETUP_ID}

    def listens_to(self, arbitration_id: int) -> bool:
        return arbitration_id == SETUP_ID or arbitration_id in self._channels

    def feed(self, now_s: float, frame: Frame) -> list[Frame]:
        """Handle one received frame; returns the frames to transmit."""
        if frame.arbitration_id == SETUP_ID:
            return self._setup(now_s, frame.data)
        channel = self._channels.get(frame.arbitration_id)
        if channel is None or not frame.data:
            self.counters.ignored_frames += 1
            return []
        channel.last_rx_s = now_s
        first = frame.data[0]
        out: list[bytes] = []
        if first == OP_PARAMS_REQUEST:
            try:
                block_size, _t1, _t3 = parse_parameters(frame.data)
            except ValueError:
                self.counters.ignored_frames += 1
                return []
            channel.link.peer_block_size = block_size
            out.append(self._params.timing.parameter_bytes(OP_PARAMS_RESPONSE))
        elif first == OP_KEEP_ALIVE:
            out.append(self._params.timing.parameter_bytes(OP_PARAMS_RESPONSE))
        elif first == OP_BREAK:
            channel.link.reset()
        elif first == OP_DISCONNECT:
            self.counters.disconnects += 1
            del self._channels[channel.rx_id]
            return [Frame(channel.tx_id, bytes((OP_DISCONNECT,)))]
        elif first >> 4 in (0x0, 0x1, 0x2, 0x3, 0x9, 0xB):
            out += channel.link.on_frame(frame.data, now_s)
            while channel.link.received:
                answer = channel.handler(channel.link.received.popleft())
                if answer is not None:  # None: the service asked for no response
                    out += channel.link.send_message(answer, now_s)
        else:
            self.counters.ignored_frames += 1
        return [Frame(channel.tx_id, data) for data in out]

    def poll(self, now_s: float) -> list[Frame]:
        """Retransmissions and timeouts due at ``now_s``."""
        frames: list[Frame] = []
        for channel in list(self._channels.values()):
            if now_s - channel.last_rx_s > self._params.channel_timeout_s:
                self.counters.channel_timeouts += 1
                del self._channels[channel.rx_id]
                frames.append(Frame(channel.tx_id, bytes((OP_DISCONNECT,))))
                continue
            failed_before = channel.link.counters.failed_messages
            late_before = channel.link.counters.ack_timeouts
            frames += [Frame(channel.tx_id, d) for d in channel.link.poll(now_s)]
            self.counters.ack_timeouts += channel.link.counters.ack_timeouts - late_before
            if channel.link.counters.failed_messages > failed_before:
                self.counters.link_failures += 1
                del self._channels[channel.rx_id]
                frames.append(Frame(channel.tx_id, bytes((OP_DISCONNECT,))))
        return frames

    def _setup(self, now_s: float, data: bytes) -> list[Frame]:
        if len(data) != 7 or data[1] != OPCODE_SETUP or data[0] not in self._handlers:
            self.counters.ignored_frames += 1
            return []
        address = data[0]
        answer_id = SETUP_ID + address
        if data[6] != APPLICATION_KWP:
            self.counters.refused += 1
            return [Frame(answer_id, bytes((0x00, OPCODE_REFUSED_APPLICATION, 0, 0, 0, 0, data[6])))]
        requested_tx = decode_id_pair(data[4], data[5])
        if requested_tx is not None and requested_tx not in self._params.tx_ids:
            self.counters.refused += 1
            self.counters.refused_ids += 1
            return [Frame(answer_id, bytes((0x00, OPCODE_REFUSED_ID, 0, 0, 0, 0, APPLICATION_KWP)))]
        if requested_tx is not None and any(
            c.tx_id == requested_tx and c.address != address for c in self._channels.values()
        ):
            self.counters.refused += 1
            return [Frame(answer_id, bytes((0x00, OPCODE_REFUSED_NO_RESOURCES, 0, 0, 0, 0, APPLICATION_KWP)))]
        # A tester re-using its receive ID replaces its old (abandoned) channel, before the receive ID
        # is chosen: the replacement gets the same one, so a tester that retried its setup and then
        # took the late answer to the first attempt still talks to the open channel.
        for old in [c for c in self._channels.values() if c.tx_id == requested_tx and c.address == address]:
            del self._channels[old.rx_id]
        rx_id = self._free_rx_id(address)
        tx_id = requested_tx if requested_tx is not None else self._free_tx_id()
        if rx_id is None or tx_id is None:
            self.counters.refused += 1
            return [Frame(answer_id, bytes((0x00, OPCODE_REFUSED_NO_RESOURCES, 0, 0, 0, 0, APPLICATION_KWP)))]
        self._channels[rx_id] = _Channel(
            address, rx_id, tx_id, Tp20Link(local=self._params.timing), now_s, self._handlers[address]
        )
        self.counters.setups += 1
        answer = (
            bytes((0x00, OPCODE_SETUP_OK)) + encode_id_pair(tx_id) + encode_id_pair(rx_id) + bytes((APPLICATION_KWP,))
        )
        return [Frame(answer_id, answer)]

    def _free_rx_id(self, address: int) -> int | None:
        base = self._params.rx_id_base + (address - 1) * self._params.channels_per_address
        for can_id in range(base, base + self._params.channels_per_address):
            if can_id not in self._channels:
                return can_id
        return None

    def _free_tx_id(self) -> int | None:
        used = {c.tx_id for c in self._channels.values()}
        for can_id in self._params.tx_ids:
            if can_id not in used:
                return can_id
        return None
