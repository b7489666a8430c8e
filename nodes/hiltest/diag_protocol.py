"""The small diagnostics protocol the DTC and measuring-block checks read (on /diagnostics).

The CAN bridge publishes both (can_bridge/node.py); the checks and their tests use only this
definition:

- a ``DiagnosticStatus`` whose name ends with ``fault memory`` (e.g. ``can_bridge: fault memory``),
  one ``KeyValue`` per stored DTC: key ``DTC <5-digit VAG code>``, value its state
  (``active``, ``stored`` or ``intermittent``: all three count as present; ``cleared`` does not);
- a ``DiagnosticStatus`` whose name ends with ``measuring blocks`` (the bridge: ``can_bridge: 01
  measuring blocks``, the control unit's address in hex before it), one ``KeyValue`` per field
  read: key ``<group, 3 digits>.<field 1-4>`` (``001.1``), value the field's number as text.

The array's header stamp is the plant time the readings belong to (the plant state they were read
from), on the plant states' base: sim time in lockstep. The tap (nodes/hil_tap/node.py) records every
/diagnostics KeyValue with that stamp (``stamp_s``, what the checks judge) and the plant time at
which it arrived (``sim_s``, later when the bridge or the tap lags).
"""

from __future__ import annotations

FAULT_MEMORY_SUFFIX = "fault memory"
MEASURING_BLOCKS_SUFFIX = "measuring blocks"
DTC_PRESENT_STATES = frozenset({"active", "stored", "intermittent"})


def dtc_key(code: str) -> str:
    return f"DTC {code}"


def block_key(group: int, field: int) -> str:
    return f"{group:03d}.{field}"


def blocks_status_suffix(address: int) -> str:
    """The end of the measuring-block status name of control unit ``address`` (0x01 engine, 0x03 ABS)."""
    return f"{address:02X} {MEASURING_BLOCKS_SUFFIX}"
