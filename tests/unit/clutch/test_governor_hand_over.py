"""Idle-governor hand-over after lock-up: a weak pedal locks up just under idle, where the idle governor
gives most of the engine's torque; a car that then drags the engine over idle (downhill) lost it within
~0.25 s and rang the drive shafts under either clutch law (robustness suite, 15-35 % pedal). The clutch
now asks for the torque the engine gave at lock-up as a pedal floor, its excess fading along a raised
cosine no steeper than ``lock_floor_fade_rate_per_s``. Shown against the same cars without it, and the floor's bounds on the controller's output."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from nodes.clutch.engagement import ClutchController
from nodes.clutch.params import load_params
from nodes.clutch.regulation import RegulationTable
from nodes.clutch.robustness import Campaign
from nodes.clutch.robustness_cases import make_case
from nodes.clutch.scalar_sim import DRIVE_AWAY_STATUS, run
from nodes.plant import model
from nodes.plant.params import load_params as load_plant_params

PARAMS = load_params()
TABLE = RegulationTable.from_yaml()
# the nominal car at 15 % pedal down 8 %, and corner050 (1,350 kg, mu0 x0.75 hot, shafts x1.3, engine -10 %)
DOWNHILL = [
    make_case("x", 1, 0.15, 0.5, 1500.0, 1.0, False, 1.0, 1.0, -8.0, 0.0),
    make_case("c", 50, 0.15, 0.5, 1350.0, 0.75, True, 1.30, 0.9, -8.0, 1.5),
]


def _oscillation_p2p_nm(floor: bool) -> np.ndarray:
    params = replace(PARAMS, control=replace(PARAMS.control, lock_torque_floor=floor))
    _, fig, _ = Campaign(DOWNHILL, params, TABLE).regulated()
    assert fig.locked.all() and not fig.stalled.any()
    return fig.oscillation_p2p_nm


def test_the_floor_takes_the_governor_step_out_of_the_shuffle_mode() -> None:
    with_floor, without = _oscillation_p2p_nm(True), _oscillation_p2p_nm(False)
    assert (with_floor < 0.7 * without).all(), (with_floor, without)  # measured: 74 vs 149, 52 vs 150 Nm


def _drive_away(pedal) -> tuple[list, int]:
    plant = model.PlantModel(load_plant_params(), dt_s=1e-3)
    plant.reset(gear=1)
    trace = run(ClutchController(PARAMS, TABLE), plant, 4.0, pedal, lambda t: DRIVE_AWAY_STATUS)
    lock = next(i for i, s in enumerate(trace.states) if s.clutch_locked)
    return trace.outputs, lock


def test_the_floor_starts_at_the_torque_given_at_lock_up_and_its_excess_fades_no_faster_than_the_rate() -> None:
    c = PARAMS.control
    outputs, lock = _drive_away(lambda t: min(0.15, 0.5 * t))
    floor = np.array([o.accelerator_pedal_floor for o in outputs])
    limit = np.array([o.accelerator_pedal_limit for o in outputs])
    assert not floor[:lock].any()  # nothing before lock-up: the launch intervention only limits
    start = lock + int(np.argmax(floor[lock:] > 0.0))
    assert start <= lock + 1 and 0.15 < floor[start] <= PARAMS.engine_adaptation.governor_max_pedal
    held = int(np.count_nonzero(floor[start:]))
    assert held > 1 and not floor[start + held :].any()  # one stretch, then none
    fading, base = floor[start : start + held], np.minimum(0.15, limit[start : start + held])
    assert (fading >= base - 1e-12).all()  # it only ever raises what the engine gets
    steepest_per_s = float(np.max(-np.diff(fading))) / c.control_period_s
    assert 0.5 * c.lock_floor_fade_rate_per_s < steepest_per_s <= 1.01 * c.lock_floor_fade_rate_per_s, steepest_per_s
    excess = floor[start] - base[0]  # a raised cosine of that height at that steepest rate
    assert held * c.control_period_s <= np.pi * excess / (2 * c.lock_floor_fade_rate_per_s) + c.control_period_s
    assert all(o.engine_intervention for o in outputs[start : start + held])
    assert not outputs[-1].engine_intervention


def test_the_floor_goes_at_once_when_the_driver_lifts_off() -> None:
    _, lock = _drive_away(lambda t: min(0.15, 0.5 * t))
    lift_s = (lock + 10) * PARAMS.control.control_period_s  # 0.1 s into the fade
    outputs, _ = _drive_away(lambda t: min(0.15, 0.5 * t) if t < lift_s else 0.0)
    after = [o.accelerator_pedal_floor for o in outputs[lock + 11 :]]
    assert outputs[lock + 5].accelerator_pedal_floor > 0.0 and not any(after)
