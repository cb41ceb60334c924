"""onlineq: on-line connectionist Q-learning (Rummery & Niranjan 1994).

The robot world and the learners run in Rust (`onlineq._core`, private); this package is the
front: typed configs and named worlds, `train` (with a callback that can stop it), `evaluate`
(also in any Gymnasium env), `trajectory`, the run summary (`RunSummary`), the trial `Outcome`
codes, the failure `anatomy`, the continuing world (`onlineq.continuing`), the step-level `Agent`
(`act`/`predict` without learning; `Agent.for_env` sizes one for a Gymnasium task), the
learners on any Gymnasium task (`onlineq.tasks`), Gymnasium environments (registered by
``import onlineq``),
a store's results in pandas (`onlineq.results`, imported on first use), plots, experiments and
the CLI. See docs/api.md.

Examples:
    >>> import onlineq
    >>> res = onlineq.train(onlineq.TrainConfig(trials=20, seed=1))
    >>> len(res.payoff)
    20
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from . import _core, continuing, tasks
from .agent import RULES, Agent
from .anatomy import Anatomy, anatomy, format_anatomy
from .config import (
    WORLD_PRESETS,
    CirclesConfig,
    CodingConfig,
    LearnerConfig,
    PolygonsConfig,
    TrainConfig,
    WorldConfig,
    world_from,
)
from .continuing import ContinuingConfig, ContinuingResult
from .outcome import Outcome
from .paper_data import SUCCESS_THRESHOLD
from .summary import RunSummary
from .training import (
    EvalResult,
    TrainResult,
    Trajectory,
    TrialBatch,
    evaluate,
    train,
    trajectory,
)

try:
    __version__ = version("onlineq")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = _core.__version__

GenerationError = _core.GenerationError
InternalError = _core.InternalError

__all__ = [
    "RULES",
    "SUCCESS_THRESHOLD",
    "WORLD_PRESETS",
    "Agent",
    "Anatomy",
    "CirclesConfig",
    "CodingConfig",
    "ContinuingConfig",
    "ContinuingResult",
    "EvalResult",
    "GenerationError",
    "InternalError",
    "LearnerConfig",
    "Outcome",
    "PolygonsConfig",
    "RunSummary",
    "TrainConfig",
    "TrainResult",
    "Trajectory",
    "TrialBatch",
    "WorldConfig",
    "__version__",
    "anatomy",
    "continuing",
    "evaluate",
    "format_anatomy",
    "results",
    "tasks",
    "train",
    "trajectory",
    "world_from",
]


def __getattr__(name: str) -> object:
    """``onlineq.results`` after ``import onlineq`` (imported on first use: it loads pandas and
    the store)."""
    if name == "results":
        import importlib

        return importlib.import_module(".results", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def _register_envs() -> None:
    from .env import register_envs

    register_envs()


_register_envs()
