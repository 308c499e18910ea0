"""The shortest trolley move that arrives with its sway below a bound (``moves[].profile: time_optimal``).

Model: the trolley-pendulum of :mod:`quaycrane_mj.control.feedback` at the move's sway frequency ``omega``
(the crane's own mode at the move's height), the speed command piecewise linear on ``N`` equal steps of
``h = T / N`` (the acceleration piecewise constant: exactly what a move's speed table does, and exact under
the zero-order-hold discretisation). For a duration ``T`` the move is feasible when some accelerations
``|a_k| <= accel`` give ``|v_k| <= speed`` at every knot, ``y_N = distance``, ``v_N = 0``, and at the end a sway
``|s_N|, |s'_N| / omega <= residual / sqrt(2)`` (so the amplitude ``sqrt(s^2 + (s'/omega)^2) <= residual``;
the trolley stands still after, and an undamped pendulum keeps that amplitude), and where ``max_sway`` is
given ``|s_k| <= max_sway`` at every knot (the sway bound during the move; between the knots, ``T / N`` apart,
it peaks a little higher). Feasibility is a linear
program (scipy's HiGHS); the shortest ``T`` is found by bisection (``T`` between the rigid-body minimum,
the trapezoid, and the trapezoid plus one sway period, where ZV already gives zero sway). The profile
returned is the feasible one at the bisection's upper end, minimising ``sum |a_k|`` (no needless
acceleration changes).

**With the hoist moving** (trolley + hoist): ``omega`` may be a function of the time from the move's start
(the sway frequency at the planned rope length then, :mod:`quaycrane_mj.control.moves` gives it from the
hoist's plan); each step then takes its own frequency, at its midpoint (the time-varying model, exact at a
held frequency per step), and the arrival bound is taken at the frequency at the end (after the trolley
stops a rope still changing length changes the amplitude slowly, as a pendulum's adiabatic invariant).

**Drive force** (``force = (F / m_t, m_L / m_t)``, :mod:`quaycrane_mj.control.traction`): at every step
``|a_k - (m_L / m_t) omega_k^2 s_k| <= F / m_t`` (the drive's pull on the small-oscillation model, the rope's
horizontal pull ``m_L omega^2 s`` taken at the step's start).
"""

from __future__ import annotations

import math

import numpy as np

from .feedback import discretise

#: Steps of the speed profile (its knots: N + 1) and the bisection's relative tolerance on the duration.
STEPS = 80
TOLERANCE = 1e-3


def _omegas(omega, h: float, n: int) -> np.ndarray:
    """The frequency of each step (rad/s): constant, or ``omega(t)`` at the steps' midpoints."""
    if callable(omega):
        return np.array([float(omega((k + 0.5) * h)) for k in range(n)])
    return np.full(n, float(omega))


def _rows(omegas: np.ndarray, h: float, n: int):
    """Su (n+1, 4, n): the states x_k = [y, v, s, s'] from rest under accelerations a (x_k = Su[k] @ a)."""
    Su, cache = np.zeros((n + 1, 4, n)), {}
    for k in range(n):
        om = float(omegas[k])
        if om not in cache:
            cache[om] = discretise(om, 0.0, h)
        A, B = cache[om]
        Su[k + 1] = A @ Su[k]
        Su[k + 1][:, k] += B[:, 0]
    return Su


