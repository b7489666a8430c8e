"""Which bus to open, by python-can's conventions, with the project's fall-backs.

Order: explicit ``-i/-c/-b`` > python-can's own configuration, read by python-can
(``can.util.load_config``: ``can.rc``, the ``CAN_INTERFACE``/``CAN_CHANNEL``/``CAN_BITRATE``/``CAN_CONFIG``
environment, can.ini; each with a ``context`` section or suffix first, keys merged across sources as
python-can merges them) > socketcan ``vcan0`` if /sys/class/net/vcan0 exists > the embedded
python-can-remote server whose port file the scripts write.
"""

from __future__ import annotations

import argparse
import os
import socket
import tempfile
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import can
import can.typechecking
import can.util

from can_bridge.errors import BusConfigError
from can_bridge.safety import check_interface

VCAN0_PATH = Path("/sys/class/net/vcan0")
DEFAULT_PORT_FILE = Path(tempfile.gettempdir()) / f"octavia-hil-{os.getuid()}" / "embedded_bus.port"
PORT_FILE_ENV = "OCTAVIA_CAN_PORT_FILE"
# A full 500 kbit/s bus is ~3,700 frames/s; the kernel's default socket buffer (~200 KiB, ~1,400
# SocketCAN frames with their skb overhead) overflows when the reader stalls for 0.4 s (a GC pause,
# or a slow emulated CPU in the VM tier). 4 MiB holds ~8 s.
SOCKETCAN_RCVBUF_BYTES = 4 * 1024 * 1024
SO_RCVBUFFORCE = getattr(socket, "SO_RCVBUFFORCE", 33)


@dataclass(frozen=True)
class BusChoice:
    """A resolved bus and where the choice came from (args, env, can.ini, vcan0, embedded)."""

    interface: str
    channel: str
    bitrate: int | None
    source: str


def add_bus_arguments(parser: argparse.ArgumentParser) -> None:
    """``-i/--interface``, ``-c/--channel``, ``-b/--bitrate`` as python-can's tools have them."""
    parser.add_argument("-i", "--interface", help="python-can interface (virtual, socketcan, remote, ...)")
    parser.add_argument("-c", "--channel", help="channel, e.g. vcan0 or ws://127.0.0.1:PORT/")
    parser.add_argument("-b", "--bitrate", type=int, help="bitrate in bit/s (500000 on the PQ powertrain CAN)")


def embedded_url(port_file: Path) -> str | None:
    """``ws://127.0.0.1:PORT/`` from a port file, or None if there is none."""
    try:
        port = int(port_file.read_text(encoding="ascii").strip())
    except (OSError, ValueError):
        return None
    return f"ws://127.0.0.1:{port}/"


def choose_bus(
    interface: str | None = None,
    channel: str | None = None,
    bitrate: int | None = None,
    config_file: Path | None = None,
    vcan_path: Path = VCAN0_PATH,
    port_file: Path | None = None,
    context: str | None = None,
) -> BusChoice:
    """Resolve the bus by the order in the module docstring; BusConfigError if none is usable."""
    if interface or channel:
        if not (interface and channel):
            raise BusConfigError(f"give both -i and -c (got interface={interface!r}, channel={channel!r})")
        return BusChoice(interface, channel, bitrate, "args")
    configured = python_can_config(config_file, context)
    if configured is not None:
        return configured if configured.bitrate is not None else replace(configured, bitrate=bitrate)
    if vcan_path.exists():
        return BusChoice("socketcan", "vcan0", bitrate, "vcan0")
    port_file = port_file or Path(os.environ.get(PORT_FILE_ENV, str(DEFAULT_PORT_FILE)))
    url = embedded_url(port_file)
    if url is None:
        raise BusConfigError(
            f"no CAN bus: no -i/-c, CAN_INTERFACE/CAN_CHANNEL, can.ini or vcan0, and no "
            f"embedded bus port file {port_file} (start: python -m can_bridge.embedded_bus "
            f"--port-file {port_file})"
        )
    return BusChoice("remote", url, bitrate, "embedded")


