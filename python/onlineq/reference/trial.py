"""One learning trial of a reference agent in a reference world (§5.1: payoff 0 until the end)."""

from __future__ import annotations

from .agent import Agent
from .world import World


def run_trial(agent: Agent, world: World, temperature: float = 0.0) -> tuple[int, float]:
    """Runs `agent` in `world` from its start until the trial ends; returns (outcome, payoff).

    Every step but the last gives payoff 0 (`agent.step`); the last goes to `agent.end`.
    """
    a = agent.begin(world.observe(), temperature=temperature)
    while True:
        outcome, payoff = world.step(a)
        if outcome != 0:
            agent.end(payoff)
            return outcome, payoff
        a = agent.step(0.0, world.observe(), temperature=temperature)
