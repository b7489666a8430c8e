"""Cases and verdicts of the clutch robustness campaign (suite "robustness"), pure code.

The controllers stay frozen (shipped regulation table and clutch parameters); what changes is
the driver (pedal levels and rates between the optimiser's grid cells) and the plant (cars the
controller does not know). Ranges are issue 17's: mass 1,350-1,950 kg, mu0 +-25 %, a hot
clutch (mu -20 %), drive-shaft stiffness +-30 %, engine torque -10 %, grade -8 % .. +12 %,
touch point +-1.5 mm. Cases: the off-grid pedal cells on the nominal car, seeded random
samples of every perturbation together, and every corner of the perturbation box.
"""

from __future__ import annotations

import itertools
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

OFF_GRID_PEDAL_LEVELS = (0.15, 0.35, 0.55, 0.75, 0.95)
OFF_GRID_PEDAL_RATES_PER_S = (0.5, 1.0, 3.3, 5.0)
# (low, high) of each perturbation; "hot_clutch" is off/on, "engine_torque_scale" nominal or -10 %
RANGES: dict[str, tuple[float, float]] = {
    "mass_kg": (1350.0, 1950.0),
    "mu0_scale": (0.75, 1.25),
    "hot_clutch": (0.0, 1.0),
    "shaft_stiffness_scale": (0.7, 1.3),
    "engine_torque_scale": (0.9, 1.0),
    "grade_percent": (-8.0, 12.0),
    "touch_point_offset_mm": (-1.5, 1.5),
}
HOT_CLUTCH_MU_SCALE = 0.8
# corners are driven at both ends of the pedal range: gentle-low and fast-high
CORNER_PEDALS = ((0.15, 0.5), (0.95, 5.0))

# targets (issue 17)
OSC_REDUCTION_MIN = 0.5
JERK_REDUCTION_MIN = 0.3
SHARE_MIN = 0.95
LOCK_TIME_MAX_S = 3.0
LOCK_GRADE_MAX_PERCENT = 8.0
LAUNCH_SPEED_MAX_RPM = 4000.0


@dataclass(frozen=True)
class Case:
    """One drive-away: the driver's pedal and the car the controller does not know."""

    name: str
    kind: str  # "grid" (nominal car), "rand" (random), "corner"
    pedal_level: float
    pedal_rate_per_s: float
    mass_kg: float
    mu0_scale: float
    hot_clutch: bool
    shaft_stiffness_scale: float
    engine_torque_scale: float
    grade_percent: float
    touch_point_offset_mm: float

    @property
    def friction_scale(self) -> float:
        """mu of this clutch over the nominal mu0 (spread times the hot-clutch fade)."""
        return self.mu0_scale * (HOT_CLUTCH_MU_SCALE if self.hot_clutch else 1.0)

    @property
    def grade_rad(self) -> float:
        return float(np.arctan(self.grade_percent / 100.0))

    def as_row(self) -> dict[str, object]:
        return asdict(self)


def _name(
    kind: str,
    index: int,
    pedal: float,
    rate: float,
    mass: float,
    mu: float,
    hot: bool,
    stiff: float,
    torque: float,
    grade: float,
    touch: float,
) -> str:
    return (
        f"{kind}{index:03d}_p{pedal * 100:.0f}_r{rate:g}_m{mass:.0f}_mu{mu:.2f}{'_hot' if hot else ''}"
        f"_k{stiff:.2f}_T{torque:.2f}_g{grade:+.1f}_tp{touch:+.2f}"
    )


def make_case(
    kind: str,
    index: int,
    pedal: float,
    rate: float,
    mass: float,
    mu: float,
    hot: bool,
    stiff: float,
    torque: float,
    grade: float,
    touch: float,
) -> Case:
    return Case(
        _name(kind, index, pedal, rate, mass, mu, hot, stiff, torque, grade, touch),
        kind,
        float(pedal),
        float(rate),
        float(mass),
        float(mu),
        bool(hot),
        float(stiff),
        float(torque),
        float(grade),
        float(touch),
    )


def grid_cases(nominal_mass_kg: float) -> list[Case]:
    """Off-grid pedal levels x rates on the nominal car."""
    return [
        make_case("grid", i, p, r, nominal_mass_kg, 1.0, False, 1.0, 1.0, 0.0, 0.0)
        for i, (p, r) in enumerate(itertools.product(OFF_GRID_PEDAL_LEVELS, OFF_GRID_PEDAL_RATES_PER_S))
    ]


