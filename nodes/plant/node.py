"""ROS 2 node around the pure plant model: inputs in, state out, two clock modes.

lockstep: publishes /clock and /plant/state at every control period and integrates the next
period only once every participant answered (nodes/common/lockstep.py); results do not depend on
machine load. realtime: a deadline-paced thread steps the physics at its own rate (1 kHz), so a command is
applied within one physics step of its arrival, and publishes every publish period; a watchdog
applies a safe input when a command stream goes stale. The loop's timing and the closed-loop
latency (state published -> controller -> command applied) are measured and reported.

Over 400 lines: one node's wiring for two clock modes (lockstep and realtime) that share the same
topics, guards and diagnostics; the physics, parameters and input guard are elsewhere (model.py,
node_config.py).
"""

from __future__ import annotations

from nodes.common.interrupts import end_quietly_on_signals

end_quietly_on_signals(__name__)  # first: a Ctrl-C during the imports below ends it quietly too

import gc
import json
import time
from dataclasses import replace
from typing import Any, Protocol

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from octavia_hil_interfaces.msg import ClutchCommand, DriverInput, GearCommand
from octavia_hil_interfaces.msg import PlantState as PlantStateMsg
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from nodes.common.convert import fill_msg, ns_to_stamp, stamp_to_ns
from nodes.common.lockstep import LockstepGate, pace_allows
from nodes.common.node_params import NodeParamError
from nodes.common.realtime import LoopStats, PacedLoop, RealtimeRequest, apply_realtime, percentiles
from nodes.plant.model import PlantModel
from nodes.plant.node_config import (
    DIAGNOSTICS_RECENT_SAMPLES,
    LATENCY_WARMUP_S,
    PARTICIPANT_TOPICS,
    STATE_REPEAT_TOPIC,
    InputGuard,
    PlantNodeConfig,
    safe_inputs,
)
from nodes.plant.params import ParameterError, load_params
from nodes.plant.state import PlantInputs
from nodes.ros.params import declare_and_read
from nodes.ros.qos import COMMAND_QOS, DIAGNOSTICS_QOS
from nodes.ros.ros_main import NodeSpec, run_node


class _StampedMsg(Protocol):
    """A command message with a std_msgs/Header (driver, clutch and gear commands)."""

    @property
    def header(self) -> Any: ...


