"""Suite "can": the bridge node's cyclic stream with 0, 2,000 and 4,000 frames/s of random foreign traffic.

The real CAN bridge node (a ROS process, paced path) sends onto the embedded bus; a state
publisher (nodes/ros/publish_state.py) gives it a fixed plant state; a generator process sends
random frames (random 11-bit IDs, among them ours and the diagnostic IDs, DLC 0-8) at the rate of
the phase. This process listens to our broadcast IDs and measures, per DBC message, the interval
between consecutive frames of ours by their bus timestamps (stamped by the embedded bus's server
when the frame reaches it): cycle p99 and the longest gap. A random frame on one of our IDs is told
from ours by its payload: with a fixed state the bridge sends a small set of payloads, learnt in the
phase without foreign traffic (an own frame outside the set would count as a gap, never hide one).

The same phases run on socketcan vcan0 with the kernel's BCM sending (``--interface socketcan``,
in the VM of scripts/with_vcan.sh where the kernel has no vcan): timestamps are then the kernel's
receive stamps and the metrics are named ``bcm_vcan_...``.

CLI roles: ``python -m nodes.bench.can_flood --traffic CHANNEL --rate R --duration S`` is the
generator (bounded in frames and time, it stops by itself); without a role it runs the phases and
prints them.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import random
import signal
import subprocess
import sys
import threading
import time
from collections import defaultdict
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import can
import numpy as np

from can_bridge.dbc_codec import DbcCodec
from can_bridge.embedded_bus import EmbeddedBusServer, scaled_startup_timeout_s
from nodes.common.results import Metric, check, report

SUITE = "can"
REPO = Path(__file__).resolve().parents[2]
LOADS_FRAMES_S = (0.0, 2000.0, 4000.0)
DIAGNOSTIC_IDS = (0x200, 0x201, 0x203, 0x740, 0x741, 0x748, 0x749, 0x300, 0x301, 0x7E0, 0x7E8, 0x7E1, 0x7E9)
NOTHING = [{"can_id": 0x1FFFFFFF, "can_mask": 0x1FFFFFFF, "extended": True}]  # a filter no frame matches


def foreign_traffic(
    channel: str,
    rate_hz: float,
    duration_s: float,
    seed: int = 16,
    stop: threading.Event | None = None,
    on_done: Callable[[int, float], None] | None = None,
    interface: str = "remote",
) -> tuple[int, float]:
    """Send random frames at ``rate_hz`` for ``duration_s`` (at most rate x duration frames and
    duration + 5 s of wall time, or until ``stop``); returns (frames sent, seconds it took)."""
    rng = random.Random(seed)
    stop = stop or threading.Event()
    ours = [s.frame_id for s in DbcCodec().specs if not s.is_extended_id]
    count = int(rate_hz * duration_s)
    sent = 0
    with can.Bus(channel, interface=interface, can_filters=NOTHING) as bus:  # sends only
        start = time.monotonic()
        give_up_s = start + duration_s + 5.0
        for i in range(count):
            due = start + i / rate_hz
            delay = due - time.monotonic()
            if delay > 0.0005:
                time.sleep(delay)
            if time.monotonic() > give_up_s or stop.is_set():
                break
            pick = rng.random()
            frame_id = (
                rng.choice(ours) if pick < 0.2 else rng.choice(DIAGNOSTIC_IDS) if pick < 0.3 else rng.randrange(0x800)
            )
            dlc = rng.randrange(9)
            bus.send(can.Message(arbitration_id=frame_id, is_extended_id=False, dlc=dlc, data=rng.randbytes(dlc)))
            sent += 1
        elapsed_s = time.monotonic() - start
        if on_done is not None:
            on_done(sent, elapsed_s)  # before the bus is closed (that can take seconds on a busy host)
        return sent, elapsed_s


@dataclass
class Listener:
    """Collects (ID, payload, bus timestamp) of every frame on our broadcast IDs."""

    bus: can.BusABC
    frames: list[tuple[int, bytes, float]] = field(default_factory=list)
    stop: threading.Event = field(default_factory=threading.Event)

    def run(self) -> None:
        while not self.stop.is_set():
            message = self.bus.recv(0.1)
            if message is not None:
                self.frames.append((message.arbitration_id, bytes(message.data), message.timestamp))

    def take(self) -> list[tuple[int, bytes, float]]:
        frames, self.frames = self.frames, []
        return frames


def cycle_metrics(
    frames: list[tuple[int, bytes, float]],
    own: dict[int, set[bytes]],
    load_hz: float,
    codec: DbcCodec,
    prefix: str = "",
) -> list[Metric]:
    """Per message: cycle p99 (target: within 2 ms of the DBC cycle) and the longest gap (<= 3 cycles)."""
    times: dict[int, list[float]] = defaultdict(list)
    foreign = 0
    for frame_id, data, stamp in frames:
        if data in own.get(frame_id, ()):
            times[frame_id].append(stamp)
        else:
            foreign += 1
    tag = f"{load_hz / 1000:g}k_foreign_fps"
    cycle_p99, max_gap = f"{prefix}cycle_p99", f"{prefix}max_gap"
    metrics = []
    for spec in codec.specs:
        if spec.is_extended_id:
            continue
        stamps = times.get(spec.frame_id, [])
        cycle_ms = spec.cycle_time_s * 1e3
        if len(stamps) < 3:
            metrics.append(check(SUITE, f"{cycle_p99}_{spec.name}_{tag}", float("nan"), "ms", le=cycle_ms + 2.0))
            continue
        intervals_ms = np.diff(np.array(stamps)) * 1e3
        metrics.append(
            check(
                SUITE, f"{cycle_p99}_{spec.name}_{tag}", float(np.percentile(intervals_ms, 99)), "ms", le=cycle_ms + 2.0
            )
        )
        metrics.append(
            check(SUITE, f"{max_gap}_{spec.name}_{tag}", float(intervals_ms.max() / cycle_ms), "cycles", le=3.0)
        )
    metrics.append(report(SUITE, f"{prefix}foreign_frames_on_our_ids_{tag}", foreign, "frames"))
    return metrics


def process_cpu_s(pid: int | None) -> float:
    """CPU seconds (user + system) a process has used, from /proc (NaN where it cannot be read)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError, TypeError):
        return float("nan")
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _start(argv: list[str], env: dict[str, str], log: Path) -> subprocess.Popen:
    with log.open("ab") as handle:
        return subprocess.Popen(
            argv,
            cwd=REPO,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=handle,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(30)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)


