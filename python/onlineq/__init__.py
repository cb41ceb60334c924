"""onlineq: on-line connectionist Q-learning (Rummery & Niranjan 1994).

The robot world and the learners run in Rust (`onlineq._core`, private); this package is the
front: typed configs, `train`, `evaluate`, the step-level `Agent`, a Gymnasium environment, plots,
experiments and the CLI.

>>> import onlineq
>>> res = onlineq.train(onlineq.TrainConfig(trials=20, seed=1))
>>> len(res.payoff)
20
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from . import _core
from .agent import Agent
from .config import CirclesConfig, CodingConfig, PolygonsConfig, TrainConfig, WorldConfig
from .training import EvalResult, TrainResult, evaluate, train, trajectory

try:
    __version__ = version("onlineq")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = _core.__version__

GenerationError = _core.GenerationError
InternalError = _core.InternalError

__all__ = [
    "Agent",
    "CirclesConfig",
    "CodingConfig",
    "EvalResult",
    "GenerationError",
    "InternalError",
    "PolygonsConfig",
    "TrainConfig",
    "TrainResult",
    "WorldConfig",
    "__version__",
    "evaluate",
    "train",
    "trajectory",
]


def _register_envs() -> None:
    from .env import register_envs

    register_envs()


_register_envs()
