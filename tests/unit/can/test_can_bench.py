"""The transmit-jitter bench takes its real-time settings in a child process, so the bench process
(and every graph it starts later, which would inherit SCHED_FIFO) stays as it was."""

from __future__ import annotations

import os

from can_bridge.dbc_codec import DbcCodec
from nodes.bench.can_rx_tx import tx_jitter_metrics


def test_tx_jitter_runs_in_a_child_and_reports_every_figure() -> None:
    policy_before = os.sched_getscheduler(0)
    metrics = {m.metric: m for m in tx_jitter_metrics(1.0)}
    assert os.sched_getscheduler(0) == policy_before
    assert set(metrics) == {"tx_jitter_p50", "tx_jitter_p99", "tx_jitter_max", "tx_skipped_cycles", "tx_frames_10ms"}
    # 1 s of the DBC's 10 ms frames (six since Motor_2 is 10 ms): every cycle sent or counted as skipped
    ten_ms = sum(1 for s in DbcCodec().specs if abs(s.cycle_time_s - 0.010) < 1e-9)
    cycles = metrics["tx_frames_10ms"].value + metrics["tx_skipped_cycles"].value
    assert 90 * ten_ms <= cycles <= 102 * ten_ms, (cycles, ten_ms)
    assert metrics["tx_jitter_max"].value >= metrics["tx_jitter_p99"].value >= 0.0
    assert metrics["tx_jitter_p99"].target == "<= 1"


def test_flood_bench_tells_our_frames_from_foreign_ones_by_payload_and_measures_gaps_in_cycles() -> None:
    from can_bridge.dbc_codec import DbcCodec
    from nodes.bench.can_flood import cycle_metrics

    codec = DbcCodec()
    motor = codec.spec("Motor_1")
    own = {motor.frame_id: {b"\x01" * 8}}
    stamps = [0.01 * k for k in range(100)]
    del stamps[50:53]  # 3 frames missing: a gap of 4 cycles
    frames = [(motor.frame_id, b"\x01" * 8, t) for t in stamps]
    frames += [(motor.frame_id, b"\x02" * 8, 0.005 + 0.01 * k) for k in range(100)]  # foreign, same ID
    frames.sort(key=lambda f: f[2])
    metrics = {m.metric: m for m in cycle_metrics(frames, own, 2000.0, codec)}
    gap = metrics["max_gap_Motor_1_2k_foreign_fps"]
    assert abs(gap.value - 4.0) < 1e-6 and not gap.ok, "4 cycles is above the 3-cycle target"
    p99 = metrics["cycle_p99_Motor_1_2k_foreign_fps"]
    assert p99.target == "<= 12" and p99.value >= 10.0
    assert metrics["foreign_frames_on_our_ids_2k_foreign_fps"].value == 100
    assert metrics["cycle_p99_Bremse_1_2k_foreign_fps"].ok is False, "a message never seen is a failure, not a pass"


def test_foreign_traffic_generator_is_bounded_in_frames_and_time() -> None:
    import time

    import can

    from can_bridge.embedded_bus import EmbeddedBusServer
    from nodes.bench.can_flood import foreign_traffic

    with EmbeddedBusServer() as server, can.Bus(server.url, interface="remote") as bus:
        start = time.monotonic()
        sent, elapsed_s = foreign_traffic(server.url, rate_hz=500.0, duration_s=1.0)
        assert sent <= 500 and elapsed_s <= 1.0 + 5.0 + 0.5 and time.monotonic() - start < 1.0 + 5.0 + 10.0
        received = []
        message = bus.recv(5.0)
        while message is not None:
            received.append(message)
            message = bus.recv(0.5)
    assert len(received) == sent
    assert {m.dlc for m in received} <= set(range(9)) and len({m.dlc for m in received}) >= 5
    assert any(m.arbitration_id == 0x280 for m in received) and any(m.arbitration_id == 0x200 for m in received)


def test_process_cpu_counts_what_a_process_used_and_nan_for_none() -> None:
    import math
    import os
    import time

    from nodes.bench.can_flood import process_cpu_s

    before = process_cpu_s(os.getpid())
    end = time.process_time() + 0.2
    while time.process_time() < end:  # 0.2 s of CPU, bounded
        pass
    assert process_cpu_s(os.getpid()) - before >= 0.15
    assert math.isnan(process_cpu_s(None)) and math.isnan(process_cpu_s(2**22 + 12345))
