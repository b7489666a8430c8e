"""The check engine on a synthetic run (tests/unit/hiltest/synthetic_run.py): each check passes
where the constructed signal meets it and fails where it does not, with value, limit and time."""

from __future__ import annotations

import math

import pytest

from nodes.hiltest.checks import evaluate
from nodes.hiltest.recording import Recording
from nodes.hiltest.sentences import SentenceError, parse_sentence
from tests.unit.hiltest.synthetic_run import make_run

ALIASES = {"gear": "/shift/status.current_gear", "pedal": "/driver/input.accelerator_pedal"}


def judge(run_dir, sentence):
    return evaluate(Recording(run_dir), parse_sentence(sentence, ALIASES))


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    return make_run(tmp_path_factory.mktemp("run"))


@pytest.mark.parametrize(
    "sentence, verdict, value, first",
    [
        ("always /plant/state.drive_shaft_torque_left_nm < 900", "pass", 800.0, None),
        ("never /plant/state.drive_shaft_torque_left_nm > 700", "fail", 800.0, 3.9),
        ("always /plant/state.drive_shaft_torque_left_nm < 900 from 5 s to 9 s", "pass", None, None),
        ("at least once gear == 3", "pass", 3.0, None),
        ("at least once gear == 4", "fail", None, None),
        ("gear == 2 within 8 s after pedal > 0.3", "pass", 3.0, None),  # pedal at 2 s, gear 2 at 5 s
        ("gear == 3 within 2 s after pedal > 0.3", "fail", 5.0, 4.0),
        ("gear == 1 within 0.5 s after 2.5 s", "pass", 0.5, None),
        ("gear goes 1 -> 2 -> 3", "pass", 3.0, None),
        ("gear goes 1 -> 3 -> 2", "fail", 2.0, None),
        ("p99(/plant/state.drive_shaft_torque_left_nm) <= 900", "pass", None, None),
        ("max(/plant/state.drive_shaft_torque_left_nm) < 700", "fail", 800.0, 3.9),
        ("mean(/plant/state.engine_speed_rad_s) > 129 from 0 s to 10 s", "pass", 130.0, None),
        ("rms(/driver/input.accelerator_pedal) < 0.1", "fail", None, None),
        ("/shift/status.state == 'UPSHIFT' within 3 s after 3 s", "pass", None, None),
        ("Motor_1 cycle 10 ms ± 10 %", "pass", 10.0, None),
        ("Bremse_1 cycle 10 ms ± 10 %", "fail", 20.0, None),
        ("Bremse_1 counter continuous", "pass", 0.0, None),
        ("Bremse_1 counter jumps >= 1", "fail", 0.0, None),
        ("Motor_1 timeouts (500 ms) == 0", "pass", 0.0, None),
        ("Motor_1 timeouts (5 ms) == 0", "fail", None, None),  # every 10 ms interval is one
        ("Bremse_1 checksum valid", "error", None, None),  # a real Bremse_1 has no checksum: cannot be judged
        (
            "Motor_1.Engine_Speed matches /plant/state.engine_speed_rad_s * 9.549297 within quantisation",
            "pass",
            None,
            None,
        ),
        ("Motor_1.Engine_Speed matches /plant/state.engine_speed_rad_s * 10 within quantisation", "fail", None, None),
        ("measuring block 001.1 <= 900", "pass", 850.0, None),
        ("measuring block 001.1 < 800", "fail", 850.0, 1.0),  # at its stamp, 1.0 s (the tap got it at 1.4 s)
        ("measuring block 001.1 <= 900 from 0.9 s to 1.1 s", "pass", 850.0, None),  # judged at the stamp
        ("measuring block 001.1 <= 900 from 1.3 s to 1.5 s", "error", None, None),  # not at the arrival
        ("measuring block 03-001.1 <= 900", "error", None, None),  # the run published no ABS (03) blocks
        ("DTC 00283 absent", "pass", 0.0, None),
        ("DTC 00283 present within 1 s after 6 s", "fail", None, 7.0),
        ("no node died", "pass", 0.0, None),
        ("no NaN", "pass", 0.0, None),
    ],
)
def test_verdicts(run, sentence, verdict, value, first):
    result = judge(run, sentence)
    assert result.verdict == verdict, result
    if value is not None:
        assert result.value == pytest.approx(value, rel=1e-3, abs=1e-6)
    if first is not None:
        assert result.first_violation_s == pytest.approx(first, abs=0.011)
    if verdict == "pass":
        assert result.first_violation_s is None
    assert result.limit


