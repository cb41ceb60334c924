"""onlineq.train / evaluate / trajectory: logs consistent, determinism, errors, callbacks, the
run summary, acting in Gymnasium envs, the deprecated names of 0.x."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import onlineq
from onlineq import Outcome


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


def log_bits(res) -> list[bytes]:
    return [np.asarray(getattr(res, k)).tobytes() for k in LOG]


LOG = ("payoff", "outcome", "steps", "updates", "temperature")


@pytest.mark.parametrize(("every", "k"), [(1, 7), (5, 10), (4, 28)])
def test_a_callback_returning_false_after_k_trials_gives_exactly_k(tiny_train, every, k):
    full = onlineq.train(tiny_train())
    seen = []

    def stop_at_k(batch: onlineq.TrialBatch) -> bool:
        seen.append((batch.start, len(batch)))
        return batch.done < k

    res = onlineq.train(tiny_train(), callback=stop_at_k, every=every)
    assert res.trials == k and not res.completed and res.stopped_by == "callback"
    assert seen[-1][0] + seen[-1][1] == k and all(n == every for _, n in seen)
    # the trials that ran are those of the full run, bit for bit
    assert log_bits(res) == [np.asarray(getattr(full, f))[:k].tobytes() for f in LOG]
    # a run stopped at its last batch stopped nothing
    done = onlineq.train(tiny_train(), callback=lambda b: b.done < 30, every=10)
    assert done.trials == 30 and done.completed and done.stopped_by is None


@pytest.mark.parametrize("exploration", ["boltzmann", "epsilon"])
def test_the_batches_are_the_log_once_each_in_order(tiny_train, exploration):
    cfg = tiny_train(exploration=exploration)
    batches: list[onlineq.TrialBatch] = []
    res = onlineq.train(cfg, callback=batches.append, every=7)  # None goes on
    assert res.completed and res.stopped_by is None
    assert [(b.start, len(b)) for b in batches] == [(0, 7), (7, 7), (14, 7), (21, 7), (28, 2)]
    for field in LOG:
        joined = np.concatenate([getattr(b, field) for b in batches])
        assert joined.dtype == getattr(res, field).dtype
        assert joined.tobytes() == getattr(res, field).tobytes(), field
    np.testing.assert_array_equal(np.concatenate([b.trial for b in batches]), np.arange(30))
    assert {(b.exploration, b.total) for b in batches} == {(exploration, 30)}
    expect = [cfg.exploration_value(k) for k in range(30)]
    np.testing.assert_allclose(np.concatenate([b.temperature for b in batches]), expect)


def test_a_diverged_run_hands_over_its_last_trials_too(tiny_train):
    """Training stops at the diverged trial (not a multiple of `every`): the rest still comes."""
    batches: list[onlineq.TrialBatch] = []
    res = onlineq.train(
        tiny_train(output="linear", eta=1e3, seed=1), callback=batches.append, every=7
    )
    assert res.diverged_at is not None and res.trials == res.diverged_at + 1 < 30
    assert res.trials % 7 != 0 and sum(len(b) for b in batches) == res.trials
    assert batches[-1].done == res.trials
    assert res.completed and res.stopped_by is None  # a diverged run is complete (and kept)


def test_keyboard_interrupt_in_the_callback_returns_the_partial_run(tiny_train):
    def interrupt(batch: onlineq.TrialBatch) -> None:
        if batch.done >= 12:
            raise KeyboardInterrupt

    res = onlineq.train(tiny_train(), callback=interrupt, every=4)
    assert res.trials == 12 and not res.completed and res.stopped_by == "interrupt"
    assert res.agent.updates == res.total_updates
    full = onlineq.train(tiny_train())
    assert res.payoff.tobytes() == full.payoff[:12].tobytes()


def test_other_exceptions_of_the_callback_propagate(tiny_train):
    class StopError(Exception):
        pass

    def boom(batch):
        raise StopError

    with pytest.raises(StopError):
        onlineq.train(tiny_train(), callback=boom, every=5)
    with pytest.raises(ValueError, match="every"):
        onlineq.train(tiny_train(), every=0)


def test_progress_is_deprecated_and_still_called_as_before(tiny_train):
    calls = []
    with pytest.warns(DeprecationWarning, match="progress"):
        res = onlineq.train(tiny_train(), progress=lambda d, t: calls.append((d, t)), every=10)
    assert calls == [(10, 30), (20, 30), (30, 30)] and res.completed
    with pytest.warns(DeprecationWarning), pytest.raises(ValueError, match="callback, progress"):
        onlineq.train(tiny_train(), progress=print, callback=print)


def test_arguments_after_the_first_are_keyword_only_with_a_deprecated_positional_form(
    tiny_train,
):
    import inspect

    for fn in (onlineq.train, onlineq.evaluate, onlineq.trajectory):
        params = list(inspect.signature(fn).parameters.values())
        assert params[0].kind is inspect.Parameter.POSITIONAL_OR_KEYWORD
        assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in params[1:]), fn.__name__
    calls = []
    with pytest.warns(DeprecationWarning) as caught:
        onlineq.train(tiny_train(), lambda d, t: calls.append(d), 15)
    assert calls == [15, 30]
    assert any("progress, every by position" in str(w.message) for w in caught)
    agent = onlineq.Agent()
    with pytest.warns(DeprecationWarning, match="rooms, max_steps by position"):
        ev = onlineq.evaluate(agent, 3, 20)
    assert (ev.rooms, ev.max_steps) == (3, 20)
    with pytest.raises(TypeError, match="multiple values"), pytest.warns(DeprecationWarning):
        onlineq.evaluate(agent, 3, rooms=4)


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
    assert isinstance(tr, onlineq.Trajectory) and isinstance(tr.outcome, Outcome)
    poses = tr.poses
    assert poses.shape[1] == 3 and 2 <= len(poses) <= 61
    circle = onlineq.config.CIRCLE_ROOM_SCALE * onlineq.WorldConfig().room_size
    assert tr.room["size"] == circle == tr.world.room_size
    assert all(ob["kind"] == "circle" for ob in tr.room["obstacles"])
    start = tr.room["start"]
    np.testing.assert_allclose(poses[0], [start["x"], start["y"], start["heading"]])
    steps = np.linalg.norm(np.diff(poses[:, :2], axis=0), axis=1)
    assert np.all(steps <= 0.25 + 1e-12)
    # the same room and outcome as the evaluation's room 2 at the same time-out
    ev = onlineq.evaluate(res.agent, rooms=3, world="circle", max_steps=60)
    assert (tr.outcome, len(poses) - 1) == (ev.outcome[2], ev.steps[2])
    with pytest.warns(DeprecationWarning, match=r"\.outcome"):
        assert tr["outcome"] == tr.outcome
    with pytest.warns(DeprecationWarning), pytest.raises(KeyError):
        tr["path"]


def test_evaluate_and_trajectory_take_epsilon_or_temperature_at_most_one(tiny_train):
    agent = onlineq.train(tiny_train(trials=200)).agent
    greedy = onlineq.evaluate(agent, rooms=30, max_steps=30)
    eps0 = onlineq.evaluate(agent, rooms=30, max_steps=30, epsilon=0.0)
    np.testing.assert_array_equal(greedy.steps, eps0.steps)
    assert (greedy.temperature, greedy.epsilon, eps0.temperature, eps0.epsilon) == (
        0.0,
        None,
        None,
        0.0,
    )
    rand = onlineq.evaluate(agent, rooms=30, max_steps=30, epsilon=1.0)
    assert not np.array_equal(rand.steps, greedy.steps), "epsilon = 1 acts at random"
    np.testing.assert_array_equal(
        rand.steps, onlineq.evaluate(agent, rooms=30, max_steps=30, epsilon=1.0).steps
    )
    t = onlineq.trajectory(agent, index=1, max_steps=30, epsilon=1.0)
    assert len(t.poses) - 1 <= 30
    for kw, field in [
        ({"temperature": 0.1, "epsilon": 0.1}, "temperature, epsilon"),
        ({"epsilon": 1.5}, "epsilon"),
        ({"temperature": -1.0}, "temperature"),
        ({"temperature": float("inf")}, "temperature"),
        ({"seed": -1}, "seed"),
    ]:
        with pytest.raises(ValueError, match=field):
            onlineq.evaluate(agent, rooms=2, **kw)
        with pytest.raises(ValueError, match=field):
            onlineq.trajectory(agent, **kw)


def _gymnasium_loop(agent, env, episodes, seed):
    """Gymnasium's own loop with `predict`: (return, length) per episode."""
    out = []
    for k in range(episodes):
        obs, _ = env.reset(seed=seed if k == 0 else None)
        ret, n, done = 0.0, 0, False
        while not done:
            action, state = agent.predict(obs)
            assert state is None
            obs, r, terminated, truncated, _ = env.step(action)
            ret, n, done = ret + float(r), n + 1, terminated or truncated
        out.append((ret, n))
    return out


