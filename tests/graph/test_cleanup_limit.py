"""A node process whose clean-up hangs ends by itself (nodes/ros/ros_main.py: faulthandler's watchdog,
which needs no GIL), with every thread's stack in its log and exit 1, instead of hanging its launcher
and every test that waits for it. The limit is cut to 1 s in the child; its on_exit sleeps 30 s."""

from __future__ import annotations

import sys
import time

import pytest

pytestmark = pytest.mark.graph

CHILD = """
import time
import rclpy.node
from nodes.ros import ros_main

ros_main.CLEANUP_LIMIT_S = 1.0

class Hanging(rclpy.node.Node):
    def __init__(self):
        super().__init__("hanging")
        self.create_timer(0.05, self.done)

    def done(self):
        raise ros_main.NodeFinished("done")

ros_main.run_node(ros_main.NodeSpec("hanging", Hanging, on_exit=lambda node: time.sleep(30.0)))
"""


def test_a_clean_up_that_hangs_ends_after_the_limit_with_its_stacks_and_exit_1(procs):
    started = time.monotonic()
    proc = procs.start("hanging", [sys.executable, "-c", CHILD])
    code = proc.wait(timeout=25)
    log = procs.log("hanging")
    assert code == 1, log
    assert time.monotonic() - started < 20.0
    assert "Timeout (0:00:01)!" in log and "<lambda>" in log and "_end" in log, log  # where it hung


def test_a_clean_up_within_the_limit_is_not_cut(procs):
    proc = procs.start("quick", [sys.executable, "-c", CHILD.replace("time.sleep(30.0)", "time.sleep(0.2)")])
    assert proc.wait(timeout=25) == 0, procs.log("quick")
    assert "Timeout" not in procs.log("quick")
