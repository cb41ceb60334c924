"""Type stubs of the private extension `onlineq._core` (checked by mypy.stubtest).

The dicts the extension returns are typed by the private TypedDicts below (stub-only: they do not
exist at runtime, hence their leading underscore).
"""

from collections.abc import Callable
from typing import TypedDict, final

import numpy as np
import numpy.typing as npt

_F64 = npt.NDArray[np.float64]
_U8 = npt.NDArray[np.uint8]
_U32 = npt.NDArray[np.uint32]

class _TrialBatch(TypedDict):
    """Trials ``start, start + 1, ...`` of a run, as `train` hands them to its callback."""

    start: int
    payoff: _F64
    outcome: _U8
    steps: _U32
    updates: _U32
    temperature: _F64

class _TrainOutput(TypedDict):
    payoff: _F64
    outcome: _U8
    steps: _U32
    updates: _U32
    temperature: _F64
    diverged_at: int | None
    completed: bool
    stopped_by: str | None
    agent: Agent

class _EvalOutput(TypedDict):
    payoff: _F64
    outcome: _U8
    steps: _U32

class _AnatomyOutput(TypedDict):
    outcome: _U8
    steps: _U32
    payoff: _F64
    kind: _U8
    wall: npt.NDArray[np.bool_]
    early: npt.NDArray[np.bool_]
    bearing: _F64
    seen_by: npt.NDArray[np.int32]
    loop_period: _U32

class _Windows(TypedDict):
    steps: _U32
    goals: _U32
    crashes: _U32
    timeouts: _U32
    rooms: _U32
    payoff: _F64
    updates: npt.NDArray[np.uint64]
    temperature: _F64

class _ContinuingTrainOutput(_Windows):
    diverged_at: int | None
    completed: bool
    agent: Agent

__all__ = [
    "EVAL_LOG_COLUMNS",
    "N_ACTIONS",
    "OUTCOMES",
    "TRIAL_LOG_COLUMNS",
    "WINDOW_LOG_COLUMNS",
    "Agent",
    "ContinuingWorld",
    "GenerationError",
    "InternalError",
    "World",
    "__version__",
    "_panic",
    "anatomy",
    "anatomy_kinds",
    "bench_learner",
    "bench_train",
    "bench_world",
    "check_agent_config",
    "default_train_config_json",
    "default_world_config",
    "evaluate",
    "evaluate_continuing",
    "generate_room",
    "learner_fields_json",
    "limits_json",
    "linear_schedule",
    "train",
    "train_continuing",
    "trajectory",
    "world_preset",
    "world_preset_names",
]

__version__: str
"""The extension's version (the package's: one number, set in the workspace's Cargo.toml)."""
N_ACTIONS: int
"""Actions of the robot: {left, straight, right} × {move forward, stay} (§5.2), 6."""
OUTCOMES: list[tuple[str, int]]
"""The trial outcomes as (name, code) pairs, as `onlineq.Outcome` numbers them."""
TRIAL_LOG_COLUMNS: list[tuple[str, str]]
"""The trial log's columns as (name, type) pairs, in the log's order."""
EVAL_LOG_COLUMNS: list[tuple[str, str]]
"""The evaluation log's columns as (name, type) pairs, in the log's order."""
WINDOW_LOG_COLUMNS: list[tuple[str, str]]
"""The continuing run's window log's columns as (name, type) pairs, in the log's order."""

class GenerationError(ValueError): ...
class InternalError(RuntimeError): ...

@final
class World:
    def __new__(cls, config_json: str, seed: int = 0, stream: str = "rooms") -> World: ...
    def reset(self, seed: int | None = None) -> None: ...
    def set_room(self, room_json: str) -> None: ...
    def set_pose(self, x: float, y: float, heading: float) -> None: ...
    def step(self, action: int) -> tuple[int, float]: ...
    def observe(self) -> npt.NDArray[np.float64]: ...
    def sense(self) -> npt.NDArray[np.float64]: ...
    def observe_into(self, out: npt.NDArray[np.float64]) -> None: ...
    @property
    def pose(self) -> tuple[float, float, float]: ...
    @property
    def steps(self) -> int: ...
    @property
    def outcome(self) -> int: ...
    @property
    def room_index(self) -> int: ...
    def room_json(self) -> str: ...
    def config_json(self) -> str: ...
    def state_json(self) -> str: ...
    @staticmethod
    def from_state_json(text: str) -> World: ...