class PlantNode(Node):
    def __init__(self) -> None:
        super().__init__("plant")
        self.cfg = declare_and_read(self, PlantNodeConfig)
        self.cfg.validate()
        if self.get_parameter("use_sim_time").value:
            raise NodeParamError(
                "use_sim_time",
                True,
                "false",
                message=(
                    "parameter 'use_sim_time' = true is refused: the plant is the clock source (it publishes /clock "
                    "in lockstep) and cannot wait for a clock of its own; give use_sim_time to the other nodes"
                ),
            )
        self.params = load_params(self.cfg.params_file)
        self.model = PlantModel(self.params, dt_s=1.0 / self.cfg.physics_rate_hz)
        self.model.reset(vehicle_speed_m_s=self.cfg.initial_speed_m_s, gear=self.cfg.initial_gear)
        self.steps_per_publish = self.cfg.physics_rate_hz // self.cfg.publish_rate_hz
        self.period_ns = 1_000_000_000 // self.cfg.publish_rate_hz
        self.inputs = PlantInputs(target_gear=self.cfg.initial_gear)
        self.pedal_limits = {"shift": 1.0, "clutch": 1.0}  # the engine sees min(driver pedal, these) ...
        self.clutch_pedal_floor = 0.0  # ... raised to this (the clutch's torque-increase request; engine_pedal)
        self.guard = InputGuard()
        self.logged_rejections: set[tuple[str, str]] = set()
        self.last_stamp_ns: dict[str, int] = {}
        self.out_of_step = 0  # commands ignored because they answered an older step
        self.last_input_wall_s = {name: time.monotonic() for name in PARTICIPANT_TOPICS}
        self.stale_inputs: set[str] = set()
        self.overruns = 0
        # realtime: controller commands carry the stamp of the state they answer; latency is
        # measured from that state's publication to the physics step that applies the command.
        # every command received since the last physics step: each is one closed-loop event (a burst
        # of late commands counts once per command, not once per step)
        self.pending_latency: dict[str, list[int]] = {"clutch": [], "shift": []}
        self.loop_latency_ms: dict[str, list[float]] = {"clutch": [], "shift": []}
        self.receipt_latency_ms: dict[str, list[float]] = {"clutch": [], "shift": []}  # state -> command received
        # Start-up is not the steady state (first matches, a late joiner draining its queue of
        # states once): a source's commands in the LATENCY_WARMUP_S after its first are counted, not timed.
        self.first_command_wall_s: dict[str, float] = {}
        self.latency_warmup_events: dict[str, int] = {"clutch": 0, "shift": 0}
        self.latency_warmup_max_ms: dict[str, float] = {"clutch": 0.0, "shift": 0.0}

        self.input_topics = {k: self.resolve_topic_name(v) for k, v in PARTICIPANT_TOPICS.items()}  # for the logs
        self.state_pub = self.create_publisher(PlantStateMsg, "plant/state", COMMAND_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", DIAGNOSTICS_QOS)
        self.create_subscription(DriverInput, "driver/input", self._on_driver, COMMAND_QOS)
        self.create_subscription(ClutchCommand, "clutch/command", self._on_clutch, COMMAND_QOS)
        self.create_subscription(GearCommand, "shift/gear_command", self._on_gear, COMMAND_QOS)
        if self.cfg.clock_mode == "lockstep":
            self.create_timer(1.0, self._publish_diagnostics)
            self.clock_pub = self.create_publisher(Clock, "/clock", COMMAND_QOS)  # absolute: use_sim_time reads /clock
            # The current step again while the plant waits for answers (late joiners, a lost first message):
            # never on plant/state, where each message is a new state.
            self.repeat_pub = self.create_publisher(PlantStateMsg, STATE_REPEAT_TOPIC, COMMAND_QOS)
            self.published_ns: int | None = None  # the newest stamp published on plant/state
            self.heard_from: set[str] = set()  # participants that answered at least once
            self.paused_for: list[str] = []  # participants gone from the graph (the simulation holds)
            self.gate = LockstepGate(self.cfg.lockstep_participants, self.cfg.lockstep_timeout_s)
            self.gate.start_step(0, time.monotonic(), timeout_s=self.cfg.lockstep_startup_timeout_s)
            self._announce()
            # Re-announce the current step until answered (covers discovery) and time out dead peers.
            self.create_timer(0.1, self._lockstep_tick)
            self.last_step_wall_s: float | None = None  # wall time of the last step (real-time factor limit)
            if self.cfg.lockstep_max_real_time_factor > 0.0:
                self.create_timer(self.period_ns * 1e-9 / 2.0, self._lockstep_paced_tick)
        else:
            for note in apply_realtime(
                RealtimeRequest(
                    self.cfg.rt_fifo_priority, self.cfg.rt_lock_memory, self.cfg.rt_cpu, self.cfg.rt_freeze_gc
                )
            ):
                self.get_logger().info(f"real-time: {note}")
            # The physics thread asks for /diagnostics right after each second's last state (the 100th
            # at 100 Hz), so the report's GIL time (~0.5 ms) falls in the 10 ms before the next one; a
            # 1 s timer has a fixed phase to the publish grid and, in some runs, landed just before a
            # publish each second (publish jitter p99 ~1-2 ms in those runs, 0.07 ms in others).
            self.diagnostics_due = self.create_guard_condition(self._publish_diagnostics)
            self.publishes_per_diagnostics = self.cfg.publish_rate_hz
            self.diagnostics_requested_at_publish = 0
            idle = (lambda: gc.collect(0)) if self.cfg.rt_freeze_gc else None
            self.next_publish_step = self.steps_per_publish
            # Sleep until rt_spin_s before each 1 ms deadline, spin the rest (0.15 ms: ~15 % of a core).
            self.loop = PacedLoop(
                1.0 / self.cfg.physics_rate_hz, self._realtime_cycle, spin_s=self.cfg.rt_spin_s, idle=idle
            )
            self.publish_stats = LoopStats(1.0 / self.cfg.publish_rate_hz)
            self.last_publish_s: float | None = None
            self.loop.start()
        self.get_logger().info(
            f"plant up: {self.cfg.clock_mode}, physics {self.cfg.physics_rate_hz} Hz, state {self.cfg.publish_rate_hz} Hz, "
            f"participants {list(self.cfg.lockstep_participants) if self.cfg.clock_mode == 'lockstep' else '-'}"
        )

    # --- inputs ------------------------------------------------------------------------------
    def _in_sequence(self, source: str, msg: _StampedMsg) -> bool:
        """Only a command for the current step (lockstep) or a newer one (realtime) may change the
        inputs: a repeated answer to a re-announced earlier state must not overwrite a newer one."""
        stamp_ns = stamp_to_ns(msg.header.stamp)
        if self.cfg.clock_mode == "lockstep":
            if stamp_ns != self.gate.stamp_ns:
                self.out_of_step += 1
                return False
        elif stamp_ns < self.last_stamp_ns.get(source, -1):
            self.out_of_step += 1
            return False
        self.last_stamp_ns[source] = stamp_ns
        return True

    def _accept(self, source: str, msg: _StampedMsg, names: tuple[str, ...]) -> bool:
        if not self._in_sequence(source, msg):
            return False
        problem = self.guard.check(msg, names)
        if problem:
            self.guard.rejected += 1
            text = f"rejected {self.input_topics[source]}: {problem}; holding the last good value"
            kind = (source, problem.split("=")[0].split(" outside")[0])
            if kind not in self.logged_rejections:  # each new kind of problem is always logged
                self.logged_rejections.add(kind)
                self.get_logger().warning(text)
            else:
                self.get_logger().warning(text, throttle_duration_sec=1.0)
            return False
        self.last_input_wall_s[source] = time.monotonic()
        if source in self.stale_inputs:
            self.stale_inputs.discard(source)
            self.get_logger().info(f"{self.input_topics[source]} alive again")
        return True

    def _on_driver(self, msg: DriverInput) -> None:
        names = ("accelerator_pedal", "brake_pedal", "steering_wheel_angle_rad", "road_grade_rad")
        if self._accept("driver", msg, names):
            self.inputs = replace(
                self.inputs,
                kickdown=bool(msg.kickdown),
                accelerator_pedal=float(msg.accelerator_pedal),
                brake_pedal=float(msg.brake_pedal),
                steering_wheel_angle_rad=float(msg.steering_wheel_angle_rad),
                road_grade_rad=float(msg.road_grade_rad),
            )
        self._lockstep_offer("driver", msg)

    def _on_clutch(self, msg: ClutchCommand) -> None:
        if self._accept(
            "clutch", msg, ("release_travel_setpoint_mm", "accelerator_pedal_limit", "accelerator_pedal_floor")
        ):
            self.inputs = replace(self.inputs, release_travel_setpoint_mm=float(msg.release_travel_setpoint_mm))
            self.pedal_limits["clutch"] = float(msg.accelerator_pedal_limit) if msg.engine_intervention else 1.0
            self.clutch_pedal_floor = float(msg.accelerator_pedal_floor) if msg.engine_intervention else 0.0
            self._note_receipt("clutch", msg)
        self._lockstep_offer("clutch", msg)

    def _on_gear(self, msg: GearCommand) -> None:
        if self._accept("shift", msg, ("target_gear", "shift_force_n", "accelerator_pedal_limit")):
            self.pedal_limits["shift"] = float(msg.accelerator_pedal_limit) if msg.engine_intervention else 1.0
            self.inputs = replace(self.inputs, target_gear=int(msg.target_gear), shift_force_n=float(msg.shift_force_n))
            self._note_receipt("shift", msg)
        self._lockstep_offer("shift", msg)

    def _note_receipt(self, source: str, msg: _StampedMsg) -> None:
        if self.cfg.clock_mode != "realtime":
            return
        stamp_ns = stamp_to_ns(msg.header.stamp)
        first = self.first_command_wall_s.setdefault(source, time.monotonic())
        if time.monotonic() - first < LATENCY_WARMUP_S:
            self.latency_warmup_events[source] += 1
            self.latency_warmup_max_ms[source] = max(
                self.latency_warmup_max_ms[source], (time.time_ns() - stamp_ns) / 1e6
            )
            return
        self.pending_latency[source].append(stamp_ns)
        if len(self.receipt_latency_ms[source]) < 1_000_000:
            self.receipt_latency_ms[source].append((time.time_ns() - stamp_ns) / 1e6)

    def _apply_safe_inputs(self) -> PlantInputs:
        return safe_inputs(
            self.inputs,
            self.pedal_limits,
            self.stale_inputs,
            self.cfg,
            self.model.state.gear_engaged,
            self.clutch_pedal_floor,
        )

    # --- lockstep ----------------------------------------------------------------------------
    def _lockstep_ready(self) -> bool:
        """Every participant answered; at step 0 also every expected reader (recorders) is matched,
        so nothing of the run goes unrecorded."""
        if not self.gate.ready():
            return False
        if self.gate.stamp_ns == 0 and self.state_pub.get_subscription_count() < self.cfg.lockstep_min_subscribers:
            return time.monotonic() - self.gate.step_started_wall_s > self.cfg.lockstep_startup_timeout_s
        return True

    def _lockstep_offer(self, source: str, msg: _StampedMsg) -> None:
        if self.cfg.clock_mode != "lockstep":
            return
        self.heard_from.add(source)
        if self.gate.offer(source, stamp_to_ns(msg.header.stamp), True) and self._lockstep_ready() and self._paced():
            self._lockstep_advance()

    def _readers_matched(self) -> bool:
        return self.state_pub.get_subscription_count() >= self.cfg.lockstep_min_subscribers

    def _announce(self) -> None:
        """The current step: on plant/state the first time (step 0 once the expected readers are
        matched, so the recorders get it), on plant/state_repeat every later time."""
        if self.published_ns != self.gate.stamp_ns and (self.gate.stamp_ns != 0 or self._readers_matched()):
            self._publish_state()
        else:
            self._publish_state(repeat=True)

    def _paced(self) -> bool:
        """The real-time factor limit allows the next step now (``lockstep_max_real_time_factor``)."""
        return pace_allows(
            self.period_ns, self.last_step_wall_s, time.monotonic(), self.cfg.lockstep_max_real_time_factor
        )

    def _lockstep_paced_tick(self) -> None:
        """With a real-time factor limit: the steps that were answered before the wall clock allowed them."""
        if self._lockstep_ready() and self._paced():
            self._lockstep_advance()

    def _lockstep_advance(self) -> None:
        self.last_step_wall_s = time.monotonic()
        if self.published_ns != self.gate.stamp_ns:
            self._publish_state()  # step 0 went out on the repeat topic only: the recorders get it now
        self.model.step(self._apply_safe_inputs(), n_steps=self.steps_per_publish)
        self.gate.start_step(self.gate.stamp_ns + self.period_ns, time.monotonic())
        self._publish_state()

    def _participants_left(self) -> list[str]:
        """Participants awaited that answered before and whose publisher has left the graph (a scenario
        player that finished): nobody is there to answer, so the simulation holds instead of running on
        with their safe input. A participant that hangs (still in the graph) is timed out as before."""
        return [
            p
            for p in self.gate.waiting_for()
            if p in self.heard_from and self.count_publishers(self.input_topics[p]) == 0
        ]

    def _lockstep_tick(self) -> None:
        left = self._participants_left()
        if left:
            if left != self.paused_for:
                self.get_logger().warning(
                    f"lockstep: {', '.join(left)} left the graph at t={self.gate.stamp_ns / 1e9:.3f} s: holding the "
                    "simulation there (no safe input: nobody is there to answer)"
                )
            self.paused_for = left
            self.gate.step_started_wall_s = time.monotonic()  # no time-out while nobody is there
            self._announce()
            return
        self.paused_for = []
        newly_stale = self.gate.expire(time.monotonic())
        if newly_stale:
            self.stale_inputs.update(newly_stale)
            self.get_logger().error(
                f"lockstep: no answer from {', '.join(newly_stale)} within {self.cfg.lockstep_timeout_s} s at "
                f"t={self.gate.stamp_ns / 1e9:.3f} s; applying the safe input and no longer waiting for it"
            )
        if self._lockstep_ready() and self._paced():
            self._lockstep_advance()
        elif not self._lockstep_ready():
            self._announce()  # re-announce: late joiners and lost first messages

    # --- realtime ----------------------------------------------------------------------------
    def _realtime_cycle(self, cycle: int) -> None:
        """One paced physics cycle (own thread): integrate up to wall time, publish when due."""
        now = time.monotonic()
        for source, last in self.last_input_wall_s.items():
            if now - last > self.cfg.command_timeout_s and source not in self.stale_inputs:
                self.stale_inputs.add(source)
                self.get_logger().warning(
                    f"{self.input_topics[source]} stale for > {self.cfg.command_timeout_s} s: safe input applied"
                )
        due_steps = cycle + 1 - self.model.state.step_index
        if due_steps > 1:
            self.overruns += 1  # cycles were skipped: catch up the physics, count it
        if due_steps > 0:
            self.model.step(self._apply_safe_inputs(), n_steps=due_steps)
            applied_ns = time.time_ns()
            for source in ("clutch", "shift"):
                pending, self.pending_latency[source] = self.pending_latency[source], []
                if len(self.loop_latency_ms[source]) < 1_000_000:
                    self.loop_latency_ms[source].extend((applied_ns - stamp_ns) / 1e6 for stamp_ns in pending)
        if self.model.state.step_index >= self.next_publish_step:
            behind = (self.model.state.step_index - self.next_publish_step) // self.steps_per_publish
            self.next_publish_step += (behind + 1) * self.steps_per_publish
            began = time.perf_counter()
            interval = None if self.last_publish_s is None else began - self.last_publish_s
            self.last_publish_s = began
            self._publish_state()
            self.publish_stats.add(0.0, interval, time.perf_counter() - began)
            if self.publish_stats.cycles % self.publishes_per_diagnostics == 0:
                self.diagnostics_requested_at_publish = self.publish_stats.cycles
                self.diagnostics_due.trigger()

    def timing_summary(self, recent: int | None = None) -> dict[str, float]:
        """Loop statistics over the whole run, or over the last ``recent`` samples of each list
        (the 1 Hz /diagnostics: cheap enough not to stall the physics thread on the GIL)."""
        if self.cfg.clock_mode != "realtime":
            return {}
        summary = {f"step_{k}": v for k, v in self.loop.stats.summary(recent).items()}
        summary.update(
            {
                f"publish_{k}": v
                for k, v in self.publish_stats.summary(recent).items()
                if k.startswith(("period_jitter", "cycles"))
            }
        )
        for source, values in self.loop_latency_ms.items():
            values = values if recent is None else values[-recent:]
            summary[f"latency_{source}_events"] = len(values)
            (
                summary[f"latency_{source}_p50_ms"],
                summary[f"latency_{source}_p99_ms"],
                summary[f"latency_{source}_max_ms"],
            ) = percentiles(values, (50, 99, 100))
            summary[f"latency_{source}_warmup_events"] = self.latency_warmup_events[source]
            summary[f"latency_{source}_warmup_receipt_max_ms"] = self.latency_warmup_max_ms[source]
        return summary

    def finish(self) -> None:
        if self.cfg.clock_mode == "realtime":
            self.loop.stop()
            if self.loop.error is not None and "context is invalid" not in str(self.loop.error):
                self.get_logger().error(f"real-time loop stopped: {self.loop.error!r}")
            if self.cfg.timing_stats_file:
                with open(self.cfg.timing_stats_file, "w", encoding="utf-8") as handle:
                    json.dump(
                        {
                            **self.timing_summary(),
                            "skipped_cycles": self.overruns,
                            "step_lateness_s": self.loop.stats.lateness_s,
                            "step_late_starts_monotonic_s": self.loop.stats.late_starts,
                            "publish_intervals_s": self.publish_stats.intervals_s,
                            "latency_ms": self.loop_latency_ms,
                            "receipt_latency_ms": self.receipt_latency_ms,
                        },
                        handle,
                    )

    # --- outputs -----------------------------------------------------------------------------
    def _sim_time_ns(self) -> int:
        return round(self.model.state.time_s * 1e9)

    def _publish_state(self, repeat: bool = False) -> None:
        state = self.model.state
        msg = fill_msg(PlantStateMsg(), state)
        stamp_ns = self.gate.stamp_ns if self.cfg.clock_mode == "lockstep" else self.get_clock().now().nanoseconds
        ns_to_stamp(stamp_ns, msg.header.stamp)
        msg.header.frame_id = "base_link"
        if repeat:
            self.repeat_pub.publish(msg)
            return
        if self.cfg.clock_mode == "lockstep":
            clock = Clock()
            ns_to_stamp(stamp_ns, clock.clock)
            self.clock_pub.publish(clock)
            self.published_ns = stamp_ns
        self.state_pub.publish(msg)

    def _publish_diagnostics(self) -> None:
        status = DiagnosticStatus(name=self.get_fully_qualified_name(), hardware_id="octavia_hil_plant")
        state = self.model.state
        if state.engine_stalled:
            status.level, status.message = DiagnosticStatus.WARN, "engine stalled"
        elif self.stale_inputs:
            status.level, status.message = (
                DiagnosticStatus.ERROR,
                f"stale inputs: {', '.join(sorted(self.stale_inputs))}",
            )
        else:
            status.level, status.message = DiagnosticStatus.OK, "ok"
        values = {
            "sim_time_s": f"{state.time_s:.3f}",
            "clock_mode": self.cfg.clock_mode,
            "rejected_inputs": str(self.guard.rejected),
            "out_of_step_commands": str(self.out_of_step),
            "skipped_cycles": str(self.overruns),
            "stale_inputs": ",".join(sorted(self.stale_inputs)),
        }
        values.update({k: f"{v:.4g}" for k, v in self.timing_summary(recent=DIAGNOSTICS_RECENT_SAMPLES).items()})
        if self.cfg.clock_mode == "realtime":
            values["requested_at_publish"] = str(self.diagnostics_requested_at_publish)
        status.values = [KeyValue(key=k, value=v) for k, v in values.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(array)


SPEC = NodeSpec("plant", PlantNode, (NodeParamError, ParameterError), on_exit=lambda node: node.finish())


def main(args: list[str] | None = None) -> None:
    run_node(SPEC, args)


if __name__ == "__main__":
    main()
