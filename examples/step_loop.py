"""The step-level loop: your own episode loop on `onlineq/RobotNav-v0`, the agent learning on-line.

`onlineq.train` runs whole runs in Rust; this is the same learner driven one step at a time from
Python, as you would in your own environment or with your own logging: ``Agent.begin`` at the
first state (Fig. 1 / Fig. 2 steps 1-6 at t = 0), ``Agent.step`` after every move (step 7, then
steps 3-6), ``Agent.end`` with the final payoff (step 4 with Q = 0 beyond the trial). The
temperature follows the paper's schedule (§5.2: T falls linearly from 0.05 to 0.01), over the
first 40 % of the episodes here.

    python examples/step_loop.py                    # 2,000 rooms, MCQ-L, eta = 1, lambda = 0.5
    python examples/step_loop.py --episodes 200 --rule qlambda

Prints the mean payoff and the outcomes of each tenth of the episodes, then of a greedy test on
100 new rooms (`onlineq.evaluate` through the same env).
"""

from __future__ import annotations

import argparse
from collections import Counter

import gymnasium as gym
import numpy as np

import onlineq


def temperature(episode: int, episodes: int, start: float = 0.05, end: float = 0.01) -> float:
    """T of `episode`: linear from `start` to `end` over the first 40 % of the episodes (§5.2)."""
    span = max(1, int(0.4 * episodes))
    return end + (start - end) * max(0.0, 1.0 - episode / span)


def run(episodes: int, rule: str = "mcql", seed: int = 0) -> dict:
    """Trains one agent for `episodes` rooms (200-step trials, the world's) with the step-level
    API; returns the per-episode payoff, outcome and steps, and the agent."""
    env = gym.make("onlineq/RobotNav-v0")
    agent = onlineq.Agent(rule=rule, mode="online", eta=1.0, lam=0.5, gamma=0.99, seed=seed)
    payoff = np.zeros(episodes)
    outcome: list[onlineq.Outcome] = []
    steps = np.zeros(episodes, dtype=int)
    obs, info = env.reset(seed=seed)
    for k in range(episodes):
        t = temperature(k, episodes)
        a = agent.begin(obs, temperature=t)
        while True:
            obs, r, terminated, truncated, info = env.step(a)
            steps[k] += 1
            if terminated or truncated:
                agent.end(r)
                payoff[k] = r
                outcome.append(info["outcome"])
                break
            a = agent.step(r, obs, temperature=t)
        obs, info = env.reset()
    env.close()
    return {"payoff": payoff, "outcome": outcome, "steps": steps, "agent": agent}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--episodes", type=int, default=2000)
    p.add_argument("--rule", default="mcql", choices=sorted(onlineq.RULES))
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--test-rooms", type=int, default=100)
    args = p.parse_args(argv)
    res = run(args.episodes, args.rule, args.seed)
    block = max(1, args.episodes // 10)
    for lo in range(0, args.episodes, block):
        counts = Counter(o.name.lower() for o in res["outcome"][lo : lo + block])
        mean = res["payoff"][lo : lo + block].mean()
        print(f"episodes {lo:5d}-{lo + block - 1:5d}: mean payoff {mean:.3f}  {dict(counts)}")
    env = gym.make("onlineq/RobotNav-v0")
    ev = onlineq.evaluate(res["agent"], env=env, episodes=args.test_rooms, seed=args.seed + 1)
    print(
        f"greedy test on {args.test_rooms} new rooms: mean payoff {ev.mean_payoff:.3f}, "
        f"goal {ev.goal}, crash {ev.crash}, timeout {ev.timeout}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
