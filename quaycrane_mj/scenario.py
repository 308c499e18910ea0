"""Scenario files: the one schema of a ``quaycrane run`` (YAML, ``schema_version: 1``).

A scenario names the crane (an MJCF scene), the run's length and time step, the payload, the
spreader's initial pose, the motor commands, the wind, named parameter overrides and the video::

    schema_version: 1
    name: paper_hoist
    model: ../mjcf/scaled_prototype/scene.xml     # relative to this file
    duration: 10.0                                # s
    timestep: 1.0e-5                              # s; default: the MJCF's <option timestep>
    record_rate: 1000                             # Hz of the time series
    payload: {mass: 0.765}                        # kg, spreader + container + sheaves
    initial: {spreader_height: 1.0, spreader_offset: [0, 0, 0], spreader_velocity: [0, 0, 0]}
    motors:
      motor_hoist_left:  {speed: [[0.0, 157.08]]} # synchronous speed w0 (rad/s), piecewise linear
      motor_hoist_right: {speed: [[0.0, 157.08]]}
      motor_trolley:     {brake: true}
    wind: {velocity: [0, 0, 0]}                   # m/s; or series: [[t, vx, vy, vz], ...]; or gust: {...}
    parameters: {}                                # named overrides (`quaycrane info MJCF` lists them)
    video: {enabled: false, camera: side, fps: 30, width: 640, height: 480}

Validation happens in two stages, both before anything is simulated or written:

1. :func:`validate` checks the document against the schema (:class:`Scenario`): unknown keys, wrong
   types, non-physical values (negative mass, zero duration, times that go backwards, ...).
2. :func:`check` checks it against the model it names: the MJCF exists and compiles, motor, camera
   and parameter names exist, the video fits the offscreen buffer, the duration and the record rate
   are whole numbers of time steps, the commanded trolley travel stays on the rail, and the time step
   resolves the stiffest mode (cables, belts, motors) — the last by a one-step dry run of
   :func:`quaycrane_mj.simulate.simulate`, which performs exactly the checks the real run would.

Every problem is reported as ``key.path = value: what is wrong. Example: key: {path: good_value}``;
all problems of a stage are collected into one :class:`ScenarioError`.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import warnings
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Annotated, Any, Literal, get_args, get_origin

import numpy as np
import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .commands import MotorCommand, Wind
from .model import MOTORS, ModelError

SCHEMA_VERSION = 1

# --------------------------------------------------------------------------------------------------
# YAML: PyYAML reads YAML 1.1, where ``1e-5`` is a *string*; scenarios are full of such numbers, so
# the loader here also reads exponent-only floats as floats. Duplicate keys are errors (PyYAML would
# silently keep the last one).


class _Loader(yaml.SafeLoader):
    pass


_EXP_FLOAT = re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$")
_Loader.add_implicit_resolver("tag:yaml.org,2002:float", _EXP_FLOAT, list("-+0123456789"))


class _Dumper(yaml.SafeDumper):
    """Writes what :class:`_Loader` reads back: a string like ``1e5`` (or such a hash) gets quotes."""


_Dumper.add_implicit_resolver("tag:yaml.org,2002:float", _EXP_FLOAT, list("-+0123456789"))


def _construct_mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False):
    seen: dict[Any, yaml.Node] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                "while reading a mapping", node.start_mark, f"found the key {key!r} twice", key_node.start_mark)
        seen[key] = key_node
    return loader.construct_mapping(node, deep=deep)


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def parse_yaml(text: str, source: str = "<string>") -> Any:
    """Parse YAML the way scenario files are read (``1e-5`` is a float; duplicate keys are errors).

    Raises:
        ScenarioError: The text is not valid YAML; the message gives the line and column.
    """
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as e:
        raise ScenarioError([Problem("", None, f"{source} is not valid YAML: {e}".replace("\n", " "),
                                     "name: my_run")]) from None


# --------------------------------------------------------------------------------------------------
# Problems and the error that carries them


@dataclasses.dataclass(frozen=True)
class Problem:
    """One thing wrong with a scenario.

    Attributes:
        path: Dotted key path, e.g. ``payload.mass`` or ``motors.motor_trolley.speed[1][0]``; empty
            for the document as a whole.
        value: The value received (``MISSING`` when the key is absent).
        message: What is wrong.
        example: A valid YAML snippet for this key.
    """

    path: str
    value: Any
    message: str
    example: str

    def __str__(self) -> str:
        ex = f". Example: {self.example}" if self.example and "e.g." not in self.message else ""
        if self.path and self.message.startswith(self.path):  # the message names key and value itself
            return f"{self.message}{ex}"
        where = self.path or "scenario"
        got = "" if self.value is MISSING else f" = {_flow(self.value)}"
        return f"{where}{got}: {self.message}{ex}"


class _Missing:
    def __repr__(self) -> str:
        return "MISSING"


MISSING = _Missing()


class ScenarioError(ValueError):
    """A scenario is invalid. ``problems`` lists every problem found; ``str()`` shows them all."""

    def __init__(self, problems: Sequence[Problem], source: str | None = None):
        self.problems = list(problems)
        self.source = source
        head = f"{source}: " if source else ""
        if len(self.problems) == 1:
            text = f"{head}{self.problems[0]}"
        else:
            text = f"{head}{len(self.problems)} problems:\n" + "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(text)


def _flow(value: Any) -> str:
    """A value as one line of YAML flow style (``[0, 5, 0]``, ``{mass: 0.765}``, ``1.0e-05``)."""
    if isinstance(value, tuple):
        value = list(value)
    try:
        text = yaml.dump(value, Dumper=_Dumper, default_flow_style=True, width=math.inf, sort_keys=False).strip()
    except yaml.YAMLError:
        return repr(value)
    if text.endswith("\n..."):
        text = text[:-4]
    elif text.endswith("..."):
        text = text[:-3].strip()
    return text


def _snippet(path: Sequence[str], value: Any) -> str:
    """``a: {b: {c: VALUE}}`` for the path ``a.b.c``."""
    inner = _flow(value)
    for key in reversed(path[1:]):
        inner = f"{{{key}: {inner}}}"
    return f"{path[0]}: {inner}" if path else inner


# --------------------------------------------------------------------------------------------------
# The schema


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False, validate_default=False)


def _length(n: int, what: str):
    def check(v: list[float]) -> list[float]:
        if len(v) != n:
            raise ValueError(f"expected exactly {n} numbers {what}, got {len(v)}")
        return v

    return AfterValidator(check)


Vec3 = Annotated[list[float], _length(3, "[x, y, z]")]
TimeValue = Annotated[list[float], _length(2, "[t, value] per row")]
TimeVec3 = Annotated[list[float], _length(4, "[t, vx, vy, vz] per row")]


def _check_times(rows: Sequence[Sequence[float]], what: str) -> None:
    t = [r[0] for r in rows]
    if t and t[0] < 0:
        raise ValueError(f"times must be >= 0 s; the first is {t[0]} ({what})")
    for a, b in zip(t, t[1:]):
        if not b > a:
            raise ValueError(f"times must increase strictly (a step is a short ramp); {b} s follows {a} s ({what})")


class Payload(_Strict):
    """The hanging load."""

    mass: float | None = Field(None, gt=0, examples=[0.765],
                               description="kg; spreader + container + sheaves; default: the MJCF's")


class Initial(_Strict):
    """The spreader's state at t = 0 (the crane is in static equilibrium around it)."""

    spreader_height: float | None = Field(None, gt=0, examples=[1.0],
                                          description="m; height of the spreader's mass centre; default: the MJCF's")
    spreader_offset: Vec3 = Field([0.0, 0.0, 0.0], examples=[[0.0, 0.05, 0.0]],
                                  description="m, world X Y Z; displacement from the rest pose under the trolley")
    spreader_velocity: Vec3 = Field([0.0, 0.0, 0.0], examples=[[0.0, 0.1, 0.0]],
                                    description="m/s, world frame; initial linear velocity")
    spreader_yaw: float = Field(0.0, ge=-0.5, le=0.5, examples=[0.01],
                                description="rad; initial skew about Z, released from rest")


