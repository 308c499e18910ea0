"""quaycrane-mj: a MuJoCo simulator of a scaled container quay crane's trolley, hoist and spreader.

Quick start::

    import quaycrane_mj as qc
    res = qc.simulate("mjcf/scaled_prototype/scene.xml", duration=10.0,
                      motors={"motor_hoist_left": qc.MotorCommand(speed=[(0.0, 157.08)]),
                              "motor_hoist_right": qc.MotorCommand(speed=[(0.0, 157.08)])})
    res["spreader_z"]
"""

__version__ = "0.1.0"

from .commands import MotorCommand, Wind  # noqa: E402
from .model import CraneModel, ModelError, load, parameter_table  # noqa: E402
from .simulate import SimResult, SimulationError, simulate  # noqa: E402

__all__ = ["CraneModel", "ModelError", "MotorCommand", "SimResult", "SimulationError", "Wind", "load",
           "parameter_table", "simulate", "__version__"]
