"""The measuring-block values via UDS ReadDataByIdentifier (0x22) over ISO-TP (can-isotp).

For newer tools. Physical IDs (our choice, 11-bit, OBD-style): engine 01 request 0x7E0 ->
response 0x7E8; ABS 03 request 0x7E3 -> response 0x7EB. DID 0x2000 + group returns that
group's 3-byte measuring-block entries (formula, a, b) — the same bytes KWP 0x21 returns —
so a UDS tester decodes them with the same VW formulas. Read-only: write/IO/routine
services are refused (NRC 0x33); unknown DIDs get 0x31, unknown services 0x11.
"""
from __future__ import annotations

from collections import deque
from typing import Callable

import can
import isotp

from can_bridge.kwp2000 import KwpServer

UDS_IDS: dict[int, tuple[int, int]] = {0x01: (0x7E0, 0x7E8), 0x03: (0x7E3, 0x7EB)}
DID_GROUP_BASE = 0x2000
SID_SESSION = 0x10
SID_READ_DID = 0x22
SID_TESTER_PRESENT = 0x3E
NRC_SERVICE_NOT_SUPPORTED = 0x11
NRC_INCORRECT_LENGTH = 0x13
NRC_REQUEST_OUT_OF_RANGE = 0x31
NRC_SECURITY_ACCESS_DENIED = 0x33
WRITE_SERVICES = frozenset({0x11, 0x14, 0x27, 0x2E, 0x2F, 0x31, 0x34, 0x35, 0x36, 0x3D, 0x85})


def _nrc(sid: int, code: int) -> bytes:
    return bytes((0x7F, sid, code))


class UdsServer:
    """UDS request -> response, reading groups through a control unit's KwpServer."""

    def __init__(self, kwp: KwpServer) -> None:
        self._kwp = kwp

    def handle(self, request: bytes) -> bytes:
        if not request:
            return _nrc(0x00, NRC_INCORRECT_LENGTH)
        sid = request[0]
        if sid == SID_SESSION:
            if len(request) != 2 or request[1] not in (0x01, 0x03):
                return _nrc(sid, NRC_INCORRECT_LENGTH if len(request) != 2 else 0x12)
            return bytes((0x50, request[1], 0x00, 0x32, 0x01, 0xF4))  # P2 50 ms, P2* 5 s
        if sid == SID_TESTER_PRESENT:
            return bytes((0x7E, 0x00)) if request[1:] == b"\x00" else _nrc(sid, NRC_INCORRECT_LENGTH)
        if sid == SID_READ_DID:
            if len(request) < 3 or (len(request) - 1) % 2:
                return _nrc(sid, NRC_INCORRECT_LENGTH)
            answer = bytearray((0x62,))
            for i in range(1, len(request), 2):
                did = (request[i] << 8) | request[i + 1]
                group = did - DID_GROUP_BASE
                if not 1 <= group <= 255:
                    return _nrc(sid, NRC_REQUEST_OUT_OF_RANGE)
                block = self._kwp.handle(bytes((0x21, group)))
                if block[0] != 0x61:
                    return _nrc(sid, NRC_REQUEST_OUT_OF_RANGE)
                answer += request[i:i + 2] + block[2:]
            return bytes(answer)
        if sid in WRITE_SERVICES:
            return _nrc(sid, NRC_SECURITY_ACCESS_DENIED)
        return _nrc(sid, NRC_SERVICE_NOT_SUPPORTED)


class UdsIsoTpEndpoint:
    """ISO-TP (can-isotp's TransportLayerLogic, no thread of its own) around a UdsServer.

    The caller feeds received frames and calls ``process`` regularly; ``send`` transmits.
    """

    def __init__(self, server: UdsServer, request_id: int, response_id: int,
                 send: Callable[[can.Message], None]) -> None:
        self._server = server
        self.request_id = request_id
        self.response_id = response_id
        self._rx: deque[isotp.CanMessage] = deque()
        self._send = send

        def rxfn(_timeout: float) -> isotp.CanMessage | None:
            return self._rx.popleft() if self._rx else None

        def txfn(msg: isotp.CanMessage) -> None:
            self._send(can.Message(arbitration_id=msg.arbitration_id, is_extended_id=msg.is_extended_id,
                                   data=bytes(msg.data[:msg.dlc])))

        address = isotp.Address(isotp.AddressingMode.Normal_11bits, txid=response_id, rxid=request_id)
        self._stack = isotp.TransportLayerLogic(rxfn, txfn, address,
                                                params={"blocking_send": False, "tx_padding": 0x55})
        self.requests = 0

    def feed(self, message: can.Message) -> None:
        if message.arbitration_id == self.request_id and not message.is_extended_id:
            self._rx.append(isotp.CanMessage(message.arbitration_id, message.dlc, bytearray(message.data)))

    def process(self) -> None:
        """Run ISO-TP (flow control, timeouts) and answer complete requests."""
        self._stack.process(rx_timeout=0.0)
        while self._stack.available():
            request = self._stack.recv()
            if request is None:
                break
            self.requests += 1
            self._stack.send(self._server.handle(bytes(request)))
            self._stack.process(rx_timeout=0.0)
