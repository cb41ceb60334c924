"""onlineq.train / evaluate / trajectory: logs consistent, determinism, errors, callbacks."""

from __future__ import annotations

import numpy as np
import pytest

import onlineq


def test_train_log_is_consistent(tiny_train):
    cfg = tiny_train()
    res = onlineq.train(cfg)
    assert res.trials == 30
    assert set(np.unique(res.outcome)) <= {1, 2, 3}
    assert np.all((res.steps >= 1) & (res.steps <= 40))
    # on-line: one update per action (t = 1..n-1 plus the terminal one)
    np.testing.assert_array_equal(res.updates, res.steps)
    assert res.total_updates == int(res.steps.sum())
    assert res.agent.updates == res.total_updates
    np.testing.assert_allclose(res.temperature, [cfg.temperature(k) for k in range(30)])
    # payoffs are in their defined sets
    goal = res.outcome == 1
    assert np.all(res.payoff[goal] == 1.0)
    crash = res.outcome == 2
    assert np.all((res.payoff[crash] > 0) & (res.payoff[crash] <= 0.5))
    timeout = res.outcome == 3
    assert np.all((res.payoff[timeout] > 0.3) & (res.payoff[timeout] <= 0.8))
    assert np.all(res.steps[timeout] == 40)


def test_same_seed_same_bits_and_different_seed_differs(tiny_train):
    a = onlineq.train(tiny_train())
    b = onlineq.train(tiny_train())
    c = onlineq.train(tiny_train(seed=4))
    for k in ("payoff", "outcome", "steps", "updates"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
    for k, w in a.weights.items():
        np.testing.assert_array_equal(w, b.weights[k])
    assert not np.array_equal(a.weights["w_hidden"], c.weights["w_hidden"])


def test_replay_counts_one_update_per_pair(tiny_train):
    res = onlineq.train(tiny_train(mode="replay", rule="qlambda"))
    np.testing.assert_array_equal(res.updates, res.steps)


def test_progress_callback_and_interrupt(tiny_train):
    calls = []
    onlineq.train(tiny_train(), progress=lambda d, t: calls.append((d, t)), every=10)
    assert calls[:3] == [(10, 30), (20, 30), (30, 30)]

    class StopError(Exception):
        pass

    def boom(done, total):
        raise StopError

    with pytest.raises(StopError):
        onlineq.train(tiny_train(), progress=boom, every=5)


def test_training_improves_on_a_short_budget():
    """A learning check, not a timing one: 3000 trials of on-line mcql beat the first 300."""
    cfg = onlineq.TrainConfig(
        rule="mcql", mode="online", eta=2.0, lam=0.25, trials=3000, t_trials=1500, seed=1
    )
    res = onlineq.train(cfg)
    assert res.payoff[-500:].mean() > res.payoff[:300].mean() + 0.1


def test_evaluate_counts_add_up_and_do_not_learn(tiny_train):
    res = onlineq.train(tiny_train())
    before = res.agent.weights
    ev = onlineq.evaluate(res.agent, rooms=50, max_steps=30, temperature=0.0)
    assert ev.goal + ev.crash + ev.timeout == 50
    assert ev.mean_payoff == pytest.approx(float(ev.payoff.mean()))
    assert np.all(ev.steps <= 30)
    for k, w in res.agent.weights.items():
        np.testing.assert_array_equal(w, before[k])
    ev2 = onlineq.evaluate(res.agent, rooms=50, max_steps=30, temperature=0.0)
    np.testing.assert_array_equal(ev.payoff, ev2.payoff)
    circ = onlineq.evaluate(res.agent, rooms=5, world="circle", max_steps=30)
    assert circ.rooms == 5


def test_trajectory_follows_the_world(tiny_train):
    res = onlineq.train(tiny_train())
    tr = onlineq.trajectory(res.agent, world="circle", index=2, max_steps=60)
    poses = tr["poses"]
    assert poses.shape[1] == 3 and 2 <= len(poses) <= 61
    assert tr["room"]["size"] == 25.0
    assert all(ob["kind"] == "circle" for ob in tr["room"]["obstacles"])
    start = tr["room"]["start"]
    np.testing.assert_allclose(poses[0], [start["x"], start["y"], start["heading"]])
    steps = np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=1)
    assert np.all(steps <= 0.25 + 1e-12)


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"eta": 0.0}, "eta"),
        ({"lam": 1.5}, "lam"),
        ({"gamma": -0.1}, "gamma"),
        ({"trials": -5}, "trials"),
        ({"rule": "sarsa"}, "rule"),
        ({"mode": "offline"}, "mode"),
        ({"lamda": 0.5}, "lamda"),
        ({"eta": "fast"}, "eta"),
    ],
)
def test_bad_config_is_rejected_with_the_field_named(kw, field):
    with pytest.raises(ValueError, match=field):
        onlineq.TrainConfig(**kw)


