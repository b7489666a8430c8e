"""The bridge's bus loop: the cyclic stream is served on time whatever arrives on the bus.

One I/O thread owns the bus and the pure EcuEmulator. Each cycle it sends what is due (newest
plant values, broadcast frames, TP 2.0 / UDS timers), then receives only until the next frame is
due (and at most ``max_rx_batch`` frames): a flood of foreign frames waits in the receive queue,
it never holds back a transmission. The old loop drained every received frame before it polled
the broadcaster; 2,000 frames/s of random traffic kept it draining for seconds (Motor_1 at 26 Hz).

What a received frame costs on this thread is kept small (own-echo check, diagnostics, decode);
publishing into ROS, the expensive part, is handed to :class:`PublishQueue`'s own thread through a
bounded queue that drops (and counts) when ROS cannot keep up, never blocking the bus.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import can

from can_bridge.decoder import FrameDecoder
from can_bridge.ecu_emulator import EcuEmulator
from can_bridge.kernel_cyclic import KernelCyclic
from can_bridge.measured import MeasuredVehicleData
from nodes.plant.state import PlantState

IDLE_WAIT_S = 0.005  # longest receive wait when nothing is due sooner (TP 2.0 timers, state hand-over)


class Receiver(Protocol):
    def recv(self, timeout_s: float) -> can.Message | None: ...


@dataclass
class ReceivedFrame:
    """One frame for ROS: the raw frame and, when it changed the decoded record, that record."""

    message: can.Message
    record: MeasuredVehicleData | None


@dataclass
class IoCounters:
    cycles: int = 0
    rx_frames: int = 0
    rx_batches_cut: int = 0  # receive stopped because a transmission was due (frames left waiting)
    diagnostic_frames: int = 0


class BridgeIo:
    """The bus loop around ``emulator``: :meth:`step` once per cycle, :meth:`run` until stopped.

    ``latest_state`` returns the newest plant state (set by another thread; a plain reference);
    ``on_frame`` gets every received frame that is not our own echo (the node queues it for ROS).
    """

    def __init__(
        self,
        emulator: EcuEmulator,
        decoder: FrameDecoder,
        receiver: Receiver,
        latest_state: Callable[[], PlantState | None],
        on_frame: Callable[[ReceivedFrame], None],
        clock: Callable[[], float] = time.monotonic,
        max_rx_batch: int = 256,
    ) -> None:
        self.emulator = emulator
        self.decoder = decoder
        self._receiver = receiver
        self._latest_state = latest_state
        self._on_frame = on_frame
        self._clock = clock
        self._max_rx_batch = max_rx_batch
        self._handed: PlantState | None = None
        self.counters = IoCounters()

    def step(self) -> None:
        """Transmit what is due, then receive until the next transmission is due."""
        self.counters.cycles += 1
        state = self._latest_state()
        if state is not None and state is not self._handed:
            self.emulator.update_state(state)
            self._handed = state
        deadline = min(self.emulator.poll(), self._clock() + IDLE_WAIT_S)
        message = self._receiver.recv(max(0.0, deadline - self._clock()))
        taken = 0
        while message is not None:
            self._handle(message)
            taken += 1
            if taken >= self._max_rx_batch or self._clock() >= deadline:
                self.counters.rx_batches_cut += 1
                return
            message = self._receiver.recv(0.0)

    def run(self, stop: threading.Event) -> None:
        while not stop.is_set():
            self.step()

    def _handle(self, message: can.Message) -> None:
        self.counters.rx_frames += 1
        emulator = self.emulator
        broadcaster = emulator.broadcaster
        if isinstance(broadcaster, KernelCyclic) and broadcaster.is_own_echo(message):
            return  # our own BCM frame coming back (a raw socket never sees its own sends)
        diagnostic = not message.is_extended_id and (
            emulator.tp20.listens_to(message.arbitration_id) or message.arbitration_id in emulator.uds
        )
        emulator.on_message(message)
        if diagnostic:
            self.counters.diagnostic_frames += 1
            record = None
        else:
            record = self.decoder.record if self.decoder.feed(message) else None
        self._on_frame(ReceivedFrame(message, record))


@dataclass
class PublishCounters:
    queued: int = 0
    published: int = 0
    dropped: int = 0  # the queue was full: ROS could not keep up with the bus
    failed: int = 0  # publish raised (e.g. the ROS context shut down by a signal meanwhile)
    last_error: str = ""


class PublishQueue:
    """Bounded hand-over from the bus thread to a publishing thread (``publish`` is called there).

    ``put`` never blocks: when ``capacity`` frames wait already, the new one is dropped and counted.
    """

    def __init__(
        self, publish: Callable[[ReceivedFrame], None], capacity: int = 20_000, name: str = "can-publish"
    ) -> None:
        self._publish = publish
        self._capacity = capacity
        self._items: deque[ReceivedFrame] = deque()
        self._wake = threading.Event()
        self._stop = threading.Event()
        self.counters = PublishCounters()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)

    def start(self) -> None:
        self._thread.start()

    @property
    def backlog(self) -> int:
        return len(self._items)

    def put(self, item: ReceivedFrame) -> None:
        if len(self._items) >= self._capacity:
            self.counters.dropped += 1
            return
        self._items.append(item)
        self.counters.queued += 1
        if not self._wake.is_set():
            self._wake.set()

    def _run(self) -> None:
        while not self._stop.is_set():
            self._wake.wait(0.1)
            self._wake.clear()
            self.drain()

    def drain(self) -> int:
        """Publish everything queued now (the thread does this; tests may call it directly)."""
        n = 0
        while self._items and not self._stop.is_set():
            try:
                self._publish(self._items.popleft())
            except Exception as error:  # noqa: BLE001 - this thread must outlive any one frame's failure
                self.counters.failed += 1
                self.counters.last_error = str(error)
                continue
            n += 1
        self.counters.published += n
        return n

    def stop(self, timeout_s: float = 2.0) -> bool:
        """Stop the thread; False when it is still running after ``timeout_s`` (inside a publish)."""
        self._stop.set()
        self._wake.set()
        if self._thread.is_alive():
            self._thread.join(timeout_s)
        return not self._thread.is_alive()