class MotorSpec(_Strict):
    """One motor's command (MotorCommand): a speed profile and a holding brake."""

    speed: list[TimeValue] = Field([[0.0, 0.0]], min_length=1, examples=[[[0.0, 0.0], [0.5, 157.08]]],
                                   description="[[t (s), w0 (rad/s)], ...]: synchronous speed, piecewise linear")
    brake: Any = Field(False, examples=[[[0.0, 0.0], [4.0, 1.0]]],
                       description="true/false for the whole run, or [[t (s), 0 or 1], ...] (a step function)")
    power: bool = Field(True, examples=[False],
                        description="false: the motor is de-energised (no torque; speed ignored)")

    @field_validator("speed")
    @classmethod
    def _speed_times(cls, v):
        _check_times(v, "[t, w0] rows")
        return v

    @field_validator("brake", mode="before")
    @classmethod
    def _brake(cls, v):
        if isinstance(v, bool):
            return v
        ok = isinstance(v, list) and v and all(
            isinstance(r, list) and len(r) == 2 and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                        for x in r) for r in v)
        if not ok:
            raise ValueError("expected true, false or a list of [t, 0 or 1] rows")
        rows = [[float(t), float(x)] for t, x in v]
        if any(x not in (0.0, 1.0) for _, x in rows):
            raise ValueError("each brake row is [t, 0] (released) or [t, 1] (engaged)")
        if any(not math.isfinite(t) for t, _ in rows):
            raise ValueError("brake times must be finite")
        _check_times(rows, "[t, 0 or 1] rows")
        return rows

    def command(self) -> MotorCommand:
        """The :class:`~quaycrane_mj.commands.MotorCommand` this spec describes."""
        brake = self.brake if isinstance(self.brake, bool) else tuple((t, x) for t, x in self.brake)
        return MotorCommand(speed=tuple((t, w) for t, w in self.speed), brake=brake, power=self.power)


