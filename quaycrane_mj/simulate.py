"""The step loop: scenario inputs -> model + plugins -> MuJoCo stepping -> recorded channels.

One step is ``mj_step1`` (positions, velocities, tendon lengths and Jacobians), the plugins'
``before_step`` (forces from that state), ``mj_step2`` (actuation, acceleration, integration).
"""

from __future__ import annotations

import copy
import dataclasses
import math
import time as _time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import mujoco
import numpy as np

from . import __version__
from .commands import MotorCommand, Wind
from .model import MOTORS, CraneModel, load
from .plugins import AirDrag, AsynchronousMotors, Cables, RailExcitation, RotorFriction
from .engine import _diverged, run_compiled, run_python
from .recording import Recorder
from .statics import InitialState, equilibrium

#: Parameters of the plugins themselves (not MJCF fields) that ``parameters:`` may set.
PLUGIN_PARAMETERS = {
    "rail.amplitude": (0.0, "m", "height amplitude of the rail profile Z(y) under the wheels (eq. 14-15; 0: off)"),
    "rail.wavelength": (0.5, "m", "wavelength of the rail profile along Y"),
    "friction.regularization_speed": (1e-3, "rad/s", "speed below which the rotors' Coulomb friction "
                                      "M_fr sign(omega) is regularised as M_fr tanh(omega / omega_s)"),
}

#: Fraction of the diagonal estimate 2/omega that a time step may use (see StabilityEstimate).
STABILITY_MARGIN = 0.9

#: A dof moving faster than this (m/s or rad/s) has run away: nothing in the crane comes near it.
RUNAWAY_SPEED = 1.0e4


class TimestepError(ValueError):
    """The time step is above the stiffest mode's stability limit.

    Attributes:
        timestep: The step asked for (s).
        max_timestep: The largest step the check accepts (s).
        element: The stiffest mode's element.
    """

    def __init__(self, message: str, *, timestep: float, max_timestep: float, element: str):
        super().__init__(message)
        self.timestep, self.max_timestep, self.element = timestep, max_timestep, element


def suggested_timestep(max_timestep: float) -> float:
    """A round step (1, 2 or 5 x 10^n s) at most half of ``max_timestep``: stable with room to spare,
    and accurate (at half the limit the paper's lift metrics agree with 1e-5 s to five digits)."""
    target = 0.5 * max_timestep
    e = math.floor(math.log10(target))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**e <= target:
            return float(f"{m * 10.0**e:.3g}")
    return float(f"{10.0 ** e:.3g}")


class SimulationError(RuntimeError):
    """The simulation diverged or MuJoCo warned; the message names the time and the likely cause."""

    def __init__(self, message: str, time: float):
        super().__init__(message)
        self.time = time


@dataclasses.dataclass(frozen=True)
class StabilityEstimate:
    """The stiffest mode of the model and the largest explicit time step that resolves it.

    Attributes:
        omega: Its angular frequency (rad/s), from the diagonal of stiffness over inertia.
        element: What it is (e.g. ``motor_hoist_left on pulley_11``).
        max_timestep: 0.9 x 2 / omega (s): the semi-implicit Euler limit of that mode with a 10 %
            margin, because coupling to its neighbours raises the true frequency above the diagonal
            estimate (measured on the scaled prototype: 4.5e-5 s runs, 5e-5 s diverges, 2/omega = 5.1e-5 s).
    """

    omega: float
    element: str
    max_timestep: float


