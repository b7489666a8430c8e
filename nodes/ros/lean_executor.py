"""A single-threaded rclpy executor that keeps its wait set and calls callbacks directly.

Why: rclpy's SingleThreadedExecutor rebuilds the whole wait set in Python for every wait, wraps
every callback in a Task and coroutine, and triggers its own guard condition twice per callback,
so the next wait returns at once and rebuilds again. Measured here (rclpy Jazzy, one message per
spin): 100-170 us of CPU per message with one node, 190-300 us with four (this executor: 27 and
66 us); with the graph's ~10 callbacks per 10 ms per process that was 20-40 % of a core per node
process (the plant's executor thread: ~44 %, now ~8 %). This executor builds the wait
set once (again only when a node's entities change), refills it each wait (cheap C calls) and
runs ready callbacks in place. Same semantics for a single thread: timers, subscriptions,
services, clients, guard conditions, waitables (QoS events) and tasks; callback groups need no
arbitration with one thread. Coroutine callbacks and waitables still go through rclpy's Task.
"""

from __future__ import annotations

import inspect
from contextlib import AbstractContextManager, ExitStack
from typing import Any, Protocol

from rclpy.executors import Executor, ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.task import Task


class _HasHandle(Protocol):
    """An rclpy entity (subscription, timer, client, service, guard condition) and its rcl handle."""

    @property
    def handle(self) -> AbstractContextManager[Any]: ...


