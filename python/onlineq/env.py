"""Gymnasium environments: the robot world of §5 (`onlineq/RobotNav-v0`), the circle world of
Fig. 7 (`onlineq/CircleWorld-v0`) and the continuing world of §7 (`onlineq/RobotNavContinuing-v0`,
or `continuing=True`)."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any, ClassVar, Literal

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _core
from .config import WorldConfig, world_from
from .continuing import EVENTS, ContinuingConfig
from .outcome import Outcome
from .rooms import Room

__all__ = ["ENV_IDS", "SEEDINGS", "RobotNavEnv", "Seeding", "register_envs"]

Seeding = Literal["np_random", "streams"]
"""Where the rooms of `reset` come from (see `RobotNavEnv`, "Seeding")."""

SEEDINGS: tuple[Seeding, ...] = ("np_random", "streams")

ENV_IDS: dict[str, dict[str, object]] = {
    "onlineq/RobotNav-v0": {},
    "onlineq/CircleWorld-v0": {"world": "circle"},
    "onlineq/RobotNavContinuing-v0": {"continuing": True},
}
"""The registered ids and their keyword arguments."""


class RobotNavEnv(gym.Env[np.ndarray, np.int64]):
    """
    ## Description
    The simulated mobile robot of Rummery & Niranjan (1994), §5.1-5.2: a disc in a square walled
    room of random convex obstacles must reach a goal, seeing only five range finders and the
    goal's distance and angle. Every `reset` draws a fresh room, as in the paper.

    ## Action Space
    `Discrete(6)`: 0 left 15° + forward 0.25, 1 forward, 2 right 15° + forward, 3 left 15° in place,
    4 nothing (the paper's redundant action), 5 right 15° in place. The turn happens first.

    ## Observation Space
    `observation="coded"` (default): `Box(0, 1, (26,), float64)`, the coarse coding of §5.2 (3
    sigmoid units per range, 5 for goal distance, 6 for goal angle). `observation="raw"`:
    `Box((7,), float64)`: five ranges in [0, max_range], goal distance in [0, L√2], goal angle
    in [-π, π] relative to the heading.

    ## Rewards
    0 on every step but the last: 1 for the goal; 0.5·exp(-2·d_goal/L) for a crash; the crash
    payoff + 0.3 for a timeout ("safe").

    ## Starting State
    Start, heading and goal uniform in free space; the start disc touches nothing, the goal disc
    touches no obstacle, start and goal are at least 2.0 apart.

    ## Episode End
    `terminated` on goal or crash (the disc swept along the move touches an obstacle or a wall);
    `truncated` on timeout after `max_steps` (200) actions. `info["outcome"]` says which, as an
    `onlineq.Outcome` (``Outcome.GOAL``, ``CRASH``, ``TIMEOUT``; ``RUNNING`` before the end).

    The time-out is the world's own (`max_steps`, paid the timeout payoff): the one source of
    the episode length. The ids are registered with ``max_episode_steps`` equal to their world's
    `max_steps`, so `spec.max_episode_steps` reports it and Gymnasium's `TimeLimit` at that count
    never cuts an episode before the world does. Change the length with ``max_steps=``;
    ``gym.make(..., max_episode_steps=n)`` only adds Gymnasium's own cut at n (without the
    timeout payoff).

    ## Seeding
    `seeding="np_random"` (default, Gymnasium's convention): each `reset` draws a 64-bit room
    seed from `self.np_random` (seeded by ``reset(seed=s)``, as Gymnasium's own envs are) and
    builds the room from it, so ``reset(seed=s)`` and the resets after it are reproducible and
    an unseeded env gets fresh rooms. `seeding="streams"`: the paper's named streams, as
    `onlineq.train` uses them: ``reset(seed=s)`` then plain resets give rooms 0, 1, 2, ... of the
    stream "rooms" of s, exactly the rooms of ``onlineq.train(TrainConfig(seed=s))`` (an env
    never seeded starts at seed 0).

    ## The continuing world (`continuing=True`, §7)
    No episode ends (`terminated` and `truncated` are always False): at a goal the robot is paid
    the goal payoff, a new goal is placed and it carries on; at a crash it is paid the crash
    payoff and put back at a free pose; after `max_steps` steps without either (a time-out) it is
    put back too, paid 0. `info["event"]` is "none", "goal", "crash" or "timeout";
    `info["room_index"]` the room of the stream "continuing-rooms". `reset(seed=s)` restarts the
    stream of `s`; `reset()` moves on to the next room. `continuing` may also be a
    `ContinuingConfig` or a dict of its fields (`goals_per_room`, `relocation`,
    `timeout_payoff`). With `seeding="np_random"` every `reset` starts the stream at a seed
    drawn from `self.np_random`. The continuing id has no `max_episode_steps` (nothing ends).

    ## Arguments
    `gym.make("onlineq/RobotNav-v0", observation="coded", render_mode=None, world=None,
    max_steps=None, continuing=False, seeding="np_random")`; `world` is a `WorldConfig`, a dict
    of its fields, or a named world ("paper", "v0.1", "v0.2", "circle", "circle-v0.1"; see
    `onlineq.config.WORLD_PRESETS`).

    ## Version History
    * v0: initial version; `max_episode_steps` registered, `seeding` (default "np_random", was
      the named streams), `info["outcome"]` an `Outcome` (was a string) in onlineq 1.0.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        observation: str = "coded",
        render_mode: str | None = None,
        world: WorldConfig | Mapping[str, object] | str | None = None,
        max_steps: int | None = None,
        continuing: bool | ContinuingConfig | Mapping[str, object] = False,
        seeding: Seeding = "np_random",
    ) -> None:
        if observation not in ("coded", "raw"):
            raise ValueError(f"observation = {observation!r}: expected 'coded' or 'raw'")
        if seeding not in SEEDINGS:
            raise ValueError(f"seeding = {seeding!r}: expected one of {', '.join(SEEDINGS)}")
        self.seeding: Seeding = seeding
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: expected one of human, rgb_array")
        cfg = world_from(world, max_steps)
        self.world_config = cfg
        self.observation_kind = observation
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(_core.N_ACTIONS)
        max_range = cfg.max_range if cfg.max_range is not None else cfg.room_size * math.sqrt(2)
        if observation == "coded":
            self.observation_space = spaces.Box(0.0, 1.0, (cfg.n_inputs,), np.float64)
        else:
            n = len(cfg.ray_angles_deg)
            low = np.array([0.0] * n + [0.0, -math.pi])
            high = np.array([max_range] * n + [cfg.room_size * math.sqrt(2), math.pi])
            self.observation_space = spaces.Box(low, high, dtype=np.float64)
        self.continuing = _continuing_arg(continuing)
        self._core: Any = (
            _core.World(cfg.to_core_json(), 0)
            if self.continuing is None
            else _core.ContinuingWorld(cfg.to_core_json(), self.continuing.to_core_json(), 0)
        )
        self._trail: list[tuple[float, float]] = []
        self._fig: Any = None

    # --- Gymnasium API ---------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Draws a new room: from `self.np_random` (seeded by `seed`), or with
        `seeding="streams"` the next room of the sequence (`seed` restarts it at room 0)."""
        super().reset(seed=seed)
        if self.seeding == "np_random":
            self._core.reset(int(self.np_random.integers(0, 2**64, dtype=np.uint64)))
        else:
            self._core.reset(seed)
        if options and "room" in options:
            if self.continuing is not None:
                raise ValueError("options['room']: not supported by the continuing world")
            self._core.set_room(json.dumps(options["room"]))
        self._trail = [self._core.pose[:2]]
        if self.render_mode == "human":
            self.render()
        return self._obs(), self._info(0)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One action; see the class docstring for payoffs and episode ends."""
        if isinstance(action, (bool, np.bool_)) or not self.action_space.contains(action):
            raise ValueError(
                f"action = {action!r}: must be an integer in 0..{_core.N_ACTIONS - 1} (not a bool)"
            )
        if self.continuing is not None:
            return self._step_continuing(int(action))
        outcome, payoff = self._core.step(int(action))
        self._trail.append(self._core.pose[:2])
        if self.render_mode == "human":
            self.render()
        terminated = outcome in (1, 2)
        truncated = outcome == 3
        return self._obs(), float(payoff), terminated, truncated, self._info(outcome)

    def render(self) -> np.ndarray | None:
        """rgb_array: the frame as (H, W, 3) uint8; human: draws into a matplotlib window."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode=...")
            return None
        from .render import draw_room, ray_endpoints, render_rgb

        if self.render_mode == "human":
            import matplotlib.pyplot as plt

            if self._fig is None:
                plt.ion()
                self._fig = plt.figure(figsize=(5, 5))
            fig = self._fig
        else:
            from matplotlib.figure import Figure

            fig = Figure(figsize=(4, 4), dpi=80)
        fig.clear()
        ax = fig.add_subplot(1, 1, 1)
        cfg = self.world_config
        raw = self._core.sense()
        rays = ray_endpoints(self._core.pose, raw, cfg.ray_angles_deg)
        draw_room(
            ax,
            self.room,
            self._core.pose,
            cfg.robot_radius,
            cfg.goal_radius,
            rays,
            np.asarray(self._trail),
            title=f"step {self._core.steps}",
        )
        if self.render_mode == "human":
            fig.canvas.draw_idle()
            fig.canvas.flush_events()
            return None
        return render_rgb(fig)

    def close(self) -> None:
        """Closes the human-mode window."""
        if self._fig is not None:
            import matplotlib.pyplot as plt

            plt.close(self._fig)
            self._fig = None

    # --- geometry read-back ----------------------------------------------------------------------
    @property
    def room(self) -> Room:
        """The current room: size, goal, start, obstacles (polygon vertices or circles)."""
        room: Room = json.loads(self._core.room_json())
        return room

    @property
    def pose(self) -> tuple[float, float, float]:
        """The robot's (x, y, heading)."""
        return tuple(self._core.pose)  # type: ignore[return-value]

    def raw_observation(self) -> np.ndarray:
        """The 7 raw sensor values, whatever `observation` is."""
        return self._core.sense()

    # --- helpers ---------------------------------------------------------------------------------
    def _step_continuing(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        event, payoff, new_room = self._core.step(action)
        if new_room or event != 0:
            self._trail = []
        self._trail.append(self._core.pose[:2])
        if self.render_mode == "human":
            self.render()
        info = {
            "event": EVENTS[event],
            "steps": self._core.steps,
            "room_index": self._core.room_index,
            "new_room": new_room,
        }
        return self._obs(), float(payoff), False, False, info

    def _obs(self) -> np.ndarray:
        return self._core.observe() if self.observation_kind == "coded" else self._core.sense()

    def _info(self, outcome: int) -> dict[str, Any]:
        if self.continuing is not None:
            return {
                "event": "none",
                "steps": self._core.steps,
                "room_index": self._core.room_index,
                "new_room": True,
            }
        return {"outcome": Outcome(outcome), "steps": self._core.steps}

    # --- pickling --------------------------------------------------------------------------------
    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_core"] = self._core.state_json()
        state["_fig"] = None
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        state = dict(state)
        core = _core.World if state.get("continuing") is None else _core.ContinuingWorld
        state["_core"] = core.from_state_json(state["_core"])
        self.__dict__.update(state)


def _continuing_arg(
    continuing: bool | ContinuingConfig | Mapping[str, object],
) -> ContinuingConfig | None:
    if continuing is False:
        return None
    if continuing is True:
        return ContinuingConfig()
    if isinstance(continuing, ContinuingConfig):
        return continuing
    if isinstance(continuing, Mapping):
        return ContinuingConfig.model_validate(dict(continuing))
    raise ValueError(
        f"continuing = {continuing!r}: expected True/False, a ContinuingConfig or a dict of its "
        "fields"
    )


def register_envs() -> None:
    """Registers `ENV_IDS` (idempotent): `onlineq/RobotNav-v0`, `onlineq/CircleWorld-v0` with
    ``max_episode_steps`` their world's `max_steps`, and `onlineq/RobotNavContinuing-v0`."""
    registry = gym.envs.registration.registry
    for env_id, kwargs in ENV_IDS.items():
        if env_id in registry:
            continue
        world = kwargs.get("world", "paper")
        episodic = not kwargs.get("continuing", False)
        gym.register(
            id=env_id,
            entry_point="onlineq.env:RobotNavEnv",
            kwargs=kwargs,
            max_episode_steps=WorldConfig.preset(str(world)).max_steps if episodic else None,
        )