def stability_estimate(model: mujoco.MjModel, data: mujoco.MjData, cables: Cables,
                       motors: AsynchronousMotors, friction: RotorFriction | None = None) -> StabilityEstimate:
    """Estimate the stiffest mode: every spring's k (dL/dq)^2 against the joint-space inertia diagonal.

    Springs counted: cables (tendon Jacobian and routing map), MuJoCo's fixed tendons (belts, wheels)
    and the motors' electromagnetic stiffness U^2 C (eq. 1 rings as a spring at frequencies >> d).
    The rotors' regularised friction is an explicit damper of M_fr / omega_s: its rate
    (M_fr / omega_s) / I counts like an omega (explicit limit 2 / rate).
    """
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    Mdiag = np.maximum(np.diag(M), 1e-300)
    best = (0.0, "")
    Jd = cables.jacobian(data)
    Jd[:, cables.rot_dof] -= cables.G
    k_c = cables.EA / np.maximum(data.ten_length[cables.ids], 1e-9)
    for i, name in enumerate(cables.names):
        w = np.sqrt(k_c[i] * Jd[i] ** 2 / Mdiag)
        j = int(np.argmax(w))
        best = max(best, (float(w[j]), f"cable {name} on dof {j}"))
    for t in range(model.ntendon):
        if model.tendon_type[t] != mujoco.mjtTendon.mjTENDON_FIXED or model.tendon_stiffness[t] == 0:
            continue
        for k in range(model.tendon_adr[t], model.tendon_adr[t] + model.tendon_num[t]):
            dof = model.jnt_dofadr[model.wrap_objid[k]]
            w = math.sqrt(model.tendon_stiffness[t] * model.wrap_prm[k] ** 2 / Mdiag[dof])
            best = max(best, (w, f"{model.tendon(t).name} on {model.joint(model.wrap_objid[k]).name}"))
    for i, a in enumerate(motors.ids):
        dof = model.jnt_dofadr[model.actuator_trnid[a, 0]]
        w = math.sqrt(motors.gear[i] ** 2 * motors.C[i] / Mdiag[dof])
        best = max(best, (w, f"{motors.names[i]} (U^2 C = {motors.gear[i] ** 2 * motors.C[i]:.4g} N m/rad) on "
                             f"{model.joint(model.actuator_trnid[a, 0]).name}"))
    if friction is not None:
        for k, dof in enumerate(friction.dofs):
            rate = friction.torque[k] / friction.omega_s / Mdiag[dof]
            best = max(best, (rate, f"the friction of {model.joint(model.dof_jntid[dof]).name} "
                                    f"regularised over {friction.omega_s:g} rad/s"))
    omega, element = best
    return StabilityEstimate(omega=omega, element=element,
                             max_timestep=STABILITY_MARGIN * 2.0 / omega if omega > 0 else math.inf)


@dataclasses.dataclass(frozen=True)
class SimResult:
    """A finished run: named channels sampled at ``record_rate``, and what produced them.

    Attributes:
        channels: Name -> 1-D array, all the same length; ``channels["time"]`` is the sample time (s).
        units: Name -> SI unit.
        info: Run metadata: versions, MJCF path and hash, timestep, the resolved inputs, the initial
            state, slack time and tension extremes per cable, wall time.
    """

    channels: Mapping[str, np.ndarray]
    units: Mapping[str, str]
    info: Mapping[str, object]

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.channels[name]
        except KeyError:
            raise KeyError(f"no channel {name!r}; channels are: {', '.join(self.channels)}") from None

    @property
    def time(self) -> np.ndarray:
        return self.channels["time"]

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.channels)


def _steps(duration: float, dt: float, what: str) -> int:
    n = duration / dt
    if abs(n - round(n)) > 1e-6 * max(1.0, n):
        raise ValueError(f"{what} = {duration} s is not a whole number of time steps of {dt} s")
    return int(round(n))