class Gust(_Strict):
    """A trapezoidal gust: ``mean`` until ``start``, up to ``peak`` in ``rise`` s, ``hold`` s, down in ``fall`` s."""

    mean: Vec3 = Field([0.0, 0.0, 0.0], examples=[[0.0, 0.0, 0.0]], description="m/s, world frame")
    peak: Vec3 = Field(..., examples=[[0.0, 8.0, 0.0]], description="m/s, world frame")
    start: float = Field(..., ge=0, examples=[1.0], description="s")
    rise: float = Field(..., gt=0, examples=[0.5], description="s")
    hold: float = Field(0.0, ge=0, examples=[1.0], description="s")
    fall: float = Field(..., gt=0, examples=[0.5], description="s")


_WIND_EXAMPLE = {"velocity": [0.0, 5.0, 0.0]}


class WindSpec(_Strict):
    """Wind velocity (m/s, world frame): exactly one of ``velocity``, ``series`` or ``gust``."""

    velocity: Vec3 | None = Field(None, examples=[[0.0, 5.0, 0.0]], description="m/s; a steady wind")
    series: list[TimeVec3] | None = Field(None, min_length=1, examples=[[[0.0, 0.0, 0.0, 0.0], [2.0, 0.0, 5.0, 0.0]]],
                                          description="[[t (s), vx, vy, vz (m/s)], ...], piecewise linear")
    gust: Gust | None = Field(None, examples=[{"mean": [0, 0, 0], "peak": [0, 8, 0], "start": 1.0, "rise": 0.5,
                                               "hold": 1.0, "fall": 0.5}])

    @field_validator("series")
    @classmethod
    def _series_times(cls, v):
        if v is not None:
            _check_times(v, "[t, vx, vy, vz] rows")
        return v

    @model_validator(mode="after")
    def _one_form(self):
        given = [k for k in ("velocity", "series", "gust") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of velocity, series or gust (got {', '.join(given) or 'none'})")
        return self

    def wind(self) -> Wind:
        """The :class:`~quaycrane_mj.commands.Wind` this spec describes."""
        if self.velocity is not None:
            return Wind.constant(self.velocity)
        if self.series is not None:
            return Wind(series=tuple(tuple(r) for r in self.series))
        g = self.gust
        return Wind.gust(mean=g.mean, peak=g.peak, start=g.start, rise=g.rise, hold=g.hold, fall=g.fall)


class Video(_Strict):
    """An offscreen MP4 (H.264) of the run, rendered from one of the MJCF's cameras."""

    enabled: bool = Field(False, examples=[True], description="write video.mp4 (also: quaycrane run --video)")
    camera: str = Field("side", examples=["side"], description="a <camera name=...> of the MJCF")
    fps: float = Field(30.0, gt=0, le=240, examples=[30], description="frames per second of simulated time")
    width: int = Field(640, gt=0, examples=[640], description="pixels; even (H.264); <= <global offwidth>")
    height: int = Field(480, gt=0, examples=[480], description="pixels; even (H.264); <= <global offheight>")

    @field_validator("width", "height")
    @classmethod
    def _even(cls, v):
        if v % 2:
            raise ValueError("must be even (H.264 with yuv420p needs even frame sizes)")
        return v


class Provenance(_Strict):
    """What produced a resolved scenario (written by ``quaycrane run``; informational on input)."""

    quaycrane_mj_version: str = Field(..., examples=["0.1.0"])
    mujoco_version: str = Field(..., examples=["4.0.1"])
    numpy_version: str = Field(..., examples=["2.4.6"])
    python_version: str = Field(..., examples=["3.11.9"])
    model_sha256: str = Field(..., pattern=r"^[0-9a-f]{64}$", examples=["0" * 64])


_NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]*$"


