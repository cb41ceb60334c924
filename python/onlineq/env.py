"""Gymnasium environments: the robot world of §5 (`onlineq/RobotNav-v0`), the circle world of
Fig. 7 (`onlineq/CircleWorld-v0`) and the continuing world of §7 (`onlineq/RobotNavContinuing-v0`,
or `continuing=True`)."""

from __future__ import annotations

import json
import math
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _core
from .config import WorldConfig, world_from
from .continuing import EVENTS, ContinuingConfig

__all__ = ["RobotNavEnv", "register_envs"]

_OUTCOME = {0: "running", 1: "goal", 2: "crash", 3: "timeout"}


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
    `truncated` on timeout after `max_steps` (200) actions. `info["outcome"]` names which.

    ## The continuing world (`continuing=True`, §7)
    No episode ends (`terminated` and `truncated` are always False): at a goal the robot is paid
    the goal payoff, a new goal is placed and it carries on; at a crash it is paid the crash
    payoff and put back at a free pose; after `max_steps` steps without either (a time-out) it is
    put back too, paid 0. `info["event"]` is "none", "goal", "crash" or "timeout";
    `info["room_index"]` the room of the stream "continuing-rooms". `reset(seed=s)` restarts the
    stream of `s`; `reset()` moves on to the next room. `continuing` may also be a
    `ContinuingConfig` or a dict of its fields (`goals_per_room`, `relocation`,
    `timeout_payoff`).

    ## Arguments
    `gym.make("onlineq/RobotNav-v0", observation="coded", render_mode=None, world=None,
    max_steps=None, continuing=False)`; `world` is a `WorldConfig`, a dict of its fields, or a
    named world ("paper", "v0.1", "circle", "circle-v0.1"; see `onlineq.config.WORLD_PRESETS`).

    ## Version History
    * v0: initial version.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["human", "rgb_array"], "render_fps": 10}

    def __init__(
        self,
        observation: str = "coded",
        render_mode: str | None = None,
        world: WorldConfig | dict[str, Any] | str | None = None,
        max_steps: int | None = None,
        continuing: bool | ContinuingConfig | dict[str, Any] = False,
    ) -> None:
        if observation not in ("coded", "raw"):
            raise ValueError(f"observation = {observation!r}: expected 'coded' or 'raw'")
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
        """Draws the next room; `seed` restarts the room sequence (room 0 of that seed)."""
        super().reset(seed=seed)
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
        if not self.action_space.contains(action):
            raise ValueError(f"action = {action!r}: must be an integer in 0..6")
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
        from .plots import draw_room, ray_endpoints, render_rgb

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
    def room(self) -> dict[str, Any]:
        """The current room: size, goal, start, obstacles (polygon vertices or circles)."""
        room: dict[str, Any] = json.loads(self._core.room_json())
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
        return {"outcome": _OUTCOME[outcome], "steps": self._core.steps}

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
    continuing: bool | ContinuingConfig | dict[str, Any],
) -> ContinuingConfig | None:
    if continuing is False:
        return None
    if continuing is True:
        return ContinuingConfig()
    if isinstance(continuing, ContinuingConfig):
        return continuing
    if isinstance(continuing, dict):
        return ContinuingConfig.model_validate(continuing)
    raise ValueError(
        f"continuing = {continuing!r}: expected True/False, a ContinuingConfig or a dict of its "
        "fields"
    )


def register_envs() -> None:
    """Registers `onlineq/RobotNav-v0`, `onlineq/CircleWorld-v0` and
    `onlineq/RobotNavContinuing-v0` (idempotent)."""
    registry = gym.envs.registration.registry
    if "onlineq/RobotNav-v0" not in registry:
        gym.register(id="onlineq/RobotNav-v0", entry_point="onlineq.env:RobotNavEnv")
    if "onlineq/CircleWorld-v0" not in registry:
        gym.register(
            id="onlineq/CircleWorld-v0",
            entry_point="onlineq.env:RobotNavEnv",
            kwargs={"world": "circle"},
        )
    if "onlineq/RobotNavContinuing-v0" not in registry:
        gym.register(
            id="onlineq/RobotNavContinuing-v0",
            entry_point="onlineq.env:RobotNavEnv",
            kwargs={"continuing": True},
        )
