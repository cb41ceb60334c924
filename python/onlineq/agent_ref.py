"""An agent given by value or by path, and the world it is tested in.

`onlineq.evaluate`, `onlineq.trajectory` and `onlineq.anatomy` take an `Agent` or the path of an
agent file (`as_agent`), and test it in the world given, else in the agent's own (`Agent.world`:
the world it was trained in, from a training result or an agent file's run record), else in the
paper's (`tested_world`). Issue 32: an agent trained in the circle world was tested in the paper's.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from .agent import Agent
from .config import WorldConfig, world_from

__all__ = ["as_agent", "tested_world"]


def as_agent(agent: Agent | str | os.PathLike[str]) -> Agent:
    """`agent`, or the agent in the file at that path (`Agent.load`; the world it was trained in
    from its run record, or from the ``summary.json`` beside it, as a sweep's run directory and
    an older `onlineq train` write it)."""
    if isinstance(agent, Agent):
        return agent
    if not isinstance(agent, str | os.PathLike):
        raise TypeError(
            f"agent: expected an Agent or the path of an agent file, got {type(agent).__name__}"
        )
    loaded = Agent.load(agent)
    if loaded.world is None:
        loaded._world = _summary_world(Path(agent).with_name("summary.json"))
    return loaded


def _summary_world(path: Path) -> WorldConfig | None:
    """The world of the run config in a run's summary.json, or None (none there, or not valid)."""
    from .safe_read import FileReadError, read_json

    if not path.is_file():
        return None
    try:
        summary = read_json(path, 1 << 20)
    except FileReadError:
        return None
    cfg = summary.get("config") if isinstance(summary, dict) else None
    world = cfg.get("world") if isinstance(cfg, dict) else None
    try:
        return WorldConfig.model_validate(world) if isinstance(world, dict) else None
    except ValueError:
        return None


def tested_world(
    agent: Agent, world: str | WorldConfig | Mapping[str, object] | None, max_steps: int | None
) -> tuple[WorldConfig, str]:
    """(the world to test `agent` in, why): `world` if given, else the agent's own, else the
    paper's; `max_steps` replaces its time-out."""
    if world is not None:
        return world_from(world, max_steps), "given"
    if agent.world is not None:
        return world_from(agent.world, max_steps), "agent"
    return world_from(None, max_steps), "default"
