"""The bridge's bus loop under a receive flood, in fake time: the cyclic stream keeps its cycle.

A fake bus always has another random foreign frame waiting, and each received frame costs
``FRAME_COST_S`` of (fake) time: more frames than the loop can ever drain. The loop that drained
everything before serving the broadcaster sent nothing at all under this; BridgeIo must keep every
frame within one frame's cost of its cycle and still answer diagnostics in the flood.
"""

from __future__ import annotations

import random

import can
import pytest

from can_bridge.bridge_io import BridgeIo, PublishQueue, ReceivedFrame
from can_bridge.broadcaster import LONG_GAP_CYCLES, Broadcaster
from can_bridge.dbc_codec import DbcCodec, frame_key
from can_bridge.decoder import FrameDecoder
from can_bridge.ecu_emulator import EcuEmulator
from can_bridge.health import ERROR, HealthInputs, health_report
from can_bridge.synthetic import constant_state

CODEC = DbcCodec()
FRAME_COST_S = 0.0004  # fake time one received frame takes: 2,500 frames/s at most


class FakeClock:
    def __init__(self) -> None:
        self.now_s = 100.0

    def __call__(self) -> float:
        return self.now_s


class FloodBus:
    """recv() always returns a frame (random ID incl. ours and the diagnostic IDs, DLC 0-8) and
    advances the clock by its cost; ``inject`` puts a chosen frame at the head of the queue."""

    def __init__(self, clock: FakeClock, ids: list[int], seed: int = 16) -> None:
        self.clock = clock
        self.rng = random.Random(seed)
        self.ids = ids
        self.sent: list[can.Message] = []
        self.injected: list[can.Message] = []
        self.received = 0

    def inject(self, message: can.Message) -> None:
        self.injected.append(message)

    def recv(self, timeout_s: float) -> can.Message | None:
        self.clock.now_s += FRAME_COST_S
        self.received += 1
        if self.injected:
            message = self.injected.pop(0)
        else:
            dlc = self.rng.randrange(9)
            message = can.Message(
                arbitration_id=self.rng.choice(self.ids), is_extended_id=False, dlc=dlc, data=self.rng.randbytes(dlc)
            )
        message.timestamp = self.clock.now_s
        return message

    def send(self, message: can.Message) -> None:
        message.timestamp = self.clock.now_s
        self.sent.append(message)


def _setup(clock: FakeClock) -> tuple[FloodBus, BridgeIo, list[ReceivedFrame]]:
    ours = [s.frame_id for s in CODEC.specs if not s.is_extended_id]
    diagnostic = [0x200, 0x201, 0x203, 0x740, 0x741, 0x748, 0x7E0, 0x7E1, 0x300]
    bus = FloodBus(clock, ours + diagnostic + [random.Random(1).randrange(0x800) for _ in range(50)])
    emulator = EcuEmulator(bus.send, clock=clock, codec=CODEC, max_tx_rate_hz=20_000.0)
    decoder = FrameDecoder(CODEC, {frame_key(i, False) for i in emulator.tp20.response_ids()})
    handed: list[ReceivedFrame] = []
    state = constant_state()
    return bus, BridgeIo(emulator, decoder, bus, lambda: state, handed.append, clock=clock), handed


def _intervals_s(sent: list[can.Message], frame_id: int) -> list[float]:
    times = [m.timestamp for m in sent if m.arbitration_id == frame_id]
    return [b - a for a, b in zip(times, times[1:])]


def test_a_receive_flood_never_delays_the_cyclic_stream_by_more_than_one_frame() -> None:
    clock = FakeClock()
    bus, io, handed = _setup(clock)
    end_s = clock.now_s + 3.0
    while clock.now_s < end_s:
        io.step()
    assert bus.received > 0.95 * 3.0 / FRAME_COST_S, "the loop received all the time it had"
    broadcaster = io.emulator.broadcaster
    assert isinstance(broadcaster, Broadcaster)
    for spec in CODEC.specs:
        intervals = _intervals_s(bus.sent, spec.frame_id)
        assert len(intervals) >= 3.0 / spec.cycle_time_s - 2, spec.name
        assert max(intervals) <= spec.cycle_time_s + FRAME_COST_S + 1e-9, spec.name
        assert min(intervals) >= spec.cycle_time_s - FRAME_COST_S - 1e-9, spec.name
    c = broadcaster.counters
    assert not c.long_gaps and not c.skipped_cycles
    assert c.max_lateness_s <= FRAME_COST_S + 1e-9
    assert io.counters.rx_batches_cut > 0, "receive was cut short for the transmissions"
    assert len(handed) == io.counters.rx_frames - 0, "every foreign frame went to ROS"
    assert any(h.record is not None for h in handed) and io.decoder.counters.unknown_total > 0