def test_evaluate_in_a_gymnasium_env_is_gymnasiums_own_loop(tiny_train):
    agent = onlineq.train(tiny_train(trials=1500, t_trials=1000, eta=2.0, lam=0.25)).agent
    env = gym.make("onlineq/RobotNav-v0", max_steps=40)
    ev = onlineq.evaluate(agent, env=env, episodes=25, seed=8)
    assert ev.rooms == 25 and ev.goal + ev.crash + ev.timeout == 25 and ev.max_steps == 40
    assert ev.goal > 0 and ev.timeout > 0, "a trained robot reaches some goals, not all"
    loop = _gymnasium_loop(agent, env, 25, 8)
    assert list(zip(ev.payoff.tolist(), ev.steps.tolist(), strict=True)) == loop
    # a goal pays 1, a time-out takes 40 steps: the outcomes are the env's
    assert np.all(ev.payoff[ev.outcome == Outcome.GOAL] == 1.0)
    assert np.all(ev.steps[ev.outcome == Outcome.TIMEOUT] == 40)
    with pytest.raises(ValueError, match="episodes"):
        onlineq.evaluate(agent, env=env)
    with pytest.raises(ValueError, match="rooms"):
        onlineq.evaluate(agent, env=env, episodes=2, rooms=2)
    with pytest.raises(ValueError, match="episodes"):
        onlineq.evaluate(agent, episodes=2)


