"""ECU-side KWP2000 (ISO 14230-3 services as VW uses them on TP 2.0), read-only but for the fault memory.

Requests and answers are whole application messages (TP 2.0 does the segmentation).
Supported: StartDiagnosticSession 0x10 (0x89 = VW diagnostic session), TesterPresent 0x3E
(``3E 02``, responseRequired = no: no answer at all; ``handle`` returns None),
ReadDataByLocalIdentifier 0x21 (measuring blocks -> 0x61 GG + 3-byte entries),
ReadEcuIdentification 0x1A 0x9B (our layout: part number, component, ASCII),
the fault memory (fault_memory.py): ReadDiagnosticTroubleCodesByStatus 0x18 (``18 02 FF 00``:
``58 n`` + per fault VAG code (2 bytes) and status), ReadStatusOfDiagnosticTroubleCodes 0x17
(``17 hi lo``: ``57 01 hi lo status`` + our extension: frequency counter, or ``57 00`` when not
stored) and ClearDiagnosticInformation 0x14 (``14 FF 00``: ``54 FF 00``).
Everything else gets a negative response 0x7F SID NRC; services that write or drive outputs
are refused explicitly.
"""

from __future__ import annotations

from collections.abc import Callable

from can_bridge import measuring_blocks
from can_bridge.errors import MeasuringBlockRangeError
from can_bridge.fault_memory import FaultMemory
from can_bridge.groups import GroupTable
from nodes.plant.state import PlantState

NEGATIVE_RESPONSE = 0x7F
POSITIVE_OFFSET = 0x40

SID_START_DIAGNOSTIC_SESSION = 0x10
SID_CLEAR_DIAGNOSTIC_INFORMATION = 0x14
SID_READ_STATUS_OF_DTC = 0x17
SID_READ_DTC_BY_STATUS = 0x18
SID_READ_ECU_IDENTIFICATION = 0x1A
SID_READ_DATA_BY_LOCAL_ID = 0x21
SID_TESTER_PRESENT = 0x3E

NRC_SERVICE_NOT_SUPPORTED = 0x11
NRC_SUBFUNCTION_NOT_SUPPORTED_INVALID_FORMAT = 0x12
NRC_CONDITIONS_NOT_CORRECT = 0x22
NRC_REQUEST_OUT_OF_RANGE = 0x31
NRC_SECURITY_ACCESS_DENIED = 0x33

TESTER_PRESENT_RESPONSE = 0x01  # ISO 14230-3 responseRequired = yes
TESTER_PRESENT_NO_RESPONSE = 0x02  # responseRequired = no
VW_DIAGNOSTIC_SESSION = 0x89
DEFAULT_SESSION = 0x81
IDENTIFICATION_OPTION = 0x9B
DTC_GROUP_ALL = (0xFF, 0x00)  # groupOfDTC "all" as VW testers send it
DTC_STATUS_REQUESTS = frozenset({0x00, 0x01, 0x02, 0x03})  # all of them answered with every stored fault
MAX_DTCS_PER_ANSWER = 0xFF

# Services that change the ECU or its outputs: a HIL emulator answers reads only.
WRITE_SERVICES: frozenset[int] = frozenset(
    {
        0x27,  # SecurityAccess (no login: nothing to unlock)
        0x2E,  # WriteDataByIdentifier
        0x30,  # InputOutputControlByLocalIdentifier
        0x31,  # StartRoutineByLocalIdentifier
        0x34,  # RequestDownload
        0x35,  # RequestUpload
        0x36,  # TransferData
        0x3B,  # WriteDataByLocalIdentifier
    }
)


def negative_response(service_id: int, nrc: int) -> bytes:
    """``7F SID NRC``."""
    return bytes((NEGATIVE_RESPONSE, service_id, nrc))