def _solve(distance, speed, accel, omega, residual, max_sway, T, n, objective=False, force=None):
    from scipy.optimize import linprog

    h = T / n
    oms = _omegas(omega, h, n)
    Su = _rows(oms, h, n)
    omega = float(omega(T)) if callable(omega) else float(omega)  # the arrival's frequency
    r = residual / math.sqrt(2.0)
    # variables: a (n), and with the objective |a| bounds t (n): a - t <= 0, -a - t <= 0
    V = Su[1:, 1, :]  # speeds at the knots 1..n
    A_ub = [V, -V]
    b_ub = [np.full(n, speed), np.full(n, speed)]
    if max_sway is not None:
        S = Su[1:, 2, :]  # sways at the knots 1..n
        A_ub += [S, -S]
        b_ub += [np.full(n, max_sway), np.full(n, max_sway)]
    if force is not None:  # |a_k - c omega_k^2 s_k| <= f, s_k the sway at the step's start
        f, c = force
        Fk = np.eye(n) - c * (oms ** 2)[:, None] * Su[:n, 2, :]
        A_ub += [Fk, -Fk]
        b_ub += [np.full(n, f), np.full(n, f)]
    for row, lim in ((Su[n][2], r), (Su[n][3] / omega, r)):
        A_ub += [row[None, :], -row[None, :]]
        b_ub += [[lim], [lim]]
    A_ub, b_ub = np.vstack(A_ub), np.concatenate(b_ub)
    A_eq, b_eq = np.vstack([Su[n][0], Su[n][1]]), np.array([distance, 0.0])
    bounds = [(-accel, accel)] * n
    c = np.zeros(n)
    if objective:
        I = np.eye(n)
        A_ub = np.vstack([np.hstack([A_ub, np.zeros((A_ub.shape[0], n))]), np.hstack([I, -I]), np.hstack([-I, -I])])
        b_ub = np.concatenate([b_ub, np.zeros(2 * n)])
        A_eq = np.hstack([A_eq, np.zeros((2, n))])
        bounds += [(0, accel)] * n
        c = np.concatenate([np.zeros(n), np.ones(n)])
    res = linprog(c, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
    return res.x[:n] if res.status == 0 else None


def trapezoid_time(distance: float, speed: float, accel: float) -> float:
    D = abs(distance)
    return D / speed + speed / accel if D >= speed * speed / accel else 2 * math.sqrt(D / accel)


def time_optimal_profile(distance: float, speed: float, accel: float, omega, residual: float = 0.001,
                         steps: int = STEPS, max_sway: float | None = None, force=None) -> np.ndarray:
    """The speed profile ``[[t, v], ...]`` (from t = 0, v = 0, to the end, v = 0) of the shortest move over
    ``distance`` (m, signed) within ``speed`` (m/s) and ``accel`` (m/s^2) whose residual sway amplitude at
    the sway frequency ``omega`` (rad/s; or a function of the time from the move's start, s -> rad/s) is at
    most ``residual`` (m), with ``max_sway`` (m) whose sway stays within it at the profile's knots, and with
    ``force = (F / m_t, m_L / m_t)`` (m/s^2, -) whose drive force stays within ``F`` (module docstring).

    Raises:
        ValueError: No feasible move up to the trapezoid plus two sway periods (a ``max_sway`` below what
            the acceleration's own steady sway ``accel / omega^2`` needs, or a force below the move's needs).
    """
    if distance == 0:
        return np.array([[0.0, 0.0], [0.0, 0.0]])
    om_lo = float(omega(0.0)) if callable(omega) else float(omega)  # the slowest period bounds the search
    if callable(omega):
        om_lo = min(om_lo, *(float(omega(t)) for t in np.linspace(0.0, 4 * trapezoid_time(distance, speed, accel), 9)))
    a_eff = accel if force is None else min(accel, force[0] / (1.0 + force[1]))  # a held accel with its steady sway
    lo = trapezoid_time(distance, speed, accel)
    hi = trapezoid_time(distance, speed, a_eff) + 2 * (2 * math.pi / om_lo)
    if max_sway is not None:  # a tight bound: the move crawls at the lower acceleration it allows
        hi = max(hi, trapezoid_time(distance, speed, min(a_eff, max_sway * om_lo ** 2)) + 2 * (2 * math.pi / om_lo))
    args = (distance, speed, accel, omega, residual, max_sway)
    if _solve(*args, hi, steps, force=force) is None:
        raise ValueError(f"no time-optimal move of {distance} m within {hi:.3g} s (speed {speed}, accel {accel}, "
                         f"max_sway {max_sway}{'' if force is None else f', force {force[0]:.4g} m_t'}): raise "
                         f"max_sway{'' if force is None else ' or max_force'}")
    if _solve(*args, lo, steps, force=force) is not None:
        hi = lo
    while hi - lo > TOLERANCE * hi:
        mid = 0.5 * (lo + hi)
        if _solve(*args, mid, steps, force=force) is None:
            lo = mid
        else:
            hi = mid
    a = _solve(*args, hi, steps, objective=True, force=force)
    if a is None:  # the objective's LP at the same T: numerically on the edge, take the feasibility one
        a = _solve(*args, hi, steps, force=force)
    h = hi / steps
    v = np.concatenate([[0.0], np.cumsum(a) * h])
    v[-1] = 0.0
    v = np.clip(v, -speed, speed)
    t = np.arange(steps + 1) * h
    return np.column_stack([t, v])


class FrequencyAlong:
    """The sway frequency (rad/s) along a plan's heights, from a move's start: ``omega(t)`` for
    :func:`time_optimal_profile` (trolley + hoist).

    ``height(t)`` (m, absolute time) is the planned spreader height, ``accel(t)`` (m/s^2) its acceleration and
    ``sway_frequency(z)`` (Hz) the model's mode (a modal analysis: ~30 ms a call). While the hoist accelerates
    the load the ropes pull ``m (g + z'')``: the frequency is ``omega(z) sqrt(1 + z'' / g)`` (a pendulum's
    offset ``s = L theta`` obeys ``s'' = -(g - L'') / L s - a`` exactly, ``L' = -z'``). Where the height stays
    put over the move's window (``window``
    seconds from ``start``, sampled at 64 points to 1e-9 m) the frequency is that one number, exactly; where it
    changes, ``sway_frequency`` is tabulated over the window's heights (17 of them, at most 2 cm apart up to
    41; ``1 / sqrt(L)`` is smooth: linear interpolation to about 1e-4) and interpolated. A table of an earlier
    move is taken where it covers the heights.
    """

    def __init__(self, height, start: float, window: float, sway_frequency, table=None, accel=None, g: float = 9.81):
        self.height, self.start, self.accel, self.g = height, float(start), accel, float(g)
        zs = np.array([height(self.start + t) for t in np.linspace(0.0, window, 64)])
        self.constant = float(np.ptp(zs)) < 1e-9
        covers = table is not None and table[0][0] <= zs.min() and zs.max() <= table[0][-1]
        self.table = table if covers else None  # a table of an earlier move, where it covers these heights
        if self.constant:
            self.omega0 = 2 * math.pi * float(sway_frequency(float(zs[0])))
        elif self.table is None:
            lo, hi = float(zs.min()) - 0.05, float(zs.max()) + 0.05  # 17 heights, at most 2 cm apart (41 at most)
            grid = np.linspace(lo, hi, int(min(41, max(17, math.ceil((hi - lo) / 0.02) + 1))))
            self.table = (grid, np.array([float(sway_frequency(float(z))) for z in grid]))

    def __call__(self, t: float) -> float:
        if self.constant:
            return self.omega0
        grid, f = self.table
        t = self.start + t
        lift = 1.0 if self.accel is None else math.sqrt(max(1.0 + float(self.accel(t)) / self.g, 0.0))
        return 2 * math.pi * float(np.interp(self.height(t), grid, f)) * lift
