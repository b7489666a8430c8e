"""QoS profiles shared by the graph's publishers and subscribers (one place, so both ends match)."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Readers that must see every message of a run although they start spinning late (recorders, the
# CAN bridge's sim-time diagnostics): 1000 deep, 10 s of plant states at 100 Hz, held by DDS for them.
RECORD_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
# /diagnostics from the graph's nodes: kept for a reader that matches late (DDS discovery of one
# publisher-reader pair can take seconds at start-up: the HIL tap lost the CAN bridge's first 2-4 s
# of measuring blocks in runs here). Transient local offers, so every default reader still matches.
DIAGNOSTICS_QOS = QoSProfile(
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    history=HistoryPolicy.KEEP_LAST,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
COMMAND_QOS = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST)
# Peer streams a lockstep controller waits on (driver input, shift and clutch status): transient
# local, so a subscription that matches late (discovery at start-up) still gets the message for
# the step it needs instead of timing out and going on without it.
PEER_QOS = QoSProfile(
    depth=50,
    reliability=ReliabilityPolicy.RELIABLE,
    history=HistoryPolicy.KEEP_LAST,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
