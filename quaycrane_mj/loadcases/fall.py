"""A hoist's drum-rope-load system in load coordinates, rigid ropes: the closed forms of a falling or
braked load (issue 10's emergency stop), from the model's own numbers.

Per metre of descent each drum turns ``k_d = 2 / r_d`` (two falls per rope, two ropes per drum: the
crane's reeving) and each of the four headblock sheaves ``k_s = 1 / r_s``. The inertias are the mass
matrix's diagonal at the MJCF's pose (body inertia about the axle + armature: the motor's rotor through
U^2); the Coulomb friction is each joint's ``frictionloss`` (the friction plugin's). So
``m_eff = m + 2 J_d k_d^2 + 4 J_s k_s^2`` and ``F_fr = 2 fr_d k_d + 4 fr_s k_s`` (N at the load).
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

#: The bodies this reads (the names contract of quaycrane_mj.model): one drum, one headblock sheave, the
#: motor that drives that drum. The two drums, and the four sheaves, are alike in both shipped cranes.
DRUM, SHEAVE, MOTOR = "drum_left", "sheave_front_21", "motor_hoist_left"


class RigidFall:
    """The closed-form constants of the hoist in load coordinates (see the module's docstring).

    Attributes:
        M: The mass matrix at the MJCF's pose; ``dof(name)`` a joint's dof.
        r_d, J_d, fr_d, k_d: The drum's radius (m), inertia (kg m^2), friction (N m), rad per m of descent.
        U: The hoist motor's gear ratio.
        mass, W: The payload (kg) and its weight (N).
        m_eff: The effective mass at the load (kg); F_fr: the bearings' friction at the load (N).
    """

    def __init__(self, model_path: str | Path, payload_mass: float, g: float = 9.81):
        from ..model import load

        m = load(model_path).model
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        M = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, d, M)

        def dof(j):
            return int(m.jnt_dofadr[m.joint(j).id])

        self.M, self.dof = M, dof
        self.r_d, r_s = (float(m.geom_size[m.geom(g_).id, 0]) for g_ in (DRUM, SHEAVE))
        self.J_d, J_s = M[dof(DRUM), dof(DRUM)], M[dof(SHEAVE), dof(SHEAVE)]
        self.fr_d = float(m.dof_frictionloss[dof(DRUM)])
        fr_s = float(m.dof_frictionloss[dof(SHEAVE)])
        self.U = float(m.actuator_gear[m.actuator(MOTOR).id, 0])
        k_d, k_s = 2.0 / self.r_d, 1.0 / r_s  # rad per m of descent
        self.k_d = k_d
        self.mass = payload_mass
        self.m_eff = payload_mass + 2 * self.J_d * k_d ** 2 + 4 * J_s * k_s ** 2  # kg
        self.W = payload_mass * g
        self.F_fr = 2 * self.fr_d * k_d + 4 * fr_s * k_s  # N at the load

    def brake_force(self, tau_b: float) -> float:
        """Force at the load (N) of both drums' brakes slipping at ``tau_b`` (N m at the motor shafts)."""
        return 2 * self.U * tau_b * self.k_d

    def free_fall(self) -> float:
        """Downward acceleration (m/s^2) with no drive torque and no brake."""
        return (self.W - self.F_fr) / self.m_eff

    def braking(self, tau_b: float) -> float:
        """Deceleration (m/s^2) of a descent with both brakes slipping at ``tau_b``."""
        return (self.brake_force(tau_b) + self.F_fr - self.W) / self.m_eff
