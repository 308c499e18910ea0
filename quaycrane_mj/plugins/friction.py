"""Coulomb friction of the rotors' bearings: M_fr sign(dphi/dt) of eq. 18-19 and 26-30.

The paper writes each rotor's friction as ``-M_fr sign(dphi/dt)``. This plugin applies it with the
sign regularised over a small speed ``omega_s``::

    tau = -M_fr tanh(dphi/dt / omega_s)

which is the paper's term for any rotor turning faster than a few omega_s, and a stiff viscous
torque (M_fr / omega_s) for one nearly at rest, so that a rotor at rest under a torque below M_fr
creeps at less than omega_s instead of chattering. The torque values are the MJCF's joint
``frictionloss`` (``default class="drum"`` and ``"sheave"``); the plugin switches MuJoCo's own
friction constraint off for those joints, so the friction is counted once. (MuJoCo's frictionloss,
which the bare viewer uses, is a constraint with true stiction; as a per-step torque the friction
costs no constraint rows, a quarter of the step's time on this model.)
"""

from __future__ import annotations

import mujoco
import numpy as np

from .._jit import kernel
from ..model import CraneModel, rotor_bodies

#: Default regularisation speed (rad/s): 0.03 % of the drums' hoisting speed (3.9 rad/s).
DEFAULT_OMEGA_S = 1e-3


@kernel
def friction_kernel(qvel, dofs, torque, omega_s, qfrc):
    """Add -M_fr tanh(omega / omega_s) on each rotor dof to ``qfrc``."""
    for k in range(dofs.size):
        qfrc[dofs[k]] -= torque[k] * np.tanh(qvel[dofs[k]] / omega_s)


class RotorFriction:
    """Regularised Coulomb friction on every rotor joint (drums, pulleys, sheaves).

    Args:
        crane: The loaded crane (friction torques from its joints' ``frictionloss``).
        omega_s: Regularisation speed (rad/s), > 0.
    """

    def __init__(self, crane: CraneModel, *, omega_s: float = DEFAULT_OMEGA_S):
        if not omega_s > 0:
            raise ValueError(f"friction.regularization_speed = {omega_s!r}: must be > 0 rad/s, e.g. 1e-3")
        m = crane.model
        dofs = [int(m.jnt_dofadr[m.body_jntadr[m.body(b).id]]) for b in rotor_bodies(m)]
        self.dofs = np.array(dofs, dtype=np.int64)
        self.torque = m.dof_frictionloss[self.dofs].copy()
        self.omega_s = float(omega_s)

    def take_over(self, model: mujoco.MjModel) -> None:
        """Switch MuJoCo's friction constraint off on the rotors; this plugin's torque replaces it."""
        model.dof_frictionloss[self.dofs] = 0.0

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Nothing to reset: the friction has no state."""

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        friction_kernel(data.qvel, self.dofs, self.torque, self.omega_s, data.qfrc_applied)
