"""The main job: start the whole graph, play a scenario, stop cleanly, summarise.

    scripts/run_hil.sh [--scenario default|short|FILE] [--clock-mode lockstep|realtime] [--run-dir DIR]

Each node is its own process (nodes/launch/supervisor.py), or, with ``--compose plant,shift,clutch,driver``,
the named nodes share one process and executor (nodes/ros/container.py). The CAN side uses
socketcan vcan0 when the host has it, otherwise the embedded default bus (python-can-remote on
127.0.0.1).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
import time
from datetime import datetime
from pathlib import Path

import yaml

from nodes.common.realtime import drop_inherited_realtime
from nodes.common.ros_env import apply_process_defaults
from nodes.driver.scenario import ScenarioError, load_scenario
from nodes.launch.graph_plan import (
    GRAPH,
    RECORDER,
    RECORDER_DRAIN_S,
    CanChoice,
    GraphPlanError,
    embedded_bus_url,
    host_has_vcan0,
    load_graph_config,
    node_parameters,
    normalize_namespace,
    params_file,
    ros_arguments,
)
from nodes.launch.graph_plan import choose_can as plan_can
from nodes.launch.supervisor import Child, Supervisor

ROOT = Path(__file__).resolve().parents[2]
GRAPH_CONFIG = ROOT / "ros_ws" / "src" / "octavia_hil" / "config" / "hil.yaml"


def available_nodes() -> dict[str, str]:
    """The graph's nodes whose modules exist in this checkout (the graph grows with the issues)."""
    found = {}
    for name, node in GRAPH.items():
        if (ROOT / Path(*node.module.split("."))).with_suffix(".py").exists():
            found[name] = node.module
    return found


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="run_hil", description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="default", help="bundled scenario name or a YAML file (default: default)")
    parser.add_argument("--clock-mode", choices=("lockstep", "realtime"), default="lockstep")
    parser.add_argument("--run-dir", type=Path, help="output folder (default: runs/<time>-<scenario>)")
    parser.add_argument("--timeout-s", type=float, default=0.0, help="wall-clock limit (default: 3 x duration + 120 s)")
    parser.add_argument(
        "-i", "--interface", help="python-can interface for the CAN bridge (default: vcan0 or embedded)"
    )
    parser.add_argument("-c", "--channel", help="python-can channel for the CAN bridge")
    parser.add_argument(
        "--namespace", default="", help="ROS namespace of the whole graph, e.g. car1 (topics move with it)"
    )
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots")
    parser.add_argument(
        "--compose",
        default="",
        metavar="NODE,NODE,...",
        help="run these nodes in one process (ROS 2 composition), e.g. plant,shift,clutch,driver",
    )
    parser.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NODE.PARAM=VALUE",
        help="override a node parameter, e.g. --set plant.lockstep_timeout_s=5 (YAML value)",
    )
    return parser.parse_args(argv)


def choose_can(args: argparse.Namespace, supervisor: Supervisor, run_dir: Path, python: str) -> CanChoice:
    """The bridge's bus (nodes/launch/graph_plan.choose_can); starts the embedded bus server when needed."""
    choice = plan_can(args.interface, args.channel, host_has_vcan0())
    if not choice.embedded:
        print(f"run_hil: {choice.reason}")
        return choice
    port_file = run_dir / "can_bus.port"
    supervisor.start(
        "can_bus",
        [python, "-m", "can_bridge.embedded_bus", "--port-file", str(port_file)],
        run_dir / "logs" / "can_bus.log",
    )
    from can_bridge.embedded_bus import scaled_startup_timeout_s, slow_startup_advice

    wait_s = 3 * scaled_startup_timeout_s() + 5.0  # the server gets up to 3 tries (a free port can be taken)
    deadline = time.monotonic() + wait_s
    while time.monotonic() < deadline:
        if port_file.exists() and port_file.read_text().strip():
            url = embedded_bus_url(port_file.read_text().strip())
            print(f"run_hil: {choice.reason}, {url})")
            return CanChoice(choice.interface, url, embedded=True, reason=choice.reason)
        if supervisor.poll():
            break
        time.sleep(0.05)
    raise RuntimeError(
        f"the embedded CAN bus server did not come up ({slow_startup_advice(wait_s)}); "
        f"see {run_dir / 'logs' / 'can_bus.log'}"
    )


def write_params(run_dir: Path, args: argparse.Namespace, nodes: dict[str, str], can: CanChoice | None) -> Path:
    """The graph's parameters (nodes/launch/graph_plan.py, shared with hil.launch.py) as a params file."""
    params = node_parameters(
        load_graph_config(GRAPH_CONFIG),
        list(nodes),
        clock_mode=args.clock_mode,
        scenario=str(args.scenario),
        run_dir=str(run_dir),
        can=can,
        overrides=args.set,
    )
    path = run_dir / "params.yaml"
    path.write_text(yaml.safe_dump(params_file(params, args.namespace), sort_keys=False), encoding="utf-8")
    return path


CONTAINER = "container"