def test_rust_validates_too():
    """The core re-validates what crosses the boundary (defence in depth)."""
    from onlineq import _core

    with pytest.raises(ValueError, match="eta"):
        _core.train('{"eta": -1.0, "trials": 1}')
    with pytest.raises(ValueError, match="unknown field"):
        _core.train('{"etaa": 1.0, "trials": 1}')


def test_python_defaults_match_the_core():
    import json

    from onlineq import _core

    assert json.loads(_core.default_world_config()) == onlineq.WorldConfig().model_dump(mode="json")


def test_rust_panic_is_a_python_exception():
    from onlineq import _core

    with pytest.raises(onlineq.InternalError, match="boom"):
        _core._panic("boom")
    # the interpreter is still alive and the extension still works
    assert onlineq.train(onlineq.TrainConfig(trials=2, world={"max_steps": 5})).trials == 2


def test_epsilon_exploration_follows_its_schedule(tiny_train):
    cfg = tiny_train(exploration="epsilon", epsilon_start=0.5, epsilon_end=0.05, epsilon_trials=20)
    res = onlineq.train(cfg)
    # the log's exploration column holds ε under ε-greedy exploration
    np.testing.assert_allclose(res.temperature, [cfg.epsilon(k) for k in range(30)])
    assert res.temperature[0] == 0.5 and res.temperature[-1] == 0.05
    assert cfg.exploration_value(3) == cfg.epsilon(3) != cfg.temperature(3)
    # and it is not the Boltzmann run of the same seed
    boltz = onlineq.train(tiny_train())
    assert not np.array_equal(res.steps, boltz.steps)


@pytest.mark.parametrize(
    "kw",
    [
        {"rule": "expected"},
        {"rule": "expected", "mode": "replay", "momentum": 0.5, "replay_targets": "frozen"},
        {"rule": "standard", "step_size": "obgd", "kappa": 1.5, "exploration": "epsilon"},
        {"rule": "qlambda", "prev_q": "updated", "bootstrap_timeout": True},
        {"architecture": "linear", "output": "linear", "bias": False, "init_range": 0.0},
    ],
)
def test_training_runs_with_the_options_beyond_the_paper(tiny_train, kw):
    a = onlineq.train(tiny_train(**kw))
    b = onlineq.train(tiny_train(**kw))
    np.testing.assert_array_equal(res_bits(a), res_bits(b))
    np.testing.assert_array_equal(a.updates, a.steps)
    assert all(np.all(np.isfinite(w)) for w in a.weights.values())
    assert a.agent.config == {
        **a.agent.config,
        **{k: v for k, v in kw.items() if k in a.agent.config},
    }
    default = onlineq.train(tiny_train())
    assert not np.array_equal(res_bits(a), res_bits(default)), "the option changed nothing"


def res_bits(res):
    return np.concatenate([res.payoff, *(w.ravel() for w in res.weights.values())])


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"exploration": "softmax"}, "exploration"),
        ({"epsilon_start": 1.5}, "epsilon_start"),
        ({"epsilon_end": -0.1}, "epsilon_end"),
        ({"epsilon_trials": -1}, "epsilon_trials"),
        ({"kappa": 0.0}, "kappa"),
        ({"momentum": 1.0, "mode": "replay"}, "momentum"),
        ({"output": "relu"}, "output"),
        ({"bias": "no"}, "bias"),
    ],
)
def test_bad_option_values_are_rejected_with_the_field_named(kw, field):
    with pytest.raises(ValueError, match=field):
        onlineq.TrainConfig(**kw)


def test_option_names_are_normalised():
    cfg = onlineq.TrainConfig(rule="Expected", exploration="EPSILON", step_size="OBGD")
    assert (cfg.rule, cfg.exploration, cfg.step_size) == ("expected", "epsilon", "obgd")


def test_rust_validates_the_options_too():
    from onlineq import _core

    for text, field in [
        ('{"epsilon_start": 2.0, "trials": 1}', "epsilon_start"),
        ('{"momentum": 0.5, "trials": 1}', "agent.momentum"),
        ('{"step_size": "obgd", "rule": "qlambda", "trials": 1}', "agent.step_size"),
        ('{"kappa": -1.0, "trials": 1}', "agent.kappa"),
        ('{"mode": "replay", "prev_q": "updated", "trials": 1}', "agent.prev_q"),
    ]:
        with pytest.raises(ValueError, match=field):
            _core.train(text)


def test_python_learner_defaults_match_the_core():
    """The option defaults of TrainConfig and Agent are the core's AgentConfig defaults."""
    import json

    from onlineq import _core

    core = json.loads(_core.Agent("{}", 0).config_json())
    train = onlineq.TrainConfig().model_dump()
    agent = onlineq.Agent().config
    for field in ("output", "bias", "momentum", "step_size", "kappa", "prev_q", "replay_targets"):
        assert train[field] == core[field] == agent[field], field
    for field in ("rule", "mode", "architecture", "eta", "lam", "gamma", "n_hidden", "init_range"):
        assert train[field] == core[field], field
