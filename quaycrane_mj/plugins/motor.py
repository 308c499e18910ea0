"""Asynchronous motors with first-order torque dynamics (eq. 1, 22, 25, 28) and holding brakes.

Eq. 1 in the paper's variables is ``dM/dt = U C (omega0 - U dphi/dt) - d M`` with ``M`` the torque on
the motor's pulley and ``dphi/dt`` the pulley's speed. In motor-shaft variables (``tau = M / U``,
``omega = U dphi/dt``) it reads ``dtau/dt = C (omega0 - omega) - d tau``.

The MJCF's actuator (class ``motor``) holds ``tau`` as its activation, with ``dyntype="filterexact"``,
time constant ``1/d`` and gear ``U``. This plugin switches the actuator's bias off and sets, every step,
``ctrl = (C/d) (omega0(t) - omega)``; MuJoCo then integrates ``act`` exactly over the step as
``dact/dt = d (ctrl - act) = C (omega0 - omega) - d act``: eq. 1 with ``omega`` held over the step.
``data.act`` *is* the motor torque, readable as ``data.actuator("motor_hoist_left").act``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import mujoco
import numpy as np

from .._jit import kernel
from ..commands import InputTable, MotorCommand, evaluate_table
from ..model import BRAKES, MOTORS, CraneModel


@kernel
def motor_kernel(t, knots, table, slope, cursor, omega0, kv, ids, actuator_velocity, ctrl):
    """Eq. 1's input: ctrl = (C/d) (omega0(t) - omega) for each motor (``ids`` index the actuators)."""
    evaluate_table(t, knots, table, slope, cursor, omega0)
    for k in range(ids.size):
        a = ids[k]
        ctrl[a] = kv[k] * (omega0[k] - actuator_velocity[a])


class AsynchronousMotors:
    """Eq. 1 for every motor of the crane, with its speed command and brake.

    Args:
        crane: The loaded crane.
        commands: Per motor name, its :class:`MotorCommand`. A motor not named stays parked: field
            off (omega0 = 0) and brake engaged, as the MJCF leaves it.
    """

    def __init__(self, crane: CraneModel, commands: Mapping[str, MotorCommand]):
        m = crane.model
        unknown = sorted(set(commands) - set(MOTORS))
        if unknown:
            raise ValueError(f"motors.{unknown[0]}: no such motor; the crane's motors are {', '.join(MOTORS)}")
        self.names = MOTORS
        self.ids = np.array([m.actuator(n).id for n in MOTORS], dtype=np.int64)
        self.act_adr = m.actuator_actadr[self.ids].astype(int)
        self.gear = m.actuator_gear[self.ids, 0].copy()
        self.kv = -m.actuator_biasprm[self.ids, 2].copy()  # C / d  (N m s/rad)
        self.d = 1.0 / m.actuator_dynprm[self.ids, 0]  # 1/s
        self.C = self.kv * self.d  # N m/rad
        if np.any(self.kv <= 0) or np.any(~np.isfinite(self.d)) or np.any(self.d <= 0):  # MJCF check
            bad = MOTORS[int(np.argmin(self.kv))]
            raise ValueError(f"actuator {bad}: needs dynprm[0] = 1/d > 0 and biasprm[2] = -C/d < 0 "
                             f"(class 'motor' in quay_crane.xml)")
        parked = MotorCommand(speed=((0.0, 0.0),), brake=True)
        cmds = {n: commands.get(n, parked) for n in MOTORS}
        self.powered = np.array([bool(cmds[n].power) for n in MOTORS])
        self.kv = np.where(self.powered, self.kv, 0.0)  # a de-energised motor gives no torque
        self.inputs = InputTable([cmds[n].speed_series(n) for n in MOTORS])
        # Brake events, sorted by time: (t, equality id, engaged, qpos address, qpos0).
        events = []
        for n in MOTORS:
            eq = m.equality(BRAKES[n]).id
            joint = int(m.eq_obj1id[eq])
            qadr = int(m.jnt_qposadr[joint])
            for t, on in cmds[n].brake_events(n):
                events.append((t, eq, on, qadr, float(m.qpos0[qadr])))
        self.events = sorted(events, key=lambda e: e[0])
        self._k = 0

    def take_over(self, model: mujoco.MjModel) -> None:
        """Switch the MJCF's steady-state bias off: eq. 1 now lives in ``act``."""
        model.actuator_biasprm[self.ids, :] = 0.0

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData, torque: np.ndarray | None = None) -> None:
        """Start the motors at shaft torque ``torque`` (N m, default 0) and apply the t <= 0 brake states."""
        data.act[self.act_adr] = 0.0 if torque is None else np.where(self.powered, torque, 0.0)
        self.inputs.rewind()
        self._k = 0
        self.apply_events(model, data, data.time)

    def apply_events(self, model: mujoco.MjModel, data: mujoco.MjData, t: float) -> None:
        """Engage or release the brakes whose events are due by time ``t`` (s); called between steps.

        An engaged brake locks its shaft where it is (the equality's reference is moved there)."""
        while self._k < len(self.events) and self.events[self._k][0] <= t:
            _, eq, on, qadr, q0 = self.events[self._k]
            if on and not data.eq_active[eq]:
                model.eq_data[eq, 0] = data.qpos[qadr] - q0  # lock where the shaft is now
            data.eq_active[eq] = on
            self._k += 1

    def event_steps(self, dt: float) -> list[int]:
        """The step indices at which brake events fall due (the first step with t >= event time)."""
        return sorted({max(0, math.ceil(t / dt - 1e-9)) for t, *_ in self.events})

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        tab = self.inputs
        motor_kernel(data.time, tab.knots, tab.table, tab.slope, tab.cursor, tab.values, self.kv, self.ids,
                     data.actuator_velocity, data.ctrl)
