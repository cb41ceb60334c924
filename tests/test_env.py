"""The Gymnasium environments: checker, determinism, pickling (every registered id, both
seedings), the time limit, seeding, spaces, rendering, geometry."""

from __future__ import annotations

import json
import pickle
import re

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils import seeding
from gymnasium.utils.env_checker import check_env

import onlineq
from onlineq import Outcome, _core
from onlineq.env import ENV_IDS, SEEDINGS

IDS = list(ENV_IDS)
EPISODIC = [i for i in IDS if not ENV_IDS[i].get("continuing")]


def ended(info: dict) -> object:
    """What an info says about the end: the outcome (episodic) or the event (continuing)."""
    return info["outcome"] if "outcome" in info else info["event"]


def rollout(env: gym.Env, seed: int, n: int = 300) -> list:
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    out = [obs.copy()]
    for _ in range(n):
        obs, r, term, trunc, info = env.step(int(rng.integers(6)))
        out.append((obs.copy(), r, term, trunc, ended(info)))
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs.copy())
    return out


def test_every_registered_id_is_tested():
    registered = {k for k in gym.envs.registration.registry if k.startswith("onlineq/")}
    assert (
        registered
        == set(IDS)
        == {
            "onlineq/RobotNav-v0",
            "onlineq/CircleWorld-v0",
            "onlineq/RobotNavContinuing-v0",
        }
    )


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("observation", ["coded", "raw"])
@pytest.mark.parametrize("seeding_", SEEDINGS)
def test_check_env_passes_without_warnings(env_id, observation, seeding_, recwarn):
    env = gym.make(env_id, observation=observation, seeding=seeding_)
    check_env(env.unwrapped, skip_render_check=True)
    assert not [w for w in recwarn if "gymnasium" in str(w.filename).lower()]


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("seeding_", SEEDINGS)
def test_same_seed_same_rollout_and_different_seed_different_room(env_id, seeding_):
    a, b = gym.make(env_id, seeding=seeding_), gym.make(env_id, seeding=seeding_)
    ra, rb = rollout(a, 5), rollout(b, 5)
    assert len(ra) == len(rb)
    for x, y in zip(ra, rb, strict=True):
        if isinstance(x, tuple):
            np.testing.assert_array_equal(x[0], y[0])
            assert x[1:] == y[1:]
        else:
            np.testing.assert_array_equal(x, y)
    a.reset(seed=5)
    room5 = a.unwrapped.room
    a.reset(seed=6)
    assert a.unwrapped.room != room5


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("seeding_", SEEDINGS)
def test_env_pickles_mid_episode(env_id, seeding_):
    env = gym.make(env_id, seeding=seeding_).unwrapped
    env.reset(seed=11)
    for a in (3, 4, 5, 3):  # turns in place: the trial cannot end
        end = ended(env.step(a)[4])
        assert end is Outcome.RUNNING if env.continuing is None else end == "none"
    clone = pickle.loads(pickle.dumps(env))
    assert clone.room == env.room and clone.pose == env.pose
    for a in (1, 3, 1, 1, 5, 1):
        o1 = env.step(a)
        o2 = clone.step(a)
        np.testing.assert_array_equal(o1[0], o2[0])
        assert o1[1:] == o2[1:]
        if o1[2] or o1[3]:
            break
    # and the next rooms too (the np_random generator travels with the env)
    for e in (env, clone):
        e.reset()
    assert clone.room == env.room


@pytest.mark.parametrize("env_id", IDS)
def test_the_time_limit_is_the_worlds_own(env_id):
    """spec.max_episode_steps is the world's max_steps (the continuing world has none), and an
    episode run to the limit ends by the world's time-out, with its payoff."""
    env = gym.make(env_id)
    world = env.unwrapped.world_config
    if env_id not in EPISODIC:
        assert env.spec.max_episode_steps is None
        return
    assert (
        env.spec.max_episode_steps
        == world.max_steps
        == onlineq.WorldConfig.preset(ENV_IDS[env_id].get("world", "paper")).max_steps
    )
    env.reset(seed=1)
    for k in range(world.max_steps):
        _, r, term, trunc, info = env.step(4)  # "nothing": never crashes, never arrives
        assert not term and trunc == (k == world.max_steps - 1)
    assert info["outcome"] is Outcome.TIMEOUT and r > 0.3  # the crash payoff + 0.3


