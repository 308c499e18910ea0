"""Shared helpers of the scenario, CLI, results and render tests: paths, a valid scenario, one short run.

(Kept out of conftest.py, which holds the physics tests' fixtures; test modules import from here.)
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "mjcf" / "scaled_prototype" / "scene.xml"
SCRIPTS = ROOT / "scripts"
PAPER = SCRIPTS / "paper_hoist.yaml"
#: Short enough for CI (0.1 s of simulated time is ~0.15 s of stepping), long enough to hoist.
SHORT = ["--set", "duration=0.1", "--set", "video.enabled=false"]

#: One valid scenario document: every schema test breaks one field of a copy of it.
VALID = {
    "schema_version": 1,
    "name": "unit_test",
    "model": str(SCENE),
    "duration": 0.05,
    "timestep": 1.0e-5,
    "record_rate": 1000,
    "payload": {"mass": 0.765},
    "initial": {"spreader_height": 1.0, "spreader_offset": [0, 0, 0], "spreader_velocity": [0, 0, 0]},
    "motors": {
        "motor_hoist_left": {"speed": [[0.0, 157.08]]},
        "motor_hoist_right": {"speed": [[0.0, 157.08]]},
        "motor_trolley": {"brake": True},
    },
    "wind": {"velocity": [0, 0, 0]},
    "parameters": {},
    "video": {"enabled": False, "camera": "side", "fps": 30, "width": 640, "height": 480},
}


@pytest.fixture
def valid_doc() -> dict:
    """A fresh deep copy of :data:`VALID`."""
    return copy.deepcopy(VALID)


@pytest.fixture(scope="session")
def short_run(tmp_path_factory) -> Path:
    """The output folder of ``quaycrane run paper_hoist.yaml`` cut to 0.1 s (no video), run once."""
    from quaycrane_mj.cli import main

    out = tmp_path_factory.mktemp("runs") / "paper_short"
    assert main(["run", str(PAPER), "--out", str(out), "--quiet", *SHORT]) == 0
    return out
