"""A worked example of a user controller: sway damping by the trolley, a PD law on a camera's reading.

Use it from a scenario (see scripts/examples/move_cycle_pd.yaml; not a shipped scenario: it needs this file beside it)::

    controller:
      python: pd_controller.py:PDController     # relative to the scenario file
      rate: 100                                 # Hz: called at t = 0, 0.01, ... (zero-order hold)
      params: {damping: 0.5, position_gain: 0.5}

The law. With ``s`` the spreader's offset from the trolley along the rail (a camera on the trolley
sees it), the pendulum obeys ``s'' = -omega^2 s - a`` for a trolley acceleration ``a``. Adding
``k s`` to the trolley's planned speed makes ``a = a_planned + k s'``, so the sway gets a damper:
``s'' + k s' + omega^2 s = -a_planned``, damping ratio ``k / (2 omega)``. ``damping`` chooses that ratio
(``k = 2 damping omega``, omega from the model's sway mode at the current height); a weak position
loop (``position_gain``, 1/s) brings the trolley back onto its planned path afterwards. The command
goes to the motor as a synchronous speed through the drive's ratio, clipped to the motor's limit.

The interface (quaycrane_mj.control.controllers): ``__init__(params, setup)`` once; then
``__call__(t, sensors, planned)`` at each tick, returning ``{motor: rad/s}``; an optional ``reset()`` is
called at the start of every run (this one keeps no state between ticks but a cache, so it has none).
"""

from __future__ import annotations

import math

import numpy as np


class PDController:
    def __init__(self, params, setup):
        self.damping = float(params.get("damping", 0.5))
        self.kp = float(params.get("position_gain", 0.5))
        self.camera = str(params.get("sensor", "spreader_pos"))
        unknown = set(params) - {"damping", "position_gain", "sensor"}
        if unknown:
            raise ValueError(f"PDController: unknown parameter(s) {sorted(unknown)}")
        self.setup = setup
        self.ratio = setup.drive.trolley_ratio             # trolley m/s per motor rad/s
        self.limit = setup.drive.max_motor_speed["motor_trolley"]
        self._omega = {}

    def omega(self, height):
        key = round(height, 2)  # cache per centimetre of height (setup.sway_frequency interpolates a table)
        if key not in self._omega:
            self._omega[key] = 2 * math.pi * self.setup.sway_frequency(height)
        return self._omega[key]

    def __call__(self, t, sensors, planned):
        y = sensors["trolley_position"][0]
        sway = sensors[self.camera][1] - y                  # spreader Y - trolley Y (m)
        y_ref, v_ref, _ = self.setup.trolley_reference(t)
        k = 2.0 * self.damping * self.omega(sensors["hoist_height"][0])
        v = v_ref + k * sway - self.kp * (y - y_ref)
        return {"motor_trolley": float(np.clip(v / self.ratio, -self.limit, self.limit))}
