"""onlineq.tasks: the encoders (by hand), the episode driver (against the same begin/step/end
calls written out), its errors, and smoke runs of the examples on tiny budgets."""

from __future__ import annotations

import copy
import doctest
import importlib.util
import math
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.wrappers import TimeLimit

import onlineq
from onlineq import tasks
from onlineq.tasks import CoarseCoding, Identity, OneHot, encoder_for, linear_schedule, run_episodes

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def example(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


class Chain(gym.Env):
    """States 0..4 (Discrete, start 10); action 1 moves right, 0 left; reaching 4 terminates
    with reward 1, every other step −0.1."""

    observation_space = spaces.Discrete(5, start=10)
    action_space = spaces.Discrete(2)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.s = 0
        return 10 + self.s, {}

    def step(self, action):
        self.s = min(4, self.s + 1) if action == 1 else max(0, self.s - 1)
        done = self.s == 4
        return 10 + self.s, (1.0 if done else -0.1), done, False, {}


def tabular(**kw):
    base = {
        "rule": "mcql",
        "n_inputs": 5,
        "n_actions": 2,
        "architecture": "linear",
        "output": "linear",
        "bias": False,
        "init_range": 0.0,
        "eta": 0.5,
        "lam": 0.5,
        "gamma": 0.9,
        "seed": 3,
    }
    return onlineq.Agent(**{**base, **kw})


def test_one_hot_and_identity():
    enc = OneHot(5, start=10)
    np.testing.assert_array_equal(enc(12), [0, 0, 1, 0, 0])
    with pytest.raises(ValueError, match=r"10\.\.14"):
        enc(15)
    ident = Identity(4)
    np.testing.assert_array_equal(ident(np.arange(4, dtype=np.float32)), [0, 1, 2, 3])
    with pytest.raises(ValueError, match="expected 4"):
        ident(np.zeros(3))


def test_coarse_coding_by_hand():
    enc = CoarseCoding([[0.0, 1.0], [2.0]], [0.5, [-0.25]])
    assert enc.size == 3
    f = lambda z: 1 / (1 + math.exp(-z))  # noqa: E731
    got = enc([0.3, 1.5])
    want = [f((0.3 - 0.0) / 0.5), f((0.3 - 1.0) / 0.5), f((1.5 - 2.0) / -0.25)]
    np.testing.assert_allclose(got, want, rtol=1e-15)
    assert np.all((got > 0) & (got < 1))
    for centres, scales, match in [
        ([[0.0]], [1.0, 2.0], "dimensions"),
        ([[0.0, 1.0]], [[1.0]], "one scale per centre"),
        ([[0.0]], [0.0], "non-zero"),
        ([[]], [1.0], "at least one"),
        ([[math.nan]], [1.0], "finite"),
    ]:
        with pytest.raises(ValueError, match=match):
            CoarseCoding(centres, scales)
    with pytest.raises(ValueError, match="expected 2"):
        enc([1.0, 2.0, 3.0])


def test_encoder_for_each_space():
    assert encoder_for(spaces.Discrete(7, start=2)) == OneHot(7, 2)
    assert encoder_for(spaces.Box(-1, 1, (2, 3))) == Identity(6)
    coarse = encoder_for(spaces.Box(-1, 1, (2,)), [[0.0], [0.0, 0.5]], [1.0, 1.0])
    assert isinstance(coarse, CoarseCoding) and coarse.size == 3
    with pytest.raises(ValueError, match="dimensions"):
        encoder_for(spaces.Box(-1, 1, (3,)), [[0.0]], [1.0])
    with pytest.raises(ValueError, match="both"):
        encoder_for(spaces.Box(-1, 1, (1,)), [[0.0]], None)
    with pytest.raises(ValueError, match="one-hot"):
        encoder_for(spaces.Discrete(3), [[0.0]], [1.0])
    with pytest.raises(ValueError, match="only Discrete and Box"):
        encoder_for(spaces.MultiBinary(3))


def test_linear_schedule():
    s = linear_schedule(1.0, 0.2, 4)
    assert [s(k) for k in range(6)] == pytest.approx([1.0, 0.8, 0.6, 0.4, 0.2, 0.2], abs=1e-15)
    assert linear_schedule(0.3, 0.1, 0)(0) == 0.1
    with pytest.raises(ValueError, match="episodes"):
        linear_schedule(1.0, 0.0, -1)


def manual_episodes(env, agent, episodes, epsilon, bootstrap, seed):
    """The begin/step/end calls run_episodes makes, written out."""
    enc = encoder_for(env.observation_space)
    out = []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed if k == 0 else None)
        a = agent.begin(enc(obs), epsilon=epsilon(k))
        ret, n = 0.0, 0
        while True:
            obs, r, term, trunc, _ = env.step(a)
            ret, n = ret + r, n + 1
            if term or trunc:
                # a terminal state wins over a time limit reached on the same step
                if trunc and not term and bootstrap:
                    agent.end(r, enc(obs), epsilon=epsilon(k))
                else:
                    agent.end(r)
                out.append((ret, n, trunc and not term))
                break
            a = agent.step(r, enc(obs), epsilon=epsilon(k))
    return out