class Scenario(_Strict):
    """A hoist scenario, schema version 1. Units are SI throughout (s, m, kg, rad/s, Hz)."""

    schema_version: Literal[1] = Field(..., examples=[1])
    name: str = Field(..., pattern=_NAME_PATTERN, max_length=100, examples=["paper_hoist"],
                      description="letters, digits, _ . - ; the default output folder is runs/<name>")
    description: str = Field("", examples=["the paper's hoist start-up"], description="free text")
    model: str = Field(..., min_length=1, examples=["../mjcf/scaled_prototype/scene.xml"],
                       description="MJCF file, relative to the scenario file")
    duration: float = Field(..., gt=0, examples=[10.0], description="s, simulated time")
    timestep: float | None = Field(None, gt=0, examples=[1.0e-5], description="s; default: the MJCF's")
    record_rate: float = Field(1000.0, gt=0, examples=[1000], description="Hz of the recorded time series")
    payload: Payload = Field(default_factory=Payload, examples=[{"mass": 0.765}])
    initial: Initial = Field(default_factory=Initial, examples=[{"spreader_height": 1.0}])
    motors: dict[str, MotorSpec] = Field(default_factory=dict,
                                         examples=[{"motor_hoist_left": {"speed": [[0.0, 157.08]]}}])
    wind: WindSpec = Field(default_factory=lambda: WindSpec(velocity=[0.0, 0.0, 0.0]), examples=[_WIND_EXAMPLE])
    parameters: dict[str, float] = Field(default_factory=dict, examples=[{"cable.stiffness": 5.0e5}],
                                         description="named overrides; `quaycrane info MJCF` lists them")
    video: Video = Field(default_factory=Video, examples=[{"enabled": True, "camera": "side"}])
    provenance: Provenance | None = Field(None, examples=[None],
                                          description="written by quaycrane run into scenario.resolved.yaml")

    def model_path(self, base_dir: str | Path | None = None) -> Path:
        """The MJCF's path: ``model`` taken relative to ``base_dir`` (the scenario file's folder)."""
        p = Path(self.model).expanduser()
        return p if p.is_absolute() or base_dir is None else Path(base_dir) / p

    def simulate_kwargs(self) -> dict[str, Any]:
        """Keyword arguments of :func:`quaycrane_mj.simulate.simulate` (all but the model and callbacks)."""
        return dict(
            duration=self.duration,
            timestep=self.timestep,
            record_rate=self.record_rate,
            payload_mass=self.payload.mass,
            spreader_height=self.initial.spreader_height,
            spreader_offset=tuple(self.initial.spreader_offset),
            spreader_velocity=tuple(self.initial.spreader_velocity),
            spreader_yaw=self.initial.spreader_yaw,
            motors={n: spec.command() for n, spec in self.motors.items()},
            wind=self.wind.wind(),
            parameters=dict(self.parameters),
        )


# --------------------------------------------------------------------------------------------------
# Stage 1: the schema


