"""ECU-side KWP2000 (ISO 14230-3 services as VW uses them on TP 2.0), read-only.

Requests and answers are whole application messages (TP 2.0 does the segmentation).
Supported: StartDiagnosticSession 0x10 (0x89 = VW diagnostic session), TesterPresent 0x3E,
ReadDataByLocalIdentifier 0x21 (measuring blocks -> 0x61 GG + 3-byte entries),
ReadEcuIdentification 0x1A 0x9B (our layout: part number, component, ASCII).
Everything else gets a negative response 0x7F SID NRC; services that write or drive outputs
are refused explicitly.
"""
from __future__ import annotations

from typing import Callable

from can_bridge import measuring_blocks
from can_bridge.errors import MeasuringBlockRangeError
from can_bridge.groups import GroupTable
from nodes.plant.state import PlantState

NEGATIVE_RESPONSE = 0x7F
POSITIVE_OFFSET = 0x40

SID_START_DIAGNOSTIC_SESSION = 0x10
SID_READ_ECU_IDENTIFICATION = 0x1A
SID_READ_DATA_BY_LOCAL_ID = 0x21
SID_TESTER_PRESENT = 0x3E

NRC_SERVICE_NOT_SUPPORTED = 0x11
NRC_SUBFUNCTION_NOT_SUPPORTED_INVALID_FORMAT = 0x12
NRC_CONDITIONS_NOT_CORRECT = 0x22
NRC_REQUEST_OUT_OF_RANGE = 0x31
NRC_SECURITY_ACCESS_DENIED = 0x33

VW_DIAGNOSTIC_SESSION = 0x89
DEFAULT_SESSION = 0x81
IDENTIFICATION_OPTION = 0x9B

# Services that change the ECU or its outputs: a HIL emulator answers reads only.
WRITE_SERVICES: frozenset[int] = frozenset({
    0x14,  # ClearDiagnosticInformation
    0x27,  # SecurityAccess (no login: nothing to unlock)
    0x2E,  # WriteDataByIdentifier
    0x30,  # InputOutputControlByLocalIdentifier
    0x31,  # StartRoutineByLocalIdentifier
    0x34,  # RequestDownload
    0x35,  # RequestUpload
    0x36,  # TransferData
    0x3B,  # WriteDataByLocalIdentifier
})


def negative_response(service_id: int, nrc: int) -> bytes:
    """``7F SID NRC``."""
    return bytes((NEGATIVE_RESPONSE, service_id, nrc))


class KwpServer:
    """Answers KWP2000 requests for one control unit from the latest plant state.

    ``state_source`` returns the PlantState to read; ``range_errors`` counts fields whose value
    a formula could not show (answered as the nearest end of the range).
    """

    def __init__(self, table: GroupTable, state_source: Callable[[], PlantState]) -> None:
        self._table = table
        self._state_source = state_source
        self.session = DEFAULT_SESSION
        self.range_errors = 0
        self.requests = 0
        self.negative_responses = 0
        for fields_ in table.groups.values():  # build the formula tables now, not mid-session
            for field in fields_:
                measuring_blocks.value_range(field.formula)

    def handle(self, request: bytes) -> bytes:
        """The answer to one request (positive or 7F)."""
        self.requests += 1
        answer = self._dispatch(request)
        if answer[0] == NEGATIVE_RESPONSE:
            self.negative_responses += 1
        return answer

    def _dispatch(self, request: bytes) -> bytes:
        if not request:
            return negative_response(0x00, NRC_SUBFUNCTION_NOT_SUPPORTED_INVALID_FORMAT)
        sid = request[0]
        if sid == SID_START_DIAGNOSTIC_SESSION:
            if len(request) != 2 or request[1] not in (DEFAULT_SESSION, VW_DIAGNOSTIC_SESSION):
                return negative_response(sid, NRC_SUBFUNCTION_NOT_SUPPORTED_INVALID_FORMAT)
            self.session = request[1]
            return bytes((sid + POSITIVE_OFFSET, request[1]))
        if sid == SID_TESTER_PRESENT:
            return bytes((sid + POSITIVE_OFFSET,))
        if sid == SID_READ_DATA_BY_LOCAL_ID:
            if len(request) != 2:
                return negative_response(sid, NRC_SUBFUNCTION_NOT_SUPPORTED_INVALID_FORMAT)
            return self._read_group(request[1])
        if sid == SID_READ_ECU_IDENTIFICATION:
            if len(request) != 2 or request[1] != IDENTIFICATION_OPTION:
                return negative_response(sid, NRC_REQUEST_OUT_OF_RANGE)
            text = f"{self._table.part_number:<12.12}{self._table.component:<20.20}".encode("ascii", "replace")
            return bytes((sid + POSITIVE_OFFSET, IDENTIFICATION_OPTION)) + text
        if sid in WRITE_SERVICES:
            return negative_response(sid, NRC_SECURITY_ACCESS_DENIED)
        return negative_response(sid, NRC_SERVICE_NOT_SUPPORTED)

    def _read_group(self, group: int) -> bytes:
        fields_ = self._table.groups.get(group)
        if fields_ is None:
            return negative_response(SID_READ_DATA_BY_LOCAL_ID, NRC_REQUEST_OUT_OF_RANGE)
        state = self._state_source()
        answer = bytearray((SID_READ_DATA_BY_LOCAL_ID + POSITIVE_OFFSET, group))
        for field in fields_:
            value = field.read(state)
            try:
                answer += measuring_blocks.encode_entry(field.formula, value)
            except MeasuringBlockRangeError:
                self.range_errors += 1
                low, high = measuring_blocks.value_range(field.formula)
                clamped = low if not value > low else high  # NaN and below -> low
                answer += measuring_blocks.encode_entry(field.formula, clamped)
        return bytes(answer)


def parse_group_answer(answer: bytes) -> tuple[int, list[tuple[int, int, int]]]:
    """(group, [(formula, a, b), ...]) of a positive 0x61 answer (tester side)."""
    if len(answer) < 2 or answer[0] != SID_READ_DATA_BY_LOCAL_ID + POSITIVE_OFFSET or (len(answer) - 2) % 3:
        raise ValueError(f"not a measuring-block answer: {answer.hex(' ')}")
    entries = [(answer[i], answer[i + 1], answer[i + 2]) for i in range(2, len(answer), 3)]
    return answer[1], entries
