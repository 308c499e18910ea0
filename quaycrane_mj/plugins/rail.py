"""Rail imperfections: the kinematic excitations Z11(t), Z12(t) under the trolley's wheels (eq. 14-15).

The wheel springs are MJCF fixed tendons ``wheel_front`` (length ``q13 + a3 phi1``) and ``wheel_rear``
(``q13 - a4 phi1``). A rail whose height under a wheel is ``Z`` moves that spring's rest length to
``Z`` and its damper's reference speed to ``dZ/dt``; eq. 14-15 are then exactly MuJoCo's tendon
spring-damper plus the ``+c dZ/dt`` term this plugin adds. The rail profile is a sinusoid of height
``amplitude`` and ``wavelength`` along Y (the paper gives no profile: both are scenario parameters,
off by default); each wheel sits at ``y = q12 + y_w`` where ``y_w`` is its tendon's pitch coefficient.
"""

from __future__ import annotations

import mujoco
import numpy as np

from .._jit import kernel
from ..model import CraneModel

WHEELS = ("wheel_front", "wheel_rear")


@kernel
def rail_kernel(qpos, qvel, travel_q, travel_v, amplitude, wavenumber, wheel_y, coef, damping, ids, dofs,
                lengthspring, z, zdot, qfrc, apply):
    """Move each wheel spring's rest length to the rail height Z under it; add c dZ/dt to ``qfrc``."""
    y, vy = qpos[travel_q], qvel[travel_v]
    for i in range(ids.size):
        phase = wavenumber * (y + wheel_y[i])
        z[i] = amplitude * np.sin(phase)
        zdot[i] = amplitude * wavenumber * np.cos(phase) * vy
        lengthspring[ids[i], 0] = z[i]
        lengthspring[ids[i], 1] = z[i]
        if apply:
            for k in range(dofs.size):
                qfrc[dofs[k]] += damping[i] * zdot[i] * coef[i, k]


class RailExcitation:
    """A sinusoidal rail profile Z(y) = amplitude sin(2 pi y / wavelength) under each wheel.

    Args:
        crane: The loaded crane.
        amplitude: Rail height amplitude (m).
        wavelength: Rail profile wavelength along Y (m).
    """

    def __init__(self, crane: CraneModel, *, amplitude: float, wavelength: float):
        if not wavelength > 0:
            raise ValueError(f"rail.wavelength = {wavelength!r}: must be > 0 m, e.g. 0.5")
        m = crane.model
        self.amplitude, self.wavenumber = float(amplitude), 2 * np.pi / float(wavelength)
        self.ids = np.array([m.tendon(w).id for w in WHEELS], dtype=np.int64)
        self.travel_q = crane.joint_qpos("trolley_travel")
        self.travel_v = crane.joint_dof("trolley_travel")
        self.dofs = np.array([crane.joint_dof("trolley_vertical"), crane.joint_dof("trolley_pitch")],
                             dtype=np.int64)
        coef = np.zeros((len(WHEELS), 2))
        for i, t in enumerate(self.ids):
            for k in range(m.tendon_adr[t], m.tendon_adr[t] + m.tendon_num[t]):
                dof = m.jnt_dofadr[m.wrap_objid[k]]
                coef[i, 0 if dof == self.dofs[0] else 1] = m.wrap_prm[k]
        self.coef = coef  # d(length)/d(q13, phi1) per wheel
        self.wheel_y = coef[:, 1].copy()  # a wheel's y offset is its spring's pitch lever arm
        self.damping = m.tendon_damping[self.ids].copy()
        self.z = np.zeros(len(WHEELS))
        self.zdot = np.zeros(len(WHEELS))

    def take_over(self, model: mujoco.MjModel) -> None:
        """Nothing to switch off: MuJoCo's wheel spring-dampers stay, with a moving reference."""

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.before_step(model, data, apply=False)

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData, apply: bool = True) -> None:
        rail_kernel(data.qpos, data.qvel, self.travel_q, self.travel_v, self.amplitude, self.wavenumber,
                    self.wheel_y, self.coef, self.damping, self.ids, self.dofs, model.tendon_lengthspring,
                    self.z, self.zdot, data.qfrc_applied, apply)
