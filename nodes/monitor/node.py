"""Run monitor: records the graph's topics into the run folder (CSV per topic and one MCAP file
with ROS 2 schemas, readable by `ros2 bag info/play` and Foxglove) and writes summary.json.

Not a lockstep participant: it only listens (reliable, deep queues) and never slows the graph.
With ``summary_end_s`` set it ends by itself once that state is recorded and the topics are quiet
(nodes/monitor/run_end.py): run_hil waits for that instead of cutting a backlog off with a SIGINT.
"""

from __future__ import annotations

from nodes.common.interrupts import end_quietly_on_signals

end_quietly_on_signals(__name__)  # first: a Ctrl-C during the imports below ends it quietly too

import csv
import functools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from octavia_hil_interfaces.msg import (
    ClutchCommand,
    ClutchStatus,
    DriverInput,
    GearCommand,
    MeasuredVehicleData,
    ShiftStatus,
)
from octavia_hil_interfaces.msg import PlantState as PlantStateMsg
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.serialization import serialize_message

from nodes.common.convert import stamp_to_ns
from nodes.common.mcap_recorder import McapRecorder
from nodes.common.node_params import NodeParamError
from nodes.common.typed_config import described, ranged
from nodes.monitor.run_end import RunEnd
from nodes.monitor.summary import RunSummary
from nodes.ros.params import declare_and_read
from nodes.ros.qos import RECORD_QOS
from nodes.ros.ros_main import NodeFinished, NodeSpec, run_node

TOPICS: dict[str, type] = {
    "plant/state": PlantStateMsg,
    "driver/input": DriverInput,
    "shift/status": ShiftStatus,
    "shift/gear_command": GearCommand,
    "clutch/status": ClutchStatus,
    "clutch/command": ClutchCommand,
    "can/measured": MeasuredVehicleData,
}


@dataclass(frozen=True)
class MonitorNodeConfig:
    run_dir: str = described("the run folder: data/*.csv per topic, run.mcap, summary.json", default="runs/latest")
    plant_physics_rate_hz: int = ranged(
        0,
        20000,
        "Hz",
        default=0,
        description="the plant's physics rate: the summary's simulated time is its "
        "step index over this (0 = the span of the recorded stamps)",
    )
    summary_end_s: float = ranged(
        0.0,
        1e6,
        "s",
        default=0.0,
        description="model time the summary ends at (run_hil: the scenario's end in lockstep); later states "
        "are recorded, not summarised (0 = summarise every state)",
    )

    def validate(self) -> None:
        if not self.run_dir:
            raise NodeParamError("run_dir", self.run_dir, "a writable folder path")


def _type_name(msg_type: type) -> str:
    """'octavia_hil_interfaces/msg/PlantState' from the generated class."""
    return f"{msg_type.__module__.split('.')[0]}/msg/{msg_type.__name__}"


class TopicCsv:
    """One CSV per topic: t_s (header stamp) then the message's scalar fields."""

    def __init__(self, path: Path, msg_type: type[Any]) -> None:  # a generated ROS message class
        self.names = [
            n
            for n, t in msg_type.get_fields_and_field_types().items()
            if n != "header" and "[" not in t and "/" not in t
        ]
        self.file: IO[str] = path.open("w", newline="", encoding="utf-8")
        self.writer = csv.writer(self.file)
        self.writer.writerow(["t_s", *self.names])
        self.rows = 0

    def write(self, msg: Any) -> None:
        row = [f"{stamp_to_ns(msg.header.stamp) / 1e9:.6f}"]
        for name in self.names:
            value = getattr(msg, name)
            row.append(
                f"{value:.9g}" if isinstance(value, float) else str(int(value)) if isinstance(value, bool) else value
            )
        self.writer.writerow(row)
        self.rows += 1

    def close(self) -> None:
        self.file.close()


class MonitorNode(Node):
    def __init__(self) -> None:
        super().__init__("monitor")
        self.cfg = declare_and_read(self, MonitorNodeConfig)
        self.cfg.validate()
        self.run_dir = Path(self.cfg.run_dir)
        (self.run_dir / "data").mkdir(parents=True, exist_ok=True)
        self.summary = RunSummary(physics_rate_hz=self.cfg.plant_physics_rate_hz, window_end_s=self.cfg.summary_end_s)
        self.recorders: dict[str, TopicCsv] = {}
        self.resolved: dict[str, str] = {}
        self.mcap = McapRecorder(self.run_dir / "run.mcap", {"run_dir": str(self.run_dir)})
        for topic, msg_type in TOPICS.items():
            name = topic.replace("/", "_")
            self.recorders[topic] = TopicCsv(self.run_dir / "data" / f"{name}.csv", msg_type)
            self.resolved[topic] = self.resolve_topic_name(topic)  # /car1/plant/state in a namespace
            self.mcap.add_topic(self.resolved[topic], _type_name(msg_type))
            self.create_subscription(msg_type, topic, functools.partial(self._on_msg, topic), RECORD_QOS)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(1.0, self._flush, clock=steady)
        self.run_end = RunEnd()
        if self.cfg.summary_end_s > 0:
            self.create_timer(0.25, lambda: self._end_when_done(steady), clock=steady)
        self.get_logger().info(f"recording {len(TOPICS)} topics into {self.run_dir / 'data'}")

    def _on_msg(self, topic: str, msg: Any) -> None:
        self.recorders[topic].write(msg)
        stamp_ns = stamp_to_ns(msg.header.stamp)
        self.mcap.write(self.resolved[topic], serialize_message(msg), log_time_ns=stamp_ns, publish_time_ns=stamp_ns)
        if topic == "plant/state":
            self.summary.add_state(msg, stamp_to_ns(msg.header.stamp) / 1e9)
        elif topic == "shift/status":
            self.summary.add_shift_status(msg)
        self.run_end.on_message(self.summary.window_complete)

    def _end_when_done(self, steady: Clock) -> None:
        if self.run_end.tick(steady.now().nanoseconds / 1e9):
            raise NodeFinished(
                f"the scenario's end ({self.cfg.summary_end_s:g} s) is recorded and the topics are quiet"
            )

    def _flush(self) -> None:
        for recorder in self.recorders.values():
            recorder.file.flush()

    def finish(self) -> None:
        for recorder in self.recorders.values():
            recorder.close()
        self.mcap.close()
        data = self.summary.to_dict()
        data["rows_per_topic"] = {self.resolved[t]: r.rows for t, r in self.recorders.items()}
        (self.run_dir / "summary.json").write_text(json.dumps(data, indent=2), encoding="utf-8")


SPEC = NodeSpec("monitor", MonitorNode, (NodeParamError,), on_exit=lambda node: node.finish())


def main(args: list[str] | None = None) -> None:
    run_node(SPEC, args)


if __name__ == "__main__":
    main()
