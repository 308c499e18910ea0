"""Python plugins: what the MJCF cannot say, added to the forces at every step.

Each plugin is a small object:

* its constructor resolves names to indices and reads its parameters from the MJCF (once);
* ``take_over(model)`` switches off the native MuJoCo element it replaces, so nothing is counted twice;
* ``reset(model, data)`` sets its per-run state;
* ``before_step(model, data)`` runs between ``mj_step1`` and ``mj_step2`` and only does arithmetic on
  preallocated arrays: it *adds* to ``qfrc_applied`` / ``xfrc_applied`` (cleared by the step loop
  before the plugins run) or writes its own actuators' ``ctrl``.

Modules: :mod:`.motor` (eq. 1 asynchronous motors and brakes), :mod:`.cable` (eq. 10 tension-only
cables with drum/sheave payout, eq. 18-19, 31), :mod:`.friction` (the rotors' Coulomb friction,
eq. 18-19, 26-30), :mod:`.aero` (eq. 38-39 air drag and wind), :mod:`.rail` (rail excitation Z11, Z12
of eq. 14-15).
"""

from .aero import AirDrag
from .base import Plugin
from .cable import Cables
from .friction import RotorFriction
from .motor import AsynchronousMotors
from .rail import RailExcitation

__all__ = ["AirDrag", "AsynchronousMotors", "Cables", "Plugin", "RailExcitation", "RotorFriction"]
