"""The robustness rig's hill-hold brake lets go as a hill-start assist does: a car held on a downhill
rolls off without the step of the grade force that, released at once, gave every downhill case the
same jerk under both clutch laws (13-21 m/s3 at 10 Hz: 50 cases no clutch law could change)."""

from __future__ import annotations

import numpy as np

from nodes.clutch.batch_sim import Scenario
from nodes.clutch.hill_hold import HillHoldPlant
from nodes.common.ride_jerk import ride_jerk
from nodes.plant.batch_varied import VariedBatchPlant
from nodes.plant.params import load_params

GRADE_RAD = float(np.arctan(-0.067))  # rand061's downhill
MASS_KG = 1661.0


def _peak_jerk_rolling_off(release_s: float) -> tuple[float, float]:
    """Clutch open, pedal pressed at 0: (peak 10 Hz jerk, speed after 1.5 s) of the free-rolling car."""
    params = load_params()
    plant = VariedBatchPlant([params], 1e-3, gear=1, grade_rad=np.array([GRADE_RAD]))
    scenario = Scenario(np.array([0.3]), np.array([5.0]), 1.5)
    rig = HillHoldPlant(plant, scenario, np.array([MASS_KG]), 0.02, release_s=release_s)
    open_mm = np.array([12.0])
    rig.step(np.zeros(1), open_mm, 500)  # pre-roll, held
    accel, speed = [], 0.0
    for _ in range(150):  # 10 ms steps, as the campaign's controller period
        out = rig.step(np.zeros(1), open_mm, 10)
        accel.append(float(out["longitudinal_accel_m_s2"][0]))
        speed = float(out["vehicle_speed_m_s"][0])
    return float(np.abs(ride_jerk(np.array(accel), 100.0)).max()), speed


def test_the_brake_fades_and_the_car_rolls_off_without_a_jerk_step() -> None:
    faded, v_faded = _peak_jerk_rolling_off(0.5)
    at_once, v_at_once = _peak_jerk_rolling_off(0.0)
    assert at_once > 12.0 and faded < at_once / 3.0, (at_once, faded)  # 17.0 and 5.2 m/s3
    assert v_faded > 0.5 and v_at_once > v_faded  # it does roll, a little later
