"""Lockstep (sim-time) bookkeeping, free of rclpy so it is unit-tested on its own.

Protocol (see README "Clock modes"): the plant publishes state k stamped t_k and waits until
every participant has answered with a command stamped t_k; then it integrates one control
period and publishes state k+1. A controller that also needs a peer's status (clutch <-> shift)
answers state k only once it holds the peer's status for the previous step, so the answer never
depends on which message the network delivered first. Dead peers are timed out (wall clock),
reported, and stop being waited for until they answer again: a dead node never hangs the graph.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class LockstepGate:
    """Plant side: which participants have answered the current step."""

    participants: tuple[str, ...]
    timeout_s: float
    stamp_ns: int = 0
    answers: dict[str, Any] = field(default_factory=dict)
    stale: set[str] = field(default_factory=set)
    step_started_wall_s: float = 0.0
    ignored_old: int = 0
    ignored_future: int = 0

    step_timeout_s: float | None = None

    def start_step(self, stamp_ns: int, wall_now_s: float, timeout_s: float | None = None) -> None:
        """Announce a step; ``timeout_s`` overrides the default for this step (e.g. at start-up)."""
        self.stamp_ns = stamp_ns
        self.answers = {}
        self.step_started_wall_s = wall_now_s
        self.step_timeout_s = timeout_s

    def offer(self, name: str, stamp_ns: int, payload: Any) -> bool:
        """Record an answer; returns True if it was for the current step."""
        if name not in self.participants:
            return False
        if stamp_ns < self.stamp_ns:
            self.ignored_old += 1
            return False
        if stamp_ns > self.stamp_ns:
            self.ignored_future += 1
            return False
        self.answers[name] = payload
        self.stale.discard(name)
        return True

    def waiting_for(self) -> tuple[str, ...]:
        return tuple(p for p in self.participants if p not in self.answers and p not in self.stale)

    def ready(self) -> bool:
        return not self.waiting_for()

    def expire(self, wall_now_s: float) -> tuple[str, ...]:
        """Mark participants that did not answer within timeout_s as stale; return the new ones."""
        limit = self.timeout_s if self.step_timeout_s is None else self.step_timeout_s
        if wall_now_s - self.step_started_wall_s < limit:
            return ()
        newly = self.waiting_for()
        self.stale.update(newly)
        return newly


@dataclass
class PeerSync:
    """Controller side: release state k once every peer's status for step k-1 is in."""

    peers: tuple[str, ...]
    timeout_s: float
    last_processed_ns: int | None = None
    history_len: int = 64
    peer_history: dict[str, dict[int, Any]] = field(default_factory=dict)
    pending: list[tuple[int, Any, float]] = field(default_factory=list)
    stale: set[str] = field(default_factory=set)

    def on_peer(self, name: str, stamp_ns: int, status: Any) -> None:
        if name not in self.peers:
            return
        history = self.peer_history.setdefault(name, {})
        history[stamp_ns] = status
        if len(history) > self.history_len:
            del history[min(history)]
        self.stale.discard(name)

    def _peer_status_for(self, name: str, stamp_ns: int | None) -> Any:
        """The peer's status for the step before this one: never a newer one (determinism)."""
        history = self.peer_history.get(name, {})
        usable = [s for s in history if stamp_ns is None or s <= stamp_ns]
        return history[max(usable)] if usable else None

    def on_state(self, stamp_ns: int, state: Any, wall_now_s: float) -> bool:
        """Queue a state; returns False for a repeat of an already processed stamp."""
        if self.last_processed_ns is not None and stamp_ns <= self.last_processed_ns:
            return False
        if any(s == stamp_ns for s, _, _ in self.pending):
            return False
        self.pending.append((stamp_ns, state, wall_now_s))
        self.pending.sort(key=lambda item: item[0])
        return True

    def _peer_ready(self, name: str) -> bool:
        if name in self.stale or self.last_processed_ns is None:
            return True
        return self.last_processed_ns in self.peer_history.get(name, {})

    def pop_ready(self, wall_now_s: float) -> list[tuple[int, Any, dict[str, Any], tuple[str, ...]]]:
        """States that may be processed now, oldest first, with the peer statuses to use."""
        released = []
        while self.pending:
            stamp_ns, state, queued_wall_s = self.pending[0]
            waiting = [p for p in self.peers if not self._peer_ready(p)]
            if waiting and wall_now_s - queued_wall_s >= self.timeout_s:
                self.stale.update(waiting)
                waiting = []
            if waiting:
                break
            self.pending.pop(0)
            previous_ns = self.last_processed_ns
            statuses = {p: self._peer_status_for(p, previous_ns if previous_ns is not None else -1) for p in self.peers}
            self.last_processed_ns = stamp_ns
            released.append((stamp_ns, state, statuses, tuple(sorted(self.stale))))
        return released


def pace_allows(period_ns: int, last_step_wall_s: float | None, wall_now_s: float, max_real_time_factor: float) -> bool:
    """Whether the plant may integrate its next period now: each step takes at least period / factor of wall
    time after the last (``last_step_wall_s``; None: the first), 0 = no limit. Per step, not since the start:
    a graph that waited for a slow peer must not catch up in a burst. A peer that is not a lockstep
    participant (the CAN bridge, paced by the wall clock) then sees the sim time no faster than its own: on
    a fast machine the lockstep graph ran 2-3 times faster than real time and a 1 s bus-off (sim) was a
    0.37 s silence on the bus, under a 500 ms receiver timeout."""
    if max_real_time_factor <= 0.0 or last_step_wall_s is None:
        return True
    return wall_now_s - last_step_wall_s >= period_ns * 1e-9 / max_real_time_factor
