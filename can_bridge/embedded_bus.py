"""The embedded default bus: a python-can-remote server over a ``virtual`` bus on 127.0.0.1.

Lets separate processes (bridge, logger, player, ``python -m can.viewer``) share one CAN bus
without kernel SocketCAN. The server runs as a child process (python-can-remote's own
``python -m can_remote``), bound to loopback only (its default host is 0.0.0.0), on a free
port; readiness is a successful TCP connect polled up to a deadline. The deadline scales with the
machine's load (:func:`scaled_startup_timeout_s`; at a load average of 15 on 2 cores the fixed 15 s it
had were not enough) and ``OCTAVIA_CAN_STARTUP_TIMEOUT_S`` / ``--startup-timeout`` set it.
CLI: ``python -m can_bridge.embedded_bus --port-file F`` writes the port once the server
accepts, and stops the server and removes F on SIGTERM/SIGINT.
"""

from __future__ import annotations

import argparse
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from types import FrameType

from can_bridge.errors import BusConfigError

HOST = "127.0.0.1"
STARTUP_TIMEOUT_ENV = "OCTAVIA_CAN_STARTUP_TIMEOUT_S"
BASE_STARTUP_TIMEOUT_S = 15.0  # an idle machine starts the server in well under 1 s
MAX_SCALED_STARTUP_TIMEOUT_S = 180.0


def load_per_cpu() -> float:
    """1-minute load average per CPU (0 where the OS does not tell)."""
    try:
        return os.getloadavg()[0] / (os.cpu_count() or 1)
    except OSError:
        return 0.0


def scaled_startup_timeout_s(base_s: float = BASE_STARTUP_TIMEOUT_S) -> float:
    """How long to wait for a server to accept: ``OCTAVIA_CAN_STARTUP_TIMEOUT_S`` if set, otherwise
    ``base_s`` times the load per CPU when that is above 1 (capped at 180 s)."""
    raw = os.environ.get(STARTUP_TIMEOUT_ENV, "").strip()
    if raw:
        try:
            value = float(raw)
        except ValueError:
            raise BusConfigError(f"{STARTUP_TIMEOUT_ENV}={raw!r}: expected seconds, e.g. 60") from None
        if not 0 < value <= 3600:
            raise BusConfigError(f"{STARTUP_TIMEOUT_ENV}={raw!r}: expected 0 < seconds <= 3600")
        return value
    return min(MAX_SCALED_STARTUP_TIMEOUT_S, base_s * max(1.0, load_per_cpu()))


def slow_startup_advice(waited_s: float) -> str:
    """What to do when a start-up wait ran out: the load, and the variable that sets the wait."""
    return (
        f"waited {waited_s:.0f} s (load average {load_per_cpu() * (os.cpu_count() or 1):.1f} on "
        f"{os.cpu_count() or 1} CPUs); on a busy machine set {STARTUP_TIMEOUT_ENV}=120 (or --startup-timeout) "
        "to wait longer, or stop what loads it"
    )


