"""`Outcome`: how a trial ended (§5.1-5.2), the one code table of the package.

The codes are the core's (`onlineq._core.OUTCOMES`, from `onlineq_core::world::Outcome`): the
per-trial logs (`TrainResult.outcome`, the store's ``log.parquet``), `EvalResult.outcome`,
`Trajectory.outcome` and the Gymnasium environment's ``info["outcome"]`` all use them.

>>> from onlineq import Outcome
>>> Outcome.GOAL, int(Outcome.GOAL), Outcome.GOAL.label
(<Outcome.GOAL: 1>, 1, 'goal')
>>> Outcome(3).label
'timeout'
"""

from __future__ import annotations

import warnings
from enum import IntEnum

from . import _core

__all__ = ["Outcome"]

_CODES: dict[str, int] = dict(_core.OUTCOMES)


class Outcome(IntEnum):
    """How a trial ended: the core's outcome codes (``RUNNING`` while it goes on)."""

    RUNNING = _CODES["running"]
    """The trial goes on (never in a per-trial log)."""
    GOAL = _CODES["goal"]
    """The robot's centre came within `goal_radius` of the goal."""
    CRASH = _CODES["crash"]
    """The robot's disc touched an obstacle or a wall."""
    TIMEOUT = _CODES["timeout"]
    """`max_steps` actions without goal or crash ("safe" in Table 3)."""

    @property
    def label(self) -> str:
        """The lower-case name, as the core writes it (``"goal"``)."""
        return self.name.lower()

    def __eq__(self, other: object) -> bool:
        if isinstance(other, str):  # the env's info["outcome"] was a string before 1.0
            warnings.warn(
                f"comparing an Outcome with the string {other!r} is deprecated: compare with "
                f"Outcome.{other.upper()} (or use .label)",
                DeprecationWarning,
                stacklevel=2,
            )
            return self.label == other
        return int.__eq__(self, other)

    def __ne__(self, other: object) -> bool:
        return not self == other

    __hash__ = int.__hash__
