"""A fault injected by hand into a running graph through the injector's service
(octavia_hil_interfaces/srv/InjectFault, CLI nodes.ros.inject_fault), and refused when malformed."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from nodes.hiltest.checks import evaluate
from nodes.hiltest.recording import Recording
from nodes.hiltest.sentences import parse_sentence

ROOT = Path(__file__).resolve().parents[2]


def test_srv_is_installed_for_ros2_interface_show():
    from octavia_hil_interfaces.srv import InjectFault

    assert {"kind", "target", "start_s", "stop_s", "params_json", "clear"} <= set(
        InjectFault.Request.get_fields_and_field_types()
    )
    share = [
        p
        for p in (ROOT / "ros_ws" / "install").glob(
            "octavia_hil_interfaces/share/octavia_hil_interfaces/srv/InjectFault.srv"
        )
    ]
    assert share, "InjectFault.srv not installed (what `ros2 interface show` reads)"


# The graph runs in lockstep, as fast as the machine does, while each CLI call is a process start and a
# service discovery (~1-2 s): on a fast day the 8 s case had passed 8 s of sim time before the third call.
# So the accepted faults go first, in the full 12 s short scenario, at sim times that leave several calls'
# margin; the refused requests, which do not depend on time, after. (Paced by the wall clock the bridge's
# and the injector's fault times are the wall clock's stamps, not sim time: noted, not changed here.)
SENSOR_FAULT_S = 3.0
CAN_FAULT_S = (7.0, 8.5)
BY_HAND_CASE = """name: by_hand
description: The bundled short scenario, pull away at 50 % and a stop from 9 s.
scenario: short
duration_s: 12
checks:
  - no node died
"""


@pytest.mark.graph
@pytest.mark.slow
def test_inject_gain_fault_by_hand(procs, tmp_path):
    out = tmp_path / "out"
    case = tmp_path / "by_hand.yaml"
    case.write_text(BY_HAND_CASE)
    graph = procs.start(
        "graph_run",
        [sys.executable, "-m", "nodes.hiltest.graph_run", str(case), "--injector", "--out", str(out)],
    )
    cli = [sys.executable, "-m", "nodes.ros.inject_fault"]

    def call(*args: str, timeout_s: float = 120) -> subprocess.CompletedProcess:
        return subprocess.run(
            cli + list(args), env=procs.env, cwd=ROOT, capture_output=True, text=True, timeout=timeout_s
        )

    accepted = call(
        "sensor_gain",
        "/plant/state.vehicle_speed_m_s",
        "--param",
        "gain=0",
        "--start-s",
        str(SENSOR_FAULT_S),
        "--timeout-s",
        "240",
        timeout_s=300,
    )
    assert accepted.returncode == 0 and "accepted" in accepted.stdout, accepted.stdout + accepted.stderr
    # a CAN fault by hand: the bridge's own service (/can_bridge/inject_fault), validated against the DBC
    start_s, stop_s = CAN_FAULT_S
    can_accepted = call("can_stop", "Motor_1", "--start-s", str(start_s), "--stop-s", str(stop_s))
    assert can_accepted.returncode == 0, can_accepted.stdout + can_accepted.stderr
    refused = call("sensor_melt", "/plant/state.vehicle_speed_m_s")
    assert refused.returncode == 1 and "REFUSED" in refused.stdout and "sensor_melt" in refused.stdout, (
        refused.stdout + refused.stderr
    )
    can_refused = call("can_stop", "Motor_9")
    assert can_refused.returncode == 1 and "Motor_9" in can_refused.stdout, can_refused.stdout + can_refused.stderr
    graph.wait(timeout=900)
    rec = Recording(out / "by_hand")
    lost = evaluate(rec, parse_sentence("Motor_1 timeouts (500 ms) == 1 from 2 s"))
    assert lost.verdict == "pass", lost
    assert evaluate(rec, parse_sentence("Bremse_1 timeouts (500 ms) == 0 from 2 s")).verdict == "pass"
    faulted = rec.series("/plant/state.vehicle_speed_m_s")
    true = rec.series("/plant/state_true.vehicle_speed_m_s")
    true_at = dict(zip(np.round(true.t_s, 3), true.values))  # both recorders saw the same stamped states
    pairs = np.array(
        [(t, f, true_at[round(t, 3)]) for t, f in zip(faulted.t_s, faulted.values) if round(t, 3) in true_at]
    )
    assert len(pairs) > 500, "the two recordings share too few stamps"
    t, f, v = pairs[:, 0], pairs[:, 1], pairs[:, 2]
    before, after = t < SENSOR_FAULT_S - 0.01, t > SENSOR_FAULT_S + 0.005
    assert np.array_equal(f[before], v[before]), f"before {SENSOR_FAULT_S} s the sensor reads the true value"
    assert np.all(f[after] == 0.0) and np.max(v[after]) > 2.0, (
        f"from {SENSOR_FAULT_S} s on it reads 0 while the car moves"
    )
