"""Controllers that run at their own rate: the interface, the built-in anti-sway controller, user classes.

A controller is called at ``t_k = k / rate`` for ``k = 0 .. duration * rate`` (so ``duration * rate + 1``
times) with what the crane's sensors read at that instant, and returns the motors' synchronous speed
commands (rad/s) to hold until the next tick (zero-order hold). The interface::

    class MyController:
        def __init__(self, params: dict, setup: Setup): ...      # once, before the run
        def __call__(self, t: float, sensors: Mapping[str, np.ndarray],
                     planned: Mapping[str, float]) -> Mapping[str, float]: ...
        def reset(self) -> None: ...                              # optional: at the start of every run

A controller that keeps state between calls (a filter's estimate, an integral) should clear it in
``reset()``: the run calls it before its first tick, so one controller object (the one a checked
scenario's ``simulate_kwargs()`` holds) gives the same run every time it is simulated.

``sensors`` holds every MJCF ``<sensor>`` by name (its values, with the MJCF's ``noise`` as Gaussian
noise, seeded by the scenario) and the crane's own signals: ``trolley_position`` (m, world Y, the
travel encoder), ``trolley_speed`` (m/s), ``hoist_height`` (m, the spreader height the drums' encoders
give: the planned height), and per motor ``<motor>_speed`` (rad/s, the shaft encoder). ``planned`` is
each motor's planned command at ``t`` (rad/s, from the moves or the speed tables); a motor missing
from the returned mapping keeps its planned command. A controller may also return
``"brake:<motor>": True/False`` to engage or release that motor's brake.

``Setup`` gives the controller what it may need to know: the rate, the drive's ratios
(:class:`~quaycrane_mj.control.drive.Drive`), the motors, the sensor names, the planned moves and the
sway frequency at a height (the model's small-oscillation analysis).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .drive import TROLLEY_MOTOR, Drive
from .feedback import AntiSway, Weights
from .usercode import ControllerError, NotImported, guarded, import_allowed, static_check, syntax_check


@dataclasses.dataclass(frozen=True)
class Setup:
    """What a controller is told before the run.

    Attributes:
        rate: Its rate (Hz); ``1 / rate`` is a whole number of time steps.
        duration: The run's length (s).
        drive: The crane's drive ratios and limits.
        motors: The motor names.
        sensors: The names in the ``sensors`` mapping it will get.
        moves: The planned moves (:class:`~quaycrane_mj.control.moves.PlannedMove`), possibly empty.
        planned: ``planned(t) -> {motor: rad/s}``, the planned commands at any time.
        trolley_reference: ``(t) -> (y, v, a)``, the planned trolley position (m), speed, acceleration.
        height_reference: ``(t) -> z``, the planned spreader height (m).
        sway_frequency: ``(height) -> Hz``, the model's sway mode along Y at that spreader height.
        hoist_reference: ``(t) -> (z, w, b)``, the planned spreader height (m), lift speed, acceleration.
        traction: The drives' force limits and the masses they move
            (:class:`~quaycrane_mj.control.traction.Traction`; given to the MPC).
    """

    rate: float
    duration: float
    drive: Drive
    motors: tuple[str, ...]
    sensors: tuple[str, ...]
    moves: tuple = ()
    planned: Callable[[float], Mapping[str, float]] | None = None
    trolley_reference: Callable[[float], tuple[float, float, float]] | None = None
    height_reference: Callable[[float], float] | None = None
    sway_frequency: Callable[[float], float] | None = None
    hoist_reference: Callable[[float], tuple[float, float, float]] | None = None
    traction: Any = None


class AntiSwayController:
    """The built-in feedback anti-sway controller of the trolley (``controller: {type: anti_sway}``).

    LQR on the linearised trolley-pendulum with a Kalman filter on the camera-like sway measurement,
    gain-scheduled on the hoist height (:mod:`quaycrane_mj.control.feedback`); it tracks the planned
    trolley move and removes the sway. Parameters (``params:``): ``sway_sensor`` (the MJCF sensor that
    gives the spreader's world position, default ``spreader_pos``), ``position``, ``speed``, ``sway``,
    ``accel`` (the LQR's Bryson weights: acceptable position error m, speed error m/s, sway m and
    feedback acceleration m/s^2), ``meas_sigma`` (camera noise for the filter, m; default: the sensor's
    MJCF noise), ``process_accel`` (m/s^2), ``a_clip`` (m/s^2), ``damping`` (design sway damping ratio),
    ``frequency_scale`` (the design model's sway frequency over the model's own, 1: exact; for studies of
    a wrong model).
    """

    PARAMS = {"sway_sensor": "spreader_pos", "position": 0.02, "speed": 0.05, "sway": 0.005, "accel": 0.3,
              "meas_sigma": None, "process_accel": 0.05, "a_clip": 1.0, "damping": 0.0, "frequency_scale": 1.0}

    def __init__(self, params: Mapping[str, Any], setup: Setup, *, sensor_noise: Mapping[str, float] | None = None):
        unknown = sorted(set(params) - set(self.PARAMS))
        if unknown:
            raise ControllerError(f"controller.params.{unknown[0]}: unknown parameter of anti_sway; it takes "
                                  f"{', '.join(self.PARAMS)}")
        p = {**self.PARAMS, **dict(params)}
        self.sensor = str(p["sway_sensor"])
        if self.sensor not in setup.sensors:
            raise ControllerError(f"controller.params.sway_sensor = {self.sensor!r}: no such sensor; the sensors are "
                                  f"{', '.join(setup.sensors)}")
        sigma = p["meas_sigma"]
        if sigma is None:
            sigma = float((sensor_noise or {}).get(self.sensor, 0.0))
        self.setup = setup
        heights = [setup.height_reference(t) for t in np.linspace(0.0, setup.duration, 41)] if \
            setup.height_reference else [setup.drive.hoist[0] + 1.0]
        lo, hi = min(heights), max(heights)
        grid = np.linspace(lo, hi, 9) if hi > lo else [lo]
        w = Weights(position=float(p["position"]), speed=float(p["speed"]), sway=float(p["sway"]),
                    accel=float(p["accel"]))
        scale = float(p["frequency_scale"])  # < 1 or > 1: a deliberately wrong model (robustness studies)
        self.core = AntiSway(setup.rate, lambda z: 2 * math.pi * scale * setup.sway_frequency(z), grid, weights=w,
                             meas_sigma=float(sigma), process_accel=float(p["process_accel"]),
                             a_clip=float(p["a_clip"]), zeta=float(p["damping"]))
        self.ratio = setup.drive.trolley_ratio
        self.limit = setup.drive.max_motor_speed[TROLLEY_MOTOR]
        self.reset()

    def reset(self) -> None:
        """Before a run: the filter's estimate, the feedback's integral and the last encoder reading cleared."""
        self.core.reset()
        self._y_prev = None

    def __call__(self, t, sensors, planned):
        y_r, v_r, a_r = self.setup.trolley_reference(t)
        y = float(sensors["trolley_position"][0])
        # the trolley's speed as an encoder gives it: the position change over the last tick (its mean
        # speed), not the instantaneous speed, which carries the belts' 140 Hz ringing aliased by the
        # controller's sampling into the loop
        v = (y - self._y_prev) * self.setup.rate if self._y_prev is not None else float(sensors["trolley_speed"][0])
        self._y_prev = y
        sway = float(sensors[self.sensor][1]) - y  # camera: the spreader's Y relative to the trolley
        v_cmd = self.core.update(trolley_y=y, trolley_v=v, sway=sway, y_ref=y_r, v_ref=v_r, a_ref=a_r,
                                 height=float(sensors["hoist_height"][0]))
        w = float(np.clip(v_cmd / self.ratio, -self.limit, self.limit))
        if w * self.ratio != v_cmd:  # anti-windup: the feedback's integral stops where the motor saturates
            self.core.v_fb = w * self.ratio - v_r
        return {TROLLEY_MOTOR: w}


def load_user_class(spec: str, base_dir: str | Path | None = None):
    """``path/to/file.py:ClassName`` (the path relative to ``base_dir``) -> the class."""
    path, sep, name = str(spec).rpartition(":")
    if not sep or not path or not name.isidentifier():
        raise ControllerError(f"controller.python = {spec!r}: expected path/to/file.py:ClassName, "
                              f"e.g. examples/pd_controller.py:PDController")
    file = Path(path).expanduser()
    if not file.is_absolute() and base_dir is not None:
        file = Path(base_dir) / file
    if not file.is_file():
        raise ControllerError(f"controller.python = {spec!r}: no file {file} (a relative path is taken from the "
                              f"scenario file's folder)")
    if file.suffix != ".py":
        raise ControllerError(f"controller.python = {spec!r}: {file} is not a Python file (a controller is a .py "
                              f"file), e.g. controller: {{python: my_controller.py:MyController}}")
    syntax_check(file, spec)  # not Python: bad input (exit 2), as validate says without importing
    if not import_allowed():  # validate: checked without running it
        note = static_check(file, name, spec)
        return lambda params, setup: NotImported(note)
    mod_name = f"quaycrane_user_controller_{abs(hash(str(file.resolve())))}"
    sp = importlib.util.spec_from_file_location(mod_name, file)
    if sp is None or sp.loader is None:
        raise ControllerError(f"controller.python = {spec!r}: {file} cannot be imported as a Python module")
    mod = importlib.util.module_from_spec(sp)
    sys.modules[mod_name] = mod
    try:
        with guarded(str(file), "", "import"):
            sp.loader.exec_module(mod)
    except BaseException:
        sys.modules.pop(mod_name, None)
        raise
    cls = getattr(mod, name, None)
    if cls is None or not callable(cls):
        found = [k for k, v in vars(mod).items() if isinstance(v, type) and v.__module__ == mod_name]
        raise ControllerError(f"controller.python = {spec!r}: {file.name} defines no class {name!r}"
                              f"{'; it defines ' + ', '.join(found) if found else ''}")
    return cls


def check_output(out: Any, motors: Sequence[str], t: float) -> dict[str, float]:
    """A controller's return value as ``{motor: rad/s}`` plus ``{"brake:<motor>": bool}`` and
    ``{"ramp:<motor>": rad/s^2}`` (the speed then ramps at that rate from the tick on: a first-order hold;
    it needs the motor's speed in the same return), or an error."""
    if out is None:
        return {}
    if not isinstance(out, Mapping):
        raise ControllerError(f"the controller returned {type(out).__name__} at t = {t:g} s; it must return a mapping "
                              f"{{motor: rad/s}}, e.g. {{'motor_trolley': 50.0}}")
    res: dict[str, float] = {}
    for k, v in out.items():
        prefix = next((p for p in ("brake:", "ramp:") if isinstance(k, str) and k.startswith(p)), "")
        motor = k[len(prefix):] if prefix else k
        if motor not in motors:
            raise ControllerError(f"the controller returned {k!r} at t = {t:g} s; the motors are {', '.join(motors)}")
        if prefix == "brake:":
            res[k] = bool(v)
            continue
        if prefix == "ramp:" and motor not in out:
            raise ControllerError(f"the controller returned {k!r} at t = {t:g} s without {motor!r}: a ramp starts "
                                  f"from the speed it returns with it")
        try:
            x = float(v)
        except (TypeError, ValueError):
            raise ControllerError(f"the controller returned {k!r}: {type(v).__name__} at t = {t:g} s; expected a "
                                  f"speed in rad/s (a number)") from None
        if not math.isfinite(x):
            raise ControllerError(f"the controller returned {k!r}: {x} at t = {t:g} s; speeds and ramps must be "
                                  f"finite")
        res[k] = x
    return res
