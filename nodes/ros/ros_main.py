"""The one main() every node uses: init, spin, clean shutdown on Ctrl-C/SIGTERM, exit codes.

A process runs one node (``python -m nodes.plant.node``) or several composed in one executor
(``nodes/ros/container.py``, ROS 2 composition for rclpy): each node module describes itself
with a :class:`NodeSpec`. Exit 0 on a normal stop, 2 on a configuration error (the message names
the node and the parameter), and a traceback + 1 for anything unexpected while the graph runs
(printed, then the same clean-up).
SIGINT/SIGTERM at any moment give exit 0 without a traceback (nodes/common/interrupts.py): during
the clean-up further signals are ignored, so it always finishes, and the nodes are destroyed
before the context is shut down, a half-built one too (garbage-collected first: one left for the
interpreter's exit, after rclpy.shutdown, was the exit -11 seen after a bad parameter).
"""

from __future__ import annotations

import faulthandler
import gc
import os
import sys
import time
import traceback
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException

from nodes.common.interrupts import NodeInterrupted, cleaning_up, exiting, running, signals_received
from nodes.common.ros_env import apply_process_defaults


def make_executor() -> Any:
    """nodes/ros/lean_executor.LeanExecutor (the default: a cached wait set, callbacks called
    in place); OCTAVIA_EXECUTOR=single gives rclpy's SingleThreadedExecutor, =events its
    experimental EventsExecutor (seen here to spin a core and ignore SIGINT/SIGTERM)."""
    choice = os.environ.get("OCTAVIA_EXECUTOR", "lean")
    if choice == "single":
        from rclpy.executors import SingleThreadedExecutor

        return SingleThreadedExecutor()
    if choice == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor()
    if choice != "lean":
        raise ValueError(f"OCTAVIA_EXECUTOR={choice!r}: expected lean, single or events")
    from nodes.ros.lean_executor import LeanExecutor

    return LeanExecutor()


class NodeFinished(Exception):
    """Raised inside a callback to leave spin() normally (e.g. the scenario has ended)."""


@dataclass(frozen=True)
class NodeSpec:
    """How to build one node and end it: what its module's main() and a container need."""

    name: str
    factory: Callable[[], Any]
    config_errors: tuple[type[BaseException], ...] = ()
    on_exit: Callable[[Any], None] | None = None


def init(args: list[str] | None = None, **kwargs: Any) -> None:
    """``rclpy.init`` with the project's process defaults set first (LOCALHOST discovery unless the
    user chose otherwise): rcl reads them when the context is made, not when rclpy is imported."""
    apply_process_defaults()
    rclpy.init(args=args, **kwargs)


def run_node(spec: NodeSpec, args: list[str] | None = None) -> None:
    run_nodes([spec], args)


def run_nodes(specs: Sequence[NodeSpec], args: list[str] | None = None) -> None:
    """Build the nodes in order, spin them in one executor, end them in reverse order.

    A NodeFinished from any node ends the whole process normally (exit 0)."""
    nodes: list[tuple[NodeSpec, Any]] = []
    code = 0
    config_errors = tuple({e for spec in specs for e in spec.config_errors})
    building = ""
    executor = None
    # a crash in native code (rcl, DDS, a bus driver) prints every thread's Python stack to the
    # node's log instead of only an exit -11
    faulthandler.enable()
    running()  # from here a SIGINT/SIGTERM raises NodeInterrupted: cleaned up below
    try:
        init(args)
        executor = make_executor()
        for spec in specs:
            building = spec.name
            # no local name for the node: one left in this frame outlived the clean-up's collection and
            # was destroyed by the interpreter's exit, after rclpy.try_shutdown (see _end)
            nodes.append((spec, spec.factory()))
            executor.add_node(nodes[-1][1])
        building = ""
        executor.spin()
    except NodeFinished as done:
        if nodes and str(done):
            nodes[-1][1].get_logger().info(str(done))
    except config_errors as error:
        print(f"{building or specs[0].name}: configuration error: {error}", file=sys.stderr)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException, NodeInterrupted):
        pass
    except Exception as error:  # noqa: BLE001 - printed here so that the clean-up below sees it handled
        # A RuntimeError from rclpy is the stop itself when the context is already shut down (a take()
        # cut by the shutdown) or when a SIGINT/SIGTERM came in: NodeInterrupted raised inside a
        # pybind11 call reaches us as "RuntimeError: Unable to convert call argument" (seen in a CI
        # run: the monitor ended with exit 1 and that traceback after a Ctrl-C to its process group).
        stopping = not rclpy.ok() or bool(signals_received())
        if not (isinstance(error, RuntimeError) and stopping):
            traceback.print_exc()
            code = 1
    finally:
        cleaning_up()  # a second Ctrl-C (the launcher's, after the terminal's) is ignored now
        # a clean-up that hangs ends the process after CLEANUP_LIMIT_S with every thread's stack in its
        # log and exit 1 (faulthandler's own thread: it needs no GIL). Seen here about once in 35
        # Ctrl-Cs: rclpy's destroy_node spinning in native code with the GIL held, signals ignored.
        faulthandler.dump_traceback_later(CLEANUP_LIMIT_S, exit=True)
        _end(executor, nodes)
        faulthandler.cancel_dump_traceback_later()
        exiting()
    sys.exit(code)


CLEANUP_LIMIT_S = (
    60.0  # the flush, each on_exit (the monitor writes its summary and MCAP, the CAN bridge joins threads)
)
FLUSH_S = 2.0  # at the end, how long a process waits (in all) for its readers to acknowledge what it sent


def _flush(nodes: list[tuple[Any, Any]], budget_s: float = FLUSH_S) -> None:
    """Wait until every reliable reader has acknowledged the nodes' last messages (``budget_s`` at
    most): a composed plant that ended with its scenario player took its last 0.11 s of states
    with it, unsent to the monitor (a HIL case then failed its last check)."""
    deadline = time.monotonic() + budget_s
    for _, node in nodes:
        for publisher in node.publishers:
            if publisher.topic_name.endswith(("/rosout", "/parameter_events")):
                continue
            left_s = deadline - time.monotonic()
            if left_s <= 0:
                return
            try:
                publisher.wait_for_all_acked(Duration(nanoseconds=int(left_s * 1e9)))
            except Exception:  # noqa: BLE001 - a context already shut down by the signal: nothing to wait for
                return


def _end(executor: Any, nodes: list[tuple[Any, Any]]) -> None:
    """Executor, each node's on_exit, the readers' acknowledgements, then each node's destroy_node,
    then a collection, then the context. on_exit first: rclpy's wait_for_all_acked holds the GIL,
    and the CAN bridge's bus thread, still broadcasting, went silent for the flush's 2 s and then
    sent once more (a HIL check counted that as a timeout of every frame)."""
    if executor is not None:
        executor.shutdown()  # releases the handles the lean executor holds for its wait set
    for spec, node in reversed(nodes):
        if spec.on_exit is not None:
            spec.on_exit(node)
    _flush(nodes)
    for _, node in reversed(nodes):
        node.destroy_node()
    node = None  # the loop's name would keep the last node alive past the collection below
    nodes.clear()
    gc.collect()  # a node whose constructor raised (a reference cycle) goes while rcl is up
    rclpy.try_shutdown()
