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
node's frame. ``is_own_echo`` tells them apart by content and time: a frame with one of our IDs
whose payload the kernel was cycling at the frame's (kernel receive) timestamp is ours and is not
decoded; another node's frame on the same ID (a replayed log, a tester) carries other data and is.
The history of superseded payloads is kept for ``echo_window_s`` (a reader lagging longer than
that would decode its own old frames) and at most ``ECHO_HISTORY_MAX`` payloads per frame.

Reading every echo costs Python time a slow host does not have: in a QEMU TCG guest the bridge read
7.7 k of the kernel's 17.8 k frames and answered TP 2.0 requests seconds late. So, as a real ECU's
acceptance filter does, the IDs the kernel is cycling for us are excluded from the raw socket in the
kernel (inverted filters joined with CAN_RAW_JOIN_FILTERS), each from the moment its task starts:
until then a frame on that ID (a replayed log) is still received and decoded. A foreign frame on an
ID we are sending is then not seen (``exclude_own_ids=False`` reads them all again, e.g. to decode
a log replayed over the live stream); where the filter cannot be set, ``is_own_echo`` still sorts.
"""

from __future__ import annotations

import socket
import time
from collections.abc import Callable, Sequence
from typing import Any, Protocol

import can

from can_bridge.broadcaster import BroadcastCounters, phase_offsets_s
from can_bridge.bus_factory import acceptance_filters
from can_bridge.dbc_codec import DbcCodec, FrameSpec, frame_key
from can_bridge.errors import EncodeError
from can_bridge.safety import TxGuard
from can_bridge.signals import FrameValues

CAN_INV_FILTER = 0x20000000  # linux/can.h: the filter matches frames that do NOT match id/mask
ECHO_HISTORY_MAX = 8192  # superseded payloads remembered per frame (~5 s of 100 Hz updates)
ECHO_SLACK_S = 0.05  # a frame stamped this long after its payload was replaced is still ours


class CyclicTask(Protocol):
    def modify_data(self, messages: Sequence[can.Message]) -> None: ...
    def stop(self) -> None: ...


class _Entry:
    __slots__ = ("spec", "offset_s", "payloads", "task", "started_s", "superseded", "values")

    def __init__(self, spec: FrameSpec, offset_s: float) -> None:
        self.spec = spec
        self.offset_s = offset_s
        self.payloads: list[bytes] | None = None
        self.superseded: dict[bytes, float] = {}  # payload -> wall time it stopped being sent (oldest first)
        self.task: CyclicTask | None = None
        self.started_s: float | None = None
        self.values: dict[str, float] | None = None  # the physical values the payloads encode


class KernelCyclic:
    """Kernel-timed cyclic transmission of the DBC frames on a bus with ``send_periodic`` (socketcan)."""

    def __init__(
        self,
        codec: DbcCodec,
        guard: TxGuard,
        clock: Callable[[], float] = time.monotonic,
        specs: Sequence[FrameSpec] | None = None,
        wall_clock: Callable[[], float] = time.time,
        echo_window_s: float = 5.0,
        exclude_own_ids: bool = True,
        accept: frozenset[tuple[int, bool]] | None = None,
    ) -> None:
        """``wall_clock`` is the clock of received frames' timestamps (SocketCAN: wall time).
        ``exclude_own_ids``: leave the IDs we cycle out of the receive socket (see the module docstring).
        ``accept``: the (ID, extended) the socket receives at all (the ECUs' acceptance list, set when
        the bus was opened); the IDs we cycle then leave that list, and no inverted filter is needed."""
        self._exclude_own_ids = exclude_own_ids
        self._accept = accept
        self._codec = codec
        self._guard = guard
        self._clock = clock
        self._wall_clock = wall_clock
        self._echo_window_s = echo_window_s
        chosen = list(specs if specs is not None else codec.specs)
        self._entries = {s.name: _Entry(s, off) for s, off in zip(chosen, phase_offsets_s(chosen))}
        self._by_key = {frame_key(e.spec.frame_id, e.spec.is_extended_id): e for e in self._entries.values()}
        self.own_echoes = 0
        self._bus: Any = None
        self._attached_s = 0.0
        self._counters = BroadcastCounters()
        self._settled_tx: dict[str, int] = {}
        self._excluded: set[tuple[int, bool]] = set()  # (ID, extended) the receive socket's kernel filter leaves out
        self.filter_errors = 0

    @property
    def counters(self) -> BroadcastCounters:
        """Counters with ``tx`` up to now (see the module docstring)."""
        self._counters.tx = self.tx_counts()
        return self._counters

    def is_own_echo(self, message: can.Message) -> bool:
        """True for a received frame the kernel sent for us (counted in ``own_echoes``)."""
        entry = self._by_key.get(frame_key(message.arbitration_id, message.is_extended_id))
        if entry is None or entry.started_s is None or message.is_remote_frame:
            return False
        data = bytes(message.data)
        if data not in (entry.payloads or ()):
            stopped = entry.superseded.get(data)
            if stopped is None or (message.timestamp and message.timestamp > stopped + ECHO_SLACK_S):
                return False
        self.own_echoes += 1
        return True

    def attach(self, bus: Any) -> None:
        """Use ``bus`` from now on (a fresh one after an outage: its predecessor's tasks died with it)."""
        self._settled_tx = self.tx_counts()
        for entry in self._entries.values():
            if entry.task is not None:
                self._guard.release_cyclic(entry.spec.cycle_time_s)
            entry.task, entry.started_s = None, None
        self._bus = bus
        self._attached_s = self._clock()
        self._excluded = set()  # a new socket has no filters
        self.poll()

    def detach(self) -> None:
        """The bus is gone (outage): stop counting; ``attach`` sets the tasks up again."""
        self.attach(None)

    def update(self, values: FrameValues) -> None:
        """New physical values; the payloads of changed frames are handed to the kernel."""
        for name, frame_values in values.items():
            entry = self._entries.get(name)
            if entry is None or (frame_values == entry.values and entry.payloads is not None):
                # unchanged: no re-encoding (16 payloads a frame with a counter; at 20 states/s in a
                # QEMU TCG guest that alone kept the bus thread from ever answering a TP 2.0 setup)
                continue
            entry.values = dict(frame_values)
            try:
                payloads = self._codec.encode_sequence(name, frame_values)
            except EncodeError:
                self._counters.encode_errors[name] = self._counters.encode_errors.get(name, 0) + 1
                continue
            if payloads == entry.payloads:
                continue
            self._supersede(entry, payloads)
            entry.payloads = payloads
            task = entry.task
            if task is not None:  # _call runs the action at once, while the loop variables are current
                self._call(entry, lambda: task.modify_data(self._messages(entry)))  # noqa: B023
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
                entry.payloads = None  # refused (listen-only, rate budget): asked again on the next update
        started = False
        for entry in starting:
            if not self._call(entry, lambda: self._start(entry, self._messages(entry))):  # noqa: B023 (run at once)
                self._guard.release_cyclic(entry.spec.cycle_time_s)
                entry.payloads = None  # tried again with the next update, not on every poll
            else:
                self._excluded.add((entry.spec.frame_id, entry.spec.is_extended_id))
                started = True
        if started and self._exclude_own_ids:
            self._exclude_from_receive()
        return next_due

    def _exclude_from_receive(self) -> None:
        """Kernel filter on the raw socket: every frame but those on the IDs in ``_excluded``."""
        sock = getattr(self._bus, "socket", None)
        if sock is None or not hasattr(self._bus, "set_filters"):
            return  # not a SocketCAN bus (a fake in tests): is_own_echo does the sorting
        if self._accept is not None:
            try:  # positive filters: python-can's own fallback understands them too
                self._bus.set_filters(acceptance_filters(self._accept - self._excluded))
            except (OSError, AttributeError, ValueError):
                self.filter_errors += 1
            return
        filters = [
            {"can_id": frame_id | CAN_INV_FILTER, "can_mask": 0x1FFFFFFF if extended else 0x7FF, "extended": extended}
            for frame_id, extended in sorted(self._excluded)
        ]
        try:
            sock.setsockopt(socket.SOL_CAN_RAW, socket.CAN_RAW_JOIN_FILTERS, 1)
            self._bus.set_filters(filters)
        except (OSError, AttributeError, ValueError):
            self.filter_errors += 1
            return
        if getattr(self._bus, "_is_filtered", True) is False:
            # python-can fell back to filtering in Python, which does not know inverted filters and
            # would drop every frame: receive everything again and let is_own_echo sort
            self.filter_errors += 1
            self._bus.set_filters(None)

    def _supersede(self, entry: _Entry, payloads: list[bytes]) -> None:
        now = self._wall_clock()
        history = entry.superseded
        for old in entry.payloads or ():
            history.pop(old, None)
            history[old] = now  # re-inserted: the dict stays ordered by time
        for new in payloads:
            history.pop(new, None)
        while history:
            oldest, stopped = next(iter(history.items()))
            if stopped >= now - self._echo_window_s and len(history) <= ECHO_HISTORY_MAX:
                break
            del history[oldest]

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
        return [
            can.Message(arbitration_id=spec.frame_id, is_extended_id=spec.is_extended_id, data=p)
            for p in entry.payloads or ()
        ]

    def tx_counts(self) -> dict[str, int]:
        """Cycles the kernel was scheduled to send so far, per frame (settled plus running tasks)."""
        now = self._clock()
        counts = dict(self._settled_tx)
        for name, entry in self._entries.items():
            if entry.started_s is not None:
                counts[name] = counts.get(name, 0) + 1 + int((now - entry.started_s) / entry.spec.cycle_time_s)
        return counts
