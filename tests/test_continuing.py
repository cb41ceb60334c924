"""The continuing world (§7, issue 12): the Rust event logic against the NumPy reference on long
fixed action streams, `onlineq.continuing.train` / `evaluate` on tiny budgets (counts that add
up, same seed same bits), and bad input."""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

import onlineq
from onlineq import _core, continuing
from onlineq.reference import continuing as ref
from onlineq.reference import world as ref_world


def _action(step: int) -> int:
    """A fixed action stream: mostly forward, some turns and stays."""
    h = hashlib.sha256(str(step).encode()).digest()[0]
    return 1 if h < 140 else h % 6


RULES = {
    "default": {},
    "same-room": {"relocation": "same_room", "goals_per_room": 3},
    "one-goal-pays-timeouts": {"goals_per_room": 1, "timeout_payoff": True},
}
WORLDS = {
    "paper-wide-goal": onlineq.WorldConfig(max_steps=40, goal_radius=1.2),
    "point": onlineq.WorldConfig(robot_radius=0.0, max_steps=30, goal_radius=0.8),
    "open": onlineq.WorldConfig(
        max_steps=25,
        goal_radius=1.0,
        min_start_goal=1.0,
        obstacles={"kind": "circles", "count_min": 0, "count_max": 3},
        start_clearance=0.3,
    ),
}


@pytest.mark.parametrize("rules", list(RULES))
@pytest.mark.parametrize("world", list(WORLDS))
def test_events_match_the_reference_continuing_world(world, rules):
    w = WORLDS[world]
    core = _core.ContinuingWorld(w.to_core_json(), json.dumps(RULES[rules]), 9)
    oracle = ref.ContinuingWorld(ref_world.make_config(w.model_dump(mode="json")), RULES[rules], 9)
    events = np.zeros(4, dtype=int)
    for step in range(2500):
        a = _action(step)
        ev, pay, new_room = core.step(a)
        ev_r, pay_r, new_room_r = oracle.step(a)
        assert (ev, new_room, core.room_index) == (ev_r, new_room_r, oracle.room_index), step
        assert pay == pytest.approx(pay_r, abs=1e-12), step
        p = oracle.world.pose
        np.testing.assert_allclose(core.pose, (p.x, p.y, p.heading), rtol=0, atol=1e-9)
        assert json.loads(core.room_json())["goal"] == pytest.approx(oracle.room["goal"])
        events[ev] += 1
    assert events[1] > 0 and events[2] > 0, f"goals and crashes exercised: {events}"
    if world == "paper-wide-goal":
        assert events[3] > 0, "time-outs exercised"


TINY = onlineq.TrainConfig(seed=4)


def test_training_counts_add_up_and_traces_never_reset():
    res = continuing.train(TINY, steps=2500, window=1000)
    np.testing.assert_array_equal(res.window_steps, [1000, 1000, 500])
    assert res.steps == 2500 and res.total_updates == 2500
    assert res.agent is not None and res.agent.in_trial, "begin once, never end"
    assert res.completed and res.diverged_at is None
    np.testing.assert_allclose(res.goals_per_1000, res.goals / [1.0, 1.0, 0.5])
    assert int(res.goals.sum() + res.crashes.sum() + res.timeouts.sum()) > 10
    # T falls over the same fraction of the run as the episodic schedule: 0.4 of 2500 steps.
    np.testing.assert_allclose(res.temperature, [0.05, 0.05 - 0.04 * 1000 / 1000, 0.01])


def test_same_seed_same_bits_and_frozen_evaluation():
    a = continuing.train(TINY, steps=2000, window=500)
    b = continuing.train(TINY, steps=2000, window=500)
    for field in ("goals", "crashes", "timeouts", "rooms", "payoff", "updates"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))
    for k, v in a.agent.weights.items():
        np.testing.assert_array_equal(v, b.agent.weights[k])
    c = continuing.train(TINY.model_copy(update={"seed": 5}), steps=2000, window=500)
    assert not np.array_equal(a.payoff, c.payoff)
    episodic = onlineq.train(onlineq.TrainConfig(trials=50, seed=4)).agent
    e1 = continuing.evaluate(episodic, steps=3000, seed=4, temperature=0.01)
    e2 = continuing.evaluate(episodic, steps=3000, seed=4, temperature=0.01)
    np.testing.assert_array_equal(e1.payoff, e2.payoff)
    assert e1.total_updates == 0 and e1.agent is None
    assert e1.steps == 3000 and len(e1.goals) == 3


def test_progress_is_called_and_can_stop_the_run():
    seen = []

    def progress(done, total):
        seen.append((done, total))
        if done >= 1000:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        continuing.train(TINY, steps=5000, every=500, progress=progress)
    assert seen == [(500, 5000), (1000, 5000)]


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: continuing.train({"mode": "replay"}, steps=10), "mode"),
        (lambda: continuing.train(TINY, steps=0), "steps"),
        (lambda: continuing.train(TINY, steps=10, window=0), "window"),
        (lambda: continuing.train(TINY, steps=10, t_steps=-1), "t_steps"),
        (lambda: continuing.train(TINY, steps=10, continuing={"goals_per_room": 0}), "goals"),
        (lambda: continuing.train(TINY, steps=10, continuing={"relocation": "x"}), "relocation"),
        (lambda: continuing.train(TINY, steps=10, continuing={"goal": 1}), "goal"),
        (lambda: continuing.evaluate(onlineq.Agent(), steps=10, temperature=-1), "temperature"),
        (lambda: continuing.evaluate(onlineq.Agent(), steps=10, world="x"), "'paper', 'v0.1'"),
        (lambda: continuing.evaluate(onlineq.Agent(), steps=True), "steps"),
    ],
)
def test_bad_input_names_the_field(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_core_refuses_bad_rules_itself():
    w = onlineq.WorldConfig().to_core_json()
    with pytest.raises(ValueError, match=r"continuing\.goals_per_room"):
        _core.ContinuingWorld(w, '{"goals_per_room": 0}', 0)
    run = json.dumps({"steps": 10, "window": 5, "t_steps": 0, "continuing": {}})
    with pytest.raises(ValueError, match="mode"):
        _core.train_continuing(onlineq.TrainConfig(mode="replay").to_core_json(), run)
