"""The step-level Agent API: layout, forcing, errors leave state unchanged, save/load."""

from __future__ import annotations

import numpy as np
import pytest

import onlineq


def obs(seed: int = 0, n: int = 26) -> np.ndarray:
    return np.random.default_rng(seed).uniform(0, 1, n)


def test_weights_layout_and_set_weights_round_trip():
    ag = onlineq.Agent(seed=0)
    w = ag.weights
    assert {k: v.shape for k, v in w.items()} == {
        "w_hidden": (6, 3, 26),
        "b_hidden": (6, 3),
        "w_out": (6, 3),
        "b_out": (6,),
    }
    assert all(np.all(np.abs(v) <= 0.1) for v in w.values())
    w2 = {k: v * 2 for k, v in w.items()}
    ag.set_weights(w2)
    for k in w:
        np.testing.assert_array_equal(ag.weights[k], w2[k])
    shared = onlineq.Agent(architecture="shared", n_hidden=4, seed=1)
    assert shared.weights["w_hidden"].shape == (4, 26)
    assert shared.weights["w_out"].shape == (6, 4)


def test_q_values_are_the_sigmoid_networks():
    ag = onlineq.Agent(seed=3)
    w, x = ag.weights, obs(1)
    h = 1 / (1 + np.exp(-(np.einsum("ahi,i->ah", w["w_hidden"], x) + w["b_hidden"])))
    q = 1 / (1 + np.exp(-(np.sum(w["w_out"] * h, axis=1) + w["b_out"])))
    np.testing.assert_allclose(ag.q_values(x), q, rtol=1e-12)


def test_forced_actions_and_seeded_exploration():
    a1, a2 = onlineq.Agent(seed=5), onlineq.Agent(seed=5)
    assert a1.begin(obs(0), action=4) == 4
    a2.begin(obs(0), action=4)
    seq1 = [a1.step(0.0, obs(k), temperature=1.0) for k in range(1, 30)]
    seq2 = [a2.step(0.0, obs(k), temperature=1.0) for k in range(1, 30)]
    assert seq1 == seq2 and len(set(seq1)) > 1


def snapshot(ag: onlineq.Agent):
    return ag.weights, ag.updates, ag.in_trial, ag._core.rng_json()


def same(s1, s2) -> bool:
    return all(np.array_equal(s1[0][k], s2[0][k]) for k in s1[0]) and s1[1:] == s2[1:]


@pytest.mark.parametrize("mode", ["online", "replay"])
@pytest.mark.parametrize("rule", ["standard", "mcql", "qlambda"])
def test_bad_calls_raise_and_leave_the_agent_unchanged(rule, mode):
    ag = onlineq.Agent(rule=rule, mode=mode, seed=2)
    with pytest.raises(RuntimeError, match="begin"):
        ag.step(0.0, obs(0))
    with pytest.raises(RuntimeError, match="begin"):
        ag.end(1.0)
    ag.begin(obs(0), temperature=0.1)
    ag.step(0.0, obs(1), temperature=0.1)
    before = snapshot(ag)
    bad_obs = obs(2)
    bad_obs[3] = np.nan
    cases = [
        (lambda: ag.step(0.0, obs(2, 25)), "obs"),
        (lambda: ag.step(0.0, bad_obs), "obs"),
        (lambda: ag.step(0.0, obs(2), action=6), "action"),
        (lambda: ag.step(0.0, obs(2), action=-1), "action"),
        (lambda: ag.step(0.0, obs(2), temperature=-1.0), "temperature"),
        (lambda: ag.step(float("nan"), obs(2)), "reward"),
        (lambda: ag.end(float("inf")), "reward"),
        (lambda: ag.q_values(obs(2, 27)), "obs"),
    ]
    for call, field in cases:
        with pytest.raises(ValueError, match=field):
            call()
        assert same(before, snapshot(ag)), field


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"eta": 0.0}, "eta"),
        ({"eta": -1.0}, "eta"),
        ({"lam": 1.01}, "lam"),
        ({"gamma": -0.5}, "gamma"),
        ({"rule": "sarsa"}, "rule"),
        ({"mode": "batch"}, "mode"),
        ({"n_hidden": 0}, "n_hidden"),
        ({"seed": -1}, "seed"),
    ],
)
def test_bad_agent_config(kw, field):
    with pytest.raises(ValueError, match=field):
        onlineq.Agent(**kw)