def test_faulty_runs_are_caught(tmp_path):
    bad = make_run(
        tmp_path / "bad", counter_jump_at=100, motor1_gap_after_s=6.0, dtc_at_s=6.4, nan_at_s=5.0, died="clutch"
    )
    counter = judge(bad, "Bremse_1 counter continuous")
    assert (counter.verdict, counter.value) == ("fail", 1.0) and counter.first_violation_s == pytest.approx(
        2.0, abs=0.011
    )
    jumps = judge(bad, "Bremse_1 counter jumps >= 1")
    assert (jumps.verdict, jumps.value) == ("pass", 1.0)
    lost = judge(bad, "Motor_1 timeouts (500 ms) == 1")  # stopped at 6 s: one timeout to the end of the bus
    assert (lost.verdict, lost.value) == ("pass", 1.0) and lost.first_violation_s == pytest.approx(6.0, abs=0.011)
    assert judge(bad, "Motor_1 timeouts (500 ms) == 0").verdict == "fail"
    assert judge(bad, "Motor_1 timeouts (500 ms) == 0 to 5.9 s").verdict == "pass"
    cycle = judge(bad, "Motor_1 cycle 10 ms ± 10 %")  # stopped at 6 s while Bremse_1 goes on
    assert cycle.verdict == "fail" and cycle.value > 3000
    assert judge(bad, "DTC 00283 present within 1 s after 6 s").value == pytest.approx(0.4)
    assert judge(bad, "DTC 00283 absent").verdict == "fail"
    nan = judge(bad, "no NaN")
    assert nan.verdict == "fail" and nan.first_violation_s == pytest.approx(5.0)
    died = judge(bad, "no node died")
    assert died.verdict == "fail" and "clutch" in died.detail


def test_errors_are_not_passes(run, tmp_path):
    missing_field = judge(run, "always /plant/state.no_such_field < 1")
    assert missing_field.verdict == "error" and "no_such_field" in missing_field.detail
    no_trigger = judge(run, "gear == 2 within 8 s after pedal > 0.9")
    assert no_trigger.verdict == "error" and "never happened" in no_trigger.detail
    assert math.isnan(no_trigger.value)
    (run / "data" / "diagnostics.csv").rename(tmp_path / "moved.csv")
    try:
        assert judge(run, "DTC 00283 absent").verdict == "error"
    finally:
        (tmp_path / "moved.csv").rename(run / "data" / "diagnostics.csv")


def test_unknown_sentence_lists_the_forms():
    with pytest.raises(SentenceError, match="the forms are"):
        parse_sentence("gear is three")
    with pytest.raises(SentenceError, match="alias"):
        parse_sentence("always speed > 3")


def test_frames_after_the_last_recorded_plant_state_are_not_judged(tmp_path):
    """The monitor's recording may end before the tap's, and a frame may trail its state by the lag:
    frames without their whole band recorded are counted, not judged
    against an incomplete band (a CI run failed on 78 such frames); a real mismatch still fails."""
    short = make_run(tmp_path / "short")
    path = short / "data" / "plant_state.csv"
    lines = path.read_text().splitlines()
    kept = [lines[0]] + [row for row in lines[1:] if float(row.split(",")[0]) <= 7.0]
    path.write_text("\n".join(kept) + "\n")
    sentence = "Motor_1.Engine_Speed matches /plant/state.engine_speed_rad_s * 9.549297 within quantisation lag 2 s"
    ok = judge(short, sentence)
    assert ok.verdict == "pass", ok
    assert "after 5.00 s (the last plant state - the lag) not judged" in ok.detail
    wrong = judge(short, sentence.replace("9.549297", "10"))
    assert wrong.verdict == "fail" and wrong.first_violation_s is not None and wrong.first_violation_s <= 5.0
