"""Plays a scenario: keyframed driver input, or speed tracking where the scenario sets a target."""
from __future__ import annotations

from dataclasses import dataclass, replace

from nodes.driver.scenario import DriverSample, Scenario


@dataclass
class SpeedTracker:
    """PI speed controller mapping the speed error to pedal (positive) or brake (negative)."""

    kp_per_m_s: float = 0.25
    ki_per_m: float = 0.04
    brake_gain: float = 0.6
    integral_m: float = 0.0
    last_t_s: float | None = None

    def command(self, now_s: float, target_m_s: float, speed_m_s: float) -> tuple[float, float]:
        dt = 0.0 if self.last_t_s is None else max(0.0, now_s - self.last_t_s)
        self.last_t_s = now_s
        error = target_m_s - speed_m_s
        u = self.kp_per_m_s * error + self.ki_per_m * self.integral_m
        if 0.0 < u < 1.0 or (u >= 1.0 and error < 0) or (u <= 0.0 and error > 0):
            self.integral_m += error * dt  # anti-windup: integrate only while not saturated outward
        if u >= 0.0:
            return min(u, 1.0), 0.0
        return 0.0, min(-u * self.brake_gain, 1.0)


class ScenarioPlayer:
    def __init__(self, scenario: Scenario, tracker: SpeedTracker | None = None) -> None:
        self.scenario = scenario
        self.tracker = tracker or SpeedTracker()

    def step(self, now_s: float, vehicle_speed_m_s: float) -> DriverSample:
        sample = self.scenario.sample(now_s)
        if sample.target_speed_m_s is None:
            self.tracker.last_t_s = None
            return sample
        if self.tracker.last_t_s is None:  # bumpless switch-in: start from the scenario's pedal
            error = sample.target_speed_m_s - vehicle_speed_m_s
            self.tracker.integral_m = (sample.accelerator_pedal - self.tracker.kp_per_m_s * error) / self.tracker.ki_per_m
        pedal, brake = self.tracker.command(now_s, sample.target_speed_m_s, vehicle_speed_m_s)
        return replace(sample, accelerator_pedal=pedal, brake_pedal=brake)