def flood_metrics(phase_s: float = 30.0, out_dir: Path | None = None, interface: str = "remote") -> list[Metric]:
    """The three phases in one bridge run; returns every cycle metric. ``interface``: "remote" (the
    embedded bus, paced sending) or "socketcan" (vcan0, the kernel's BCM sending)."""
    if interface not in ("remote", "socketcan"):
        raise ValueError(f"flood bench interface {interface!r}: 'remote' or 'socketcan'")
    out_dir = out_dir or Path("/tmp")
    out_dir.mkdir(parents=True, exist_ok=True)
    codec = DbcCodec()
    env = dict(
        os.environ,
        PYTHONUNBUFFERED="1",
        ROS_AUTOMATIC_DISCOVERY_RANGE=os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST"),
        ROS_LOG_DIR=str(out_dir / "ros_logs"),
        ROS_DOMAIN_ID=os.environ.get("OCTAVIA_BENCH_DOMAIN_ID", str(150 + os.getpid() % 50)),
    )
    env["PYTHONPATH"] = f"{REPO}{os.pathsep}{env['PYTHONPATH']}" if env.get("PYTHONPATH") else str(REPO)
    ours = [{"can_id": s.frame_id, "can_mask": 0x7FF, "extended": False} for s in codec.specs if not s.is_extended_id]
    total_s = phase_s * len(LOADS_FRAMES_S) + 600.0
    metrics: list[Metric] = []
    bridge_fifo = int(os.environ.get("OCTAVIA_BENCH_BRIDGE_FIFO", "0"))  # the node's default: SCHED_OTHER
    kernel = interface == "socketcan"
    prefix = "bcm_vcan_" if kernel else ""
    with contextlib.ExitStack() as stack:
        server = None if kernel else stack.enter_context(EmbeddedBusServer())
        channel = "vcan0" if server is None else server.url
        bus = stack.enter_context(can.Bus(channel, interface=interface, can_filters=ours))
        bridge_log = out_dir / f"{prefix}flood_bridge.log"
        bridge_log.unlink(missing_ok=True)
        bridge = _start(
            [
                sys.executable,
                "-m",
                "can_bridge.node",
                "--ros-args",
                "-p",
                f"interface:={interface}",
                "-p",
                f"channel:={channel}",
                "-p",
                f"cyclic_tx:={'kernel' if kernel else 'paced'}",
                "-p",
                f"rt_fifo_priority:={bridge_fifo}",
            ],
            env,
            bridge_log,
        )
        state = _start(
            [sys.executable, "-m", "nodes.ros.publish_state", "--duration", str(total_s)],
            env,
            out_dir / "flood_state.log",
        )
        listener = Listener(bus)
        thread = threading.Thread(target=listener.run, name="flood-listener", daemon=True)
        thread.start()
        try:
            # rclpy under the VM tier's emulated CPU takes tens of seconds to start (tests/vcan: 180 s)
            deadline = time.monotonic() + scaled_startup_timeout_s(180.0)
            while not any(f[0] == 0x280 for f in listener.frames):  # the bridge broadcasts
                if time.monotonic() > deadline or bridge.poll() is not None:
                    raise RuntimeError(f"the bridge did not broadcast; see {bridge_log}")
                time.sleep(0.2)
            time.sleep(1.0)  # past the start-up
            listener.take()
            own: dict[int, set[bytes]] = defaultdict(set)
            for load_hz in LOADS_FRAMES_S:
                traffic = None
                if load_hz > 0:
                    (out_dir / "flood_traffic.log").unlink(missing_ok=True)
                    traffic = _start(
                        [
                            sys.executable,
                            "-m",
                            "nodes.bench.can_flood",
                            "--traffic",
                            channel,
                            "--interface",
                            interface,
                            "--rate",
                            str(load_hz),
                            "--duration",
                            str(phase_s + 60.0),
                        ],
                        env,
                        out_dir / "flood_traffic.log",
                    )
                    # a Python generator imports numpy and parses the DBC first: under the VM tier's
                    # emulated CPU that took over 30 s (the first BCM run gave up there)
                    wait_until = time.monotonic() + scaled_startup_timeout_s(120.0)
                    while not any(data not in own.get(frame_id, ()) for frame_id, data, _ in listener.take()):
                        if time.monotonic() > wait_until or traffic.poll() is not None:  # it is sending now
                            raise RuntimeError(f"no foreign traffic; see {out_dir / 'flood_traffic.log'}")
                        time.sleep(0.2)
                    listener.take()
                busy = {"bridge": bridge.pid} | ({} if server is None else {"bus_server": server.pid})
                cpu_before = {name: process_cpu_s(pid) for name, pid in busy.items()}
                time.sleep(phase_s)
                frames = listener.take()
                tag = f"{load_hz / 1000:g}k_foreign_fps"
                for name, pid in busy.items():  # which process the load lands on (1.0 = one core)
                    used = (process_cpu_s(pid) - cpu_before[name]) / phase_s
                    metrics.append(report(SUITE, f"{prefix}{name}_cpu_{tag}", used, "cores"))
                if load_hz == 0:
                    for frame_id, data, _stamp in frames:  # nobody else on the bus: all ours
                        own[frame_id].add(data)
                metrics += cycle_metrics(frames, own, load_hz, codec, prefix)
                if traffic is not None:
                    _stop(traffic)
                    metrics.append(_achieved_rate(out_dir / "flood_traffic.log", load_hz, prefix))
            if bridge.poll() is not None:
                raise RuntimeError(f"the bridge ended with {bridge.returncode}; see {bridge_log}")
        finally:
            listener.stop.set()
            thread.join(2.0)
            _stop(state)
            _stop(bridge)
    return metrics + bridge_side_metrics(bridge_log.read_text(errors="replace"), codec, bridge_fifo, prefix)


