"""UDS ReadDataByIdentifier over ISO-TP (can-isotp tester stack against our endpoint)."""
from __future__ import annotations

import math
from collections import deque

import can
import isotp
import pytest

from can_bridge import measuring_blocks as mb
from can_bridge.groups import load_default_tables
from can_bridge.kwp2000 import KwpServer
from can_bridge.synthetic import constant_state
from can_bridge.uds_server import UDS_IDS, UdsIsoTpEndpoint, UdsServer

STATE = constant_state()


def _pair(address: int):
    request_id, response_id = UDS_IDS[address]
    to_tester: deque[isotp.CanMessage] = deque()
    endpoint_holder: list[UdsIsoTpEndpoint] = []

    def ecu_send(message: can.Message) -> None:
        to_tester.append(isotp.CanMessage(message.arbitration_id, message.dlc, bytearray(message.data)))

    def tester_tx(msg: isotp.CanMessage) -> None:
        endpoint_holder[0].feed(can.Message(arbitration_id=msg.arbitration_id, is_extended_id=False,
                                            data=bytes(msg.data[:msg.dlc])))

    endpoint = UdsIsoTpEndpoint(UdsServer(KwpServer(load_default_tables()[address], lambda: STATE)),
                                request_id, response_id, ecu_send)
    endpoint_holder.append(endpoint)
    tester = isotp.TransportLayerLogic(lambda t: to_tester.popleft() if to_tester else None, tester_tx,
                                       isotp.Address(isotp.AddressingMode.Normal_11bits, txid=request_id, rxid=response_id),
                                       params={"blocking_send": False})

    def ask(request: bytes) -> bytes:
        tester.send(request)
        for _ in range(200):
            tester.process(rx_timeout=0.0)
            endpoint.process()
            if tester.available():
                return bytes(tester.recv())
        raise AssertionError("no UDS answer")

    return ask


def test_read_did_returns_the_measuring_block_over_multi_frame_isotp() -> None:
    ask = _pair(0x03)
    answer = ask(bytes([0x22, 0x20, 0x01]))  # 3 + 12 bytes: first frame + consecutive frame
    assert answer[:3] == bytes([0x62, 0x20, 0x01]) and len(answer) == 15
    speeds = [mb.decode(*answer[i:i + 3]) for i in range(3, 15, 3)]
    assert speeds[0] == pytest.approx(STATE.wheel_speed_fl_rad_s * 0.308 * 3.6, abs=0.06)
    both = ask(bytes([0x22, 0x20, 0x01, 0x20, 0x05]))
    assert both[15:17] == bytes([0x20, 0x05])
    assert mb.decode(*both[17:20]) == pytest.approx(math.degrees(STATE.steering_wheel_angle_rad), abs=0.022)


@pytest.mark.parametrize(("request_", "answer"), [
    (bytes([0x22, 0x20, 0x63]), bytes([0x7F, 0x22, 0x31])),   # unknown group DID
    (bytes([0x22, 0xF1, 0x90]), bytes([0x7F, 0x22, 0x31])),   # unknown DID
    (bytes([0x22, 0x20]), bytes([0x7F, 0x22, 0x13])),         # bad length
    (bytes([0x2E, 0x20, 0x01, 0x00]), bytes([0x7F, 0x2E, 0x33])),  # write refused
    (bytes([0x19, 0x02, 0xFF]), bytes([0x7F, 0x19, 0x11])),   # not supported
    (bytes([0x3E, 0x00]), bytes([0x7E, 0x00])),
])
def test_nrcs_and_tester_present(request_: bytes, answer: bytes) -> None:
    assert _pair(0x01)(request_) == answer
