"""Plot of the robustness campaign: each target's figure over each perturbed parameter."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from nodes.clutch.robustness_cases import (
    JERK_REDUCTION_MIN,
    LAUNCH_SPEED_MAX_RPM,
    LOCK_TIME_MAX_S,
    OSC_REDUCTION_MIN,
    Case,
    Verdicts,
)

PARAMS = (
    ("pedal_level", "pedal [-]"),
    ("pedal_rate_per_s", "pedal rate [1/s]"),
    ("mass_kg", "mass [kg]"),
    ("friction_scale", "mu / mu0 (hot incl.)"),
    ("shaft_stiffness_scale", "c_A scale"),
    ("engine_torque_scale", "engine torque scale"),
    ("grade_percent", "grade [%]"),
    ("touch_point_offset_mm", "touch point offset [mm]"),
)


def plot(path: Path, cases: Sequence[Case], r: dict[str, np.ndarray], v: Verdicts) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = (
        ("oscillation_reduction", "osc. reduction", OSC_REDUCTION_MIN, v.oscillation_ok, "ge"),
        ("jerk_reduction", "jerk (10 Hz) reduction", JERK_REDUCTION_MIN, v.jerk_ok, "ge"),
        ("engagement_time_s", "lock-up time [s]", LOCK_TIME_MAX_S, v.lock_ok, "le"),
        ("launch_engine_speed_rpm", "launch speed [rpm]", LAUNCH_SPEED_MAX_RPM, v.launch_speed_ok, "le"),
    )
    fig, axes = plt.subplots(len(rows), len(PARAMS), figsize=(3.0 * len(PARAMS), 2.6 * len(rows)), sharey="row")
    for i, (key, label, limit, ok, _) in enumerate(rows):
        y = np.asarray(r[key], dtype=float)
        finite = np.isfinite(y)
        # a case without a figure (never locked) is drawn at the edge of the panel, as failed
        lo, hi = (np.nanmin(y), np.nanmax(y)) if finite.any() else (0.0, 1.0)
        edge = (
            hi + 0.1 * (hi - lo + 1e-9)
            if key in ("engagement_time_s", "launch_engine_speed_rpm")
            else lo - 0.1 * (hi - lo + 1e-9)
        )
        y_plot = np.where(finite, y, edge)
        for j, (attr, xlabel) in enumerate(PARAMS):
            ax = axes[i, j]
            x = np.array([getattr(c, attr) for c in cases], dtype=float)
            ax.scatter(x[ok], y_plot[ok], s=6, c="tab:blue", alpha=0.6, label="meets target")
            ax.scatter(x[~ok], y_plot[~ok], s=10, c="tab:red", marker="x", label="fails")
            ax.axhline(limit, color="k", lw=0.8, ls="--")
            ax.grid(alpha=0.3)
            if i == len(rows) - 1:
                ax.set_xlabel(xlabel)
            if j == 0:
                ax.set_ylabel(label)
    axes[0, 0].legend(fontsize=7, loc="lower left")
    fig.suptitle(
        f"clutch robustness: frozen controller, {len(cases)} cases (red: target missed; "
        "no figure = never locked, drawn at the panel edge)"
    )
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_lock_reference(path: Path, cases: Sequence[Case], r: dict[str, np.ndarray], v: Verdicts) -> Path:
    """Lock-up time of the law over the idealised launch's (``launch_reference.py``), per case: below the
    diagonal would beat the reference; right of the 3 s line even the reference misses the target."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ideal = np.asarray(r["idealised_lock_time_s"], dtype=float)
    actual = np.asarray(r["engagement_time_s"], dtype=float)
    grade = np.array([c.grade_percent for c in cases])
    shown = np.isfinite(ideal) & np.isfinite(actual)
    fig, ax = plt.subplots(figsize=(6.5, 5.5))
    points = ax.scatter(ideal[shown], actual[shown], c=grade[shown], cmap="coolwarm", s=10, vmin=-8, vmax=12)
    late = shown & v.lock_applies & ~v.lock_ok
    ax.scatter(ideal[late], actual[late], facecolors="none", edgecolors="k", s=28, lw=0.6, label="lock target missed")
    top = float(np.nanmax(actual[shown])) if shown.any() else 12.0
    ax.plot([0, top], [0, top], "k-", lw=0.8, label="= idealised launch")
    ax.axhline(LOCK_TIME_MAX_S, color="k", ls="--", lw=0.8)
    ax.axvline(LOCK_TIME_MAX_S, color="k", ls=":", lw=0.8)
    ax.set_xlabel("idealised launch lock-up time [s]")
    ax.set_ylabel("lock-up time, shipped law [s]")
    ax.set_title(f"{int(np.count_nonzero(shown))} cases that lock up; never locked not shown")
    fig.colorbar(points, ax=ax, label="grade [%]")
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