def _inner_model(annotation: Any) -> Any:
    """The BaseModel class inside ``X | None`` or ``dict[str, X]`` (tagged), or None."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    origin = get_origin(annotation)
    args = get_args(annotation)
    if origin is dict and len(args) == 2:
        inner = _inner_model(args[1])
        return ("dict", inner) if inner is not None else None
    for a in args:
        inner = _inner_model(a)
        if inner is not None:
            return inner
    return None


def _resolve(loc: Sequence[Any]):
    """Walk ``loc`` through the schema: (the valid part of the key path, (path, example) of its deepest
    field that has one or None, the model class reached)."""
    cls: Any = Scenario
    path: list[str] = []
    example: tuple[list[str], Any] | None = None
    for seg in loc:
        if isinstance(seg, int) or cls is None:
            break
        if isinstance(cls, tuple):  # dict[str, Model]: seg is a key of the dict
            path.append(str(seg))
            cls = cls[1]
            continue
        field = cls.model_fields.get(seg)
        if field is None:
            break
        path.append(seg)
        if field.examples:
            example = (list(path), field.examples[0])
        cls = _inner_model(field.annotation)
    return path, example, cls


def _example(loc: Sequence[Any]) -> str:
    path, example, cls = _resolve(loc)
    if example is not None:
        return _snippet(*example)
    if isinstance(cls, type) and issubclass(cls, BaseModel):
        return "keys: " + ", ".join(cls.model_fields)
    return ""


def _loc_text(loc: Sequence[Any]) -> str:
    out = ""
    for seg in loc:
        if isinstance(seg, int):
            out += f"[{seg}]"
        else:
            out += ("." if out else "") + str(seg)
    return out


_MESSAGES = {
    "float_type": "expected a number",
    "float_parsing": "expected a number",
    "int_type": "expected a whole number",
    "int_from_float": "expected a whole number",
    "bool_type": "expected true or false",
    "string_type": "expected a text string",
    "list_type": "expected a list [..]",
    "dict_type": "expected a mapping {key: value}",
    "model_type": "expected a mapping {key: value}",
    "model_attributes_type": "expected a mapping {key: value}",
    "finite_number": "must be a finite number",
    "string_pattern_mismatch": "may contain only letters, digits, '_', '.' and '-', starting with a letter or digit",
}


def _describe(err: Mapping[str, Any]) -> str:
    kind = err["type"]
    ctx = err.get("ctx") or {}
    if kind in _MESSAGES:
        return _MESSAGES[kind]
    if kind == "missing":
        return "is required"
    if kind == "greater_than":
        return f"must be > {ctx.get('gt')}"
    if kind == "greater_than_equal":
        return f"must be >= {ctx.get('ge')}"
    if kind == "less_than_equal":
        return f"must be <= {ctx.get('le')}"
    if kind == "less_than":
        return f"must be < {ctx.get('lt')}"
    if kind == "literal_error":
        return f"must be {ctx.get('expected')}"
    if kind in ("too_short", "too_long"):
        lo, hi = ctx.get("min_length"), ctx.get("max_length")
        return f"expected {'exactly ' + str(lo) if lo == hi else 'at least ' + str(lo)} items" if lo is not None else \
            f"expected at most {hi} items"
    if kind == "value_error":
        return str(ctx.get("error", err.get("msg", "invalid value")))
    return str(err.get("msg", kind)).rstrip(".").lower()


def _problem_from(err: Mapping[str, Any]) -> Problem:
    loc = tuple(err["loc"])
    kind = err["type"]
    if kind == "extra_forbidden":
        parent = loc[:-1]
        _, _, cls = _resolve(parent)
        keys = list(cls.model_fields) if isinstance(cls, type) and issubclass(cls, BaseModel) else []
        where = f"under {_loc_text(parent)}" if parent else "at the top level"
        close = [k for k in keys if _similar(str(loc[-1]), k)]
        hint = f"did you mean {close[0]}? " if close else ""
        ex = _example(parent) if parent else "schema_version: 1"
        return Problem(_loc_text(loc), err.get("input"),
                       f"unknown key; {hint}the keys {where} are {', '.join(keys)}", ex)
    value = MISSING if kind == "missing" else err.get("input")
    return Problem(_loc_text(loc), value, _describe(err), _example(loc))


def _similar(a: str, b: str) -> bool:
    import difflib

    return difflib.SequenceMatcher(None, a.lower(), b.lower()).ratio() > 0.75


def validate(data: Any, *, source: str | None = None) -> Scenario:
    """Check a parsed scenario document against the schema.

    Args:
        data: The document, e.g. ``parse_yaml(text)`` or a dict.
        source: Where it came from (a file name), shown in the error.

    Returns:
        The :class:`Scenario`.

    Raises:
        ScenarioError: One :class:`Problem` per key that is wrong.
    """
    if not isinstance(data, Mapping):
        raise ScenarioError([Problem("", data, "a scenario is a mapping of keys to values",
                                     "schema_version: 1")], source)
    try:
        return Scenario.model_validate(dict(data))
    except ValidationError as e:
        problems, seen = [], set()
        for err in e.errors():
            p = _problem_from(err)
            if p.path not in seen:
                seen.add(p.path)
                problems.append(p)
        raise ScenarioError(problems, source) from None


# --------------------------------------------------------------------------------------------------
# --set KEY=VALUE


def parse_set(item: str) -> tuple[list[str], Any]:
    """Split ``--set`` input: ``payload.mass=1.5`` -> (["payload", "mass"], 1.5).

    The value is read as YAML (``[0, 5, 0]``, ``true``, ``5e5``). Everything after ``parameters.`` is one
    key, since parameter names contain dots (``parameters.cable.stiffness=5e5``).

    Raises:
        ScenarioError: No ``=``, an empty key, or a value that is not YAML.
    """
    key, eq, text = item.partition("=")
    key = key.strip()
    if not eq or not key or any(not part for part in key.split(".")):
        raise ScenarioError([Problem("", item, "--set expects KEY=VALUE with a dotted key",
                                     "--set payload.mass=1.5")])
    head, _, rest = key.partition(".")
    path = [head, rest] if head == "parameters" and rest else key.split(".")
    try:
        value = yaml.load(text, Loader=_Loader) if text.strip() else None  # noqa: S506
    except yaml.YAMLError as e:
        raise ScenarioError([Problem(key, text, f"--set value is not valid YAML ({e.problem})",
                                     f"--set {key}=[0, 5, 0]")]) from None
    return path, value


def apply_sets(data: Mapping[str, Any], items: Iterable[str]) -> dict[str, Any]:
    """A copy of ``data`` with each ``--set KEY=VALUE`` applied (intermediate mappings are created).

    Setting one of the wind's forms (``wind.velocity``, ``wind.series``, ``wind.gust``) replaces the
    others, so ``--set wind.velocity=[0,5,0]`` works on a scenario with a gust.
    """
    import copy

    out = copy.deepcopy(dict(data))
    for item in items:
        path, value = parse_set(item)
        node = out
        for i, key in enumerate(path[:-1]):
            nxt = node.get(key)
            if nxt is None:
                nxt = node[key] = {}
            if not isinstance(nxt, dict):
                where = ".".join(path[:i + 1])
                raise ScenarioError([Problem(where, nxt, f"--set {item}: {where} is not a mapping, so it has no "
                                             f"key {path[i + 1]!r}", _example(path[:i + 1]))])
            node = nxt
        if path[0] == "wind" and len(path) == 2 and path[1] in ("velocity", "series", "gust"):
            for other in ("velocity", "series", "gust"):
                node.pop(other, None)
        node[path[-1]] = value
    return out


def read(path: str | Path, sets: Iterable[str] = ()) -> tuple[Scenario, Path]:
    """Read, override and validate a scenario file (stage 1 only).

    Args:
        path: The YAML file.
        sets: ``KEY=VALUE`` overrides, as given to ``--set``.

    Returns:
        The :class:`Scenario` and the MJCF path it names (resolved relative to the file).

    Raises:
        FileNotFoundError: The scenario file does not exist.
        ScenarioError: It is not valid YAML or does not fit the schema.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"scenario file not found: {path} (e.g. scripts/paper_hoist.yaml)")
    data = parse_yaml(path.read_text(encoding="utf-8"), str(path))
    if isinstance(data, Mapping):
        data = apply_sets(data, sets)
    sc = validate(data, source=str(path))
    return sc, Path(os.path.normpath(sc.model_path(path.parent)))