def test_np_random_seeding_draws_each_room_from_np_random():
    """The default: reset(seed=s) seeds self.np_random, and each room is built from a 64-bit
    seed drawn from it (Gymnasium's convention); the named streams are the other option."""
    env = gym.make("onlineq/RobotNav-v0").unwrapped
    assert env.seeding == "np_random"
    cfg = onlineq.WorldConfig().to_core_json()
    env.reset(seed=42)
    gen, _ = seeding.np_random(42)
    for _ in range(3):
        drawn = int(gen.integers(0, 2**64, dtype=np.uint64))
        assert env.room == json.loads(_core.generate_room(cfg, drawn, 0))
        env.reset()
    # not the trainer's stream, which `seeding="streams"` gives
    env.reset(seed=42)
    assert env.room != json.loads(_core.generate_room(cfg, 42, 0))
    # unseeded envs get different rooms (entropy, as Gymnasium's envs)
    a, b = gym.make("onlineq/RobotNav-v0").unwrapped, gym.make("onlineq/RobotNav-v0").unwrapped
    a.reset()
    b.reset()
    assert a.room != b.room
    with pytest.raises(ValueError, match="seeding"):
        gym.make("onlineq/RobotNav-v0", seeding="rooms")


def test_info_outcome_is_the_outcome_enum():
    env = gym.make("onlineq/RobotNav-v0", max_steps=3).unwrapped
    _, info = env.reset(seed=0)
    assert info["outcome"] is Outcome.RUNNING
    for _ in range(3):
        *_, info = env.step(3)
    assert info["outcome"] is Outcome.TIMEOUT and info["outcome"] == 3
    with pytest.warns(DeprecationWarning, match="Outcome.TIMEOUT"):
        assert info["outcome"] == "timeout"


def test_observation_within_box_and_terminal_flags():
    env = gym.make("onlineq/RobotNav-v0", max_steps=25).unwrapped
    rng = np.random.default_rng(0)
    seen = set()
    obs, _ = env.reset(seed=0)
    for _ in range(3000):
        assert env.observation_space.contains(obs)
        obs, r, term, trunc, info = env.step(int(rng.integers(6)))
        out = info["outcome"]
        assert isinstance(out, Outcome)
        if out == Outcome.RUNNING:
            assert r == 0.0 and not term and not trunc
        else:
            seen.add(out)
            assert term == (out in (Outcome.GOAL, Outcome.CRASH))
            assert trunc == (out == Outcome.TIMEOUT)
            obs, _ = env.reset()
    assert {Outcome.CRASH, Outcome.TIMEOUT} <= seen


def test_reset_seed_gives_trainer_room_sequence_with_the_named_streams():
    """seeding="streams": reset(seed=s) then plain resets give rooms 0, 1, 2, ... of the seed's
    "rooms" stream."""
    env = gym.make("onlineq/RobotNav-v0", seeding="streams").unwrapped
    cfg = onlineq.WorldConfig().to_core_json()
    env.reset(seed=42)
    for k in range(3):
        assert env.room == json.loads(_core.generate_room(cfg, 42, k))
        env.reset()


def test_rgb_render_shows_the_room():
    env = gym.make("onlineq/RobotNav-v0", render_mode="rgb_array")
    env.reset(seed=1)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    # grey obstacles, a green goal and a blue robot are all in the picture
    px = frame.reshape(-1, 3).astype(int)
    grey = np.sum((np.abs(px[:, 0] - 115) < 8) & (np.abs(px[:, 1] - 115) < 8))
    green = np.sum((px[:, 1] > px[:, 0] + 40) & (px[:, 1] > px[:, 2] + 40))
    assert grey > 100 and green > 10


def test_bad_action_is_rejected_and_changes_nothing():
    env = gym.make("onlineq/RobotNav-v0").unwrapped
    env.reset(seed=2)
    pose = env.pose
    for bad in (6, -1, 2.5, "1"):
        with pytest.raises(ValueError, match="action"):
            env.step(bad)
    assert env.pose == pose and env._core.steps == 0


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"world": {"robot_radius": 6.0, "room_size": 10.0}}, "robot_radius"),
        ({"world": {"move_distance": -1.0}}, "move_distance"),
        ({"world": {"goal_radius": float("nan")}}, "goal_radius"),
        ({"world": {"robt_radius": 0.1}}, "robt_radius"),
        ({"observation": "pixels"}, "observation"),
    ],
)
def test_bad_world_parameters_get_clear_errors(kwargs, field):
    with pytest.raises(ValueError, match=field):
        gym.make("onlineq/RobotNav-v0", **kwargs)