class LeanExecutor(Executor):
    def __init__(self, *, context: Any = None) -> None:
        super().__init__(context=context)
        self._dirty = True  # rebuild before the next wait: rclpy wakes the executor (its guard
        # condition) whenever a node creates or destroys an entity
        self._stack: ExitStack | None = None
        self._wait_set: Any = None
        self._pending: list[Task] = []

    # --- the cached wait set -------------------------------------------------------------------
    def _rebuild(self) -> None:
        self._release()
        with self._nodes_lock:
            nodes = sorted(self._nodes, key=id)
        stack = ExitStack()
        self._subs = [s for n in nodes for s in n.subscriptions]
        self._timers = [t for n in nodes for t in n.timers]
        self._clients = [c for n in nodes for c in n.clients]
        self._services = [s for n in nodes for s in n.services]
        self._node_guards = [g for n in nodes for g in n.guards]
        self._waitables = [w for n in nodes for w in n.waitables]
        guards = [*self._node_guards, self._guard, self._sigint_gc]
        # Entered handles cannot be destroyed under the wait; released when the set is rebuilt or
        # the executor shuts down (a node destroyed meanwhile is freed then).
        entities: list[_HasHandle] = [*self._subs, *self._timers, *self._clients, *self._services, *guards]
        for entity in entities:
            stack.enter_context(entity.handle)
        events = 0
        for waitable in self._waitables:
            stack.enter_context(waitable)
            events += waitable.get_num_entities().num_events
        context_handle = self._context.handle
        if context_handle is None:
            raise RuntimeError("LeanExecutor: the rclpy context has no handle (not initialised or shut down)")
        stack.enter_context(context_handle)
        extra_subs = sum(w.get_num_entities().num_subscriptions for w in self._waitables)
        extra_guards = sum(w.get_num_entities().num_guard_conditions for w in self._waitables)
        extra_timers = sum(w.get_num_entities().num_timers for w in self._waitables)
        extra_clients = sum(w.get_num_entities().num_clients for w in self._waitables)
        extra_services = sum(w.get_num_entities().num_services for w in self._waitables)
        self._wait_set = _rclpy.WaitSet(
            len(self._subs) + extra_subs,
            len(guards) + extra_guards,
            len(self._timers) + extra_timers,
            len(self._clients) + extra_clients,
            len(self._services) + extra_services,
            events,
            context_handle,
        )
        self._guard_handles = [g.handle for g in guards]
        self._by_pointer: dict[str, dict[Any, Any]] = {
            "subscription": {s.handle.pointer: s for s in self._subs},
            "timer": {t.handle.pointer: t for t in self._timers},
            "client": {c.handle.pointer: c for c in self._clients},
            "service": {s.handle.pointer: s for s in self._services},
            "guard_condition": {g.handle.pointer: g for g in self._node_guards},
        }
        self._stack = stack

    def _release(self) -> None:
        """Leave the handles and forget the entities: a callback held here keeps its node alive, and a
        node that outlives rclpy's shutdown is destroyed by the interpreter's exit (ros_main._end)."""
        if self._stack is not None:
            self._stack.close()
            self._stack = None
        self._wait_set = None
        self._subs, self._timers, self._clients, self._services = [], [], [], []
        self._node_guards, self._waitables = [], []
        self._by_pointer = {}
        self._guard_handles = []

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        done = super().shutdown(timeout_sec)
        self._release()
        self._pending = []
        return done

    # --- one wait, then every ready callback ---------------------------------------------------
    def spin_once(self, timeout_sec: float | None = None) -> None:
        if self._is_shutdown:
            return
        if self._dirty or self._wait_set is None:
            self._rebuild()
            self._dirty = False
        self._run_tasks()
        ws = self._wait_set
        ws.clear_entities()
        for s in self._subs:
            ws.add_subscription(s.handle)
        for c in self._clients:
            ws.add_client(c.handle)
        for srv in self._services:
            ws.add_service(srv.handle)
        for t in self._timers:
            ws.add_timer(t.handle)
        for g in self._guard_handles:
            ws.add_guard_condition(g)
        for w in self._waitables:
            w.add_to_wait_set(ws)
        timeout_ns = -1 if timeout_sec is None or timeout_sec < 0 else int(timeout_sec * 1e9)
        ws.wait(timeout_ns)
        if self._is_shutdown:
            return
        if not self._context.ok():
            raise ExternalShutdownException()
        ready = {kind: self._known(ws, kind) for kind in self._by_pointer}
        if self._guard.handle.pointer in ws.get_ready_entities("guard_condition"):
            self._dirty = True
        ready_waitables = [w for w in self._waitables if w.is_ready(ws)]  # before the next refill
        for timer in ready["timer"]:
            if timer.handle.is_timer_ready():  # rcl reports cancelled timers as ready
                timer.handle.call_timer()
                self._call(timer.callback)
        for sub in ready["subscription"]:
            msg_info = sub.handle.take_message(sub.msg_type, sub.raw)
            if msg_info is not None:
                if sub._callback_type is sub.CallbackType.MessageOnly:
                    self._call(sub.callback, msg_info[0])
                else:
                    self._call(sub.callback, *msg_info)
        for guard in ready["guard_condition"]:
            if guard.callback is not None:
                self._call(guard.callback)
        for srv in ready["service"]:
            request, header = srv.handle.service_take_request(srv.srv_type.Request)
            if header is not None:
                response = srv.callback(request, srv.srv_type.Response())
                srv.send_response(response, header)
        for client in ready["client"]:
            header, response = client.handle.take_response(client.srv_type.Response)
            if header is not None:
                try:
                    future = client.get_pending_request(header.request_id.sequence_number)
                except KeyError:
                    continue  # the request was cancelled
                future._set_executor(self)
                future.set_result(response)
        for waitable in ready_waitables:
            data = waitable.take_data()
            for future in waitable._futures:
                future._set_executor(self)
            self._start(Task(waitable.execute, (data,), executor=self))
        self._run_tasks()

    def _known(self, ws: Any, kind: str) -> list[Any]:
        """The nodes' ready entities of ``kind``; the rest (a waitable's, this executor's own) are skipped."""
        known = self._by_pointer[kind]
        return [known[p] for p in ws.get_ready_entities(kind) if p in known]

    def _call(self, callback: Any, *args: Any) -> None:
        result = callback(*args)
        if inspect.iscoroutine(result):  # an async callback: run it as rclpy does
            self._start(Task(result, executor=self))

    def _start(self, task: Task) -> None:
        task()
        if not task.done():
            self._pending.append(task)
        elif task.exception() is not None:
            raise task.exception()

    def _run_tasks(self) -> None:
        with self._tasks_lock:  # created with Executor.create_task (e.g. futures' callbacks)
            created, self._tasks = [t for t, _, _ in self._tasks], []
        waiting, self._pending = [*self._pending, *created], []
        for task in waiting:
            if not task.done():
                self._start(task)
