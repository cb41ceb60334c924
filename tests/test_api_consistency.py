"""One consistent API (issue 32): `onlineq.tasks` is there after ``import onlineq``; `evaluate`,
`trajectory` and `anatomy` take an agent or a path and test in the agent's own world."""

from __future__ import annotations

import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest

import onlineq
from onlineq.config import TrainConfig
from onlineq.sizing import UNITS
from onlineq.tasks import DEFAULT_EPISODE_STEPS, CoarseCoding, OneHot, run_episodes, time_limit


def test_onlineq_tasks_is_loaded_by_import_onlineq():
    code = "import onlineq; print(onlineq.tasks.run_episodes.__name__, 'tasks' in onlineq.__all__)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.split() == ["run_episodes", "True"]


def test_anatomy_takes_a_path_and_the_agents_world(tmp_path):
    res = onlineq.train(TrainConfig(world="circle", trials=5, seed=2))
    path = tmp_path / "agent.npz"
    res.agent.save(path, run={"trials": 5, "config": res.config.model_dump(mode="json")})
    by_path = onlineq.anatomy(path, rooms=20)
    assert by_path.world == res.config.world
    same = onlineq.anatomy(res.agent, rooms=20, world="circle")
    np.testing.assert_array_equal(by_path.outcome, same.outcome)
    np.testing.assert_array_equal(by_path.kind, same.kind)
    paper = onlineq.anatomy(path, rooms=20, world="paper")
    assert paper.world == onlineq.world_from("paper")


# --- Agent.for_env ------------------------------------------------------------------------------
class _Counting(gym.Wrapper):
    """Counts the resets and steps of the env it wraps."""

    def __init__(self, env):
        super().__init__(env)
        self.calls = 0

    def reset(self, **kw):
        self.calls += 1
        return super().reset(**kw)

    def step(self, a):
        self.calls += 1
        return super().step(a)


def test_for_env_sizes_a_table_for_discrete_observations():
    env = gym.make("CliffWalking-v1")
    agent = onlineq.Agent.for_env(env, seed=1)
    c = agent.config
    assert (c["n_inputs"], c["n_actions"]) == (48, 4)
    assert (c["architecture"], c["output"], c["bias"]) == ("linear", "linear", False)
    assert isinstance(agent.encoder, OneHot) and agent.encoder.size == 48
    before = onlineq.evaluate(agent, env=env, episodes=1, seed=0).mean_payoff
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the agent's own encoder fits: no warning
        run_episodes(env, agent, 300, epsilon=0.1, seed=0)
    after = onlineq.evaluate(agent, env=env, episodes=1, seed=0).mean_payoff
    assert after > before


def test_for_env_codes_box_observations_without_touching_the_env():
    env = _Counting(gym.make("CartPole-v1"))
    agent = onlineq.Agent.for_env(env, seed=0, rule="expected", lam=0.3)
    assert env.calls == 0  # the ranges were measured in a copy
    enc = agent.encoder
    assert isinstance(enc, CoarseCoding) and enc.size == 4 * UNITS == agent.config["n_inputs"]
    assert (agent.config["rule"], agent.config["lam"]) == ("expected", 0.3)  # options override
    assert agent.config["output"] == "linear" and agent.config["step_size"] == "obgd"
    low, high = env.observation_space.low, env.observation_space.high
    for d, centres in enumerate(enc.centres):  # within the finite bounds (x, angle)
        if np.isfinite(low[d]) and abs(low[d]) < 1e6:
            assert low[d] <= centres[0] < centres[-1] <= high[d]
    # the same seed gives the same coding
    assert onlineq.Agent.for_env(env, seed=0).encoder == onlineq.Agent.for_env(env, seed=0).encoder


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: gym.make("MountainCarContinuous-v0"), "Discrete actions"),
        (lambda: gym.make("CartPole-v1"), "n_inputs: set from the env"),
    ],
)
def test_for_env_refuses_what_it_cannot_size(make, words):
    with pytest.raises(ValueError, match=words):
        onlineq.Agent.for_env(make(), n_inputs=3)


def test_a_hand_sized_default_agent_is_warned_about():
    env = gym.make("CartPole-v1")
    agent = onlineq.Agent(n_inputs=4, n_actions=2, seed=0)
    with pytest.warns(UserWarning, match=r"as they are.*sigmoid.*Agent\.for_env"):
        run_episodes(env, agent, 1, epsilon=0.1, seed=0)


# --- a step bound on tasks without a time limit ---------------------------------------------
def test_an_env_without_a_time_limit_is_cut_at_the_default_bound():
    env = gym.make("CliffWalking-v1")
    assert time_limit(env) is None and time_limit(gym.make("CartPole-v1")) == 500
    agent = onlineq.Agent.for_env(env)  # zero weights: greedy ties walk into the wall forever
    ev = onlineq.evaluate(agent, env=env, episodes=2, seed=0)
    assert ev.max_steps == DEFAULT_EPISODE_STEPS
    assert ev.steps.tolist() == [DEFAULT_EPISODE_STEPS] * 2 and ev.timeout == 2
    log = run_episodes(env, agent, 3, epsilon=0.0, seed=0, episode_steps=40)
    assert log.lengths.max() <= 40 and log.truncated[log.lengths == 40].all()
    with pytest.raises(ValueError, match="episode_steps = 0: must be an integer >= 1"):
        run_episodes(env, agent, 1, epsilon=0.0, episode_steps=0)