def test_too_many_obstacles_fail_in_bounded_time():
    dense = {
        "obstacles": {"kind": "polygons", "count_min": 300, "count_max": 300},
        "room_tries": 3,
        "placement_tries": 50,
        "room_size": 10.0,  # v0.1's room and disc: 300 obstacles leave no free start
        "robot_radius": 0.2,
    }
    with pytest.raises(onlineq.GenerationError, match="obstacle"):
        gym.make("onlineq/RobotNav-v0", world=dense)


def test_human_render_draws_room_robot_rays_and_trail_into_a_figure():
    env = gym.make("onlineq/RobotNav-v0", render_mode="human").unwrapped
    env.reset(seed=1)
    for a in (3, 4, 5):
        env.step(a)
    ax = env._fig.axes[0]
    n_rays = len(env.world_config.ray_angles_deg)
    # walls + obstacles + goal + robot are patches; rays (and their end dots) and the trail lines
    assert len(ax.patches) >= 3 + len(env.room["obstacles"])
    assert len(ax.lines) >= 2 * n_rays + 1
    assert ax.get_title() == "step 3"
    env.close()
    assert env._fig is None


# --- the continuing world (§7) -------------------------------------------------------------------


@pytest.mark.parametrize(
    "make",
    [
        lambda **kw: gym.make("onlineq/RobotNavContinuing-v0", **kw),
        lambda **kw: gym.make("onlineq/RobotNav-v0", continuing=True, **kw),
        lambda **kw: gym.make("onlineq/RobotNav-v0", continuing={"relocation": "same_room"}, **kw),
    ],
    ids=["id", "flag", "config"],
)
def test_continuing_env_never_ends_and_reports_events(make, recwarn):
    env = make(max_steps=30).unwrapped
    check_env(env, skip_render_check=True)
    assert not [w for w in recwarn if "gymnasium" in str(w.filename).lower()]
    rng = np.random.default_rng(3)
    env.reset(seed=3)
    events = set()
    for _ in range(1500):
        obs, r, term, trunc, info = env.step(
            int(rng.choice(6, p=[0.2, 0.5, 0.2, 0.04, 0.02, 0.04]))
        )
        assert not term and not trunc
        assert env.observation_space.contains(obs)
        events.add(info["event"])
        if info["event"] == "none":
            assert r == 0.0
        elif info["event"] == "timeout":
            assert r == 0.0  # paid only with timeout_payoff
        else:
            assert r > 0.0
    assert {"none", "crash", "timeout"} <= events


def test_continuing_env_is_the_core_stream_and_pickles_mid_stream():
    env = gym.make("onlineq/RobotNavContinuing-v0", seeding="streams").unwrapped
    env.reset(seed=8)
    core = _core.ContinuingWorld(onlineq.WorldConfig().to_core_json(), "{}", 8)
    actions = [1, 1, 0, 1, 2, 1, 1, 1, 3, 1] * 20
    for a in actions[:100]:
        assert env.step(a)[4]["event"] == ["none", "goal", "crash", "timeout"][core.step(a)[0]]
    assert env.pose == core.pose
    clone = pickle.loads(pickle.dumps(env))
    for a in actions[100:]:
        o1, o2 = env.step(a), clone.step(a)
        np.testing.assert_array_equal(o1[0], o2[0])
        assert o1[1:] == o2[1:]
    # reset() without a seed moves on to the next room; reset(seed=s) restarts the stream.
    index = env._core.room_index
    env.reset()
    assert env._core.room_index == index + 1
    env.reset(seed=8)
    assert (
        env._core.room_index == 0
        and env.pose == _core.ContinuingWorld(onlineq.WorldConfig().to_core_json(), "{}", 8).pose
    )


def test_continuing_env_bad_arguments():
    with pytest.raises(ValueError, match="continuing"):
        gym.make("onlineq/RobotNav-v0", continuing="yes")
    with pytest.raises(ValueError, match="goals_per_room"):
        gym.make("onlineq/RobotNav-v0", continuing={"goals_per_room": 0})
    env = gym.make("onlineq/RobotNavContinuing-v0").unwrapped
    with pytest.raises(ValueError, match="room"):
        env.reset(options={"room": env.room})


@pytest.mark.parametrize("name", onlineq.WORLD_PRESETS)
def test_env_accepts_every_named_world(name):
    env = gym.make("onlineq/RobotNav-v0", world=name).unwrapped
    assert env.world_config == onlineq.WorldConfig.preset(name)
    env.reset(seed=0)
    assert env.room["size"] == env.world_config.room_size


def test_env_names_the_known_worlds_for_an_unknown_one():
    listed = ", ".join(repr(n) for n in onlineq.WORLD_PRESETS)
    with pytest.raises(ValueError, match=re.escape(listed)):
        gym.make("onlineq/RobotNav-v0", world="paper2")
