"""SARSA (MCQ-L) and Q-learning (standard) as tables on Gymnasium's CliffWalking-v1.

Sutton & Barto (2018), Example 6.6: on the 4 × 12 grid, every step costs −1 and stepping into
the cliff −100 (and back to the start). Under ε-greedy exploration (ε = 0.1) SARSA learns the
safe path along the top and Q-learning the optimal path along the cliff edge, which, exploring,
it falls off more often: SARSA's return per episode is the higher one on-line.

Here the agents are onlineq's connectionist learners made tabular: one-hot inputs (48 states), a
linear network with no bias and a linear output unit, all weights 0 at the start, λ = 0, η = 0.5,
γ = 1, ε = 0.1 (drawn from the agent's exploration stream).

    python examples/cliff_walking.py                     # one seed, both rules
    python examples/cliff_walking.py --seeds 30          # the measurement: mean return per
                                                         # episode over episodes 100-500,
                                                         # 95% t-interval over seeds
"""

from __future__ import annotations

import argparse
from typing import Any

import gymnasium as gym
import numpy as np

import onlineq
from onlineq.tasks import encoder_for, run_episodes

RULES = {"SARSA (mcql)": "mcql", "Q-learning (standard)": "standard"}


def tabular_agent(rule: str, seed: int, n_states: int, n_actions: int, **kw: Any) -> onlineq.Agent:
    """A lookup table: one-hot inputs into a linear, bias-free net with a linear output."""
    params = {"eta": 0.5, "lam": 0.0, "gamma": 1.0, **kw}
    return onlineq.Agent(
        rule=rule,
        n_inputs=n_states,
        n_actions=n_actions,
        architecture="linear",
        output="linear",
        bias=False,
        init_range=0.0,
        seed=seed,
        **params,
    )


def returns(rule: str, seed: int, episodes: int, epsilon: float = 0.1) -> np.ndarray:
    """Per-episode returns of one tabular agent on CliffWalking-v1."""
    env = gym.make("CliffWalking-v1")
    enc = encoder_for(env.observation_space)
    agent = tabular_agent(rule, seed, enc.size, int(env.action_space.n))
    log = run_episodes(env, agent, episodes, epsilon=epsilon, encoder=enc, seed=seed)
    env.close()
    return log.returns


def measure(seeds: int, episodes: int = 500, first: int = 100) -> dict[str, dict[str, float]]:
    """Mean return per episode over episodes `first`..`episodes` (1-based, inclusive), per seed,
    then the mean over seeds with a 95% t-interval (scipy.stats)."""
    from scipy import stats

    out = {}
    for name, rule in RULES.items():
        per_seed = np.array([returns(rule, s, episodes)[first - 1 :].mean() for s in range(seeds)])
        lo, hi = stats.t.interval(
            0.95, len(per_seed) - 1, loc=per_seed.mean(), scale=stats.sem(per_seed)
        )
        out[name] = {"mean": float(per_seed.mean()), "lo": float(lo), "hi": float(hi)}
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--episodes", type=int, default=500)
    p.add_argument("--seeds", type=int, default=0, help="measure over this many seeds (0: one run)")
    p.add_argument("--seed", type=int, default=0, help="the seed of the single run")
    args = p.parse_args(argv)
    if args.seeds:
        first = min(100, args.episodes)
        print(
            f"CliffWalking-v1, tabular, eps = 0.1, eta = 0.5, gamma = 1, lambda = 0, "
            f"{args.episodes} episodes, {args.seeds} seeds: mean return per episode over "
            f"episodes {first}-{args.episodes}, 95% t-interval over seeds"
        )
        for name, r in measure(args.seeds, args.episodes, first).items():
            print(f"  {name:22s} {r['mean']:8.2f}   [{r['lo']:.2f}, {r['hi']:.2f}]")
        return 0
    for name, rule in RULES.items():
        r = returns(rule, args.seed, args.episodes)
        tail = r[len(r) // 5 :]
        print(f"{name:22s} mean return, last {len(tail)} episodes: {tail.mean():8.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
