"""The one main() every node uses: init, spin, clean shutdown on Ctrl-C/SIGTERM, exit codes.

Exit 0 on a normal stop, 2 on a configuration error (message names the parameter), and a
traceback + 1 for anything unexpected while the graph is still running.
"""
from __future__ import annotations

import os
import sys
from typing import Any, Callable

import rclpy
from rclpy.executors import ExternalShutdownException


def make_executor() -> Any:
    """The classic SingleThreadedExecutor; OCTAVIA_EXECUTOR=events tries rclpy's experimental
    EventsExecutor (far less overhead per callback, but seen here not to react to SIGINT, so it is
    not the default)."""
    if os.environ.get("OCTAVIA_EXECUTOR", "single") != "events":
        from rclpy.executors import SingleThreadedExecutor
        return SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor
    return EventsExecutor()


class NodeFinished(Exception):
    """Raised inside a callback to leave spin() normally (e.g. the scenario has ended)."""


def run_node(name: str, factory: Callable[[], Any], config_errors: tuple[type[BaseException], ...] = (),
             args: list[str] | None = None, on_exit: Callable[[Any], None] | None = None) -> None:
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = factory()
        rclpy.spin(node, executor=make_executor())
    except NodeFinished as done:
        if node is not None and str(done):
            node.get_logger().info(str(done))
    except config_errors as error:
        print(f"{name}: configuration error: {error}", file=sys.stderr)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RuntimeError:
        if rclpy.ok():          # a real failure, not a take() interrupted by the shutdown signal
            raise
    finally:
        if node is not None:
            if on_exit is not None:
                on_exit(node)
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    sys.exit(code)