# --------------------------------------------------------------------------------------------------
# Stage 2: the model


@dataclasses.dataclass(frozen=True)
class Checked:
    """A scenario that passed both stages, with the values its run will use.

    Attributes:
        scenario: The validated scenario.
        model_path: The MJCF file.
        timestep: The time step (s), the MJCF's when the scenario gives none.
        payload_mass: The payload (kg), the MJCF's when the scenario gives none.
        spreader_height: The initial height (m), the MJCF's when the scenario gives none.
        parameters: Every override the run applies, plugin parameters with their defaults.
        model_sha256: The MJCF's hash.
        max_timestep: The stability limit (s) of the stiffest mode.
        stiffest_mode: What that mode is.
    """

    scenario: Scenario
    model_path: Path
    timestep: float
    payload_mass: float
    spreader_height: float
    parameters: dict[str, float]
    model_sha256: str
    max_timestep: float
    stiffest_mode: str


def _whole_steps(x: float, dt: float) -> bool:
    n = x / dt
    return abs(n - round(n)) <= 1e-6 * max(1.0, n)


def _trolley_travel(m, motor: str, spec: MotorSpec, duration: float) -> tuple[float, float] | None:
    """Quasi-static trolley travel (m) a motor's command asks for: min and max of q(t), or None.

    The travel speed is w0 / U * (-b / a) for the fixed tendon (belt) ``a q_travel + b phi`` that couples
    the trolley's travel slide to the motor's joint; slip and transients only make it smaller. While the
    brake is engaged the shaft is held and the trolley does not travel.
    """
    import mujoco

    try:
        travel = m.joint("trolley_travel").id
        act = m.actuator(motor).id
    except KeyError:
        return None
    if m.actuator_trntype[act] != mujoco.mjtTrn.mjTRN_JOINT:
        return None
    joint, gear = int(m.actuator_trnid[act, 0]), float(m.actuator_gear[act, 0])
    ratio = None
    for t in range(m.ntendon):
        if m.tendon_type[t] != mujoco.mjtTendon.mjTENDON_FIXED:
            continue
        coefs = {int(m.wrap_objid[k]): float(m.wrap_prm[k]) for k in range(m.tendon_adr[t], m.tendon_adr[t] +
                                                                              m.tendon_num[t])}
        if travel in coefs and joint in coefs and len(coefs) == 2 and coefs[travel] != 0:
            ratio = -coefs[joint] / coefs[travel]
            break
    if ratio is None or gear == 0:
        return None
    speed = np.asarray(spec.speed, float)
    times = np.union1d(np.linspace(0.0, duration, 4001), speed[:, 0][speed[:, 0] <= duration])
    w0 = np.interp(times, speed[:, 0], speed[:, 1])
    if isinstance(spec.brake, bool):
        held = np.full(times.shape, spec.brake)
    else:
        b = np.asarray(spec.brake, float)
        idx = np.searchsorted(b[:, 0], times, side="right") - 1
        held = np.where(idx >= 0, b[np.maximum(idx, 0), 1] > 0.5, False)
    v = np.where(held, 0.0, w0) * ratio / gear
    q = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(times))]) + float(m.qpos0[
        m.jnt_qposadr[travel]])
    return float(q.min()), float(q.max())


