"""Cyclic broadcast by the kernel: SocketCAN's broadcast manager (BCM) sends every DBC frame at its
cycle time from a kernel timer, so the cycle no longer depends on when Python gets the CPU.

python-can's socketcan ``send_periodic`` is a BCM TX_SETUP. A frame with an alive counter is set up
as the sequence of its 16 payloads (counters 0..15), which the kernel cycles through; new values
replace the whole sequence with ``modify_data`` (a TX_SETUP that keeps the timer and the kernel's
position in the sequence, so the counter stays continuous). Only changed payloads cost a syscall.

Same interface as :class:`~can_bridge.broadcaster.Broadcaster` where the emulator uses it
(``update``, ``poll``, ``counters``), plus ``attach``: the tasks belong to one bus object and are
set up again on the bus the supervisor reopens after an outage. Frames start at their first
``update`` after ``attach``, staggered by the same phase offsets as the paced broadcaster.
``counters.tx`` counts cycles the kernel was scheduled to send (it sends them; user space does
not see each one), ``late`` stays 0: kernel timer lateness is not visible from here.

Unlike a frame our raw socket sends, a BCM frame comes back to that raw socket like any other
node's frame. ``own_echo_filter`` builds the raw-socket filter that keeps the IDs we broadcast out
(CAN_RAW_JOIN_FILTERS with one inverted filter per ID), so the bridge does not decode itself; a
replayed log is still decoded in full while nothing is broadcast (no plant state yet).
"""
from __future__ import annotations

import socket
import struct
import time
from typing import Any, Callable, Iterable, Protocol, Sequence

import can

from can_bridge.broadcaster import BroadcastCounters, phase_offsets_s
from can_bridge.dbc_codec import DbcCodec, FrameSpec
from can_bridge.errors import EncodeError
from can_bridge.safety import TxGuard
from can_bridge.signals import FrameValues


CAN_EFF_FLAG, CAN_RTR_FLAG, CAN_INV_FILTER = 0x80000000, 0x40000000, 0x20000000
CAN_SFF_MASK, CAN_EFF_MASK = 0x7FF, 0x1FFFFFFF
SOL_CAN_RAW, CAN_RAW_FILTER, CAN_RAW_JOIN_FILTERS = 101, 1, 6
PASS_ALL_FILTER = struct.pack("=II", 0, 0)      # can_id 0, mask 0: every frame (the raw socket's default)


def own_echo_filter(ids: Iterable[tuple[int, bool]]) -> bytes:
    """Packed ``struct can_filter`` array: every frame except data frames with these (ID, extended) keys."""
    filters = []
    for arbitration_id, extended in sorted(set(ids)):
        if extended:
            can_id, mask = arbitration_id | CAN_EFF_FLAG, CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_EFF_MASK
        else:
            can_id, mask = arbitration_id, CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_SFF_MASK
        filters.append(struct.pack("=II", can_id | CAN_INV_FILTER, mask))
    return b"".join(filters) or PASS_ALL_FILTER


def apply_own_echo_filter(sock: socket.socket, ids: Iterable[tuple[int, bool]]) -> None:
    """Install ``own_echo_filter`` on a SocketCAN raw socket (all filters must match: JOIN_FILTERS)."""
    sock.setsockopt(SOL_CAN_RAW, CAN_RAW_JOIN_FILTERS, 1)
    sock.setsockopt(SOL_CAN_RAW, CAN_RAW_FILTER, own_echo_filter(ids))


class CyclicTask(Protocol):
    def modify_data(self, messages: Sequence[can.Message]) -> None: ...
    def stop(self) -> None: ...


class _Entry:
    __slots__ = ("spec", "offset_s", "payloads", "task", "started_s")

    def __init__(self, spec: FrameSpec, offset_s: float) -> None:
        self.spec = spec
        self.offset_s = offset_s
        self.payloads: list[bytes] | None = None
        self.task: CyclicTask | None = None
        self.started_s: float | None = None


