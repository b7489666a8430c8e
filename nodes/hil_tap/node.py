"""HIL test tap: records what the checks need beside the monitor's topics: every CAN frame on the
bus (with its bus time and the sim time it was seen at), every /diagnostics key-value, and the
plant's true state when a sensor interposer runs. Not a lockstep participant; it only listens.
"""

from __future__ import annotations

import csv
import json
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import can
from diagnostic_msgs.msg import DiagnosticArray
from octavia_hil_interfaces.msg import PlantState as PlantStateMsg
from rclpy.node import Node

from can_bridge.bus_factory import BusChoice, open_bus
from can_bridge.errors import CanBridgeError
from nodes.common.convert import stamp_to_ns
from nodes.common.node_params import NodeParamError
from nodes.hiltest import topics
from nodes.hiltest.recording import CAN_FRAMES_CSV, DIAGNOSTICS_CSV
from nodes.monitor.node import TopicCsv
from nodes.ros.params import declare_and_read
from nodes.ros.qos import DIAGNOSTICS_QOS, RECORD_QOS
from nodes.ros.ros_main import NodeSpec, run_node


@dataclass(frozen=True)
class TapConfig:
    run_dir: str = "runs/latest"
    interface: str = ""  # python-can interface of the graph's bus ("" = no CAN recording)
    channel: str = ""
    record_true_state: bool = False  # a sensor interposer runs: also record /plant/state_true

    def validate(self) -> None:
        if not self.run_dir:
            raise NodeParamError("run_dir", self.run_dir, "a writable folder")
        if bool(self.interface) != bool(self.channel):
            raise NodeParamError("channel", self.channel, "both interface and channel, or neither")


class TapNode(Node):
    def __init__(self) -> None:
        super().__init__("hil_tap")
        self.cfg = declare_and_read(self, TapConfig)
        self.cfg.validate()
        data = Path(self.cfg.run_dir) / "data"
        data.mkdir(parents=True, exist_ok=True)
        self.meta_path = Path(self.cfg.run_dir) / "tap_meta.json"
        self.sim_s = 0.0
        self.first_state_wall_s: float | None = None
        self.lock = threading.Lock()
        self.diag_file = (data / DIAGNOSTICS_CSV).open("w", newline="", encoding="utf-8")
        self.diag = csv.writer(self.diag_file)
        self.diag.writerow(["sim_s", "wall_s", "stamp_s", "name", "level", "message", "key", "value"])
        self.create_subscription(PlantStateMsg, topics.resolved(topics.PLANT_STATE), self._on_state, RECORD_QOS)
        self.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._on_diag, DIAGNOSTICS_QOS)
        self.true_csv = None
        if self.cfg.record_true_state:
            self.true_csv = TopicCsv(data / f"{topics.csv_stem(topics.PLANT_STATE_TRUE)}.csv", PlantStateMsg)
            self.create_subscription(
                PlantStateMsg, topics.resolved(topics.PLANT_STATE_TRUE), self.true_csv.write, RECORD_QOS
            )
        self.bus = None
        self.frames = 0
        self.stop = threading.Event()
        if self.cfg.interface:
            try:
                self.bus = open_bus(BusChoice(self.cfg.interface, self.cfg.channel, None, "hil_tap"))
            except CanBridgeError as error:
                raise NodeParamError("interface", self.cfg.interface, f"an openable bus ({error})") from error
            self.can_file = (data / CAN_FRAMES_CSV).open("w", newline="", encoding="utf-8")
            self.can = csv.writer(self.can_file)
            self.can.writerow(["sim_s", "wall_s", "id", "extended", "dlc", "data"])
            self.thread = threading.Thread(target=self._can_loop, name="hil_tap_can", daemon=True)
            self.thread.start()
        self.get_logger().info(
            f"tap: CAN {'on ' + self.cfg.channel if self.bus else 'not recorded'}, diagnostics"
            f"{', true plant state' if self.true_csv else ''} -> {data}"
        )

    def _on_state(self, msg: PlantStateMsg) -> None:
        self.sim_s = stamp_to_ns(msg.header.stamp) / 1e9
        if self.first_state_wall_s is None:
            self.first_state_wall_s = time.time()

    def _on_diag(self, msg: DiagnosticArray) -> None:
        """sim_s: the plant time when the tap got it; stamp_s: the array's own stamp, the plant time
        the CAN bridge's readings belong to (its fault memory and measuring blocks), on the same base."""
        wall = time.time()
        stamp_s = stamp_to_ns(msg.header.stamp) / 1e9
        for status in msg.status:
            level = status.level[0] if isinstance(status.level, (bytes, bytearray)) else int(status.level)
            for kv in status.values:
                self.diag.writerow(
                    [
                        f"{self.sim_s:.6f}",
                        f"{wall:.6f}",
                        f"{stamp_s:.6f}",
                        status.name,
                        level,
                        status.message,
                        kv.key,
                        kv.value,
                    ]
                )

    def _can_loop(self) -> None:
        bus = self.bus
        if bus is None:
            raise RuntimeError("hil_tap: the CAN recording thread needs an open bus")
        while not self.stop.is_set():
            try:
                message = bus.recv(timeout=0.2)
            except (can.CanError, OSError):
                time.sleep(0.1)
                continue
            except Exception as error:  # noqa: BLE001 - python-can-remote's WebsocketClosed: the bus server ended
                self.get_logger().warning(f"tap: CAN recording ended: {error}")
                return
            if message is None or message.is_error_frame:
                continue
            with self.lock:
                self.can.writerow(
                    [
                        f"{self.sim_s:.6f}",
                        f"{message.timestamp:.6f}",
                        message.arbitration_id,
                        int(message.is_extended_id),
                        message.dlc,
                        bytes(message.data).hex(),
                    ]
                )
                self.frames += 1

    def finish(self) -> None:
        self.stop.set()
        if self.bus is not None:
            self.thread.join(timeout=2.0)
            with self.lock:
                self.can_file.close()
            try:
                self.bus.shutdown()
            except Exception:  # noqa: BLE001 - python-can-remote raises OSError/WebsocketClosed on a closed socket
                pass
        self.diag_file.close()
        if self.true_csv is not None:
            self.true_csv.close()
        self.meta_path.write_text(
            json.dumps(
                {"first_state_wall_s": self.first_state_wall_s, "can_frames": self.frames, "last_sim_s": self.sim_s}
            ),
            encoding="utf-8",
        )


SPEC = NodeSpec("hil_tap", TapNode, (NodeParamError,), on_exit=lambda node: node.finish())


def main(args: list[str] | None = None) -> None:
    run_node(SPEC, args)


if __name__ == "__main__":
    main()
