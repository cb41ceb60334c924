"""Expected SARSA(λ) or SARSA(λ) (MCQ-L) with ObGD steps on Gymnasium's CartPole-v1.

The four state variables (cart position and velocity, pole angle and angular velocity) are spread
over sigmoid units as the paper codes its robot's sensors (§5.2): 5, 7, 9 and 9 units with evenly
spaced centres over the usual range of each variable. A linear network with a linear output unit
reads them (Q can exceed 1: a pole kept up earns +1 a step). ObGD (Elsayed, Vasan & Mahmood 2024)
bounds every step, so η = 1 does not diverge; Boltzmann exploration (eq. 15) cools from T = 2 to
0.1 over the first 700 episodes; a time-limit end (500 steps) bootstraps from the last state.

    python examples/cartpole.py                       # 1000 episodes of expected, seed 0
    python examples/cartpole.py --rule mcql --step-size fixed --eta 0.02

Prints the mean return of every 100 episodes (a random policy scores about 22, the time limit
is 500). See docs/algorithms.md for the options.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import onlineq
from onlineq.tasks import encoder_for, linear_schedule, run_episodes

RANGES = [(-2.4, 2.4, 5), (-3.0, 3.0, 7), (-0.2, 0.2, 9), (-3.0, 3.0, 9)]
"""(low, high, units) of the coarse coding of each state variable."""


def coding(space: gym.spaces.Space) -> onlineq.tasks.CoarseCoding:
    """Evenly spaced sigmoid units, each with a scale of half the spacing."""
    centres = [list(np.linspace(lo, hi, n)) for lo, hi, n in RANGES]
    scales = [(hi - lo) / (n - 1) / 2 for lo, hi, n in RANGES]
    enc = encoder_for(space, centres, scales)
    assert isinstance(enc, onlineq.tasks.CoarseCoding)
    return enc


def run(
    episodes: int = 1000,
    seed: int = 0,
    rule: str = "expected",
    step_size: str = "obgd",
    eta: float = 1.0,
    max_steps: int | None = None,
) -> np.ndarray:
    """Per-episode returns of one agent."""
    env = gym.make("CartPole-v1", max_episode_steps=max_steps)
    enc = coding(env.observation_space)
    agent = onlineq.Agent(
        rule=rule,
        n_inputs=enc.size,
        n_actions=2,
        architecture="linear",
        output="linear",
        init_range=0.0,
        eta=eta,
        lam=0.8,
        gamma=0.95,
        step_size=step_size,
        seed=seed,
    )
    cooling = max(1, int(0.7 * episodes))
    log = run_episodes(
        env,
        agent,
        episodes,
        temperature=linear_schedule(2.0, 0.1, cooling),
        encoder=enc,
        bootstrap_timeout=True,
        seed=seed,
    )
    env.close()
    return log.returns


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--rule", default="expected", choices=["expected", "mcql", "standard"])
    p.add_argument("--step-size", default="obgd", choices=["obgd", "fixed"])
    p.add_argument("--eta", type=float, default=1.0)
    p.add_argument("--max-steps", type=int, default=None, help="time limit (default: 500)")
    args = p.parse_args(argv)
    r = run(args.episodes, args.seed, args.rule, args.step_size, args.eta, args.max_steps)
    block = max(1, min(100, len(r)))
    for i in range(0, len(r), block):
        last = min(i + block, len(r))
        print(f"episodes {i + 1:5d}-{last:5d}: mean return {r[i:last].mean():7.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