def test_save_load_round_trip_continues_identically(tmp_path):
    ag = onlineq.Agent(rule="qlambda", seed=9)
    ag.begin(obs(0), temperature=0.5)
    ag.end(0.7)
    path = ag.save(tmp_path / "a.npz")
    back = onlineq.Agent.load(path)
    assert back.config == ag.config
    assert back.updates == ag.updates == 1
    for k in ag.weights:
        np.testing.assert_array_equal(back.weights[k], ag.weights[k])
    s1 = [ag.begin(obs(1), temperature=1.0)] + [ag.step(0, obs(k), 1.0) for k in range(8)]
    s2 = [back.begin(obs(1), temperature=1.0)] + [back.step(0, obs(k), 1.0) for k in range(8)]
    assert s1 == s2


def test_bad_agent_files_are_refused(tmp_path):
    good = onlineq.Agent(seed=1).save(tmp_path / "good.npz")
    data = good.read_bytes()
    (tmp_path / "trunc.npz").write_bytes(data[: len(data) // 2])
    (tmp_path / "text.npz").write_text("hello")
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    other_arch = onlineq.Agent(n_hidden=5, seed=1).save(tmp_path / "h5.npz")
    for name in ("trunc.npz", "text.npz", "other.npz"):
        with pytest.raises(ValueError, match="agent file"):
            onlineq.Agent.load(tmp_path / name)
    # an agent of another architecture loads as itself, and its weights have its own shape
    assert onlineq.Agent.load(other_arch).weights["w_hidden"].shape == (6, 5, 26)
    with pytest.raises(ValueError, match="shape"):
        onlineq.Agent(seed=1).set_weights(onlineq.Agent.load(other_arch).weights)


def test_names_are_case_insensitive():
    a = onlineq.Agent(rule="MCQL", mode="Online", architecture="SEPARATE", seed=1)
    b = onlineq.Agent(rule="mcql", mode="online", architecture="separate", seed=1)
    assert a.config == b.config
    # the same learner: same weights, same draws, same updates
    assert same(snapshot(a), snapshot(b))
    assert a.begin(obs(0), temperature=0.5) == b.begin(obs(0), temperature=0.5)
    assert [a.step(0.1, obs(k), temperature=0.5) for k in range(1, 20)] == [
        b.step(0.1, obs(k), temperature=0.5) for k in range(1, 20)
    ]
    assert same(snapshot(a), snapshot(b))
    # as in TrainConfig, with the same Literal types
    cfg = onlineq.TrainConfig(rule="MCQL", mode="Online")
    assert onlineq.Agent.from_config(cfg).config == onlineq.Agent(rule="mcql", seed=0).config
    c = onlineq.Agent(rule="Expected", output="LINEAR", step_size="ObGD", prev_q="Updated")
    assert (c.config["rule"], c.config["output"], c.config["step_size"]) == (
        "expected",
        "linear",
        "obgd",
    )


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"rule": "sarsa"}, "rule"),
        ({"output": "tanh"}, "output"),
        ({"step_size": "adam"}, "step_size"),
        ({"prev_q": "latest"}, "prev_q"),
        ({"mode": "replay", "replay_targets": "stale"}, "replay_targets"),
        ({"architecture": "deep"}, "architecture"),
        ({"mode": "replay", "momentum": 1.0}, "momentum"),
        ({"mode": "replay", "momentum": -0.1}, "momentum"),
        ({"momentum": 0.5}, "momentum"),  # on-line
        ({"kappa": 0.0}, "kappa"),
        ({"kappa": -1.0}, "kappa"),
        ({"step_size": "obgd", "rule": "qlambda"}, "step_size"),
        ({"step_size": "obgd", "mode": "replay"}, "step_size"),
        ({"replay_targets": "frozen"}, "replay_targets"),  # on-line
        ({"prev_q": "updated", "mode": "replay"}, "prev_q"),
        ({"bias": "yes"}, "bias"),
        ({"init_range": -0.1}, "init_range"),
    ],
)
def test_bad_learner_options_name_the_field(kw, field):
    with pytest.raises(ValueError, match=field):
        onlineq.Agent(**kw)
    # TrainConfig gives the same error for the same field
    if field != "init_range":
        with pytest.raises(ValueError, match=field):
            onlineq.TrainConfig(**kw)