def processes(nodes: dict[str, str], compose: str) -> dict[str, tuple[list[str], bool]]:
    """child name -> (python -m arguments, exit expected?): a process per node, or per container.

    The container takes the place of its first node in the start order."""
    composed = [n for n in compose.split(",") if n]
    unknown = [n for n in composed if n not in nodes]
    if unknown:
        raise ValueError(f"--compose {compose!r}: {', '.join(unknown)} not in this graph ({', '.join(nodes)})")
    out: dict[str, tuple[list[str], bool]] = {}
    for name, module in nodes.items():
        if name not in composed:
            out[name] = (["-m", module], GRAPH[name].ends_run)
        elif CONTAINER not in out:
            out[CONTAINER] = (
                ["-m", "nodes.ros.container", ",".join(composed)],
                any(GRAPH[n].ends_run for n in composed),
            )
    return out


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    try:
        args.namespace = normalize_namespace(args.namespace)
    except GraphPlanError as error:
        print(f"run_hil: {error}", file=sys.stderr)
        return 2
    discovery = apply_process_defaults()
    dropped = drop_inherited_realtime()
    if dropped:
        print(f"run_hil: {dropped}")
    try:
        scenario = load_scenario(args.scenario)
    except ScenarioError as error:
        print(f"run_hil: {error}", file=sys.stderr)
        return 2
    run_dir = args.run_dir or ROOT / "runs" / f"{datetime.now():%Y%m%d-%H%M%S}-{scenario.name}"
    run_dir = run_dir.resolve()
    (run_dir / "logs").mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, ROS_LOG_DIR=str(run_dir / "logs" / "ros"), PYTHONUNBUFFERED="1")
    env["PYTHONPATH"] = f"{ROOT}{os.pathsep}{env['PYTHONPATH']}" if env.get("PYTHONPATH") else str(ROOT)
    supervisor = Supervisor(env=env, cwd=ROOT)
    python = sys.executable
    nodes = available_nodes()
    print(
        f"run_hil: scenario '{scenario.name}' ({scenario.duration_s:.0f} s simulated), {args.clock_mode} clock, "
        f"ROS_DOMAIN_ID={env.get('ROS_DOMAIN_ID', '0')}, discovery {discovery}"
        + (f", namespace {args.namespace}" if args.namespace else "")
    )
    print(
        f"run_hil: nodes {', '.join(nodes)}{f' ({args.compose} in one process)' if args.compose else ''}; "
        f"output in {run_dir}"
    )

    interrupted = False  # Ctrl-C / SIGTERM from the user
    finished = False

    def on_signal(signum: int, _frame: object) -> None:
        nonlocal interrupted
        interrupted = True

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    failure: Child | str | None = None  # the child that died, or "timeout" / "startup" / "no-summary"
    try:
        can = choose_can(args, supervisor, run_dir, python) if "can_bridge" in nodes else None
        params_path = write_params(run_dir, args, nodes, can)
        for name, (module_args, expected_exit) in processes(nodes, args.compose).items():
            supervisor.start(
                name,
                [python, *module_args, "--ros-args", *ros_arguments(args.namespace), "--params-file", str(params_path)],
                run_dir / "logs" / f"{name}.log",
                expected_exit=expected_exit,
            )
        limit_s = args.timeout_s or 3 * scenario.duration_s + 120
        start = time.monotonic()
        while not interrupted:
            for child in supervisor.poll():
                # the recorder ends by itself (exit 0) only once the scenario's end is recorded
                if child.returncode == 0 and (child.expected_exit or child.name == RECORDER):
                    print(f"run_hil: scenario finished after {time.monotonic() - start:.1f} s wall")
                    finished = True
                else:
                    failure = child
                    break
            if failure or finished:
                break
            if time.monotonic() - start > limit_s:
                print(f"run_hil: wall-clock limit of {limit_s:.0f} s reached; stopping", file=sys.stderr)
                failure = "timeout"
                break
            time.sleep(0.1)
    except (RuntimeError, ValueError) as error:  # GraphPlanError is a ValueError
        print(f"run_hil: {error}", file=sys.stderr)
        failure = "startup"
    finally:
        order = ["driver", CONTAINER, "shift", "clutch", "plant", "can_bridge", RECORDER, "can_bus"]
        # a monitor behind the graph reads its backlog to the scenario's end (lockstep) before it is stopped
        drain = {RECORDER: RECORDER_DRAIN_S} if finished and args.clock_mode == "lockstep" else {}
        for name in supervisor.stop_all(order, last=(RECORDER, "can_bus"), drain=drain):
            print(
                f"run_hil: {name} had not recorded the scenario's end {RECORDER_DRAIN_S:.0f} s after the run",
                file=sys.stderr,
            )

    if isinstance(failure, Child):  # a node died (not a timeout or a failed start-up)
        print(
            f"run_hil: node '{failure.name}' died with exit code {failure.returncode}; last lines of {failure.log_path}:",
            file=sys.stderr,
        )
        print(Supervisor.tail(failure), file=sys.stderr)
    for child in supervisor.children.values():
        if child is not failure and child.returncode not in (0, -signal.SIGINT, 130) and not child.expected_exit:
            print(
                f"run_hil: note: {child.name} ended with exit code {child.returncode} (log {child.log_path})",
                file=sys.stderr,
            )

    summary_path = run_dir / "summary.json"
    if summary_path.exists():
        summary = json.loads(summary_path.read_text())
        from nodes.monitor.summary import RunSummary

        fields = {k: v for k, v in summary.items() if k in RunSummary.__dataclass_fields__}
        print("\n== Run summary ==")
        print(RunSummary(**fields).format())
        if not args.no_plots:
            from nodes.launch.plots import plot_run

            png = plot_run(run_dir)
            if png:
                print(f"plot: {png}")
        print(f"run folder: {run_dir}")
    else:
        print(f"run_hil: no summary was written (monitor log: {run_dir / 'logs' / 'monitor.log'})", file=sys.stderr)
        failure = failure or "no-summary"
    if interrupted:
        print("run_hil: stopped by the user; every node was ended", file=sys.stderr)
        return 130
    return 1 if failure else 0


if __name__ == "__main__":
    raise SystemExit(main())
