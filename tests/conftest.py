"""Test-wide guards: loopback-only DDS, a fresh ROS_DOMAIN_ID per graph test, and cleanup of
every process a test starts (by PID)."""

from __future__ import annotations

import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Before anything imports rclpy: DDS stays on this machine.
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
_BASE_DOMAIN = int(os.environ.get("OCTAVIA_TEST_DOMAIN_BASE", str(random.Random(os.getpid()).randrange(20, 180))))
_next_domain = [_BASE_DOMAIN]


def _ros_available() -> bool:
    try:
        import octavia_hil_interfaces.msg  # noqa: F401
        import rclpy  # noqa: F401
    except ImportError:
        return False
    return True


def _in_ci() -> bool:
    return os.environ.get("CI", "").lower() in ("1", "true", "yes")


# The only skips CI accepts: facts of the environment CI is defined to have (wheel-only ROS).
CI_ALLOWED_SKIPS = ("wheel-only environment",)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if _ros_available():
        return
    if _in_ci() and any("graph" in item.keywords for item in items):
        raise pytest.UsageError(
            "CI: the graph tier cannot run: rclpy or octavia_hil_interfaces does not import "
            "(is ros_ws built and scripts/env.sh sourced?)"
        )
    skip = pytest.mark.skip(reason="ROS workspace not built/sourced: run through scripts/test.sh")
    for item in items:
        if "graph" in item.keywords:
            item.add_marker(skip)


@pytest.fixture
def domain_id() -> int:
    """A ROS domain of its own for each graph test, so runs never see each other's nodes."""
    value = _next_domain[0]
    _next_domain[0] = 20 + (value - 20 + 1) % 200
    return value


class ProcessGroup:
    """Processes started by one test; all are ended (SIGINT, SIGTERM, SIGKILL) at teardown."""

    def __init__(self, domain: int, tmp_path: Path) -> None:
        self.domain = domain
        self.tmp_path = tmp_path
        self.procs: list[tuple[str, subprocess.Popen, Path]] = []
        self.members: set[int] = set()  # PIDs in another process's group: signalled by PID, not group
        self.env = dict(
            os.environ,
            ROS_DOMAIN_ID=str(domain),
            ROS_AUTOMATIC_DISCOVERY_RANGE=os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"],
            ROS_LOG_DIR=str(tmp_path / "ros_logs"),
            PYTHONUNBUFFERED="1",
            PYTHONPATH=f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}",
        )

    def start(self, name: str, argv: list[str], process_group: int | None = None) -> subprocess.Popen:
        """Each process in a session of its own, or in ``process_group`` of this session (0: a new
        group it leads; a leader's PID: that group, as ``ros2 launch`` runs its nodes)."""
        log = self.tmp_path / f"{name}.log"
        handle = log.open("wb")
        proc = subprocess.Popen(
            argv,
            env=self.env,
            cwd=ROOT,
            stdout=handle,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            start_new_session=process_group is None,
            process_group=process_group,
        )
        handle.close()
        self.procs.append((name, proc, log))
        if process_group is not None and process_group != 0:
            self.members.add(proc.pid)
        return proc

    def node(self, name: str, module: str, params: dict[str, object] | None = None) -> subprocess.Popen:
        argv = [sys.executable, "-m", module, "--ros-args"]
        for key, value in (params or {}).items():
            if isinstance(value, (list, tuple)):
                value = "[" + ",".join(str(v) for v in value) + "]"
            elif isinstance(value, bool):
                value = "true" if value else "false"
            argv += ["-p", f"{key}:={value}"]
        return self.start(name, argv)

    def log(self, name: str) -> str:
        for n, _, path in self.procs:
            if n == name:
                return path.read_text(errors="replace")
        raise KeyError(name)

    def wait_for_log(self, name: str, text: str, timeout_s: float) -> None:
        """Until ``text`` is in the log of ``name`` (a handshake the process prints), or fail naming it."""
        deadline = time.monotonic() + timeout_s
        while text not in self.log(name):
            if time.monotonic() > deadline:
                raise AssertionError(f"{name} did not log {text!r} in {timeout_s:.0f} s:\n{self.log(name)[-1500:]}")
            time.sleep(0.05)

    def stop(self) -> None:
        for sig, wait_s in ((signal.SIGINT, 5.0), (signal.SIGTERM, 3.0), (signal.SIGKILL, 2.0)):
            alive = [p for _, p, _ in self.procs if p.poll() is None]
            for proc in alive:
                try:  # a member of a leader's group that outlived its leader is no group of its own
                    os.kill(proc.pid, sig) if proc.pid in self.members else os.killpg(proc.pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait_s
            while alive and time.monotonic() < deadline and any(p.poll() is None for p in alive):
                time.sleep(0.05)
        for _, proc, _ in self.procs:
            proc.wait()


@pytest.fixture
def procs(domain_id: int, tmp_path: Path):
    group = ProcessGroup(domain_id, tmp_path)
    yield group
    group.stop()


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo):
    """In CI a skipped test is a failure (no silent holes in the evidence), unless its reason is
    one of CI_ALLOWED_SKIPS."""
    outcome = yield
    report = outcome.get_result()
    if not (_in_ci() and report.skipped and not hasattr(report, "wasxfail")):
        return
    reason = str(report.longrepr[2] if isinstance(report.longrepr, tuple) else report.longrepr)
    if any(allowed in reason for allowed in CI_ALLOWED_SKIPS):
        return
    report.outcome = "failed"
    report.longrepr = f"CI=true: skipped tests fail the build; skip reason: {reason}"


SLOW_S = 20.0  # the "slow" marker's meaning (pyproject.toml)
_UNMARKED_SLOW: list[tuple[str, float]] = []


def pytest_runtest_logreport(report: pytest.TestReport) -> None:
    if report.when == "call" and report.duration > SLOW_S and "slow" not in report.keywords:
        _UNMARKED_SLOW.append((report.nodeid, report.duration))


def pytest_terminal_summary(terminalreporter, exitstatus: int, config: pytest.Config) -> None:
    """Name the tests that took longer than the slow marker promises without carrying it. A list,
    not a failure: a wall-clock limit would make the verdict depend on the machine's load."""
    if _UNMARKED_SLOW:
        terminalreporter.section("unmarked slow tests")
        for nodeid, seconds in sorted(_UNMARKED_SLOW, key=lambda item: -item[1]):
            terminalreporter.write_line(f"{seconds:6.1f} s  {nodeid}  (no @pytest.mark.slow)")