@pytest.mark.parametrize("rule", ["standard", "mcql", "qlambda", "expected"])
def test_bad_policies_raise_and_leave_the_agent_unchanged(rule):
    ag = onlineq.Agent(rule=rule, seed=2)
    ag.begin(obs(0), epsilon=0.2)
    ag.step(0.0, obs(1), temperature=0.1)
    before = snapshot(ag)
    cases = [
        (lambda: ag.step(0.0, obs(2), epsilon=1.5), "epsilon"),
        (lambda: ag.step(0.0, obs(2), epsilon=-0.01), "epsilon"),
        (lambda: ag.step(0.0, obs(2), epsilon=float("nan")), "epsilon"),
        (lambda: ag.step(0.0, obs(2), temperature=0.1, epsilon=0.1), "temperature, epsilon"),
        (lambda: ag.step(0.0, obs(2)), "temperature, epsilon"),  # neither, not forced
        (lambda: ag.begin(obs(2), 0.1, epsilon=0.2), "temperature, epsilon"),
        (lambda: ag.end(0.5, obs(2), epsilon=2.0), "epsilon"),
        (lambda: ag.step(0.0, obs(2), epsilon="0.1"), "epsilon"),
    ]
    if rule == "expected":  # π needs a policy, even for a forced action
        cases.append((lambda: ag.step(0.0, obs(2), action=1), "expected"))
    if rule in ("mcql", "expected"):  # their bootstrap needs the policy
        cases.append((lambda: ag.end(0.5, obs(2)), "bootstrap.temperature"))
    for call, field in cases:
        with pytest.raises(ValueError, match=field):
            call()
        assert same(before, snapshot(ag)), field
    # a forced action needs no policy for the rules that do not use π
    if rule != "expected":
        assert ag.step(0.0, obs(3), action=4) == 4


def test_positional_temperature_calls_still_work():
    a, b = onlineq.Agent(seed=4), onlineq.Agent(seed=4)
    a.begin(obs(0), 0.3)
    b.begin(obs(0), temperature=0.3)
    assert [a.step(0.0, obs(k), 0.3) for k in range(1, 9)] == [
        b.step(0.0, obs(k), temperature=0.3) for k in range(1, 9)
    ]
    a.end(0.5, obs(9), 0.3)
    b.end(0.5, bootstrap_obs=obs(9), temperature=0.3)
    for k, w in a.weights.items():
        np.testing.assert_array_equal(w, b.weights[k])


@pytest.mark.parametrize(
    ("kw", "shapes"),
    [
        ({"architecture": "linear"}, {"w_out": (6, 26), "b_out": (6,)}),
        ({"architecture": "linear", "bias": False}, {"w_out": (6, 26)}),
        ({"bias": False}, {"w_hidden": (6, 3, 26), "w_out": (6, 3)}),
        (
            {"architecture": "shared", "bias": False, "n_hidden": 4},
            {"w_hidden": (4, 26), "w_out": (6, 4)},
        ),
    ],
)
def test_weight_layouts_of_the_other_networks(kw, shapes, tmp_path):
    ag = onlineq.Agent(seed=1, **kw)
    assert {k: v.shape for k, v in ag.weights.items()} == shapes
    doubled = {k: 2 * v for k, v in ag.weights.items()}
    ag.set_weights(doubled)
    for k in shapes:
        np.testing.assert_array_equal(ag.weights[k], doubled[k])
    with pytest.raises(ValueError, match="unknown keys"):
        ag.set_weights({**doubled, "b_extra": np.zeros(6)})
    back = onlineq.Agent.load(ag.save(tmp_path / "a.npz"))
    assert back.config == ag.config