@pytest.mark.parametrize("bootstrap", [False, True])
def test_run_episodes_makes_the_calls_of_the_step_api(bootstrap):
    eps = linear_schedule(0.9, 0.1, 10)
    a, b = tabular(), tabular()
    log = run_episodes(
        TimeLimit(Chain(), 6), a, 15, epsilon=eps, bootstrap_timeout=bootstrap, seed=1
    )
    want = manual_episodes(TimeLimit(Chain(), 6), b, 15, eps, bootstrap, 1)
    np.testing.assert_allclose(log.returns, [w[0] for w in want])
    np.testing.assert_array_equal(log.lengths, [w[1] for w in want])
    np.testing.assert_array_equal(log.truncated, [w[2] for w in want])
    assert log.truncated.any() and not log.truncated.all(), "both kinds of end happened"
    for k, w in a.weights.items():
        np.testing.assert_array_equal(w, b.weights[k])
    assert a.updates == b.updates == int(log.lengths.sum())


def test_truncation_bootstraps_only_when_asked():
    runs = {}
    for bootstrap in (False, True):
        agent = tabular(rule="standard")
        run_episodes(TimeLimit(Chain(), 3), agent, 20, epsilon=0.5, bootstrap_timeout=bootstrap)
        runs[bootstrap] = agent.weights["w_out"]
    assert not np.array_equal(runs[False], runs[True])


@pytest.mark.parametrize("bootstrap", [False, True])
def test_max_steps_cuts_the_episode_in_progress_as_a_time_limit_would(bootstrap):
    """`max_steps` = the steps of all episodes together: the episode in progress ends there as
    a truncation (the same calls as a TimeLimit at that step), and no further episode starts."""
    a, b = tabular(rule="standard"), tabular(rule="standard")
    full = run_episodes(Chain(), tabular(rule="standard"), 40, epsilon=0.5)
    ends = np.cumsum(full.lengths)
    m = int(ends[5]) + max(1, int(full.lengths[6]) // 2)  # inside the 7th episode
    assert m < ends[6], "the cut falls inside an episode"
    log = run_episodes(Chain(), a, 40, epsilon=0.5, bootstrap_timeout=bootstrap, max_steps=m)
    assert len(log.lengths) == 7 and int(log.lengths.sum()) == m == a.updates
    assert log.truncated[-1] and not log.truncated[:-1].any()
    np.testing.assert_array_equal(log.lengths[:6], full.lengths[:6])
    # the same agent calls, written with a time limit on the last episode
    head = run_episodes(Chain(), b, 6, epsilon=0.5, bootstrap_timeout=bootstrap)
    last = m - int(head.lengths.sum())
    run_episodes(TimeLimit(Chain(), last), b, 1, epsilon=0.5, bootstrap_timeout=bootstrap)
    for k, w in a.weights.items():
        np.testing.assert_array_equal(w, b.weights[k])
    # a budget met exactly at an episode's end starts no new episode
    c = run_episodes(Chain(), tabular(rule="standard"), 40, epsilon=0.5, max_steps=int(ends[2]))
    np.testing.assert_array_equal(c.lengths, full.lengths[:3])
    assert not c.truncated.any()


def test_run_episodes_learns_the_chain():
    agent = tabular(rule="expected")
    log = run_episodes(Chain(), agent, 200, epsilon=0.1)
    assert log.lengths[-50:].mean() < log.lengths[:10].mean()
    q = agent.q_values(np.eye(5)[3])
    assert q[1] > q[0]  # right is better next to the goal


def test_run_episodes_errors():
    agent = tabular()
    with pytest.raises(ValueError, match="exactly one"):
        run_episodes(Chain(), agent, 1)
    with pytest.raises(ValueError, match="exactly one"):
        run_episodes(Chain(), agent, 1, temperature=0.1, epsilon=0.1)
    with pytest.raises(ValueError, match="episodes"):
        run_episodes(Chain(), agent, -1, epsilon=0.1)
    for bad in (0, -3, True, 2.0):
        with pytest.raises(ValueError, match="max_steps"):
            run_episodes(Chain(), agent, 1, epsilon=0.1, max_steps=bad)
    with pytest.raises(ValueError, match="actions"):
        run_episodes(Chain(), tabular(n_actions=3), 1, epsilon=0.1)
    with pytest.raises(ValueError, match="n_inputs"):
        run_episodes(Chain(), tabular(n_inputs=4), 1, epsilon=0.1)
    before = copy.deepcopy(agent.weights)
    with pytest.raises(ValueError, match="epsilon"):
        run_episodes(Chain(), agent, 1, epsilon=1.5)
    for k, w in agent.weights.items():
        np.testing.assert_array_equal(w, before[k])


def test_the_module_docstring_example_runs():
    assert doctest.testmod(tasks).failed == 0


def test_cliff_walking_example_smoke(capsys):
    cliff = example("cliff_walking")
    assert cliff.main(["--episodes", "5"]) == 0
    assert "SARSA" in capsys.readouterr().out
    m = cliff.measure(seeds=3, episodes=30, first=10)
    for r in m.values():
        assert r["lo"] <= r["mean"] <= r["hi"] and r["mean"] < 0
    # the single run and the measurement use the same per-seed returns
    r0 = cliff.returns("mcql", 0, 30)
    assert r0.shape == (30,) and np.all(r0 <= -13)  # the shortest path takes 13 steps


def test_cartpole_example_smoke(capsys):
    cart = example("cartpole")
    r = cart.run(episodes=4, max_steps=30)
    assert r.shape == (4,) and np.all((r >= 1) & (r <= 30))
    assert cart.main(["--episodes", "3", "--max-steps", "20", "--rule", "mcql"]) == 0
    assert "mean return" in capsys.readouterr().out