class KernelCyclic:
    """Kernel-timed cyclic transmission of the DBC frames on a bus with ``send_periodic`` (socketcan)."""

    def __init__(self, codec: DbcCodec, guard: TxGuard, clock: Callable[[], float] = time.monotonic,
                 specs: Sequence[FrameSpec] | None = None,
                 on_broadcast_ids: Callable[[Any, set[tuple[int, bool]]], None] | None = None) -> None:
        """``on_broadcast_ids(bus, ids)`` is told the set of IDs the kernel sends on ``bus`` whenever
        it grows (the node installs ``apply_own_echo_filter`` with it)."""
        self._codec = codec
        self._guard = guard
        self._clock = clock
        self._on_broadcast_ids = on_broadcast_ids
        chosen = list(specs if specs is not None else codec.specs)
        self._entries = {s.name: _Entry(s, off) for s, off in zip(chosen, phase_offsets_s(chosen))}
        self._bus: Any = None
        self._attached_s = 0.0
        self._counters = BroadcastCounters()
        self._settled_tx: dict[str, int] = {}

    @property
    def counters(self) -> BroadcastCounters:
        """Counters with ``tx`` up to now (see the module docstring)."""
        self._counters.tx = self.tx_counts()
        return self._counters

    @property
    def broadcast_ids(self) -> set[tuple[int, bool]]:
        """(ID, extended) of the frames the kernel is sending on the attached bus."""
        return {(e.spec.frame_id, e.spec.is_extended_id) for e in self._entries.values() if e.task is not None}

    def attach(self, bus: Any) -> None:
        """Use ``bus`` from now on (a fresh one after an outage: its predecessor's tasks died with it)."""
        self._settled_tx = self.tx_counts()
        for entry in self._entries.values():
            if entry.task is not None:
                self._guard.release_cyclic(entry.spec.cycle_time_s)
            entry.task, entry.started_s = None, None
        self._bus = bus
        self._attached_s = self._clock()
        self.poll()

    def detach(self) -> None:
        """The bus is gone (outage): stop counting; ``attach`` sets the tasks up again."""
        self.attach(None)

    def update(self, values: FrameValues) -> None:
        """New physical values; the payloads of changed frames are handed to the kernel."""
        for name, frame_values in values.items():
            entry = self._entries.get(name)
            if entry is None:
                continue
            try:
                payloads = self._codec.encode_sequence(name, frame_values)
            except EncodeError:
                self._counters.encode_errors[name] = self._counters.encode_errors.get(name, 0) + 1
                continue
            if payloads == entry.payloads:
                continue
            entry.payloads = payloads
            if entry.task is not None:
                self._call(entry, lambda e=entry: e.task.modify_data(self._messages(e)))
        self.poll()

    def poll(self) -> float:
        """Start the tasks whose phase offset has come; returns when the next one is due."""
        if self._bus is None:
            return self._clock() + 1.0
        now = self._clock()
        next_due = now + 1.0
        starting = []
        for entry in self._entries.values():
            if entry.task is not None or entry.payloads is None:
                continue
            due = self._attached_s + entry.offset_s
            if now < due:
                next_due = min(next_due, due)
            elif self._guard.reserve_cyclic(self._messages(entry)[0], entry.spec.cycle_time_s):
                starting.append(entry)
            else:
                entry.payloads = None    # refused (listen-only, rate budget): asked again on the next update
        if not starting:
            return next_due
        if self._on_broadcast_ids is not None:    # the echo filter goes in before the first frame
            ids = self.broadcast_ids | {(e.spec.frame_id, e.spec.is_extended_id) for e in starting}
            self._on_broadcast_ids(self._bus, ids)
        for entry in starting:
            if not self._call(entry, lambda e=entry: self._start(e, self._messages(e))):
                self._guard.release_cyclic(entry.spec.cycle_time_s)
                entry.payloads = None    # tried again with the next update, not on every poll
        return next_due

    def _start(self, entry: _Entry, messages: list[can.Message]) -> None:
        entry.task = self._bus.send_periodic(messages, entry.spec.cycle_time_s, store_task=True)
        entry.started_s = self._clock()

    def _call(self, entry: _Entry, action: Callable[[], None]) -> bool:
        try:
            action()
            return True
        except (can.CanError, OSError, ValueError):
            name = entry.spec.name
            self._counters.send_errors[name] = self._counters.send_errors.get(name, 0) + 1
            return False

    def _messages(self, entry: _Entry) -> list[can.Message]:
        spec = entry.spec
        return [can.Message(arbitration_id=spec.frame_id, is_extended_id=spec.is_extended_id, data=p)
                for p in entry.payloads or ()]

    def tx_counts(self) -> dict[str, int]:
        """Cycles the kernel was scheduled to send so far, per frame (settled plus running tasks)."""
        now = self._clock()
        counts = dict(self._settled_tx)
        for name, entry in self._entries.items():
            if entry.started_s is not None:
                counts[name] = counts.get(name, 0) + 1 + int((now - entry.started_s) / entry.spec.cycle_time_s)
        return counts
