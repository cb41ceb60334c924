"""Hypothesis on the Python API (issue 6): random valid TrainConfigs train a few trials without
error and give consistent logs; random invalid ones are refused, in Python and in the core, with
the field named. Example counts are small (the reliability folder stays well under a minute).
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

import onlineq
from onlineq import _core

VALID_EXAMPLES = 80
INVALID_EXAMPLES = 150


@st.composite
def valid_world(draw: st.DrawFn) -> dict[str, Any]:
    size = draw(st.floats(6.0, 30.0))
    circles = draw(st.booleans())
    cmin = draw(st.integers(0, 4))
    obstacles: dict[str, Any] = {
        "kind": "circles" if circles else "polygons",
        "count_min": cmin,
        "count_max": cmin + draw(st.integers(0, 3)),
        "radius_min": 0.3,
        "radius_max": draw(st.floats(0.3, 1.2)),
    }
    if not circles:
        obstacles["points"] = draw(st.integers(3, 9))
    return {
        "room_size": size,
        "robot_radius": draw(st.floats(0.05, 0.4)),
        "goal_radius": draw(st.floats(0.1, 0.8)),
        "min_start_goal": draw(st.floats(0.0, 2.0)),
        "turn_deg": draw(st.floats(0.0, 180.0)),
        "move_distance": draw(st.floats(0.05, 1.5)),
        "max_steps": draw(st.integers(1, 40)),
        "ray_angles_deg": draw(st.lists(st.floats(-180, 180), min_size=1, max_size=7)),
        "max_range": draw(st.none() | st.floats(0.5, 20.0)),
        "obstacles": obstacles,
        "goal_payoff": draw(st.floats(-2.0, 2.0)),
        "crash_scale": draw(st.floats(0.0, 1.0)),
        "crash_decay": draw(st.floats(0.0, 4.0)),
        "timeout_bonus": draw(st.floats(-1.0, 1.0)),
    }


@st.composite
def valid_config(draw: st.DrawFn) -> dict[str, Any]:
    return {
        "rule": draw(st.sampled_from(["standard", "mcql", "qlambda", "MCQL"])),
        "mode": draw(st.sampled_from(["online", "replay"])),
        "architecture": draw(st.sampled_from(["separate", "shared"])),
        "eta": draw(st.floats(1e-3, 10.0)),
        "lam": draw(st.floats(0.0, 1.0)),
        "gamma": draw(st.floats(0.0, 1.0)),
        "n_hidden": draw(st.integers(1, 6)),
        "init_range": draw(st.floats(0.0, 1.0)),
        "trials": draw(st.integers(1, 6)),
        "seed": draw(st.integers(0, 2**64 - 1)),
        "t_start": draw(st.floats(0.0, 2.0)),
        "t_end": draw(st.floats(0.0, 2.0)),
        "t_trials": draw(st.integers(0, 8)),
        "bootstrap_timeout": draw(st.booleans()),
        "world": draw(valid_world()),
    }


TRAINED: list[int] = []
"""Trials of each example of the valid-config test that trained (a GenerationError skips one)."""


def test_random_valid_configs_train_and_give_consistent_logs() -> None:
    """The property below, then a check that most examples really trained: were every random
    world too dense to place a start and goal, the property would hold vacuously."""
    TRAINED.clear()
    _random_valid_configs_train_and_give_consistent_logs()
    assert len(TRAINED) >= VALID_EXAMPLES // 2, f"{len(TRAINED)} of the examples trained"
    assert sum(TRAINED) > len(TRAINED)  # multi-trial runs among them


@settings(max_examples=VALID_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(raw=valid_config())
def _random_valid_configs_train_and_give_consistent_logs(raw: dict[str, Any]) -> None:
    cfg = onlineq.TrainConfig.model_validate(raw)
    try:
        res = onlineq.train(cfg)
    except onlineq.GenerationError:  # a random dense world may not place start and goal
        return
    w = cfg.world
    n = cfg.trials
    assert res.trials == n and res.diverged_at is None and res.completed
    for name in ("outcome", "steps", "updates", "temperature"):
        assert len(getattr(res, name)) == n
    assert set(res.outcome.tolist()) <= {1, 2, 3}
    assert np.all((res.steps >= 1) & (res.steps <= w.max_steps))
    np.testing.assert_array_equal(res.updates, res.steps)  # one update per action, both modes
    assert np.all(res.steps[res.outcome == 3] == w.max_steps)
    assert np.all(res.payoff[res.outcome == 1] == w.goal_payoff)
    crash = res.payoff[res.outcome == 2]
    assert np.all((crash >= 0) & (crash <= w.crash_scale))
    timeout = res.payoff[res.outcome == 3] - w.timeout_bonus
    assert np.all((timeout >= -1e-12) & (timeout <= w.crash_scale + 1e-12))
    assert res.temperature.tolist() == [cfg.temperature(k) for k in range(n)]
    assert res.agent.updates == res.total_updates
    assert all(np.isfinite(v).all() for v in res.weights.values())
    assert res.agent.config["rule"] == cfg.rule == raw["rule"].lower()
    # the config round-trips through JSON to the same bits
    again = onlineq.train(onlineq.TrainConfig.model_validate(json.loads(cfg.model_dump_json())))
    assert again.payoff.tobytes() == res.payoff.tobytes()
    assert again.agent._core.params().tobytes() == res.agent._core.params().tobytes()
    TRAINED.append(n)


# (field path, strategy of invalid values, does the core name it too)
INVALID: list[tuple[str, st.SearchStrategy[Any], bool]] = [
    ("eta", st.floats(max_value=0.0) | st.floats(min_value=1.1e6), False),
    ("lam", st.floats(min_value=1.0001) | st.floats(max_value=-1e-6), True),
    ("gamma", st.floats(min_value=1.0001) | st.floats(max_value=-1e-6), True),
    ("n_hidden", st.integers(max_value=0) | st.integers(min_value=4097), False),
    ("init_range", st.floats(max_value=-1e-9), True),
    ("trials", st.integers(max_value=0), False),
    ("seed", st.integers(max_value=-1) | st.integers(min_value=2**64), False),
    ("t_start", st.floats(max_value=-1e-9), True),
    (
        "rule",
        st.text(max_size=8).filter(lambda s: s.lower() not in {"standard", "mcql", "qlambda"}),
        False,  # the core's serde message names the variants, not the field
    ),
    ("mode", st.sampled_from(["batch", "", "on-line", 3]), False),
    ("eta", st.sampled_from(["1.0", True, None, [1.0]]), False),
    ("trials", st.sampled_from([1.5, "3", True, None]), False),
    ("world.room_size", st.floats(max_value=0.0) | st.floats(min_value=1.01e6), True),
    ("world.robot_radius", st.floats(min_value=15.0, max_value=1e6), True),
    ("world.turn_deg", st.floats(min_value=180.001) | st.floats(max_value=-1e-9), True),
    ("world.max_steps", st.integers(max_value=0) | st.integers(min_value=1_000_001), False),
    ("world.crash_decay", st.floats(max_value=-1e-9), True),
    ("world.ray_angles_deg", st.just([]) | st.lists(st.just(math.nan), min_size=1), False),
    ("world.obstacles.count_max", st.integers(min_value=100_001), False),
    ("world.coding.range_scale_ratio", st.floats(max_value=0.0), True),
    ("world.placement_tries", st.integers(max_value=0), False),
]


def _set(d: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    out = json.loads(json.dumps(d))
    target = out
    *head, leaf = path.split(".")
    for key in head:
        target = target.setdefault(key, {})
    target[leaf] = value
    return out


@settings(max_examples=INVALID_EXAMPLES, deadline=None)
@given(data=st.data(), raw=valid_config(), which=st.integers(0, len(INVALID) - 1))
def test_random_invalid_configs_are_refused_with_the_field_named(
    data: st.DataObject, raw: dict[str, Any], which: int
) -> None:
    field, values, core_too = INVALID[which]
    value = data.draw(values, label=field)
    bad = _set(raw, field, value)
    with pytest.raises(ValidationError) as e:
        onlineq.TrainConfig.model_validate(bad)
    leaf = field.rsplit(".", 1)[-1]
    named = False
    for err in e.value.errors():
        loc = ".".join(str(p) for p in err["loc"] if p not in ("polygons", "circles"))
        # the field's own location, or a model check on its parent whose message names it
        named |= loc == field or loc.startswith(field + ".")
        named |= field.startswith(loc + ".") and leaf in err["msg"]
    assert named, (field, e.value.errors())
    if core_too:  # the same JSON (where JSON can carry it) is refused by the core, naming it
        good = json.loads(onlineq.TrainConfig.model_validate(raw).to_core_json())
        try:
            text = json.dumps(_set(good, field, value), allow_nan=False)
        except ValueError:
            return
        with pytest.raises(ValueError) as ce:
            _core.train(text)
        assert leaf in str(ce.value), str(ce.value)