def check(scenario: Scenario, model_path: str | Path) -> Checked:
    """Check a schema-valid scenario against the model it names (stage 2), without running it.

    Args:
        scenario: From :func:`validate` or :func:`read`.
        model_path: The MJCF (``scenario.model`` resolved against the scenario file's folder).

    Returns:
        The :class:`Checked` scenario with its defaults filled in from the MJCF.

    Raises:
        ScenarioError: Every problem found (missing MJCF, unknown motor, camera or parameter names, a video
            larger than the offscreen buffer, a duration or record rate that is not a whole number of time
            steps, trolley travel off the rail, a time step above the stability limit, ...).
    """
    import mujoco

    from .model import load, parameter_table
    from .simulate import PLUGIN_PARAMETERS, SimulationError, TimestepError, simulate, suggested_timestep

    sc = scenario
    model_path = Path(model_path)
    ex_motors = _snippet(["motors", MOTORS[0]], {"speed": [[0.0, 157.08]]})
    problems: list[Problem] = []
    if not model_path.is_file():
        raise ScenarioError([Problem("model", sc.model, f"MJCF file not found (looked for {model_path}; a relative "
                                     "path is taken from the scenario file's folder)",
                                     "model: ../mjcf/scaled_prototype/scene.xml")])
    try:
        base = load(model_path)
    except ModelError as e:
        raise ScenarioError([Problem("model", sc.model, str(e), "model: ../mjcf/scaled_prototype/scene.xml")]) from None
    m = base.model

    for name in sc.motors:
        if name not in MOTORS:
            problems.append(Problem(f"motors.{name}", MISSING, f"no such motor; the crane's motors are "
                                    f"{', '.join(MOTORS)}", ex_motors))

    table = parameter_table(m)
    for key, value in sc.parameters.items():
        if key in PLUGIN_PARAMETERS:
            if key == "rail.wavelength" and not value > 0:
                problems.append(Problem(f"parameters.{key}", value, f"must be > 0 ({PLUGIN_PARAMETERS[key][1]})",
                                        _snippet(["parameters", key], PLUGIN_PARAMETERS[key][0])))
            elif value < 0:
                problems.append(Problem(f"parameters.{key}", value, f"must be >= 0 ({PLUGIN_PARAMETERS[key][1]})",
                                        _snippet(["parameters", key], PLUGIN_PARAMETERS[key][0])))
            continue
        par = table.get(key)
        if par is None:
            close = [k for k in list(table) + list(PLUGIN_PARAMETERS) if _similar(key, k)][:3]
            hint = f"did you mean {', '.join(close)}? " if close else ""
            problems.append(Problem(f"parameters.{key}", value, f"no such parameter in {model_path.name}; {hint}"
                                    f"`quaycrane info {model_path}` lists them all",
                                    _snippet(["parameters", "cable.stiffness"], 5.0e5)))
            continue
        if value < 0 or (par.positive and value == 0):
            problems.append(Problem(f"parameters.{key}", value, f"must be {'> 0' if par.positive else '>= 0'} "
                                    f"({par.unit}); the MJCF's value is {par.get(m):.6g}",
                                    _snippet(["parameters", key], float(f"{par.get(m):.6g}"))))

    for key, value in sc.parameters.items():  # so that the checks below see e.g. an overridden gear
        if key in table and not any(p.path == f"parameters.{key}" for p in problems):
            table[key].set(m, float(value))

    cameras = [m.camera(i).name for i in range(m.ncam)]
    if sc.video.camera not in cameras:
        problems.append(Problem("video.camera", sc.video.camera,
                                f"no such camera in {model_path.name}; its cameras are {', '.join(cameras) or 'none'}",
                                _snippet(["video", "camera"], cameras[0] if cameras else "side")))
    for key, size, limit in (("width", sc.video.width, m.vis.global_.offwidth),
                             ("height", sc.video.height, m.vis.global_.offheight)):
        if size > limit:
            problems.append(Problem(f"video.{key}", size, f"larger than the offscreen buffer ({limit} px) of "
                                    f"{model_path.name}: set <visual><global off{key}=\"{size}\"/></visual> in the "
                                    f"MJCF, or use a smaller video", _snippet(["video", key], min(limit, 640))))

    dt = float(m.opt.timestep if sc.timestep is None else sc.timestep)
    if not _whole_steps(sc.duration, dt):
        n = max(1, round(sc.duration / dt))
        problems.append(Problem("duration", sc.duration, f"not a whole number of time steps of {dt:g} s",
                                f"duration: {_flow(float(f'{n * dt:.12g}'))}"))
    if sc.record_rate * dt > 1 + 1e-9:
        problems.append(Problem("record_rate", sc.record_rate, f"faster than one sample per time step "
                                f"(timestep {dt:g} s allows at most {1 / dt:g} Hz)", "record_rate: 1000"))
    elif not _whole_steps(1.0 / sc.record_rate, dt):
        problems.append(Problem("record_rate", sc.record_rate, f"1/record_rate must be a whole number of time steps "
                                f"of {dt:g} s", "record_rate: 1000"))

    if "motor_trolley" in sc.motors:
        span = _trolley_travel(m, "motor_trolley", sc.motors["motor_trolley"], sc.duration)
        j = m.joint("trolley_travel").id
        lo, hi = (float(x) for x in m.jnt_range[j])
        if span is not None and m.jnt_limited[j] and (span[0] < lo or span[1] > hi):
            problems.append(Problem("motors.motor_trolley.speed", sc.motors["motor_trolley"].speed,
                                    f"drives the trolley to {span[0]:.3g} .. {span[1]:.3g} m along the rail (w0/U x "
                                    f"belt radius, slip neglected), past the end of its travel "
                                    f"(trolley_travel range {lo:g} .. {hi:g} m): ramp down or brake earlier",
                                    _snippet(["motors", "motor_trolley", "speed"],
                                             [[0.0, 0.0], [0.5, 157.08], [3.0, 157.08], [3.5, 0.0]])))
    if problems:
        raise ScenarioError(problems)

    # A one-step dry run: simulate() itself loads the overrides, finds the initial equilibrium and
    # estimates the stiffest mode, so its ValueError/ModelError are exactly what the real run would say.
    kwargs = sc.simulate_kwargs()
    kwargs.update(duration=dt, timestep=dt, record_rate=1.0 / dt)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = simulate(model_path, **kwargs)
    except ModelError as e:
        text = str(e)
        hit = re.match(r"(payload\.mass|parameters\.[^\s:=]+)", text)
        path = hit.group(1) if hit else "initial"
        value = sc.initial.model_dump() if path == "initial" else MISSING
        raise ScenarioError([Problem(path, value, text, _example([path.split(".")[0]]))]) from None
    except TimestepError as e:
        msg = re.sub(r"\s*\(e\.g\. [^)]*\)", "", str(e).split(" s is ", 1)[-1])
        raise ScenarioError([Problem("timestep", dt, msg, f"timestep: {_flow(suggested_timestep(e.max_timestep))}")]) from None
    except ValueError as e:
        text = str(e)
        raise ScenarioError([Problem("", MISSING, text, "")]) from None
    except SimulationError:
        res = None  # one step cannot tell; the real run will say
    except mujoco.FatalError as e:
        raise ScenarioError([Problem("model", sc.model, f"MuJoCo: {e}", "")]) from None
    if res is None:
        return Checked(sc, model_path, dt, base.payload_mass if sc.payload.mass is None else sc.payload.mass,
                       float(m.body_pos[base.spreader_body, 2]) if sc.initial.spreader_height is None
                       else sc.initial.spreader_height, dict(sc.parameters), base.sha256, math.nan, "")
    info = res.info
    return Checked(scenario=sc, model_path=model_path, timestep=float(info["timestep"]),
                   payload_mass=float(info["payload_mass"]), spreader_height=float(info["spreader_height"]),
                   parameters={k: float(v) for k, v in info["parameters"].items()},
                   model_sha256=str(info["model_sha256"]),
                   max_timestep=float(info["stability"]["max_timestep"]),
                   stiffest_mode=str(info["stability"]["element"]))