def _achieved_rate(log: Path, load_hz: float, prefix: str = "") -> Metric:
    """What the generator really sent (on a loaded host a Python sender falls short of its rate)."""
    lines = [ln for ln in log.read_text(errors="replace").splitlines() if ln.startswith("{")]
    result = json.loads(lines[-1]) if lines else {"sent": 0, "elapsed_s": float("nan")}
    rate = result["sent"] / result["elapsed_s"] if result["elapsed_s"] > 0 else float("nan")
    return report(SUITE, f"{prefix}foreign_rate_sent_{load_hz / 1000:g}k_foreign_fps", rate, "frames/s")


def bridge_side_metrics(log: str, codec: DbcCodec, bridge_fifo: int, prefix: str = "") -> list[Metric]:
    """The bridge's own count of its send intervals over the whole run (its exit line): tells a gap
    the bridge made from one the bus server added after it."""
    line = next((ln for ln in reversed(log.splitlines()) if "broadcast at exit: " in ln), None)
    if line is None:
        return [check(SUITE, f"{prefix}bridge_exit_report", 0, "lines", ge=1)]
    counters = json.loads(line.split("broadcast at exit: ", 1)[1])
    metrics = [
        report(SUITE, f"{prefix}bridge_rt_fifo_priority", bridge_fifo, "(0 = SCHED_OTHER)"),
        report(SUITE, f"{prefix}bridge_send_long_gaps_all_phases", sum(counters["long_gaps"].values()), "gaps"),
        report(SUITE, f"{prefix}bridge_rx_frames_all_phases", counters["rx_frames"], "frames"),
        report(SUITE, f"{prefix}bridge_ros_publish_dropped", counters["ros_publish_dropped"], "frames"),
    ]
    for spec in codec.specs:
        if spec.name in counters["max_gap_ms"]:
            metrics.append(
                report(
                    SUITE,
                    f"{prefix}bridge_send_max_gap_{spec.name}_all_phases",
                    counters["max_gap_ms"][spec.name] / (spec.cycle_time_s * 1e3),
                    "cycles",
                )
            )
    return metrics


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m nodes.bench.can_flood", description=__doc__.splitlines()[0])
    parser.add_argument("--traffic", metavar="CHANNEL", help="generator role: random frames onto CHANNEL")
    parser.add_argument(
        "--interface",
        choices=("remote", "socketcan"),
        default="remote",
        help="remote: the embedded bus (paced sending); socketcan: vcan0 (BCM sending, needs vcan0)",
    )
    parser.add_argument("--json", action="store_true", help="also print each figure as a JSON line")
    parser.add_argument("--rate", type=float, default=2000.0)
    parser.add_argument("--duration", type=float, default=30.0)
    parser.add_argument("--out-dir", type=Path, default=None, help="the processes' logs (default: /tmp)")
    args = parser.parse_args(argv)
    if args.traffic:
        if not 0 < args.rate <= 20_000 or not 0 < args.duration <= 600:
            parser.error("--rate must be 0..20000 frames/s and --duration 0..600 s")
        stop = threading.Event()
        signal.signal(signal.SIGTERM, lambda _s, _f: stop.set())  # the bench ends a phase: report and exit
        foreign_traffic(
            args.traffic,
            args.rate,
            args.duration,
            stop=stop,
            on_done=lambda sent, s: print(json.dumps({"sent": sent, "elapsed_s": s}), flush=True),
            interface=args.interface,
        )
        return
    from nodes.common.results import format_table

    metrics = flood_metrics(args.duration, out_dir=args.out_dir, interface=args.interface)
    print(format_table(metrics))
    if args.json:
        for metric in metrics:
            print(metric.to_json(), flush=True)


if __name__ == "__main__":
    main()