def simulate(model: str | Path | CraneModel, *, duration: float, timestep: float | None = None,
             record_rate: float = 1000.0, payload_mass: float | None = None,
             spreader_height: float | None = None, spreader_offset: Sequence[float] = (0.0, 0.0, 0.0),
             spreader_velocity: Sequence[float] = (0.0, 0.0, 0.0), spreader_yaw: float = 0.0,
             motors: Mapping[str, MotorCommand] | None = None, wind: Wind | Sequence[float] | None = None,
             parameters: Mapping[str, float] | None = None,
             progress: Callable[[float, float], None] | None = None,
             frame_rate: float | None = None,
             on_frame: Callable[[mujoco.MjModel, mujoco.MjData], None] | None = None,
             check_stability: bool = True, engine: str = "compiled", record_energy: bool = False) -> SimResult:
    """Run one hoist scenario and return its recorded channels.

    Args:
        model: An MJCF path (e.g. ``mjcf/scaled_prototype/scene.xml``) or a :class:`CraneModel`.
        duration: Simulated time (s), > 0.
        timestep: Integration step (s); None takes the MJCF's ``<option timestep>``.
        record_rate: Samples per second of the recorded channels (Hz); 1/record_rate must be a whole
            number of time steps.
        payload_mass: Spreader + container + sheaves (kg); None keeps the MJCF's (Table 1: 0.765).
        spreader_height: Initial height of the spreader's mass centre (m); None keeps the MJCF's.
        spreader_offset: Initial displacement (m, world X, Y, Z) from the spreader's rest position
            under the trolley; the spreader is released from rest there.
        spreader_velocity: Initial linear velocity of the spreader (m/s, world frame).
        spreader_yaw: Initial skew of the spreader about Z (rad), released from rest there.
        motors: Motor name -> :class:`MotorCommand`; motors not named stay parked (brake on).
        wind: A :class:`Wind`, or a constant wind vector (m/s).
        parameters: Overrides of MJCF values (see :func:`quaycrane_mj.model.parameter_table`) and of
            :data:`PLUGIN_PARAMETERS`.
        progress: Called as ``progress(t, duration)`` about a hundred times during the run.
        frame_rate: Rate (Hz) at which to call ``on_frame`` with the running simulation.
        on_frame: ``on_frame(model, data)``, e.g. a renderer grabbing a video frame.
        check_stability: Refuse a time step above the stiffest mode's explicit stability limit.
        record_energy: Also record kinetic, potential and total energy (J); costs MuJoCo's energy
            computation every step.
        engine: ``"compiled"`` (the fused loop, default) or ``"python"`` (the same kernels called from
            a Python loop through each plugin's ``before_step``; slower, for reference and debugging).

    Returns:
        The :class:`SimResult`.

    Raises:
        ValueError: An argument is invalid (the message names it and the fix).
        ModelError: The MJCF lacks what the simulator needs, or an override is invalid.
        SimulationError: The run diverged; the message names the time and the likely cause.
    """
    wall0 = _time.perf_counter()
    params = dict(parameters or {})
    plugin_params = {k: float(params.pop(k, v[0])) for k, v in PLUGIN_PARAMETERS.items()}
    crane = model if isinstance(model, CraneModel) else load(model, parameters=params, payload_mass=payload_mass)
    if isinstance(model, CraneModel) and (params or payload_mass is not None):
        raise ValueError("parameters and payload_mass apply when loading: pass an MJCF path, or give them to "
                         "quaycrane_mj.model.load()")
    m = copy.copy(crane.model)  # plugins take over elements of their own copy
    if not (duration > 0 and math.isfinite(duration)):
        raise ValueError(f"duration = {duration!r}: must be a positive number of seconds, e.g. 10.0")
    dt = float(m.opt.timestep if timestep is None else timestep)
    if not (dt > 0 and math.isfinite(dt)):
        raise ValueError(f"timestep = {timestep!r}: must be a positive number of seconds, e.g. 1.0e-5")
    m.opt.timestep = dt
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET  # a blow-up must surface, not reset
    if record_energy:
        m.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    if not (record_rate > 0 and math.isfinite(record_rate)):
        raise ValueError(f"record_rate = {record_rate!r}: must be a positive rate in Hz, e.g. 1000")
    nsteps = _steps(duration, dt, "duration")
    every = _steps(1.0 / record_rate, dt, "1 / record_rate")
    if every < 1:
        raise ValueError(f"record_rate = {record_rate} Hz is faster than the time step {dt} s allows")
    if isinstance(wind, Wind) or wind is None:
        wind_model = wind or Wind()
    else:
        wind_model = Wind.constant(wind)
    offset = tuple(float(x) for x in spreader_offset)
    vel = tuple(float(x) for x in spreader_velocity)
    if len(offset) != 3 or len(vel) != 3:
        raise ValueError("spreader_offset and spreader_velocity are 3-vectors (m, m/s; world X, Y, Z)")
    if not math.isfinite(spreader_yaw) or abs(spreader_yaw) > 0.5:
        raise ValueError(f"spreader_yaw = {spreader_yaw!r}: must be a skew within +/-0.5 rad, e.g. 0.01")
    if engine not in ("compiled", "python"):
        raise ValueError(f"engine = {engine!r}: expected 'compiled' or 'python'")
    commands = dict(motors or {})
    height = float(m.body_pos[crane.spreader_body, 2] if spreader_height is None else spreader_height)

    # Plugins, constructed on the run's model copy, then given their elements.
    crane_run = dataclasses.replace(crane, model=m)
    motor = AsynchronousMotors(crane_run, commands)
    cables = Cables(crane_run)
    friction = RotorFriction(crane_run, omega_s=plugin_params["friction.regularization_speed"])
    drag = AirDrag(crane_run, wind_model)
    rail = None
    if plugin_params["rail.amplitude"] != 0.0:
        rail = RailExcitation(crane_run, amplitude=plugin_params["rail.amplitude"],
                              wavelength=plugin_params["rail.wavelength"])
    plugins: list = [motor, cables, friction, drag] + ([rail] if rail else [])
    for p in plugins:
        p.take_over(m)

    d = mujoco.MjData(m)
    if rail is not None:
        rail.reset(m, d)  # the rail's heights under the parked wheels enter the initial equilibrium
    init: InitialState = equilibrium(crane_run, m, d, cables, motor, height=height, offset=offset,
                                     yaw=float(spreader_yaw))
    stab = stability_estimate(m, d, cables, motor, friction)
    if check_stability and dt > stab.max_timestep:
        raise TimestepError(f"timestep = {dt:g} s is too large: the stiffest mode, {stab.element}, rings at "
                            f"{stab.omega:.4g} rad/s and needs timestep < 0.9 x 2/omega = {stab.max_timestep:.3g} s "
                            f"(e.g. timestep: {suggested_timestep(stab.max_timestep):g})",
                            timestep=dt, max_timestep=stab.max_timestep, element=stab.element)
    free = m.body_jntadr[crane.spreader_body]
    d.qvel[m.jnt_dofadr[free]:m.jnt_dofadr[free] + 3] = vel
    d.time = 0.0
    motor.reset(m, d, torque=init.motor_torque)
    cables.reset(m, d, rest_length=init.rest_length)
    for p in (friction, drag, rail):
        if p is not None:
            p.reset(m, d)

    n_samples = nsteps // every + 1
    rec = Recorder(crane_run, cables, drag, n_samples, energy=record_energy)
    frame_steps: set[int] = set()
    if on_frame is not None:
        if not (frame_rate and frame_rate > 0 and math.isfinite(frame_rate)):
            raise ValueError(f"frame_rate = {frame_rate!r}: give a positive rate (Hz) with on_frame")
        n_frames = int(math.floor(duration * frame_rate + 1e-9)) + 1
        frame_steps = {min(nsteps, int(round(k / (frame_rate * dt)))) for k in range(n_frames)}
    progress_steps = {int(round(k * nsteps / 100)) for k in range(101)} if progress else set()
    event_steps = set(motor.event_steps(dt))
    stops = sorted(frame_steps | progress_steps | event_steps)

    def on_stop(i: int) -> None:
        motor.apply_events(m, d, d.time + 0.5 * dt)  # d.time accumulates rounding: due within half a step
        if i in frame_steps:
            mujoco.mj_fwdPosition(m, d)  # kinematics of the current qpos for the renderer
            on_frame(m, d)
        if i in progress_steps:
            progress(d.time, duration)

    warn0 = np.array([w.number for w in d.warning])
    on_stop(0)
    if engine == "compiled":
        bad = run_compiled(m, d, nsteps=nsteps, every=every, motor=motor, cables=cables, friction=friction,
                           drag=drag, rail=rail,
                           recorder=rec, stops=stops, on_stop=on_stop, limit=RUNAWAY_SPEED)
    else:
        bad = run_python(m, d, nsteps=nsteps, every=every, plugins=plugins, motor=motor, recorder=rec, stops=stops,
                         on_stop=on_stop, check=lambda dd: _diverged(dd.qpos, dd.qvel, dd.act, RUNAWAY_SPEED))
    _check(m, d, warn0, stab, dt, diverged=bad >= 0)

    info = {
        "quaycrane_mj_version": __version__,
        "mujoco_version": mujoco.__version__,
        "numpy_version": np.__version__,
        "model": str(crane.path),
        "model_sha256": crane.sha256,
        "timestep": dt,
        "duration": duration,
        "record_rate": record_rate,
        "integrator": mujoco.mjtIntegrator(m.opt.integrator).name,
        "payload_mass": crane.payload_mass,
        "spreader_height": height,
        "spreader_offset": list(offset),
        "spreader_velocity": list(vel),
        "spreader_yaw": float(spreader_yaw),
        "parameters": {**crane.overrides, **plugin_params},
        "motors": {n: dataclasses.asdict(commands[n]) if n in commands else "parked" for n in MOTORS},
        "wind": [list(map(float, r)) for r in wind_model.as_array()],
        "initial_tension": dict(zip(cables.names, init.tension.tolist())),
        "initial_motor_torque": dict(zip(motor.names, init.motor_torque.tolist())),
        "initial_hand_force": init.hand_force.tolist(),
        "slack_time": dict(zip(cables.names, cables.slack_time.tolist())),
        "min_tension": dict(zip(cables.names, cables.min_tension.tolist())),
        "max_tension": dict(zip(cables.names, cables.max_tension.tolist())),
        "stability": dataclasses.asdict(stab),
        "initial_rest_length": dict(zip(cables.names, init.rest_length.tolist())),
        "final_rest_length": dict(zip(cables.names, cables.rest_length.tolist())),
        "final_qpos": d.qpos.tolist(),
        "final_qvel": d.qvel.tolist(),
        "final_act": d.act.tolist(),
        "wall_time": _time.perf_counter() - wall0,
    }
    return SimResult(channels=rec.channels(), units=rec.units, info=info)


