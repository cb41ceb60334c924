"""Bad input (issue 6): one test per row of the issue's list. Each asserts that the error names the
field and that nothing was written or changed.

Earlier tests of the same rows (field named, state unchanged) are listed in docs/reliability.md:
``tests/test_agent.py::test_bad_calls_raise_and_leave_the_agent_unchanged``,
``tests/test_env.py::test_bad_action_is_rejected_and_changes_nothing``,
``tests/experiments/test_exp_sweep.py::test_bad_sweeps_are_refused_with_the_field_named``,
``crates/onlineq-core/tests/world_bad_input.rs``.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from pydantic import ValidationError

import onlineq
from onlineq import _core
from onlineq.cli import main

TINY = {"trials": 3, "world": {"max_steps": 5}}


def _nested(path: str, value: Any) -> dict[str, Any]:
    """``"world.obstacles.count_max", 7`` -> ``{"world": {"obstacles": {"count_max": 7}}}``."""
    *head, leaf = path.split(".")
    out: dict[str, Any] = {leaf: value}
    if head[-1:] == ["obstacles"]:
        out["kind"] = "polygons"
    for key in reversed(head):
        out = {key: out}
    return out


def _merge(a: dict[str, Any], b: dict[str, Any]) -> dict[str, Any]:
    out = dict(a)
    for k, v in b.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _refused_everywhere(
    tmp_path: Path, field: str, bad: dict[str, Any], capsys: pytest.CaptureFixture[str]
) -> None:
    """`bad` (a partial TrainConfig) is refused by the config, by the core, and by the sweep CLI,
    each naming `field`, and the CLI's output directory is never created."""
    cfg = _merge(TINY, bad)
    with pytest.raises(ValidationError) as e:
        onlineq.TrainConfig.model_validate(cfg)
    # the dotted path, allowing pydantic's union tag (world.obstacles.polygons.points), or a
    # check of the parent model whose message names the rest (world: obstacles.radius_min = ...)
    msg = str(e.value)
    full = r"\.(?:polygons\.|circles\.)?".join(map(re.escape, field.split(".")))
    assert re.search(full, msg) or ".".join(field.split(".")[-2:]) + " = " in msg, msg
    # the sweep CLI: the store directory is not even created
    sweep = tmp_path / "sweep.json"
    sweep.write_text(json.dumps({"base": cfg, "grid": {"lam": [0.5]}}))
    out = tmp_path / "store"
    assert main(["sweep", str(sweep), "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert field.rsplit(".", 1)[-1] in err, err
    assert not out.exists()


# (field, value, the core names the field too). The Python config is the edge and bounds a few
# fields the core leaves open (eta <= 1e6, n_hidden <= 4096); NaN/inf and out-of-type integers do
# not survive JSON into the core, so only the Python side is checked for those.
OUT_OF_RANGE = [
    ("eta", 0.0, True),
    ("eta", 2e6, False),
    ("lam", -0.01, True),
    ("lam", 1.5, True),
    ("gamma", 1.01, True),
    ("n_hidden", 0, True),
    ("n_hidden", 5000, False),
    ("init_range", -1.0, True),
    ("trials", 0, True),
    ("seed", -1, False),
    ("seed", 2**64, False),
    ("t_start", -0.1, True),
    ("t_end", float("nan"), False),
    ("t_trials", -1, False),
    ("world.room_size", 0.0, True),
    ("world.room_size", 1e7, True),
    ("world.robot_radius", -0.2, True),
    ("world.goal_radius", 0.0, True),
    ("world.turn_deg", 181.0, True),
    ("world.move_distance", 0.0, True),
    ("world.max_steps", 0, True),
    ("world.max_range", -1.0, True),
    ("world.crash_scale", -0.5, True),
    ("world.crash_decay", -2.0, True),
    ("world.timeout_bonus", float("inf"), False),
    ("world.placement_tries", 0, True),
    ("world.room_tries", 0, True),
    ("world.ray_angles_deg", [], True),
    ("world.coding.range_centres", [0.5, -1.0], True),
    ("world.coding.angle_scale_deg", 0.0, True),
    ("world.obstacles.points", 2, True),
    ("world.obstacles.points", 1001, True),
    ("world.obstacles.count_max", 100_001, True),
    ("world.obstacles.radius_min", 0.0, True),
    ("world.obstacles.radius_min", 1e-9, True),
]


@pytest.mark.parametrize(("field", "value", "core"), OUT_OF_RANGE)
def test_config_values_out_of_range_are_refused_naming_the_field_and_nothing_is_written(
    tmp_path: Path, field: str, value: Any, core: bool, capsys: pytest.CaptureFixture[str]
) -> None:
    _refused_everywhere(tmp_path, field, _nested(field, value), capsys)
    if core:  # the core refuses the same value (defence in depth), naming the field
        raw = json.loads(onlineq.TrainConfig.model_validate(TINY).to_core_json())
        with pytest.raises(ValueError, match=rf"invalid config: world\.|agent\.|{field}"):
            _core.train(json.dumps(_merge(raw, _nested(field, value))))
        with pytest.raises(ValueError) as e:
            _core.train(json.dumps(_merge(raw, _nested(field, value))))
        assert field.rsplit(".", 1)[-1] in str(e.value), str(e.value)


WRONG_TYPE = [
    ("trials", True),
    ("trials", 2.5),
    ("trials", "30"),
    ("eta", "2"),
    ("eta", [1.0]),
    ("seed", 1.0),
    ("bootstrap_timeout", "yes"),
    ("bootstrap_timeout", 1),
    ("rule", 3),
    ("world", 3),  # a preset's name or a table; "paper" is one (issue 32)
    ("world.max_steps", "20"),
    ("world.ray_angles_deg", "abc"),
    ("world.obstacles.count_min", 2.5),
    ("world.coding.range_centres", 1.0),
]


@pytest.mark.parametrize(("field", "value"), WRONG_TYPE)
def test_config_values_of_the_wrong_type_are_refused_naming_the_field_and_nothing_is_written(
    tmp_path: Path, field: str, value: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    """No silent coercion: ``"2"`` or ``True`` is not a number, ``"yes"`` not a flag."""
    _refused_everywhere(tmp_path, field, _nested(field, value), capsys)


def test_payoffs_that_would_overflow_are_refused_in_python_and_in_the_core(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """crash_scale + |timeout_bonus| = inf would make the timeout payoff inf (then NaN weights)."""
    world = {"crash_scale": 1e308, "timeout_bonus": 1e308}
    _refused_everywhere(tmp_path, "timeout_bonus", {"world": world}, capsys)
    raw = json.loads(onlineq.TrainConfig.model_validate(TINY).to_core_json())
    with pytest.raises(ValueError, match=r"world\.timeout_bonus.*must be finite"):
        _core.train(json.dumps(_merge(raw, {"world": world})))


UNKNOWN_KEYS = ["lamda", "world.robt_radius", "world.obstacles.cout_max", "world.coding.centres"]


@pytest.mark.parametrize("field", UNKNOWN_KEYS)
def test_unknown_keys_are_refused_naming_the_key_and_nothing_is_written(
    tmp_path: Path, field: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """A typo is an error, never silently ignored: in Python, in the core, at every level."""
    _refused_everywhere(tmp_path, field, _nested(field, 1), capsys)
    raw = json.loads(onlineq.TrainConfig.model_validate(TINY).to_core_json())
    with pytest.raises(ValueError, match=field.rsplit(".", 1)[-1]):
        _core.train(json.dumps(_merge(raw, _nested(field, 1))))


def test_unknown_keys_of_a_sweep_and_of_an_agent_are_refused(tmp_path: Path) -> None:
    from onlineq.experiments.sweeps.spec import SweepConfig

    for bad in ({"grid": {"eta": [1.0]}, "seed": 3}, {"grid": {"eta": [1.0]}, "base": {"etaa": 1}}):
        with pytest.raises(ValidationError, match=r"seed|etaa"):
            SweepConfig.model_validate(bad)
    with pytest.raises(TypeError, match="lamda"):
        onlineq.Agent(lamda=0.5)  # type: ignore[call-arg]
    with pytest.raises(ValueError, match="unknown field `lamda`"):
        _core.Agent(json.dumps({"lamda": 0.5}), 0)


def _agent_state(ag: onlineq.Agent) -> tuple[bytes, int, bool, str]:
    return ag._core.params().tobytes(), ag.updates, ag.in_trial, ag._core.rng_json()


def _obs(k: int = 0, n: int = 26) -> np.ndarray:
    return np.random.default_rng(k).uniform(0, 1, n)


@pytest.mark.parametrize("bad", [6, 7, -1, 2**40, 2**64, 1.5, "1", True, np.float64(2.0)])
def test_an_action_outside_0_to_5_is_refused_and_changes_nothing(bad: Any) -> None:
    env = gym.make("onlineq/RobotNav-v0").unwrapped
    env.reset(seed=4)
    env.step(3)
    world = env._core.state_json()
    # a bool too, though Gymnasium's Discrete space takes it for an int (issue 33)
    with pytest.raises(ValueError, match=r"action = .*: must be an integer in 0\.\.5"):
        env.step(bad)
    assert env._core.state_json() == world
    ag = onlineq.Agent(seed=1)
    with pytest.raises((ValueError, OverflowError), match="action"):
        ag.begin(_obs(), action=bad)
    assert not ag.in_trial
    ag.begin(_obs(), temperature=0.1)
    before = _agent_state(ag)
    with pytest.raises((ValueError, OverflowError), match="action"):
        ag.step(0.0, _obs(1), action=bad)
    assert _agent_state(ag) == before
    # the core world refuses it too
    w = _core.World(onlineq.WorldConfig().to_core_json(), 0)
    if isinstance(bad, int) and not isinstance(bad, bool) and bad < 2**63:
        with pytest.raises(ValueError, match="action"):
            w.step(bad)
        assert w.steps == 0


BAD_OBS = [
    ("short", _obs(0, 25)),
    ("long", _obs(0, 27)),
    ("empty", np.zeros(0)),
    ("2-d", _obs(0).reshape(2, 13)),
    ("nan", np.where(np.arange(26) == 5, np.nan, _obs(0))),
    ("inf", np.where(np.arange(26) == 0, np.inf, _obs(0))),
    ("text", np.array(["a"] * 26)),
]


@pytest.mark.parametrize(("what", "bad"), BAD_OBS, ids=[w for w, _ in BAD_OBS])
def test_an_observation_of_the_wrong_shape_or_with_nan_is_refused_and_changes_nothing(
    what: str, bad: np.ndarray
) -> None:
    ag = onlineq.Agent(rule="qlambda", seed=3)
    with pytest.raises(ValueError, match=r"obs|could not convert"):
        ag.begin(bad)
    assert not ag.in_trial
    ag.begin(_obs(), temperature=0.2)
    ag.step(0.0, _obs(1), temperature=0.2)
    before = _agent_state(ag)
    for call in (
        lambda: ag.step(0.0, bad),
        lambda: ag.q_values(bad),
        lambda: ag.end(0.5, bootstrap_obs=bad),
    ):
        with pytest.raises(ValueError, match=r"obs|could not convert"):
            call()
        assert _agent_state(ag) == before
    # the world's in-place observation refuses a wrong buffer
    if what in ("short", "long", "empty"):
        w = _core.World(onlineq.WorldConfig().to_core_json(), 0)
        with pytest.raises(ValueError, match="out"):
            w.observe_into(np.zeros(bad.size))


@pytest.mark.parametrize("mode", ["online", "replay"])
def test_step_or_end_before_begin_is_refused_and_changes_nothing(mode: str) -> None:
    ag = onlineq.Agent(mode=mode, seed=5)
    before = _agent_state(ag)
    with pytest.raises(RuntimeError, match="begin"):
        ag.step(0.0, _obs())
    with pytest.raises(RuntimeError, match="begin"):
        ag.end(1.0)
    assert _agent_state(ag) == before
    # and after a trial ended, step needs a new begin
    ag.begin(_obs(), temperature=0.1)
    ag.end(1.0)
    after = _agent_state(ag)
    with pytest.raises(RuntimeError, match="begin"):
        ag.step(0.0, _obs(2))
    assert _agent_state(ag) == after


def _craft(path: Path, meta: Any, params: np.ndarray | None) -> Path:
    arrays: dict[str, Any] = {"meta": np.array(json.dumps(meta))}
    if params is not None:
        arrays["params"] = params
    np.savez(path, **arrays)
    return path


def _agent_files(tmp_path: Path) -> list[tuple[str, Path, str]]:
    """(name, file, what the error must name) for every bad agent file."""
    good = onlineq.Agent(seed=1).save(tmp_path / "good.npz")
    data = good.read_bytes()
    with np.load(good, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        params = np.array(z["params"])
    shared = {**meta, "config": {**meta["config"], "architecture": "shared"}}
    wider = {**meta, "config": {**meta["config"], "n_hidden": 4}}
    out = []
    (tmp_path / "trunc.npz").write_bytes(data[: len(data) // 2])
    out.append(("truncated", tmp_path / "trunc.npz", "agent file"))
    (tmp_path / "trunc_end.npz").write_bytes(data[:-10])
    out.append(("truncated end", tmp_path / "trunc_end.npz", "agent file"))
    (tmp_path / "empty.npz").write_bytes(b"")
    out.append(("empty", tmp_path / "empty.npz", "agent file"))
    (tmp_path / "text.npz").write_text("hello")
    out.append(("text", tmp_path / "text.npz", "agent file"))
    np.savez(tmp_path / "other.npz", x=np.zeros(3))
    out.append(("other npz", tmp_path / "other.npz", "agent file"))
    out.append(("no params", _craft(tmp_path / "np.npz", meta, None), "agent file"))
    out.append(("kind", _craft(tmp_path / "k.npz", {**meta, "kind": "x"}, params), "agent file"))
    out.append(("meta list", _craft(tmp_path / "ml.npz", [1, 2], params), "agent file"))
    out.append(("format", _craft(tmp_path / "f.npz", {**meta, "format": 99}, params), "format 99"))
    out.append(("shared", _craft(tmp_path / "sh.npz", shared, params), "params"))
    out.append(("wider", _craft(tmp_path / "w.npz", wider, params), "params"))
    out.append(("short params", _craft(tmp_path / "sp.npz", meta, params[:-1]), "params"))
    bad_cfg = {**meta, "config": {**meta["config"], "eta": -1.0}}
    out.append(("bad config", _craft(tmp_path / "bc.npz", bad_cfg, params), "eta"))
    return out


def test_an_agent_file_of_another_architecture_truncated_or_not_an_agent_is_refused(
    tmp_path: Path,
) -> None:
    files = _agent_files(tmp_path)
    assert len(files) == 13
    for name, path, needle in files:
        before = path.read_bytes()
        with pytest.raises(ValueError, match=needle):
            onlineq.Agent.load(path)
        assert path.read_bytes() == before, name
    # an agent built for another input coding cannot be evaluated in this world
    odd = onlineq.Agent(n_inputs=27, seed=0)
    with pytest.raises(ValueError, match=r"world.*27|27.*inputs"):
        onlineq.evaluate(odd, rooms=2)
    # and the CLI reports it with exit code 2
    assert main(["evaluate", str(tmp_path / "trunc.npz"), "--rooms", "2"]) == 2


def test_a_results_directory_that_is_not_a_store_is_refused_and_nothing_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import onlineq.results
    from onlineq.experiments.sweeps.store import NotAStoreError

    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "notes.txt").write_text("mine")
    a_file = tmp_path / "file"
    a_file.write_text("x")
    empty = tmp_path / "empty"
    empty.mkdir()
    cases = [busy, a_file, empty, tmp_path / "missing"]
    for d in cases:
        listing = sorted(p.name for p in tmp_path.rglob("*"))
        with pytest.raises(NotAStoreError, match=r"not .*(store|directory)"):
            onlineq.results.load(d)
        for cmd in ("plot", "report"):
            assert main([cmd, str(d), "--out", str(tmp_path / "o")]) == 2
            assert "not" in capsys.readouterr().err
        assert sorted(p.name for p in tmp_path.rglob("*")) == listing
    # a sweep into a non-empty directory that is not a store is refused before writing
    sweep = tmp_path / "sweep.json"
    sweep.write_text(json.dumps({"base": TINY, "grid": {"lam": [0.5]}}))
    assert main(["sweep", str(sweep), "--out", str(busy), "--no-progress"]) == 2
    assert "not an onlineq results store" in capsys.readouterr().err
    assert [p.name for p in busy.iterdir()] == ["notes.txt"]


@pytest.mark.parametrize(
    ("world", "field"),
    [
        ({"room_size": 10.0, "robot_radius": 5.0}, "robot_radius"),
        ({"robot_radius": 50.0}, "robot_radius"),
        ({"room_size": 10.0, "goal_radius": 6.0}, "goal_radius"),
        ({"room_size": 0.3, "robot_radius": 0.2}, "robot_radius"),
        ({"room_size": 10.0, "min_start_goal": 15.0}, "min_start_goal"),
    ],
)
def test_a_world_whose_robot_cannot_fit_is_refused_naming_the_field(
    tmp_path: Path, world: dict[str, Any], field: str, capsys: pytest.CaptureFixture[str]
) -> None:
    _refused_everywhere(tmp_path, field, {"world": world}, capsys)
    with pytest.raises(ValueError, match=field):
        gym.make("onlineq/RobotNav-v0", world=world)
    raw = json.dumps({**onlineq.WorldConfig().model_dump(mode="json"), **world})
    with pytest.raises(ValueError, match=field):
        _core.World(raw, 0)


def test_a_robot_that_fits_but_cannot_be_placed_gives_a_bounded_generation_error() -> None:
    """Radii just under L/2 leave start and goal almost no room to be min_start_goal apart (a
    hair below the farthest they can be, sqrt(2)*0.2, which validation allows): the generator
    gives up after room_tries x placement_tries draws (the defaults) with an error naming the
    limits. (Radii whose start and goal can never be min_start_goal apart are refused by
    validation, naming world.min_start_goal.)"""
    world = {"room_size": 10.0, "robot_radius": 4.9, "goal_radius": 4.9, "min_start_goal": 0.28284}
    with pytest.raises(onlineq.GenerationError, match=r"100 obstacle layouts x 1000 placements"):
        onlineq.train({**TINY, "world": {**TINY["world"], **world}})
    with pytest.raises(onlineq.GenerationError, match=r"robot_radius 4\.9"):
        gym.make("onlineq/RobotNav-v0", world=world)


def test_too_many_obstacles_give_a_bounded_generation_error_and_the_sweep_goes_on(
    tmp_path: Path,
) -> None:
    from onlineq.experiments.sweeps.runner import SweepError, run_sweep
    from onlineq.experiments.sweeps.spec import SweepConfig
    from onlineq.experiments.sweeps.store import Store

    dense = {"kind": "polygons", "count_min": 2000, "count_max": 2000}
    # default tries (100 layouts x 1000 placements): a bounded error, never a hang
    with pytest.raises(onlineq.GenerationError, match=r"count_min: 2000.*too dense"):
        onlineq.train({**TINY, "world": {"obstacles": dense, "max_steps": 5}})
    # in a sweep: that run is reported as failed, the others complete, nothing partial is kept
    cfg = SweepConfig.model_validate(
        {
            "base": TINY,
            "grid": {"world.obstacles": [{"kind": "polygons"}, dense, {"kind": "circles"}]},
        }
    )
    with pytest.raises(SweepError, match="GenerationError"):
        run_sweep(cfg, tmp_path / "s", workers=2, progress=False)
    states = [c.state for c in Store.open(tmp_path / "s").scan().values()]
    assert states == ["complete", "missing", "complete"]


_PANIC_CHILD = """
import onlineq
from onlineq import _core
try:
    _core._panic("deliberate")
except onlineq.InternalError as e:
    print("caught:", e)
print("alive:", onlineq.train({"trials": 2, "world": {"max_steps": 5}}).trials)
"""


def test_a_rust_panic_is_a_python_exception_and_never_aborts_the_interpreter() -> None:
    """In a child process, so that an abort (SIGABRT) would be seen as a return code, not kill
    the test runner; and the release profile must not set ``panic = "abort"``."""
    tomllib = pytest.importorskip("tomllib")
    out = subprocess.run(
        [sys.executable, "-c", _PANIC_CHILD], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, (out.returncode, out.stderr)
    assert "caught: Rust panic: deliberate" in out.stdout
    assert "alive: 2" in out.stdout
    repo = Path(__file__).resolve().parents[2]
    profiles = tomllib.loads((repo / "Cargo.toml").read_text())["profile"]
    assert all(p.get("panic", "unwind") == "unwind" for p in profiles.values())
