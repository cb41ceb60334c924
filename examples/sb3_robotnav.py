"""Stable-Baselines3's PPO or DQN on `onlineq/RobotNav-v0`, beside onlineq's own MCQ-L robot.

The robot world is a plain Gymnasium environment (26 coded inputs in [0, 1], 6 actions, the
payoff at the end of each trial, §5.2), so any Gymnasium learner trains on it. This trains one
SB3 model and one on-line MCQ-L robot (η = 2, λ = 0.25: Table 3's) for about the same number of
steps, and tests both greedily on the same new rooms with SB3's `evaluate_policy` (onlineq's
`Agent` has SB3's ``predict``). Needs the optional extra ``pip install 'onlineq[baselines]'``
(stable-baselines3, which brings PyTorch).

    python examples/sb3_robotnav.py                       # PPO, 200,000 steps
    python examples/sb3_robotnav.py --algo dqn --steps 100000
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

import gymnasium as gym

import onlineq
from onlineq.experiments.beyond.dqn_baseline import sb3_missing

ALGOS = ("ppo", "dqn")


def make_model(algo: str, env: gym.Env, seed: int, steps: int) -> Any:
    """An SB3 model with its default MLP policy; small rollouts when `steps` is small."""
    from stable_baselines3 import DQN, PPO

    if algo == "ppo":
        n_steps = min(2048, max(32, steps // 4))
        return PPO("MlpPolicy", env, n_steps=n_steps, batch_size=min(64, n_steps), seed=seed)
    return DQN(
        "MlpPolicy",
        env,
        learning_starts=min(1000, steps // 4),
        buffer_size=min(100_000, max(1000, steps)),
        exploration_fraction=0.3,
        seed=seed,
    )


def greedy_payoff(model: Any, episodes: int, seed: int) -> float:
    """Mean payoff of `model` (SB3's or an onlineq `Agent`) over `episodes` new rooms, greedy,
    by SB3's `evaluate_policy` (the same rooms for every model with the same `seed`)."""
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    venv = DummyVecEnv([lambda: Monitor(gym.make("onlineq/RobotNav-v0"))])
    venv.seed(seed)
    mean, _ = evaluate_policy(model, venv, n_eval_episodes=episodes, deterministic=True)
    return float(mean)


def run(algo: str, steps: int, episodes: int = 100, seed: int = 0) -> dict[str, float]:
    """Trains the SB3 model for `steps` env steps and MCQ-L for as many (whole trials), then
    tests both: their mean greedy payoff."""
    env = gym.make("onlineq/RobotNav-v0")
    model = make_model(algo, env, seed, steps)
    model.learn(total_timesteps=steps)
    # MCQ-L learns in whole trials; ~60 steps each early on (they shorten as it learns)
    trials = max(10, steps // 60)
    res = onlineq.train(onlineq.TrainConfig(eta=2.0, lam=0.25, trials=trials, seed=seed))
    return {
        algo: greedy_payoff(model, episodes, seed + 1),
        "mcql": greedy_payoff(res.agent, episodes, seed + 1),
        "mcql_steps": float(res.steps.sum()),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--algo", choices=ALGOS, default="ppo")
    p.add_argument("--steps", type=int, default=200_000, help="environment steps of training")
    p.add_argument("--episodes", type=int, default=100, help="test rooms")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    missing = sb3_missing()  # the reason, in one line, if Stable-Baselines3 cannot be imported
    if missing is not None:
        print(f"sb3_robotnav.py: {missing}", file=sys.stderr)
        return 2
    r = run(args.algo, args.steps, args.episodes, args.seed)
    print(
        f"{args.algo.upper()} after {args.steps:,} steps: mean greedy payoff {r[args.algo]:.3f} "
        f"on {args.episodes} new rooms; on-line MCQ-L after {r['mcql_steps']:,.0f} steps: "
        f"{r['mcql']:.3f}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