def random_cases(n: int, seed: int) -> list[Case]:
    """``n`` cars with every perturbation drawn at once (uniform in its range; hot clutch and
    the -10 % engine with probability 1/2), each with an off-grid pedal level and rate."""
    if n < 0:
        raise ValueError(f"n = {n} random cases must be >= 0")
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        u = {k: rng.uniform(lo, hi) for k, (lo, hi) in RANGES.items() if k not in ("hot_clutch", "engine_torque_scale")}
        hot = bool(rng.integers(0, 2))
        torque = RANGES["engine_torque_scale"][0] if rng.integers(0, 2) else 1.0
        pedal = float(rng.choice(OFF_GRID_PEDAL_LEVELS))
        rate = float(rng.choice(OFF_GRID_PEDAL_RATES_PER_S))
        out.append(
            make_case(
                "rand",
                i,
                pedal,
                rate,
                u["mass_kg"],
                u["mu0_scale"],
                hot,
                u["shaft_stiffness_scale"],
                torque,
                u["grade_percent"],
                u["touch_point_offset_mm"],
            )
        )
    return out


def corner_cases() -> list[Case]:
    """Every vertex of the perturbation box (2^7), driven gently at low pedal and fast at high."""
    keys = list(RANGES)
    out = []
    for i, vertex in enumerate(itertools.product(*(RANGES[k] for k in keys))):
        v = dict(zip(keys, vertex))
        for j, (pedal, rate) in enumerate(CORNER_PEDALS):
            out.append(
                make_case(
                    "corner",
                    2 * i + j,
                    pedal,
                    rate,
                    v["mass_kg"],
                    v["mu0_scale"],
                    v["hot_clutch"] > 0.5,
                    v["shaft_stiffness_scale"],
                    v["engine_torque_scale"],
                    v["grade_percent"],
                    v["touch_point_offset_mm"],
                )
            )
    return out


def all_cases(n_random: int, seed: int, nominal_mass_kg: float) -> list[Case]:
    return grid_cases(nominal_mass_kg) + random_cases(n_random, seed) + corner_cases()


@dataclass
class Verdicts:
    """Per-case pass/fail of each target (``lock_ok`` is True where the target does not apply)."""

    no_stall: NDArray[np.bool_]
    oscillation_ok: NDArray[np.bool_]
    jerk_ok: NDArray[np.bool_]
    lock_applies: NDArray[np.bool_]
    lock_ok: NDArray[np.bool_]
    launch_speed_ok: NDArray[np.bool_]

    def subset(self, mask: NDArray[np.bool_]) -> Verdicts:
        """The verdicts of the cases where ``mask`` holds."""
        return Verdicts(**{k: v[mask] for k, v in asdict(self).items()})

    def shares(self) -> dict[str, float]:
        lock_n = int(np.count_nonzero(self.lock_applies))
        return {
            "no_stall": float(np.mean(self.no_stall)),
            "oscillation_reduction": float(np.mean(self.oscillation_ok)),
            "jerk_reduction": float(np.mean(self.jerk_ok)),
            "lock_up_time": float(np.count_nonzero(self.lock_ok & self.lock_applies) / lock_n)
            if lock_n
            else float("nan"),
            "launch_engine_speed": float(np.mean(self.launch_speed_ok)),
        }

    def campaign_ok(self) -> dict[str, bool]:
        """The targets: no stall anywhere, >= 95 % for oscillation and jerk, every case for the rest."""
        s = self.shares()
        return {
            "no_stall": s["no_stall"] >= 1.0,
            "oscillation_reduction": s["oscillation_reduction"] >= SHARE_MIN,
            "jerk_reduction": s["jerk_reduction"] >= SHARE_MIN,
            "lock_up_time": s["lock_up_time"] >= 1.0,
            "launch_engine_speed": s["launch_engine_speed"] >= 1.0,
        }


def judge(
    grade_percent: NDArray[np.float64],
    stalled: NDArray[np.bool_],
    oscillation_reduction: NDArray[np.float64],
    jerk_reduction: NDArray[np.float64],
    lock_time_s: NDArray[np.float64],
    launch_speed_rpm: NDArray[np.float64],
) -> Verdicts:
    """Per-case verdicts; a NaN figure (never locked, nothing measured) fails its target."""
    lock_applies = np.asarray(grade_percent) <= LOCK_GRADE_MAX_PERCENT
    with np.errstate(invalid="ignore"):
        lock_ok = ~lock_applies | (np.nan_to_num(lock_time_s, nan=np.inf) <= LOCK_TIME_MAX_S)
        return Verdicts(
            no_stall=~np.asarray(stalled, dtype=bool),
            oscillation_ok=np.nan_to_num(oscillation_reduction, nan=-np.inf) >= OSC_REDUCTION_MIN,
            jerk_ok=np.nan_to_num(jerk_reduction, nan=-np.inf) >= JERK_REDUCTION_MIN,
            lock_applies=lock_applies,
            lock_ok=lock_ok,
            launch_speed_ok=np.nan_to_num(launch_speed_rpm, nan=np.inf) <= LAUNCH_SPEED_MAX_RPM,
        )