def test_a_tp20_channel_setup_in_the_flood_is_answered_within_a_cycle() -> None:
    clock = FakeClock()
    bus, io, _ = _setup(clock)
    for _ in range(200):
        io.step()
    setup = can.Message(
        arbitration_id=0x200, is_extended_id=False, data=bytes((0x01, 0xC0, 0x00, 0x10, 0x00, 0x03, 0x01))
    )
    bus.inject(setup)
    asked_s = clock.now_s
    while clock.now_s < asked_s + 0.05:
        io.step()
    answers = [m for m in bus.sent if m.arbitration_id == 0x201 and m.timestamp >= asked_s]
    assert answers, "the channel setup was answered"
    assert answers[0].timestamp - asked_s <= 0.010
    assert answers[0].data[1] == 0xD0, "positive channel response"


def test_the_drain_everything_loop_is_what_starved_the_stream() -> None:
    """The same flood through the old loop shape (receive until nothing is waiting, then transmit):
    this fake bus never runs dry, so after the first poll nothing more is sent. What the new loop
    is tested against above is a failure that really happens, not a property every loop has."""
    clock = FakeClock()
    bus, io, _ = _setup(clock)
    emulator = io.emulator
    emulator.update_state(constant_state())
    emulator.poll()
    sent_before = len(bus.sent)
    end_s = clock.now_s + 1.0
    message = bus.recv(0.005)
    while message is not None and clock.now_s < end_s:  # the old inner loop, bounded here by the test
        emulator.on_message(message)
        message = bus.recv(0.0)
    assert len([m for m in bus.sent[sent_before:] if m.arbitration_id == 0x280]) == 0


def test_health_turns_error_naming_the_count_of_gaps_over_two_cycles() -> None:
    clock = FakeClock()
    sent: list[can.Message] = []
    spec = CODEC.spec("Motor_1")
    b = Broadcaster(CODEC, clock, sent.append, specs=[spec])
    from can_bridge.params import BridgeParams
    from can_bridge.signals import SignalMapper

    b.update(SignalMapper(CODEC, BridgeParams()).map(constant_state()))
    for _ in range(10):
        clock.now_s = b.poll()
    clock.now_s += 1.5 * spec.cycle_time_s  # 2.5 cycles since the last frame: 2 missed, not more
    clock.now_s = b.poll()
    assert not b.counters.long_gaps
    for _ in range(3):
        clock.now_s = b.poll()
    clock.now_s += LONG_GAP_CYCLES * spec.cycle_time_s  # 4 cycles since the last frame: 3 missed
    b.poll()
    assert b.counters.long_gaps == {"Motor_1": 1}
    assert b.counters.max_gap_s["Motor_1"] == pytest.approx((1 + LONG_GAP_CYCLES) * spec.cycle_time_s)
    status = next(s for s in health_report(HealthInputs(broadcast=b.counters)) if s["name"] == "can_bridge: broadcast")
    assert status["level"] == ERROR
    assert "1 gaps of more than 2 missed cycles (Motor_1 1)" in str(status["message"])
    assert dict(status["values"])["long_gaps Motor_1"] == "1"


def test_publish_queue_drops_and_counts_when_ros_cannot_keep_up() -> None:
    published: list[ReceivedFrame] = []
    queue = PublishQueue(published.append, capacity=3)
    frames = [ReceivedFrame(can.Message(arbitration_id=i), None) for i in range(5)]
    for frame in frames:
        queue.put(frame)
    assert queue.counters.dropped == 2 and queue.backlog == 3
    assert queue.drain() == 3 and [f.message.arbitration_id for f in published] == [0, 1, 2]
    queue.start()
    queue.put(frames[4])
    assert queue.stop() is True  # stopped within its timeout
    assert queue.counters.published >= 3


def test_publish_queue_stop_says_when_a_publish_outlives_it() -> None:
    import threading

    inside, release = threading.Event(), threading.Event()

    def stuck(_frame: ReceivedFrame) -> None:
        inside.set()
        release.wait(10.0)

    queue = PublishQueue(stuck)
    queue.start()
    queue.put(ReceivedFrame(can.Message(arbitration_id=1), None))
    assert inside.wait(10.0)
    assert queue.stop(timeout_s=0.05) is False  # the node says so instead of destroying under it
    release.set()
    assert queue.stop() is True


def test_publish_queue_survives_a_publish_that_raises() -> None:
    """rclpy's signal handler shuts the context down while this thread publishes: counted, not fatal."""

    def publish(item: ReceivedFrame) -> None:
        if item.message.arbitration_id == 1:
            raise RuntimeError("Failed to publish: publisher's context is invalid")

    queue = PublishQueue(publish)
    for i in range(3):
        queue.put(ReceivedFrame(can.Message(arbitration_id=i), None))
    assert queue.drain() == 2
    assert queue.counters.failed == 1 and "context is invalid" in queue.counters.last_error
