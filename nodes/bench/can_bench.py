"""bench.sh can: full-load receive with loss and CPU, transmit jitter of the 10 ms frames, the bridge
node's cyclic stream under 0 / 2,000 / 4,000 frames/s of random foreign traffic (paced on the
embedded bus here, BCM on vcan0 through scripts/with_vcan.sh), and replay inter-frame timing error
(nodes/bench/can_rx_tx.py, nodes/bench/can_flood.py, nodes/replay/replay.py)."""

from __future__ import annotations

import dataclasses
import os
import subprocess
from pathlib import Path

from nodes.bench.can_flood import SUITE, flood_metrics
from nodes.bench.can_rx_tx import run_suite
from nodes.bench.durations import seconds
from nodes.common.results import PERFORMANCE, Metric, check
from nodes.replay.replay import timing_metrics

REPO = Path(__file__).resolve().parents[2]


def bcm_vcan_flood(phase_s: float, out_dir: Path) -> list[Metric]:
    """The flood phases with the kernel's BCM sending on vcan0 (natively or in the with_vcan VM).

    OCTAVIA_VCAN=0 leaves them out, and the figure ``bcm_vcan_ran`` says so (a failing figure, not
    a silent gap)."""
    if os.environ.get("OCTAVIA_VCAN", "1") == "0":
        return [check(SUITE, "bcm_vcan_ran", 0, "runs", ge=1, kind=PERFORMANCE)]
    log = out_dir / "bcm_vcan_flood.log"
    logs = out_dir / "bcm_vcan_flood"  # written back from the VM (--rwdir)
    logs.mkdir(parents=True, exist_ok=True)
    command = ["bash", str(REPO / "scripts/with_vcan.sh"), "--rwdir", str(logs), "--"]
    command += ["python", "-m", "nodes.bench.can_flood", "--interface", "socketcan", "--duration", f"{phase_s:g}"]
    command += ["--json", "--out-dir", str(logs)]
    with log.open("w") as handle:
        result = subprocess.run(command, cwd=REPO, stdout=handle, stderr=subprocess.STDOUT, timeout=3600)
    metrics = [Metric.from_json(ln) for ln in log.read_text(errors="replace").splitlines() if ln.startswith('{"suite"')]
    ran = result.returncode == 0 and bool(metrics)
    return [*metrics, check(SUITE, "bcm_vcan_ran", int(ran), "runs", ge=1, kind=PERFORMANCE)]


def run(out_dir: Path) -> list[Metric]:
    out_dir.mkdir(parents=True, exist_ok=True)
    metrics = run_suite(duration_s=seconds(60.0, 5.0), jitter_duration_s=seconds(10.0, 3.0))
    metrics += flood_metrics(phase_s=seconds(30.0, 5.0), out_dir=out_dir)
    metrics += bcm_vcan_flood(seconds(30.0, 5.0), out_dir)
    metrics += timing_metrics(out_dir=out_dir, duration_s=seconds(10.0, 2.0))
    # every figure of this suite is timing, throughput or loss under load
    return [m if m.labelled else dataclasses.replace(m, kind=PERFORMANCE) for m in metrics]
