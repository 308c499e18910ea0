"""Speed profiles of a move: the time-optimal trapezoid (a triangle when the distance is too short), with a
jerk limit the S-curve (:func:`profile`), and the exact integral of a piecewise-linear speed (:func:`integral`).
Used by :mod:`quaycrane_mj.control.moves`."""

from __future__ import annotations

import math

import numpy as np

#: Sub-intervals per piece of a jerk-limited profile: the piecewise-linear command follows the exact
#: piecewise-quadratic S-curve to (1/16)^2 / 8 = 5e-4 of a piece's curvature.
JERK_SUBDIVISION = 16


def integral(t: np.ndarray, v: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Exact integral from -inf to x of the piecewise-linear v(t) (zero before t[0], held after t[-1])."""
    F = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    i = np.clip(np.searchsorted(t, x, side="right") - 1, 0, t.size - 1)
    dx = np.where(x < t[0], 0.0, x - t[i])
    slope = np.zeros_like(t)
    slope[:-1] = np.diff(v) / np.where(np.diff(t) > 0, np.diff(t), 1.0)
    slope[-1] = 0.0
    return np.where(x < t[0], 0.0, F[i] + v[i] * dx + 0.5 * slope[i] * dx * dx)


def profile(distance: float, speed: float, accel: float, jerk: float | None = None) -> np.ndarray:
    """Speed profile ``[[t, v], ...]`` from t = 0 (v = 0) to the end (v = 0) covering ``distance`` (m).

    Args:
        distance: Signed distance (m).
        speed: Speed limit (m/s), > 0.
        accel: Acceleration limit (m/s^2), > 0.
        jerk: Jerk limit (m/s^3) or None.

    Returns:
        The profile, piecewise linear (exact for a trapezoid, sampled for a jerk-limited S-curve, with
        the distance kept exact).
    """
    D = abs(distance)
    s = math.copysign(1.0, distance)
    if D == 0:
        return np.array([[0.0, 0.0], [0.0, 0.0]])
    if D >= speed * speed / accel:  # reaches full speed
        ta, tc, vp = speed / accel, D / speed - speed / accel, speed
    else:  # triangle
        vp = math.sqrt(D * accel)
        ta, tc = vp / accel, 0.0
    t = np.array([0.0, ta, ta + tc, 2 * ta + tc])
    v = np.array([0.0, vp, vp, 0.0])
    if jerk is None:
        keep = np.concatenate([[True], np.diff(t) > 0])
        return np.column_stack([t[keep], s * v[keep]])
    tj = accel / jerk
    edges = np.unique(np.concatenate([t, t + tj]))
    pts = np.unique(np.concatenate([np.linspace(a, b, JERK_SUBDIVISION + 1) for a, b in zip(edges[:-1], edges[1:])]))
    avg = (integral(t, v, pts) - integral(t, v, pts - tj)) / tj
    avg[0] = avg[-1] = 0.0
    got = float(np.sum(0.5 * (avg[1:] + avg[:-1]) * np.diff(pts)))
    return np.column_stack([pts, s * avg * (D / got)])
