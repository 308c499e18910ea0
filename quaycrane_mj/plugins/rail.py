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

from ..model import CraneModel

WHEELS = ("wheel_front", "wheel_rear")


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
        self.ids = np.array([m.tendon(w).id for w in WHEELS])
        self.travel_q = crane.joint_qpos("trolley_travel")
        self.travel_v = crane.joint_dof("trolley_travel")
        self.dofs = np.array([crane.joint_dof("trolley_vertical"), crane.joint_dof("trolley_pitch")])
        pitch = crane.joint_dof("trolley_pitch")
        coef = np.zeros((len(WHEELS), 2))
        for i, t in enumerate(self.ids):
            for k in range(m.tendon_adr[t], m.tendon_adr[t] + m.tendon_num[t]):
                dof = m.jnt_dofadr[m.wrap_objid[k]]
                coef[i, 0 if dof == self.dofs[0] else 1] = m.wrap_prm[k]
        self.coef = coef  # d(length)/d(q13, phi1) per wheel
        self.wheel_y = coef[:, 1].copy() if pitch is not None else np.zeros(len(WHEELS))
        self.damping = m.tendon_damping[self.ids].copy()
        self.z = np.zeros(len(WHEELS))
        self.zdot = np.zeros(len(WHEELS))
        self._phase = np.zeros(len(WHEELS))
        self._f = np.zeros(2)

    def take_over(self, model: mujoco.MjModel) -> None:
        """Nothing to switch off: MuJoCo's wheel spring-dampers stay, with a moving reference."""

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.before_step(model, data, apply=False)

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData, apply: bool = True) -> None:
        y = data.qpos[self.travel_q]
        vy = data.qvel[self.travel_v]
        np.multiply(self.wheel_y + y, self.wavenumber, out=self._phase)
        np.sin(self._phase, out=self.z)
        self.z *= self.amplitude
        np.cos(self._phase, out=self.zdot)
        self.zdot *= self.amplitude * self.wavenumber * vy
        model.tendon_lengthspring[self.ids, 0] = self.z
        model.tendon_lengthspring[self.ids, 1] = self.z
        if apply:
            np.dot(self.damping * self.zdot, self.coef, out=self._f)
            data.qfrc_applied[self.dofs] += self._f
