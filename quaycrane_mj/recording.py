"""The recorder: named, SI-unit channels sampled into one preallocated array.

Channel names (all SI):

* ``time`` (s)
* trolley: ``trolley_y``, ``trolley_z`` (m, world position of its mass centre), ``trolley_pitch`` (rad,
  about +X), ``trolley_vy``, ``trolley_vz`` (m/s)
* spreader (body origin = mass centre, world frame): ``spreader_x|y|z`` (m), ``spreader_vx|vy|vz``
  (m/s), ``spreader_roll|pitch|yaw`` (rad; intrinsic Z-Y-X angles: roll about X, the paper's phi2;
  pitch about Y; yaw about Z, the skew)
* per motor: ``<motor>_torque`` (N m, shaft torque, eq. 1's M / U) and ``<motor>_speed`` (rad/s, shaft)
* per rotor (drums, pulleys, sheaves): ``<rotor>_speed`` (rad/s about its own hinge axis; positive
  hoists or drives the trolley to +Y)
* per cable: ``<cable>_tension`` (N, never negative)
* air force on the spreader: ``spreader_air_force_x|y|z`` (N), and the wind ``wind_x|y|z`` (m/s)
"""

from __future__ import annotations

import mujoco
import numpy as np

from .model import MOTORS, CraneModel, rotor_bodies
from .plugins.aero import AirDrag
from .plugins.cable import Cables


class Recorder:
    """Samples the state and the plugins' outputs into ``buffer[row]``.

    Args:
        crane: The crane (names are resolved here, once).
        cables, drag: The run's cable and drag plugins, whose outputs are recorded.
        n_samples: Rows to preallocate.
    """

    def __init__(self, crane: CraneModel, cables: Cables, drag: AirDrag, n_samples: int):
        m = crane.model
        self.cables, self.drag = cables, drag
        names, units = ["time"], ["s"]
        self._qpos_idx, self._qvel_idx, self._qpos_col, self._qvel_col = [], [], [], []

        def add(name, unit):
            names.append(name)
            units.append(unit)
            return len(names) - 1

        def qpos(joint, name, unit, offset=0.0):
            self._qpos_idx.append(crane.joint_qpos(joint))
            self._qpos_col.append(add(name, unit))
            self._qpos_off.append(offset)

        def qvel(dof, name, unit):
            self._qvel_idx.append(dof)
            self._qvel_col.append(add(name, unit))

        self._qpos_off: list[float] = []
        tb = m.body("trolley").id
        qpos("trolley_travel", "trolley_y", "m", m.body_pos[tb, 1])
        qpos("trolley_vertical", "trolley_z", "m", m.body_pos[tb, 2])
        qpos("trolley_pitch", "trolley_pitch", "rad")
        qvel(crane.joint_dof("trolley_travel"), "trolley_vy", "m/s")
        qvel(crane.joint_dof("trolley_vertical"), "trolley_vz", "m/s")
        sp = crane.spreader_body
        free = m.body_jntadr[sp]
        self._sp_q, self._sp_v = int(m.jnt_qposadr[free]), int(m.jnt_dofadr[free])
        self._sp_pos = [add(f"spreader_{a}", "m") for a in "xyz"]
        self._sp_vel = [add(f"spreader_v{a}", "m/s") for a in "xyz"]
        self._sp_ang = [add(f"spreader_{a}", "rad") for a in ("roll", "pitch", "yaw")]
        self._act_adr = np.array([m.actuator_actadr[m.actuator(n).id] for n in MOTORS])
        self._act_ids = np.array([m.actuator(n).id for n in MOTORS])
        self._mot_tau = [add(f"{n}_torque", "N m") for n in MOTORS]
        self._mot_w = [add(f"{n}_speed", "rad/s") for n in MOTORS]
        for r in rotor_bodies(m):
            qvel(int(m.jnt_dofadr[m.body_jntadr[m.body(r).id]]), f"{r}_speed", "rad/s")
        self._ten = [add(f"{c}_tension", "N") for c in cables.names]
        self._sp_drag_row = drag.bodies.index("spreader") if "spreader" in drag.bodies else None
        self._air = [add(f"spreader_air_force_{a}", "N") for a in "xyz"]
        self._wind = [add(f"wind_{a}", "m/s") for a in "xyz"]
        self.names = tuple(names)
        self.units = dict(zip(names, units))
        self.buffer = np.zeros((n_samples, len(names)))
        self._qpos_idx = np.array(self._qpos_idx)
        self._qpos_col = np.array(self._qpos_col)
        self._qpos_off = np.array(self._qpos_off)
        self._qvel_idx = np.array(self._qvel_idx)
        self._qvel_col = np.array(self._qvel_col)
        self.rows = 0

    def record(self, data: mujoco.MjData) -> None:
        row = self.buffer[self.rows]
        row[0] = data.time
        row[self._qpos_col] = data.qpos[self._qpos_idx] + self._qpos_off
        row[self._qvel_col] = data.qvel[self._qvel_idx]
        q = self._sp_q
        row[self._sp_pos] = data.qpos[q:q + 3]
        row[self._sp_vel] = data.qvel[self._sp_v:self._sp_v + 3]
        row[self._sp_ang] = quat_to_rpy(data.qpos[q + 3:q + 7])
        row[self._mot_tau] = data.act[self._act_adr]
        row[self._mot_w] = data.actuator_velocity[self._act_ids]
        row[self._ten] = self.cables.tension
        if self._sp_drag_row is not None:
            row[self._air] = self.drag.force[self._sp_drag_row]
        row[self._wind] = self.drag.wind_velocity
        self.rows += 1

    def channels(self) -> dict[str, np.ndarray]:
        """Each channel as its own (contiguous) array, for the rows recorded so far."""
        b = self.buffer[: self.rows]
        return {n: np.ascontiguousarray(b[:, i]) for i, n in enumerate(self.names)}


def quat_to_rpy(q) -> tuple[float, float, float]:
    """Unit quaternion (w, x, y, z) to intrinsic Z-Y-X angles (roll about X, pitch about Y, yaw about Z)."""
    w, x, y, z = q
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw
