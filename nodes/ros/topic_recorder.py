"""Records every topic of the graph into one MCAP file, as rosbag2 does (CDR + ros2msg schemas).

    python -m nodes.ros.topic_recorder --out run.mcap [--topics /plant/state /can/rx ...]

Topics are discovered while running (a node that starts later is recorded from then on) and
taken serialized (no decode/encode round trip). Ctrl-C or SIGTERM closes the file completely:
`ros2 bag info run.mcap` and Foxglove open it. The run's metadata goes into the file.
"""

from __future__ import annotations

import argparse
import functools
import os
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from nodes.common.mcap_recorder import McapRecorder
from nodes.common.ros2msg_schema import SchemaError
from nodes.ros import ros_main
from nodes.ros.qos import RECORD_QOS
from nodes.ros.topic_echo import import_type

ROOT = Path(__file__).resolve().parents[2]
SKIP = {"/rosout", "/parameter_events"}


def run_metadata(argv: list[str]) -> dict[str, str]:
    try:
        revision = subprocess.run(
            ["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True, timeout=5
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        revision = ""
    return {
        "started_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
        "host": socket.gethostname(),
        "ros_domain_id": os.environ.get("ROS_DOMAIN_ID", "0"),
        "ros_automatic_discovery_range": os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", ""),
        "command": " ".join(argv),
        "git_revision": revision,
    }


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(prog="topic_recorder", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True, help="the .mcap file to write")
    parser.add_argument("--topics", nargs="*", help="only these topics (default: all but /rosout, /parameter_events)")
    args, ros_args = parser.parse_known_args(argv)
    ros_main.init(ros_args)
    node = rclpy.create_node("topic_recorder")
    recorder = McapRecorder(args.out, run_metadata(["topic_recorder", *argv]))
    subscribed: dict[str, Any] = {}
    flowing: set[str] = set()

    def on_raw(topic: str, data: bytes) -> None:
        now = time.time_ns()
        recorder.write(topic, data, log_time_ns=now, publish_time_ns=now)
        if topic not in flowing:  # "recording" means subscribed; this line means matched and receiving
            flowing.add(topic)
            node.get_logger().info(f"first message on {topic}")

    def discover() -> None:
        for topic, types in node.get_topic_names_and_types():
            if topic in subscribed or topic in SKIP or (args.topics and topic not in args.topics):
                continue
            try:
                msg_type = import_type(types[0])
                recorder.add_topic(topic, types[0])
            except (ImportError, AttributeError, SchemaError) as error:
                node.get_logger().warning(f"not recording {topic} [{types[0]}]: {error}")
                subscribed[topic] = None
                continue
            qos = (
                RECORD_QOS
                if topic != "/diagnostics"
                else QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
            )
            subscribed[topic] = node.create_subscription(
                msg_type, topic, functools.partial(on_raw, topic), qos, raw=True
            )
            node.get_logger().info(f"recording {topic} [{types[0]}]")

    node.create_timer(0.5, discover, clock=Clock(clock_type=ClockType.STEADY_TIME))
    discover()
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if rclpy.ok():
            raise
    finally:
        recorder.close()
        print(
            f"topic_recorder: {recorder.messages} messages on {sum(1 for s in subscribed.values() if s)} topics -> {args.out}",
            file=sys.stderr,
        )
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
