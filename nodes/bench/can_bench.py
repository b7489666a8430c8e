"""bench.sh can: full-load receive with loss and CPU, transmit jitter of the 10 ms frames, and
replay inter-frame timing error (can_bridge/bench.py, nodes/replay/replay.py)."""
from __future__ import annotations

from pathlib import Path

from can_bridge.bench import run_suite
from nodes.bench.durations import seconds
from nodes.common.results import Metric
from nodes.replay.replay import timing_metrics


def run(out_dir: Path) -> list[Metric]:
    out_dir.mkdir(parents=True, exist_ok=True)
    metrics = run_suite(duration_s=seconds(60.0, 5.0), jitter_duration_s=seconds(10.0, 3.0))
    return metrics + timing_metrics(out_dir=out_dir, duration_s=seconds(10.0, 2.0))