def test_zero_init_range_and_a_linear_output_give_q_zero_then_unbounded_values():
    ag = onlineq.Agent(architecture="linear", output="linear", bias=False, init_range=0.0, eta=1.0)
    x = np.zeros(26)
    x[3] = 1.0
    np.testing.assert_array_equal(ag.q_values(x), np.zeros(6))
    ag.begin(x, action=2)
    ag.end(-5.0)  # a one-hot table entry moves by η (r − Q) = −5: below the sigmoid's range
    assert ag.q_values(x)[2] == -5.0


# --- acting without learning: act, predict, from_config ------------------------------------------


def test_from_config_is_the_learner_of_the_config():
    learner = {"rule": "qlambda", "architecture": "shared", "n_hidden": 4, "eta": 0.5}
    learner |= {"lam": 0.7, "gamma": 0.9, "init_range": 0.3, "seed": 12}
    coding = {"angle_centres_deg": [-90.0, 0.0, 90.0]}
    cfg = onlineq.TrainConfig(**learner, world={"coding": coding})
    ag = onlineq.Agent.from_config(cfg)
    c = ag.config
    assert c["n_inputs"] == cfg.world.n_inputs != 26 and c["n_actions"] == 6
    for field in ("rule", "mode", "architecture", "eta", "lam", "gamma", "n_hidden", "init_range"):
        assert c[field] == getattr(cfg, field), field
    by_hand = onlineq.Agent(**learner, n_inputs=cfg.world.n_inputs)
    assert same(snapshot(ag), snapshot(by_hand))
    # (tests/reliability/test_determinism.py drives it through the env: train's bits exactly)


def test_act_learns_nothing_and_leaves_the_learners_draws_alone():
    ag, twin = onlineq.Agent(seed=7), onlineq.Agent(seed=7)
    ag.begin(obs(0), temperature=0.5)
    twin.begin(obs(0), temperature=0.5)
    before = snapshot(ag)
    acted = [ag.act(obs(k), temperature=2.0) for k in range(50)]
    acted += [ag.act(obs(k), epsilon=0.5) for k in range(50)]
    assert len(set(acted)) > 1, "the draws were random"
    assert same(before, snapshot(ag)), "weights, updates, trial state and exploration stream"
    # learning goes on exactly as in the twin that never acted
    assert [ag.step(0.0, obs(k), temperature=0.5) for k in range(1, 30)] == [
        twin.step(0.0, obs(k), temperature=0.5) for k in range(1, 30)
    ]
    ag.end(1.0)
    twin.end(1.0)
    assert same(snapshot(ag), snapshot(twin))


