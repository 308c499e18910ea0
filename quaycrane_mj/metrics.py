"""The paper's transient metrics, computed from a :class:`~quaycrane_mj.simulate.SimResult`.

Settling time (issue 2's definition): the last time a signal is outside +/-5 % of its peak deviation
from its final value, the final value being the mean over the last second.
"""

from __future__ import annotations

import dataclasses

import numpy as np

#: Band of the settling time, as a fraction of the peak deviation from the final value.
SETTLING_BAND = 0.05
#: Window (s) at the end of the run whose mean is the final value.
FINAL_WINDOW = 1.0


def settling_time(t: np.ndarray, x: np.ndarray, *, band: float = SETTLING_BAND,
                  final_window: float = FINAL_WINDOW) -> float:
    """Last time ``x`` is outside ``band`` x (peak |x - final|) of its final value (s from t[0]).

    Args:
        t: Sample times (s), increasing.
        x: The signal.
        band: Fraction of the peak deviation that counts as settled.
        final_window: Length (s) of the trailing window whose mean is the final value.

    Returns:
        The settling time; 0.0 for a signal that never leaves its band.

    Raises:
        ValueError: The record is shorter than two final windows.
    """
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    if t[-1] - t[0] < 2 * final_window:
        raise ValueError(f"settling time needs a record of at least {2 * final_window} s; got {t[-1] - t[0]:.3g} s")
    final = x[t >= t[-1] - final_window].mean()
    dev = np.abs(x - final)
    peak = dev.max()
    if peak == 0:
        return 0.0
    outside = np.flatnonzero(dev > band * peak)
    return float(t[outside[-1]] - t[0]) if outside.size else 0.0


def _lin(x, unit):
    return {"value": float(x), "unit": unit}


@dataclasses.dataclass(frozen=True)
class Metric:
    value: float
    unit: str
    doc: str


def hoist_metrics(res) -> dict[str, Metric]:
    """The paper's start-up metrics (Figures 4-8 and text) for a hoist run.

    Metrics that need more record than the run has (settling times, sheave sign and speed: 2 s; lift
    speed: beyond 2 s) are NaN.

    Keys, with their paper statement:

    * ``motor_settling_time``: hoist motor shaft speed (paper: motors' transient 0.2 s)
    * ``drum_settling_time``: the belt-driven drum ("motor pulley", Fig. 4, about 1.0 s)
    * ``cargo_vz_settling_time``: spreader vertical velocity (Fig. 5, about 1.4 s)
    * ``sheave_settling_time``: spreader sheaves (Fig. 7, about 1.4 s)
    * ``sheave_sign_pattern``: +1 when the left and right sheaves turn in opposite directions about +X
    * ``lift_speed``: mean vertical speed over 2 s .. end (paper: 0.08 m/s)
    * ``height_gain``: spreader height change over the run (paper: 0.8 m in 10 s)
    * ``sway_amplitude_y`` / ``sway_amplitude_x``: half the peak-to-peak of the spreader's horizontal
      position relative to the trolley, after its first 0.1 s (paper: about 5 cm)
    * ``trolley_settling_time``: the slower of the trolley's vertical and horizontal velocities
      (Fig. 8, about 1.5 s)
    * ``trolley_max_dz`` / ``trolley_max_dy``: peak trolley displacement from its initial position
      (paper: 68e-5 and 1.6e-5 m) and their ratio ``trolley_dz_over_dy`` (paper: 42)
    """
    t = res["time"]
    out: dict[str, Metric] = {}
    long_enough = t[-1] - t[0] >= 2 * FINAL_WINDOW
    nan = float("nan")

    def settle(*names):
        return max(settling_time(t, res[n]) for n in names) if long_enough else nan

    out["motor_settling_time"] = Metric(settle("motor_hoist_left_speed", "motor_hoist_right_speed"), "s",
                                        "hoist motor shaft speed settling time")
    out["drum_settling_time"] = Metric(settle("drum_left_speed", "drum_right_speed"), "s",
                                       "hoist drum (belt-driven 'motor pulley') speed settling time")
    out["cargo_vz_settling_time"] = Metric(settle("spreader_vz"), "s", "spreader vertical velocity settling time")
    sheaves = [n for n in res.names if n.startswith("sheave_") and n.endswith("_speed")]
    out["sheave_settling_time"] = Metric(settle(*sheaves), "s", "spreader sheave speed settling time")
    late = t >= t[-1] - FINAL_WINDOW
    # Sheave hinge axes are mirrored (21 about -X, 22 about +X), so opposite world rotation shows
    # as the same sign of the joint speeds. Convert to rotation about world +X.
    w21 = -res["sheave_front_21_speed"][late].mean()
    w22 = res["sheave_front_22_speed"][late].mean()
    out["sheave_sign_pattern"] = Metric(float(-np.sign(w21 * w22)) if long_enough else nan, "-",
                                        "+1: left and right sheaves turn in opposite directions about +X")
    out["sheave_final_speed"] = Metric(float(abs(w21)) if long_enough else nan, "rad/s",
                                       "left sheave speed, last second mean")
    steady = t >= 2.0
    lift = float(np.polyfit(t[steady], res["spreader_z"][steady], 1)[0]) if steady.sum() >= 2 else nan
    out["lift_speed"] = Metric(lift, "m/s",
                               "spreader lift speed, least-squares slope of height over t >= 2 s")
    out["height_gain"] = Metric(float(res["spreader_z"][-1] - res["spreader_z"][0]), "m",
                                "spreader height gain over the run")
    after = t >= 0.1
    for ax in ("x", "y"):
        rel = res[f"spreader_{ax}"][after] - (res[f"trolley_{ax}"][after] if ax == "y" else 0.0)
        out[f"sway_amplitude_{ax}"] = Metric(float(0.5 * np.ptp(rel)) if rel.size else nan, "m",
                                             f"half peak-to-peak of spreader {ax.upper()} relative to the trolley")
    out["trolley_settling_time"] = Metric(settle("trolley_vz", "trolley_vy"), "s",
                                          "trolley velocity settling time (slower of vertical, horizontal)")
    dz = float(np.abs(res["trolley_z"] - res["trolley_z"][0]).max())
    dy = float(np.abs(res["trolley_y"] - res["trolley_y"][0]).max())
    out["trolley_max_dz"] = Metric(dz, "m", "peak trolley vertical displacement from its initial position")
    out["trolley_max_dy"] = Metric(dy, "m", "peak trolley horizontal displacement from its initial position")
    out["trolley_dz_over_dy"] = Metric(dz / dy if dy > 0 else float("inf"), "-", "ratio of the two")
    slack = res.info.get("slack_time", {})
    out["max_slack_time"] = Metric(float(max(slack.values())) if slack else 0.0, "s",
                                   "longest total time any cable was slack")
    return out