def python_can_config(config_file: Path | None, context: str | None) -> BusChoice | None:
    """The bus python-can's configuration names (bitrate None where it names none), or None when it
    names no interface and channel. The merge, precedence and value casting are
    ``can.util.load_config``'s; only "is anything configured at all" is asked here, because
    load_config refuses an empty configuration the same way as a misspelt interface."""
    path = str(config_file) if config_file else None
    suffix = f"_{context}" if context else ""
    from_env = any(
        os.environ.get(f"{name}{suffix}") or os.environ.get(name) for name in ("CAN_INTERFACE", "CAN_CONFIG")
    )
    sources = [can.rc, can.util.load_file_config(path, context or "default"), can.util.load_file_config(path)]
    if not from_env and not any(src.get("interface") or src.get("bustype") for src in sources):
        return None
    where = ("CAN_* environment" if from_env else "can.ini") + (f", context {context}" if context else "")
    try:
        config = can.util.load_config(path=path, context=context)
    except (can.exceptions.CanInterfaceNotImplementedError, ValueError) as exc:
        raise BusConfigError(f"python-can configuration ({where}): {exc}") from exc
    if config.get("channel") is None:
        return None
    try:
        bitrate = int(config["bitrate"]) if config.get("bitrate") else None
    except (TypeError, ValueError) as exc:
        raise BusConfigError(
            f"python-can configuration ({where}): bitrate {config['bitrate']!r} is not an integer"
        ) from exc
    return BusChoice(str(config["interface"]), str(config["channel"]), bitrate, "env" if from_env else "can.ini")


def acceptance_filters(ids: Iterable[tuple[int, bool]]) -> list[can.typechecking.CanFilter]:
    """python-can filters passing exactly the (ID, extended) frames in ``ids``. Given at open they
    filter where the bus can: in the kernel on socketcan, in the embedded bus's server for each
    client (python-can-remote builds the client's bus with them), in Python on a virtual bus."""
    return [
        {"can_id": i, "can_mask": 0x1FFFFFFF if extended else 0x7FF, "extended": extended}
        for i, extended in sorted(ids)
    ]


def open_bus(choice: BusChoice, allow_real_bus: bool = False, **kwargs: object) -> can.BusABC:
    """Open the chosen bus after the safety check; errors chained as BusConfigError."""
    check_interface(choice.interface, choice.channel, allow_real_bus)
    if choice.interface == "socketcan":
        require_link_up(choice.channel)
    config: dict[str, Any] = {"interface": choice.interface, "channel": choice.channel, **kwargs}  # can.Bus options
    if choice.bitrate is not None and choice.interface not in ("virtual", "remote"):
        config["bitrate"] = choice.bitrate
    try:
        bus = can.Bus(**config)
    except (can.CanError, OSError, ValueError) as exc:
        raise BusConfigError(f"cannot open {choice.interface} {choice.channel} (from {choice.source}): {exc}") from exc
    sock = getattr(bus, "socket", None)
    if choice.interface == "socketcan" and isinstance(sock, socket.socket):
        enlarge_receive_buffer(sock, SOCKETCAN_RCVBUF_BYTES)
    return bus


def require_link_up(channel: str, sys_net: Path = Path("/sys/class/net")) -> None:
    """A socket binds to a SocketCAN interface that is down, and then silently sends nothing:
    refuse it (BusConfigError), so a reconnect after an outage waits for ``ip link set up``."""
    try:
        flags = int((sys_net / channel / "flags").read_text(encoding="ascii").strip(), 16)
    except FileNotFoundError:
        raise BusConfigError(f"no network interface {channel!r} ({sys_net / channel} missing)") from None
    except (OSError, ValueError) as exc:
        raise BusConfigError(f"cannot read the state of {channel}: {exc}") from exc
    if not flags & 0x1:  # IFF_UP
        raise BusConfigError(f"{channel} is down (ip link set {channel} up)")


def enlarge_receive_buffer(sock: socket.socket, size_bytes: int) -> int:
    """Ask for ``size_bytes`` of receive buffer (SO_RCVBUFFORCE as root, else SO_RCVBUF, which
    net.core.rmem_max caps); returns what the kernel granted (it reports twice the payload size)."""
    for option in (SO_RCVBUFFORCE, socket.SO_RCVBUF):
        try:
            sock.setsockopt(socket.SOL_SOCKET, option, size_bytes)
            break
        except PermissionError:
            continue
    return sock.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF)