def test_act_is_greedy_by_default_and_draws_from_its_own_stream():
    ag = onlineq.Agent(seed=2, init_range=2.0)
    x = obs(3)
    q = ag.q_values(x)
    assert ag.act(x) == ag.act(x, 0.0) == ag.act(x, epsilon=0.0) == int(np.argmax(q))
    # Boltzmann draws follow eq. 15
    t = 0.2
    draws = np.array([ag.act(x, temperature=t) for _ in range(4000)])
    p = np.exp((q - q.max()) / t)
    p /= p.sum()
    freq = np.bincount(draws, minlength=6) / len(draws)
    np.testing.assert_allclose(freq, p, atol=0.03)
    # ε-greedy draws: ε/|A| each, plus 1 - ε on the greedy action
    draws = np.array([ag.act(x, epsilon=0.6) for _ in range(4000)])
    expect = np.full(6, 0.1)
    expect[np.argmax(q)] += 0.4
    np.testing.assert_allclose(np.bincount(draws, minlength=6) / 4000, expect, atol=0.03)
    # the stream is the agent's seed's: same seed, same draws; another seed, others
    a, b, c = (onlineq.Agent(seed=s, init_range=2.0) for s in (2, 2, 3))
    seq = [[ag_.act(x, temperature=1.0) for _ in range(40)] for ag_ in (a, b)]
    assert seq[0] == seq[1]
    assert [c.act(obs(3), temperature=1.0) for _ in range(40)] != seq[0]


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"temperature": 0.1, "epsilon": 0.1}, "temperature, epsilon"),
        ({"epsilon": 1.5}, "epsilon"),
        ({"temperature": -0.5}, "temperature"),
        ({"temperature": "hot"}, "temperature"),
    ],
)
def test_act_bad_policies_name_the_field(kw, field):
    ag = onlineq.Agent(seed=1)
    before = ag._core.rng_json()
    with pytest.raises(ValueError, match=field):
        ag.act(obs(0), **kw)
    with pytest.raises(ValueError, match="obs"):
        ag.act(np.zeros(25))
    assert ag._core.rng_json() == before and not ag.in_trial


def test_predict_has_stable_baselines3s_shape():
    ag, twin = onlineq.Agent(seed=4, init_range=1.0), onlineq.Agent(seed=4, init_range=1.0)
    action, state = ag.predict(obs(0))
    assert state is None and action.shape == () and action.dtype == np.int64
    assert int(action) == ag.act(obs(0))
    batch = np.stack([obs(k) for k in range(5)])
    actions, state = ag.predict(batch, state=None, episode_start=np.ones(5, bool))
    assert state is None and actions.shape == (5,)
    assert actions.tolist() == [ag.act(row) for row in batch]
    # deterministic=False draws at T = 0.01 (the end of §5.2's schedule) unless told otherwise
    stoch = [int(ag.predict(obs(k), deterministic=False)[0]) for k in range(30)]
    assert stoch == [twin.act(obs(k), temperature=0.01) for k in range(30)]
    eps = [int(ag.predict(obs(k), deterministic=False, epsilon=0.5)[0]) for k in range(30)]
    assert eps == [twin.act(obs(k), epsilon=0.5) for k in range(30)]
    with pytest.raises(ValueError, match="deterministic=False"):
        ag.predict(obs(0), temperature=0.1)


def test_predict_through_stable_baselines3s_evaluate_policy():
    """SB3's own evaluation loop (a vectorised env, batched observations) runs the agent and
    gets the same episodes as `onlineq.evaluate` in the same env with the same seed."""
    pytest.importorskip(
        "stable_baselines3",
        reason="the optional extra is not installed: pip install 'onlineq[baselines]'",
    )
    import gymnasium as gym
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    agent = onlineq.train(
        onlineq.TrainConfig(
            trials=1500, t_trials=1000, eta=2.0, lam=0.25, seed=3, world={"max_steps": 40}
        )
    ).agent
    venv = DummyVecEnv([lambda: Monitor(gym.make("onlineq/RobotNav-v0", max_steps=40))])
    venv.seed(6)
    rewards, lengths = evaluate_policy(
        agent, venv, n_eval_episodes=8, deterministic=True, return_episode_rewards=True
    )
    ours = onlineq.evaluate(
        agent, env=gym.make("onlineq/RobotNav-v0", max_steps=40), episodes=8, seed=6
    )
    # SB3's Monitor reports each episode's return rounded to 6 decimals (`round(ep_rew, 6)`);
    # the only reward of an episode is its payoff at the end (§5.2), so the sum is the payoff
    assert list(rewards) == [round(p, 6) for p in ours.payoff.tolist()]
    assert list(lengths) == ours.steps.tolist()
