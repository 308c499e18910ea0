"""The plugin interface the step loop calls."""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import mujoco


@runtime_checkable
class Plugin(Protocol):
    """A per-step force model. See :mod:`quaycrane_mj.plugins` for the contract."""

    def take_over(self, model: mujoco.MjModel) -> None:
        """Switch off the native element this plugin replaces (called once, before any reset)."""

    def reset(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Set per-run state from ``data`` (called after the initial state is in ``data``)."""

    def before_step(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Add this step's forces; ``data`` holds ``mj_step1``'s positions and velocities."""