def _check(m: mujoco.MjModel, d: mujoco.MjData, warn0: np.ndarray, stab: StabilityEstimate, dt: float,
           diverged: bool) -> None:
    """Stop a diverging run with a message naming the time and the likely cause."""
    warned = [mujoco.mjtWarning(k).name for k, w in enumerate(d.warning) if w.number > warn0[k]]
    if not diverged and not warned:
        return
    finite = np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all() and np.isfinite(d.act).all()
    if not finite:
        what = "non-finite state (NaN/Inf)"
    elif diverged:
        what = (f"runaway speed {float(np.abs(d.qvel).max()):.3g} (m/s or rad/s) at dof "
                f"{m.joint(m.dof_jntid[int(np.argmax(np.abs(d.qvel)))]).name}")
    else:
        what = f"MuJoCo warning {', '.join(warned)}"
    cause = (f"time step {dt:g} s against the stiffest mode, {stab.element} at {stab.omega:.4g} rad/s "
             f"(explicit limit {stab.max_timestep:.3g} s): try a smaller timestep" if dt > 0.5 * stab.max_timestep
             else "an unstable input: check the motor commands, the wind and the overridden parameters")
    raise SimulationError(f"simulation diverged at t = {d.time:.6g} s: {what}. Likely cause: {cause}", d.time)