def free_port(host: str = HOST) -> int:
    """A port the kernel just had free on ``host`` (the server binds it right after)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind((host, 0))
        return int(sock.getsockname()[1])


def wait_until_accepting(host: str, port: int, deadline_s: float, alive: subprocess.Popen[bytes]) -> None:
    """Poll TCP connect until it succeeds, the child dies, or the monotonic deadline passes."""
    while True:
        if alive.poll() is not None:
            raise BusConfigError(f"can_remote server exited with code {alive.returncode} before accepting")
        try:
            with socket.create_connection((host, port), timeout=0.2):
                return
        except OSError:
            if time.monotonic() >= deadline_s:
                raise BusConfigError(f"can_remote server not accepting on {host}:{port} in time") from None
            threading.Event().wait(0.02)  # poll interval, not a synchronisation


class EmbeddedBusServer:
    """Starts/stops ``python -m can_remote -i virtual -c 0 -H 127.0.0.1 -p PORT`` by PID."""

    def __init__(
        self, port: int | None = None, startup_timeout_s: float | None = None, log_path: Path | None = None
    ) -> None:
        """``startup_timeout_s`` None: :func:`scaled_startup_timeout_s` (load-scaled, or the variable)."""
        self._requested_port = port
        self._startup_timeout_s = startup_timeout_s if startup_timeout_s is not None else scaled_startup_timeout_s()
        self._log_path = log_path
        self._process: subprocess.Popen[bytes] | None = None
        self.port: int | None = None

    @property
    def url(self) -> str:
        if self.port is None:
            raise BusConfigError("embedded bus not started")
        return f"ws://{HOST}:{self.port}/"

    @property
    def pid(self) -> int | None:
        return None if self._process is None else self._process.pid

    def start(self) -> str:
        """Start the server and return its URL once it accepts connections."""
        attempts = 1 if self._requested_port else 3  # a chosen free port can be taken meanwhile
        last_error: BusConfigError | None = None
        for _ in range(attempts):
            port = self._requested_port or free_port()
            log = open(self._log_path, "ab") if self._log_path else subprocess.DEVNULL  # noqa: SIM115 (the child's)
            try:
                self._process = subprocess.Popen(
                    [sys.executable, "-m", "can_remote", "-i", "virtual", "-c", "0", "-H", HOST, "-p", str(port)],
                    stdin=subprocess.DEVNULL,
                    stdout=log,
                    stderr=log,
                    start_new_session=True,
                )  # a Ctrl-C to our group is ours to handle: stopped by PID below
            finally:
                if not isinstance(log, int):  # an int is subprocess.DEVNULL
                    log.close()
            try:
                wait_until_accepting(HOST, port, time.monotonic() + self._startup_timeout_s, self._process)
            except BusConfigError as exc:
                last_error = exc
                self.stop()
                continue
            self.port = port
            return self.url
        raise BusConfigError(
            f"could not start the embedded bus: {last_error}; {slow_startup_advice(self._startup_timeout_s)}"
        ) from last_error

    def stop(self, timeout_s: float = 5.0) -> None:
        """Terminate the child by PID (SIGTERM, then SIGKILL after ``timeout_s``)."""
        process, self._process = self._process, None
        if process is None or process.poll() is not None:
            return
        process.terminate()
        try:
            process.wait(timeout_s)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout_s)

    def __enter__(self) -> EmbeddedBusServer:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def main(argv: list[str] | None = None) -> None:
    """Run the embedded bus until SIGTERM/SIGINT; write its port to --port-file."""
    parser = argparse.ArgumentParser(prog="python -m can_bridge.embedded_bus", description=__doc__.splitlines()[0])
    parser.add_argument("--port-file", type=Path, required=True, help="file to write the TCP port to")
    parser.add_argument("--port", type=int, default=None, help="fixed port (default: a free one)")
    parser.add_argument("--log", type=Path, default=None, help="server log file (default: discarded)")
    parser.add_argument(
        "--startup-timeout",
        type=float,
        default=None,
        metavar="S",
        help=f"seconds to wait for the server (default: {STARTUP_TIMEOUT_ENV}, else 15 s scaled by the load per CPU)",
    )
    args = parser.parse_args(argv)
    stop = threading.Event()

    def on_signal(_signum: int, _frame: FrameType | None) -> None:
        stop.set()

    signal.signal(signal.SIGTERM, on_signal)
    signal.signal(signal.SIGINT, on_signal)
    try:
        server = EmbeddedBusServer(args.port, args.startup_timeout, log_path=args.log)
        server.start()
    except BusConfigError as exc:
        print(f"embedded_bus: {exc}", file=sys.stderr)
        raise SystemExit(1) from exc
    args.port_file.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.port_file.with_suffix(".tmp")
    tmp.write_text(f"{server.port}\n", encoding="ascii")
    os.replace(tmp, args.port_file)  # readers never see a half-written file
    print(f"embedded_bus: {server.url} (server pid {server.pid})", flush=True)
    try:
        while not stop.is_set():
            if server._process is not None and server._process.poll() is not None:
                print("embedded_bus: server exited", file=sys.stderr)
                raise SystemExit(1)
            stop.wait(0.5)
    finally:
        server.stop()
        args.port_file.unlink(missing_ok=True)


if __name__ == "__main__":
    main()
