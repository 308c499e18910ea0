"""The step loop, twice: readable Python, and the same kernels fused into one compiled loop.

Both run, per step ``i``::

    apply brake events due at t_i          (Python, between steps)
    mj_step1                               positions, velocities, tendon lengths and Jacobians
    clear qfrc_applied, xfrc_applied
    motor, cable, friction, drag (, rail)  the plugins' forces from that state
    record every ``every`` steps           raw row: t, qpos, qvel, act, ..., tensions, air force
    mj_step2                               actuation, acceleration, integration

The plugins' physics lives in their kernels (``quaycrane_mj/plugins/*.py``); the Python loop calls
them through each plugin's ``before_step``, the compiled loop (:func:`_run_chunk`) calls them
directly with MuJoCo's C ``mj_step1``/``mj_step2``, so one step costs no interpreter time. Both
produce the same numbers (``tests/test_engine.py`` checks it bit for bit).

Speed (``scripts/bench.py`` measures it; ``docs/performance.md`` has the numbers): the kernels and
the fused loop are compiled without numba's reference counting (:mod:`quaycrane_mj._jit`), so
handing them ~60 arrays per step costs nothing; everything is cached on disk, so a new process
starts stepping without compiling; and both loops run under :class:`quaycrane_mj._mjc.fast_options`,
which skips MuJoCo work whose results nothing uses (the profiler's clock reads, collision detection
in a model whose geoms cannot collide, and the sensors, which are evaluated at the stops instead)
without changing any number.
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ._jit import kernel
from ._mjc import fast_options, mj_step1, mj_step2
from .plugins.aero import drag_kernel
from .plugins.cable import cable_kernel
from .plugins.friction import friction_kernel
from .plugins.motor import motor_kernel
from .plugins.rail import rail_kernel
from .recording import snapshot_kernel


@kernel
def _diverged(qpos, qvel, act, limit):
    for x in qpos:
        if not math.isfinite(x):
            return True
    for x in act:
        if not math.isfinite(x):
            return True
    for x in qvel:
        if not math.isfinite(x) or abs(x) > limit:
            return True
    return False


@kernel
def _run_chunk(mp, dp, i0, i1, nsteps, every, dt, t0, limit,
               qpos, qvel, act, actvel, ctrl, ten_length, ten_velocity, ten_J, qfrc, xfrc, lengthspring,
               m_knots, m_table, m_slope, m_cursor, m_w0, m_kv, m_ids,
               c_ids, c_G, c_rq, c_rd, c_L0off, c_EA, c_c, c_jsrc, c_jrow, c_jcol, c_dt,
               c_tension, c_stretch, c_rest, c_slack, c_min, c_max, c_energy, mj_energy,
               w_knots, w_table, w_slope, w_cursor, w_wind, d_ids, d_coef, d_v6, d_force,
               f_dofs, f_torque, f_omega_s,
               has_rail, r_tq, r_tv, r_amp, r_k, r_wy, r_coef, r_damp, r_ids, r_dofs, r_z, r_zdot,
               buf, rec_row):
    """Steps ``i0 .. i1-1`` (the last, ``nsteps``, without ``mj_step2``). Returns the step index at
    which the state went non-finite or ran away, or -1."""
    t = t0
    for i in range(i0, i1):
        mj_step1(mp, dp)
        qfrc[:] = 0.0
        xfrc[:] = 0.0
        motor_kernel(t, m_knots, m_table, m_slope, m_cursor, m_w0, m_kv, m_ids, actvel, ctrl)
        cable_kernel(qpos, qvel, ten_length, ten_velocity, ten_J, qfrc, c_ids, c_G, c_rq, c_rd, c_L0off, c_EA,
                     c_c, c_jsrc, c_jrow, c_jcol, c_dt, c_tension, c_stretch, c_rest, c_slack, c_min, c_max, c_energy)
        friction_kernel(qvel, f_dofs, f_torque, f_omega_s, qfrc)
        drag_kernel(mp, dp, t, w_knots, w_table, w_slope, w_cursor, w_wind, d_ids, d_coef, d_v6, d_force, xfrc)
        if has_rail:
            rail_kernel(qpos, qvel, r_tq, r_tv, r_amp, r_k, r_wy, r_coef, r_damp, r_ids, r_dofs, lengthspring,
                        r_z, r_zdot, qfrc, True)
        if i % every == 0:
            snapshot_kernel(buf[rec_row[0]], t, qpos, qvel, act, actvel, c_tension, d_force, w_wind, mj_energy,
                            c_energy)
            rec_row[0] += 1
            if _diverged(qpos, qvel, act, limit):
                return i
        if i == nsteps:
            return -1
        mj_step2(mp, dp)
        t += dt
    return -1


def run_compiled(m, d, *, nsteps, every, motor, cables, friction, drag, rail, recorder, stops, on_stop, limit,
                 sensors=False):
    """Run the fused loop from step 0 to ``nsteps``, pausing before each step in ``stops``.

    Args:
        stops: Sorted step indices at which to return to Python first (brake events, video frames,
            progress marks); ``on_stop(i)`` is called there with ``data`` at the start of step ``i``.
        limit: Speed (m/s or rad/s) beyond which a dof has run away.
        sensors: Evaluate MuJoCo's sensors at every step. Nothing recorded reads them, so by default
            they are evaluated only at the stops (see :class:`~quaycrane_mj._mjc.fast_options`);
            set True once a kernel or the recorder reads ``data.sensordata`` inside the loop.

    Returns:
        The step index at which the run diverged, or -1.
    """
    ri = rail
    empty_i = np.zeros(0, dtype=np.int64)
    empty_f = np.zeros(0)
    rail_args = ((True, ri.travel_q, ri.travel_v, ri.amplitude, ri.wavenumber, ri.wheel_y, ri.coef, ri.damping,
                  ri.ids, ri.dofs, ri.z, ri.zdot) if ri is not None else
                 (False, 0, 0, 0.0, 0.0, empty_f, np.zeros((0, 2)), empty_f, empty_i, empty_i, empty_f, empty_f))
    rec_row = np.array([recorder.rows], dtype=np.int64)
    mt, wt = motor.inputs, drag.inputs
    bounds = [s for s in stops if 0 < s <= nsteps] + [nsteps + 1]
    with fast_options(m, d, sensors=sensors) as fast:
        i0 = 0
        for i1 in bounds:
            if i1 <= i0:
                continue
            bad = _run_chunk(
                m._address, d._address, i0, i1, nsteps, every, float(m.opt.timestep), float(d.time), limit,
                d.qpos, d.qvel, d.act, d.actuator_velocity, d.ctrl, d.ten_length, d.ten_velocity, d.ten_J,
                d.qfrc_applied, d.xfrc_applied, m.tendon_lengthspring,
                mt.knots, mt.table, mt.slope, mt.cursor, mt.values, motor.kv, motor.ids,
                cables.ids, cables.G, cables.rot_qadr, cables.rot_dof, cables.L0_offset, cables.EA, cables.c,
                cables.jsrc, cables.jrow, cables.jcol, cables.dt, cables.tension, cables.stretch, cables.rest_length,
                cables.slack_time, cables.min_tension, cables.max_tension, cables.energy, d.energy,
                wt.knots, wt.table, wt.slope, wt.cursor, wt.values, drag.ids, drag.coef, drag.v6, drag.force,
                friction.dofs, friction.torque, friction.omega_s,
                *rail_args, recorder.buffer, rec_row)
            recorder.rows = int(rec_row[0])
            if bad >= 0:
                return bad
            if i1 <= nsteps:
                fast.stop(on_stop, i1)
            i0 = i1
        return -1


def run_python(m, d, *, nsteps, every, plugins, motor, recorder, stops, on_stop, check, sensors=False):
    """The same loop in plain Python, calling each plugin's ``before_step`` (the reference engine)."""
    step1, step2 = mujoco.mj_step1, mujoco.mj_step2
    qfrc, xfrc = d.qfrc_applied, d.xfrc_applied
    hooks = [p.before_step for p in plugins]
    stops = [s for s in stops if 0 < s <= nsteps]
    with fast_options(m, d, sensors=sensors) as fast:
        k = 0
        for i in range(nsteps + 1):
            if k < len(stops) and stops[k] == i:
                fast.stop(on_stop, i)
                k += 1
            step1(m, d)
            qfrc[:] = 0.0
            xfrc[:] = 0.0
            for h in hooks:
                h(m, d)
            if i % every == 0:
                recorder.record(d)
                if check(d):
                    return i
            if i == nsteps:
                break
            step2(m, d)
        return -1