class KwpServer:
    """Answers KWP2000 requests for one control unit from the latest plant state.

    ``state_source`` returns the PlantState to read; ``range_errors`` counts fields whose value
    a formula could not show (answered as the nearest end of the range). ``fault_memory``: the
    unit's stored faults (an empty one when not given).
    """

    def __init__(
        self, table: GroupTable, state_source: Callable[[], PlantState], fault_memory: FaultMemory | None = None
    ) -> None:
        self._table = table
        self.fault_memory = fault_memory if fault_memory is not None else FaultMemory({})
        self._state_source = state_source
        self.session = DEFAULT_SESSION
        self.range_errors = 0
        self.requests = 0
        self.negative_responses = 0
        for fields_ in table.groups.values():  # build the formula tables now, not mid-session
            for field in fields_:
                measuring_blocks.value_range(field.formula)

    def handle(self, request: bytes) -> bytes | None:
        """The answer to one request (positive or 7F), None where none is to be sent."""
        self.requests += 1
        answer = self._dispatch(request)
        if answer is not None and answer[0] == NEGATIVE_RESPONSE:
            self.negative_responses += 1
        return answer

    def _dispatch(self, request: bytes) -> bytes | None:
        if not request:
            return negative_response(0x00, NRC_SUBFUNCTION_NOT_SUPPORTED_INVALID_FORMAT)
        sid = request[0]
        if sid == SID_START_DIAGNOSTIC_SESSION:
            if len(request) != 2 or request[1] not in (DEFAULT_SESSION, VW_DIAGNOSTIC_SESSION):
                return negative_response(sid, NRC_SUBFUNCTION_NOT_SUPPORTED_INVALID_FORMAT)
            self.session = request[1]
            return bytes((sid + POSITIVE_OFFSET, request[1]))
        if sid == SID_TESTER_PRESENT:
            if request[1:] == bytes((TESTER_PRESENT_NO_RESPONSE,)):
                return None
            if request[1:] not in (b"", bytes((TESTER_PRESENT_RESPONSE,))):
                return negative_response(sid, NRC_SUBFUNCTION_NOT_SUPPORTED_INVALID_FORMAT)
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
        if sid == SID_READ_DTC_BY_STATUS:
            if len(request) != 4 or request[1] not in DTC_STATUS_REQUESTS:
                return negative_response(sid, NRC_SUBFUNCTION_NOT_SUPPORTED_INVALID_FORMAT)
            if tuple(request[2:4]) != DTC_GROUP_ALL:
                return negative_response(sid, NRC_REQUEST_OUT_OF_RANGE)
            faults = self.fault_memory.entries()[:MAX_DTCS_PER_ANSWER]
            answer = bytearray((sid + POSITIVE_OFFSET, len(faults)))
            for fault in faults:
                answer += fault.definition.vag_code.to_bytes(2, "big") + bytes((fault.kwp_status,))
            return bytes(answer)
        if sid == SID_READ_STATUS_OF_DTC:
            if len(request) != 3:
                return negative_response(sid, NRC_SUBFUNCTION_NOT_SUPPORTED_INVALID_FORMAT)
            stored = self.fault_memory.get(int.from_bytes(request[1:3], "big"))
            if stored is None:
                return bytes((sid + POSITIVE_OFFSET, 0x00))
            return bytes((sid + POSITIVE_OFFSET, 0x01)) + request[1:3] + bytes((stored.kwp_status, stored.frequency))
        if sid == SID_CLEAR_DIAGNOSTIC_INFORMATION:
            if len(request) != 3:
                return negative_response(sid, NRC_SUBFUNCTION_NOT_SUPPORTED_INVALID_FORMAT)
            if tuple(request[1:3]) != DTC_GROUP_ALL:
                return negative_response(sid, NRC_REQUEST_OUT_OF_RANGE)
            self.fault_memory.clear()
            return bytes((sid + POSITIVE_OFFSET,)) + request[1:3]
        if sid in WRITE_SERVICES:
            return negative_response(sid, NRC_SECURITY_ACCESS_DENIED)
        return negative_response(sid, NRC_SERVICE_NOT_SUPPORTED)

    @property
    def table(self) -> GroupTable:
        return self._table

    def read_group(self, group: int, state: PlantState | None = None) -> bytes:
        """The answer to ``21 <group>`` (no request counted): what a tester would read now, or
        for ``state`` when given (a reading tied to one plant state, whatever the bus has seen)."""
        return self._read_group(group, state)

    def _read_group(self, group: int, state: PlantState | None = None) -> bytes:
        fields_ = self._table.groups.get(group)
        if fields_ is None:
            return negative_response(SID_READ_DATA_BY_LOCAL_ID, NRC_REQUEST_OUT_OF_RANGE)
        if state is None:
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


def parse_dtc_answer(answer: bytes) -> list[tuple[int, int]]:
    """[(VAG code, status), ...] of a positive 0x58 answer (tester side)."""
    if len(answer) < 2 or answer[0] != SID_READ_DTC_BY_STATUS + POSITIVE_OFFSET or len(answer) != 2 + 3 * answer[1]:
        raise ValueError(f"not a readDTCByStatus answer: {answer.hex(' ')}")
    return [((answer[i] << 8) | answer[i + 1], answer[i + 2]) for i in range(2, len(answer), 3)]


def parse_group_answer(answer: bytes) -> tuple[int, list[tuple[int, int, int]]]:
    """(group, [(formula, a, b), ...]) of a positive 0x61 answer (tester side)."""
    if len(answer) < 2 or answer[0] != SID_READ_DATA_BY_LOCAL_ID + POSITIVE_OFFSET or (len(answer) - 2) % 3:
        raise ValueError(f"not a measuring-block answer: {answer.hex(' ')}")
    entries = [(answer[i], answer[i + 1], answer[i + 2]) for i in range(2, len(answer), 3)]
    return answer[1], entries