def load_scenario(path: str | Path, sets: Iterable[str] = ()) -> Checked:
    """Read a scenario file, apply ``--set`` overrides and run both validation stages.

    Args:
        path: The YAML file.
        sets: ``KEY=VALUE`` overrides.

    Returns:
        The :class:`Checked` scenario.

    Raises:
        FileNotFoundError: The scenario file does not exist.
        ScenarioError: Anything wrong with it; every message names the key path, the value and an example.
    """
    sc, model_path = read(path, sets)
    try:
        return check(sc, model_path)
    except ScenarioError as e:
        raise ScenarioError(e.problems, str(path)) from None


def resolved(checked: Checked, *, out_dir: str | Path, provenance: Mapping[str, str],
             video_enabled: bool | None = None) -> dict[str, Any]:
    """The scenario as run, every default filled in, for ``scenario.resolved.yaml``.

    ``model`` is written relative to ``out_dir`` when both lie in one project folder (absolute
    otherwise), so that ``quaycrane run OUT/scenario.resolved.yaml`` repeats the run; ``provenance``
    holds the versions and the MJCF's hash.
    """
    sc = checked.scenario
    data = sc.model_dump(mode="python")
    target, here = checked.model_path.resolve(), Path(out_dir).resolve()
    try:
        shared = os.path.commonpath([target, here])
    except ValueError:  # another drive (Windows)
        shared = ""
    if shared and Path(shared) != Path(shared).anchor and Path(shared) != Path.home():
        model = os.path.relpath(target, here)  # the run folder and the MJCF share a project
    else:
        model = str(target)
    data["model"] = Path(model).as_posix()
    data["timestep"] = checked.timestep
    data["payload"] = {"mass": checked.payload_mass}
    data["initial"]["spreader_height"] = checked.spreader_height
    parked = {"speed": [[0.0, 0.0]], "brake": True}
    data["motors"] = {n: (sc.motors[n].model_dump() if n in sc.motors else dict(parked)) for n in MOTORS}
    wind = data["wind"]
    data["wind"] = {k: v for k, v in wind.items() if v is not None}
    data["parameters"] = dict(sorted(checked.parameters.items()))
    if video_enabled is not None:
        data["video"]["enabled"] = bool(video_enabled)
    data["provenance"] = dict(provenance)
    validate(data)  # what we write must read back
    return data


def dump_yaml(data: Any) -> str:
    """YAML text for a resolved scenario: keys in schema order, short lists in flow style."""

    class _ResolvedDumper(_Dumper):
        pass

    def _list(dumper, value):
        flow = all(not isinstance(x, (dict,)) for x in value) and len(value) <= 64
        return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=flow)

    def _float(dumper, value):
        text = repr(float(value))
        if "e" in text and "." not in text.split("e")[0]:
            mant, exp = text.split("e")
            text = f"{mant}.0e{exp}"
        if text in ("inf", "-inf", "nan"):
            text = {"inf": ".inf", "-inf": "-.inf", "nan": ".nan"}[text]
        return dumper.represent_scalar("tag:yaml.org,2002:float", text)

    _ResolvedDumper.add_representer(list, _list)
    _ResolvedDumper.add_representer(float, _float)
    return yaml.dump(data, Dumper=_ResolvedDumper, sort_keys=False, width=120, allow_unicode=True)