@final
class ContinuingWorld:
    def __new__(
        cls, world_json: str, continuing_json: str = "{}", seed: int = 0
    ) -> ContinuingWorld: ...
    def reset(self, seed: int | None = None) -> None: ...
    def step(self, action: int) -> tuple[int, float, bool]: ...
    def observe(self) -> npt.NDArray[np.float64]: ...
    def sense(self) -> npt.NDArray[np.float64]: ...
    def observe_into(self, out: npt.NDArray[np.float64]) -> None: ...
    @property
    def pose(self) -> tuple[float, float, float]: ...
    @property
    def steps(self) -> int: ...
    @property
    def room_index(self) -> int: ...
    @property
    def goals_in_room(self) -> int: ...
    @property
    def seed(self) -> int: ...
    def room_json(self) -> str: ...
    def config_json(self) -> str: ...
    def continuing_json(self) -> str: ...
    def state_json(self) -> str: ...
    @staticmethod
    def from_state_json(text: str) -> ContinuingWorld: ...

@final
class Agent:
    def __new__(cls, config_json: str, seed: int) -> Agent: ...
    def config_json(self) -> str: ...
    def q_values(self, obs: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
    def act(
        self,
        obs: npt.NDArray[np.float64],
        temperature: float | None = None,
        epsilon: float | None = None,
    ) -> int: ...
    def seed_acting(self, seed: int) -> None: ...
    def begin(
        self,
        obs: npt.NDArray[np.float64],
        temperature: float | None = None,
        action: int | None = None,
        epsilon: float | None = None,
    ) -> int: ...
    def step(
        self,
        reward: float,
        obs: npt.NDArray[np.float64],
        temperature: float | None = None,
        action: int | None = None,
        epsilon: float | None = None,
    ) -> int: ...
    def end(
        self,
        reward: float,
        bootstrap_obs: npt.NDArray[np.float64] | None = None,
        temperature: float | None = None,
        epsilon: float | None = None,
    ) -> None: ...
    def params(self) -> npt.NDArray[np.float64]: ...
    def set_params(self, params: npt.NDArray[np.float64]) -> None: ...
    @property
    def updates(self) -> int: ...
    def set_updates(self, updates: int) -> None: ...
    @property
    def in_trial(self) -> bool: ...
    @property
    def last_greedy(self) -> bool: ...
    def rng_json(self) -> str: ...
    def set_rng_json(self, text: str) -> None: ...
    def __copy__(self) -> Agent: ...

def learner_fields_json() -> str: ...
def check_agent_config(config_json: str) -> None: ...
def linear_schedule(start: float, end: float, trials: int, trial: int) -> float: ...
def limits_json() -> str: ...
def default_train_config_json() -> str: ...
def generate_room(config_json: str, seed: int, index: int = 0, stream: str = "rooms") -> str: ...
def default_world_config() -> str: ...
def world_preset(name: str) -> str: ...
def world_preset_names() -> list[str]: ...
def anatomy(
    agent: Agent,
    world_json: str,
    rooms: int,
    room_list_json: str | None = None,
    seed: int = 0,
    temperature: float = 0.0,
    config_json: str = "{}",
) -> _AnatomyOutput: ...
def anatomy_kinds() -> list[str]: ...
def train_continuing(
    train_json: str,
    run_json: str,
    progress: Callable[[int], object] | None = None,
    every: int = 100_000,
) -> _ContinuingTrainOutput: ...
def evaluate_continuing(
    agent: Agent, world_json: str, run_json: str, seed: int = 0, temperature: float = 0.0
) -> _Windows: ...
def train(
    config_json: str,
    callback: Callable[[_TrialBatch], object] | None = None,
    every: int = 1000,
    agent: Agent | None = None,
    start: int = 0,
    end: int | None = None,
) -> _TrainOutput: ...
def evaluate(
    agent: Agent,
    world_json: str,
    rooms: int,
    seed: int = 0,
    temperature: float | None = None,
    epsilon: float | None = None,
) -> _EvalOutput: ...
def trajectory(
    agent: Agent,
    world_json: str,
    seed: int = 0,
    index: int = 0,
    temperature: float | None = None,
    epsilon: float | None = None,
) -> tuple[str, npt.NDArray[np.float64], int, float]: ...
def _panic(message: str) -> None: ...
def bench_world(world_json: str, steps: int, seed: int = 0) -> tuple[int, int]: ...
def bench_learner(
    agent_json: str, steps: int, trial_len: int = 50, seed: int = 0
) -> tuple[int, int]: ...
def bench_train(train_json: str) -> tuple[int, int, int, int, int]: ...
