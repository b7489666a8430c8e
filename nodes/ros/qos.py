"""QoS profiles shared by the graph's publishers and subscribers (one place, so both ends match)."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy


def _reliable(depth: int, transient_local: bool = False) -> QoSProfile:
    durability = DurabilityPolicy.TRANSIENT_LOCAL if transient_local else DurabilityPolicy.VOLATILE
    return QoSProfile(
        depth=depth, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, durability=durability
    )


# Readers that must see every message of a run although they start spinning late (the monitor, the
# HIL tap, the topic recorder): 1000 deep, 10 s of plant states at 100 Hz, held by DDS for them.
RECORD_QOS = _reliable(1000)
# /diagnostics from the graph's nodes: kept for a reader that matches late (DDS discovery of one
# publisher-reader pair can take seconds at start-up: the HIL tap lost the CAN bridge's first 2-4 s
# of measuring blocks in runs here). Transient local offers, so every default reader still matches.
DIAGNOSTICS_QOS = _reliable(100, transient_local=True)
COMMAND_QOS = _reliable(50)
# Peer streams a lockstep controller waits on (driver input, shift and clutch status): transient
# local, so a subscription that matches late (discovery at start-up) still gets the message for
# the step it needs instead of timing out and going on without it.
PEER_QOS = _reliable(50, transient_local=True)
