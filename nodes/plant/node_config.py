"""The plant node's parameters, input guard and safe-input policy: pure (no rclpy), so they test without ROS."""

from __future__ import annotations

from collections.abc import Collection, Mapping
from dataclasses import dataclass, replace

from nodes.common.convert import finite_numbers
from nodes.common.node_params import NodeParamError
from nodes.common.typed_config import choice, described, ranged
from nodes.plant.params import vehicle_file
from nodes.plant.state import PlantInputs

DEFAULT_PARAMS_FILE = str(vehicle_file())
# Relative names: the whole graph moves with its namespace (-r __ns:=/car1, run_hil --namespace).
STATE_REPEAT_TOPIC = "plant/state_repeat"  # lockstep: the current state again while the plant waits
PARTICIPANT_TOPICS = {"driver": "driver/input", "clutch": "clutch/command", "shift": "shift/gear_command"}
DIAGNOSTICS_RECENT_SAMPLES = 1000  # /diagnostics timing figures: over the last this many samples of each kind
LATENCY_WARMUP_S = 1.0  # s of wall time after a source's first command: not in the latency statistics


@dataclass(frozen=True)
class PlantNodeConfig:
    """The plant node's ROS parameters; ranges and descriptions go to ``ros2 param describe``."""

    params_file: str = described("the vehicle parameter file (YAML)", default=DEFAULT_PARAMS_FILE)
    clock_mode: str = choice(
        "lockstep",
        "realtime",
        default="lockstep",
        description="lockstep: wait for every participant, publish /clock; realtime: wall clock (HIL)",
    )
    physics_rate_hz: int = ranged(100, 20000, "Hz", default=1000, description="physics integration rate")
    publish_rate_hz: int = ranged(
        1, 20000, "Hz", default=100, description="plant/state rate: the control period (a divisor of physics_rate_hz)"
    )
    lockstep_participants: tuple[str, ...] = choice(
        *PARTICIPANT_TOPICS,
        default=("driver", "clutch", "shift"),
        description="lockstep: the nodes whose answer each step waits for",
    )
    lockstep_timeout_s: float = ranged(
        0.05,
        600.0,
        "s",
        default=2.0,
        description="lockstep: wall time a participant may take before its safe input applies",
    )
    lockstep_startup_timeout_s: float = ranged(
        0.05, 3600.0, "s", default=60.0, description="lockstep: the first step waits this long for every node to start"
    )
    lockstep_max_real_time_factor: float = ranged(
        0.0,
        1000.0,
        default=0.0,
        description="lockstep: at most this many sim seconds per wall second (0: as fast as the participants "
        "answer; 1: never ahead of the wall clock, for peers that are not participants, such as the CAN bridge)",
    )
    lockstep_min_subscribers: int = ranged(
        0, 1000, default=0, description="lockstep: step 0 also waits until this many plant/state readers matched"
    )
    command_timeout_s: float = ranged(
        0.01, 60.0, "s", default=0.25, description="realtime: a command stream older than this is stale (safe input)"
    )
    initial_gear: int = ranged(0, 5, default=0, description="gear engaged at start (0 = neutral)")
    initial_speed_m_s: float = ranged(0.0, 60.0, "m/s", default=0.0, description="vehicle speed at start")
    stale_brake_pedal: float = ranged(0.0, 1.0, default=0.3, description="safe input for a silent driver: brake pedal")
    stale_release_travel_mm: float = ranged(
        0.0, 30.0, "mm", default=9.0, description="safe input for a silent clutch node: release travel (open)"
    )
    rt_fifo_priority: int = ranged(0, 99, default=50, description="realtime: SCHED_FIFO priority (0 = don't ask)")
    rt_lock_memory: bool = described("realtime: mlockall", default=True)
    rt_cpu: int = ranged(-1, 1023, default=-1, description="realtime: pin the process to this CPU (-1 = no)")
    rt_freeze_gc: bool = described("realtime: freeze the garbage collector after start-up", default=True)
    rt_spin_s: float = ranged(
        0.0, 0.001, "s", default=0.00015, description="realtime: spin (not sleep) this close to each physics deadline"
    )
    timing_stats_file: str = described("realtime: loop statistics as JSON at exit ('' = none)", default="")

    def validate(self) -> None:
        """Rules across parameters (each one's own range is checked when it is read)."""
        if self.publish_rate_hz > self.physics_rate_hz or self.physics_rate_hz % self.publish_rate_hz:
            raise NodeParamError("publish_rate_hz", self.publish_rate_hz, "1..physics_rate_hz and a divisor of it")
        if not self.lockstep_timeout_s <= self.lockstep_startup_timeout_s:
            raise NodeParamError(
                "lockstep_startup_timeout_s", self.lockstep_startup_timeout_s, "lockstep_timeout_s..3600"
            )


class InputGuard:
    """Keeps the last good value of each input stream; rejects NaN/inf and out-of-range values."""

    LIMITS = {
        "accelerator_pedal": (0.0, 1.0),
        "brake_pedal": (0.0, 1.0),
        "steering_wheel_angle_rad": (-12.0, 12.0),
        "road_grade_rad": (-0.35, 0.35),
        "release_travel_setpoint_mm": (-1.0, 30.0),
        "target_gear": (0, 5),
        "shift_force_n": (0.0, 2000.0),
        "accelerator_pedal_limit": (0.0, 1.0),
        "accelerator_pedal_floor": (0.0, 1.0),
    }

    def __init__(self) -> None:
        self.rejected = 0

    def check(self, msg: object, names: tuple[str, ...]) -> str | None:
        bad = finite_numbers(msg)
        if bad:
            return f"non-finite {', '.join(bad)}"
        for name in names:
            lo, hi = self.LIMITS[name]
            value = getattr(msg, name)
            if not lo <= value <= hi:
                return f"{name}={value} outside [{lo}, {hi}]"
        return None


def safe_inputs(
    inputs: PlantInputs,
    pedal_limits: Mapping[str, float],
    stale: Collection[str],
    cfg: PlantNodeConfig,
    gear_engaged: int,
    clutch_pedal_floor: float = 0.0,
) -> PlantInputs:
    """The inputs the plant integrates: each stale stream replaced by its safe value (a silent driver
    brakes, a silent clutch node opens, a silent shift controller holds the engaged gear), the
    lowest engine-intervention pedal limit of the live peers (shift: torque cut, clutch: launch
    control; none from a dead peer) and the clutch's pedal floor under the shift's cut (``engine_pedal``)."""
    limit = min((v for k, v in pedal_limits.items() if k not in stale), default=1.0)
    shift_cut = 1.0 if "shift" in stale else pedal_limits.get("shift", 1.0)
    floor = 0.0 if "clutch" in stale else min(clutch_pedal_floor, shift_cut)
    if (limit, floor) != (inputs.accelerator_pedal_limit, inputs.accelerator_pedal_floor):
        # (1 kHz: replace only on change); the model applies them, so the driver's own pedal stays in the state
        inputs = replace(inputs, accelerator_pedal_limit=limit, accelerator_pedal_floor=floor)
    if "driver" in stale:
        inputs = replace(inputs, accelerator_pedal=0.0, brake_pedal=cfg.stale_brake_pedal)
    if "clutch" in stale:
        inputs = replace(inputs, release_travel_setpoint_mm=cfg.stale_release_travel_mm)
    if "shift" in stale:
        inputs = replace(inputs, target_gear=gear_engaged, shift_force_n=0.0)
    return inputs