def test_evaluate_in_another_gymnasium_env():
    """CartPole: 4 inputs, 2 actions; every step pays 1, so the return is the length; a cut
    episode is a time-out, one that fell over is not reported (RUNNING)."""
    agent = onlineq.Agent(n_inputs=4, n_actions=2, architecture="linear", output="linear")
    env = gym.make("CartPole-v1", max_episode_steps=30)
    with pytest.warns(UserWarning, match="as they are"):  # no encoder: the values as they are
        ev = onlineq.evaluate(agent, env=env, episodes=6, seed=1, epsilon=0.2)
    np.testing.assert_array_equal(ev.payoff, ev.steps)
    assert set(ev.outcome.tolist()) <= {Outcome.RUNNING, Outcome.TIMEOUT}
    np.testing.assert_array_equal(ev.outcome == Outcome.TIMEOUT, ev.steps == 30)
    assert ev.max_steps == 30 and ev.epsilon == 0.2
    again = onlineq.evaluate(
        agent, env=env, episodes=6, seed=1, epsilon=0.2, encoder=onlineq.tasks.Identity(4)
    )  # given, the same encoder warns of nothing and acts the same
    np.testing.assert_array_equal(ev.steps, again.steps)
    with pytest.raises(ValueError, match="action space: 2 actions"):
        onlineq.evaluate(onlineq.Agent(n_inputs=4), env=env, episodes=1)


def test_the_summary_is_the_stores(tiny_train):
    from onlineq.experiments.sweeps.job import summarise
    from onlineq.experiments.sweeps.spec import RunSpec

    res = onlineq.train(tiny_train(trials=60))
    s = res.summary()
    assert isinstance(s, onlineq.RunSummary)
    spec = RunSpec(run_id="r", replicate=0, seed=3, cell={}, config=res.config)
    stored = summarise(res, spec)
    assert {k: stored[k] for k in s.model_dump()} == s.model_dump()
    # final_payoff is over the final window of the configured trials (12 of 60)
    assert s.final_window == 12
    assert s.final_payoff == pytest.approx(res.payoff[-12:].mean()) == res.mean_payoff(12)
    assert s.goals + s.crashes + s.timeouts == 60
    assert s.goals_final == int(np.sum(res.outcome[-12:] == Outcome.GOAL))
    assert res.mean_payoff(60) == pytest.approx(res.payoff.mean())
    with pytest.warns(DeprecationWarning, match="mean_payoff"):
        assert res.final_payoff(10_000) == res.mean_payoff(10_000)
    with pytest.warns(DeprecationWarning, match="goal_rate"):
        assert s["goal_rate"] == s.goals_final / 12
    with pytest.warns(DeprecationWarning, match="never filled"):
        assert res.extra == {}
    # a stopped run is never stored
    part = onlineq.train(tiny_train(trials=60), callback=lambda b: False, every=10)
    with pytest.raises(RuntimeError, match="not stored"):
        summarise(part, spec)


def test_outcome_is_the_cores_one_table(tiny_train):
    from onlineq import _core

    assert {o.label: o.value for o in Outcome} == dict(_core.OUTCOMES)
    assert [o.name for o in Outcome] == ["RUNNING", "GOAL", "CRASH", "TIMEOUT"]
    # the NumPy oracle (which never imports the core) names the same codes
    from onlineq import reference

    assert tuple(o.label for o in Outcome) == reference.OUTCOMES
    # the core's codes in a world: a robot turning in place times out
    w = _core.World(onlineq.WorldConfig(max_steps=2).to_core_json(), 0)
    assert w.step(3) == (Outcome.RUNNING, 0.0)
    assert w.step(3)[0] == Outcome.TIMEOUT
    res = onlineq.train(tiny_train())
    assert set(np.unique(res.outcome)) <= {Outcome.GOAL, Outcome.CRASH, Outcome.TIMEOUT}
    with pytest.warns(DeprecationWarning, match="Outcome.GOAL"):
        assert Outcome.GOAL == "goal"
    with pytest.warns(DeprecationWarning, match="onlineq.Outcome"):
        from onlineq.training import OUTCOMES
    assert OUTCOMES == {0: "running", 1: "goal", 2: "crash", 3: "timeout"}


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
    for field in (
        "output",
        "bias",
        "momentum",
        "step_size",
        "kappa",
        "prev_q",
        "replay_targets",
        "replay_updates",
        "replay_passes",
    ):
        assert train[field] == core[field] == agent[field], field
    for field in ("rule", "mode", "architecture", "eta", "lam", "gamma", "n_hidden", "init_range"):
        assert train[field] == core[field], field
