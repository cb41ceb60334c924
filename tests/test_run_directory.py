"""Run directories as the field keeps them, and honest ends of training (issue 32): every run
directory holds a ``config.toml`` that ``train --config`` re-runs bit for bit; ``--out`` may be
left out (auto-named); TensorBoard continues on ``--resume`` in one event stream at step =
environment steps, with the config as hparams and text; a complete run ends with a frozen test
printed and kept in summary.json; `evaluate` and `watch` default to the agent's world."""

from __future__ import annotations

import datetime
import json
import struct
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import onlineq
from onlineq.cli import main
from onlineq.cli.train import auto_out
from onlineq.config import TrainConfig, config_toml
from onlineq.frozen import DISAGREE, FrozenLine, FrozenTest

try:
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

SMALL = ["--max-steps", "40", "--t-trials", "60", "--seed", "5", "--quiet"]


def _log(out: Path) -> pd.DataFrame:
    return pd.read_parquet(out / "log.parquet").drop(columns="run_id")


def _events(logdir: Path) -> list[tuple[int, str, float]]:
    """(step, tag, value) of every summary value in the event files under `logdir`."""
    from tensorboardX.proto import event_pb2

    out = []
    for path in sorted(logdir.glob("events.out.tfevents.*")):
        data, pos = path.read_bytes(), 0
        while pos < len(data):
            (n,) = struct.unpack("<Q", data[pos : pos + 8])
            event = event_pb2.Event.FromString(data[pos + 12 : pos + 12 + n])
            pos += 12 + n + 4
            out += [(event.step, v.tag, v.simple_value) for v in event.summary.value]
    return out


# --- config.toml ----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "config",
    [
        TrainConfig(),
        TrainConfig(world="circle", eta=0.3, lam=0.0, seed=2**64 - 1, trials=7),
        TrainConfig(rule="standard", mode="replay", exploration="epsilon", t_start=0.1 / 3),
    ],
)
def test_config_toml_reads_back_as_the_same_config(config):
    text = config_toml(config, "a header\nof two lines")
    assert text.startswith("# a header\n# of two lines\n")
    assert TrainConfig.model_validate(tomllib.loads(text)) == config


def test_config_toml_re_runs_the_run_bit_for_bit(tmp_path, capsys):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["train", *SMALL, "--trials", "40", "--world", "circle", "--out", str(a)]) == 0
    assert (a / "config.toml").is_file()
    saved = json.loads((a / "summary.json").read_text())["config"]
    assert main(["train", "--config", str(a / "config.toml"), "--out", str(b), "--quiet"]) == 0
    assert json.loads((b / "summary.json").read_text())["config"] == saved
    pd.testing.assert_frame_equal(_log(a), _log(b))
    assert (a / "config.toml").read_text() == (b / "config.toml").read_text()
    # a run's summary.json is read as its config too (issue 32: 17 "unknown setting" errors)
    c = tmp_path / "c"
    assert main(["train", "--config", str(a / "summary.json"), "--out", str(c), "--quiet"]) == 0
    pd.testing.assert_frame_equal(_log(a), _log(c))


# --- auto-named --out -----------------------------------------------------------------------------
def test_out_left_out_is_auto_named_and_never_reused(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    cfg = TrainConfig(rule="standard", mode="replay", seed=3)
    when = datetime.datetime(2026, 1, 2, 3, 4, 5)
    first = auto_out(cfg, when)
    assert first == Path("runs/standard_replay__3__20260102-030405")
    first.mkdir(parents=True)
    second = auto_out(cfg, when)
    assert second == Path("runs/standard_replay__3__20260102-030405-2")
    assert main(["train", *SMALL, "--trials", "20", "--test-rooms", "0"]) == 0
    made = [p for p in Path("runs").iterdir() if p != first]
    assert len(made) == 1 and made[0].name.startswith("mcql_online__5__")
    assert (made[0] / "agent.npz").is_file() and str(made[0]) in capsys.readouterr().out


# --- TensorBoard ----------------------------------------------------------------------------------
def test_tensorboard_continues_on_resume_as_one_stream(tmp_path):
    pytest.importorskip("tensorboardX")
    whole, part = tmp_path / "whole", tmp_path / "part"
    args = [*SMALL, "--test-rooms", "0"]
    assert main(["train", *args, "--trials", "200", "--tensorboard", "--out", str(whole)]) == 0
    assert main(["train", *args, "--trials", "80", "--tensorboard", "--out", str(part)]) == 0
    # --tensorboard not given again: the run's event stream goes on
    assert main(["train", "--resume", str(part), "--trials", "200", "--quiet"]) == 0
    files = sorted((part / "tensorboard").glob("events.out.tfevents.*"))
    assert len(files) == 1
    ev_whole, ev_part = _events(whole / "tensorboard"), _events(part / "tensorboard")
    assert ev_part == ev_whole  # the same points at the same steps, as one uninterrupted run
    steps = [s for s, tag, _ in ev_part if tag == "payoff/mean"]
    assert steps[-1] == int(_log(part)["steps"].sum())  # global step = environment steps
    tags = {tag for _, tag, _ in ev_part}
    assert "_hparams_/experiment" in tags and "config/text_summary" in tags


def test_tensorboard_hparams_hold_the_config(tmp_path):
    pytest.importorskip("tensorboardX")
    from tensorboardX.proto import event_pb2, plugin_hparams_pb2

    out = tmp_path / "run"
    argv = ["train", *SMALL, "--trials", "20", "--eta", "0.25", "--tensorboard"]
    assert main([*argv, "--test-rooms", "0", "--out", str(out)]) == 0
    (path,) = (out / "tensorboard").glob("events.out.tfevents.*")
    data, pos, hparams, text = path.read_bytes(), 0, {}, ""
    while pos < len(data):
        (n,) = struct.unpack("<Q", data[pos : pos + 8])
        event = event_pb2.Event.FromString(data[pos + 12 : pos + 12 + n])
        pos += 12 + n + 4
        for v in event.summary.value:
            if v.tag == "_hparams_/session_start_info":
                content = plugin_hparams_pb2.HParamsPluginData.FromString(
                    v.metadata.plugin_data.content
                )
                info = content.session_start_info.hparams
                hparams = {k: info[k].WhichOneof("kind") and info[k] for k in info}
            if v.tag == "config/text_summary":
                text = v.tensor.string_val[0].decode()
    assert hparams["eta"].number_value == 0.25
    assert hparams["world.max_steps"].number_value == 40
    assert hparams["rule"].string_value == "mcql"
    assert "eta = 0.25" in text and "[world]" in text


# --- the frozen test ------------------------------------------------------------------------------
def _line(pay: float, goal: float) -> FrozenLine:
    return FrozenLine("greedy", pay, goal, 0.0, 1 - goal)


@pytest.mark.parametrize(
    ("test", "training", "disagrees"),
    [
        (_line(0.90, 0.90), (0.93, 0.92), False),
        (_line(0.93 - DISAGREE - 0.01, 0.92), (0.93, 0.92), True),
        # a greedy robot that times out everywhere: payoff near, no goal (issue 32)
        (_line(0.45, 0.0), (0.50, 0.30), True),
        (_line(0.5, 0.5), (None, 0.5), True),  # a diverged run: nothing to compare with
    ],
)
def test_a_frozen_test_disagrees_by_payoff_or_by_goals(test, training, disagrees):
    ft = FrozenTest(300, "paper", 0, training[0], training[1], test, test)
    assert bool(ft.disagreeing()) is disagrees
    assert (len(ft.lines()) == 2) is disagrees


def test_train_ends_with_a_frozen_test_printed_and_kept(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["train", *SMALL, "--trials", "60", "--test-rooms", "50", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    rec = json.loads((out / "summary.json").read_text())["frozen_test"]
    assert rec["rooms"] == 50 and rec["seed"] == 5 and rec["world"] == "custom"
    # the recorded tests are evaluate's, on the same rooms, greedy and at the final T
    agent = onlineq.Agent.load(out / "agent.npz")
    greedy = onlineq.evaluate(agent, rooms=50, seed=5)
    assert rec["greedy"]["mean_payoff"] == greedy.mean_payoff
    assert rec["greedy"]["goal"] == greedy.goal / 50
    final_t = float(_log(out)["temperature"].iloc[-1])
    at_t = onlineq.evaluate(agent, rooms=50, seed=5, temperature=final_t)
    assert rec["final"]["mean_payoff"] == at_t.mean_payoff
    assert "frozen test in 50 new rooms" in printed and f"{greedy.mean_payoff:.4f}" in printed


def test_test_rooms_zero_skips_the_frozen_test(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["train", *SMALL, "--trials", "20", "--test-rooms", "0", "--out", str(out)]) == 0
    assert "frozen_test" not in json.loads((out / "summary.json").read_text())
    assert "frozen test" not in capsys.readouterr().out


# --- evaluate and watch in the agent's world ------------------------------------------------------
def test_evaluate_tests_in_the_agents_world_and_says_so(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["train", "--world", "circle", *SMALL[2:], "--trials", "20", "--test-rooms", "0"]
    assert main([*argv, "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["evaluate", str(out / "agent.npz"), "--rooms", "30"]) == 0
    mine = json.loads(capsys.readouterr().out)
    assert (mine["world"], mine["world_source"]) == ("circle", "agent")
    assert main(["evaluate", str(out / "agent.npz"), "--rooms", "30", "--world", "paper"]) == 0
    paper = json.loads(capsys.readouterr().out)
    assert (paper["world"], paper["world_source"]) == ("paper", "given")
    # the Python API, given the path, agrees with the CLI in both worlds
    ev = onlineq.evaluate(out / "agent.npz", rooms=30)
    assert ev.world_name == "circle" and ev.world_source == "agent"
    assert ev.mean_payoff == mine["mean_payoff"]
    assert (
        onlineq.evaluate(str(out / "agent.npz"), rooms=30, world="paper").mean_payoff
        == (paper["mean_payoff"])
    )
    assert mine["world_config"] != paper["world_config"]


def test_an_agent_with_no_recorded_world_is_tested_in_the_paper_world(tmp_path):
    agent = onlineq.Agent(seed=1)
    assert agent.world is None
    ev = onlineq.evaluate(agent, rooms=5)
    assert (ev.world_name, ev.world_source) == ("paper", "default")
    path = tmp_path / "bare.npz"
    agent.save(path)
    assert onlineq.evaluate(path, rooms=5).world_source == "default"


def test_a_training_results_agent_knows_its_world():
    res = onlineq.train(TrainConfig(world="circle", trials=3, seed=1))
    assert res.agent.world == TrainConfig(world="circle").world
    assert onlineq.evaluate(res.agent, rooms=5).world_name == "circle"
    tr = onlineq.trajectory(res.agent)
    world_tr = onlineq.trajectory(res.agent, world="circle")
    np.testing.assert_array_equal(tr.poses, world_tr.poses)


def test_evaluate_refuses_what_is_neither_an_agent_nor_a_path():
    with pytest.raises(TypeError, match="agent: expected an Agent or the path"):
        onlineq.evaluate(3, rooms=5)  # type: ignore[arg-type]


def test_watch_plays_in_the_agents_world(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["train", "--world", "circle", *SMALL[2:], "--trials", "10", "--test-rooms", "0"]
    assert main([*argv, "--out", str(out)]) == 0
    capsys.readouterr()
    gif = tmp_path / "w.gif"
    argv = ["watch", str(out / "agent.npz"), "--rooms", "1", "--max-steps", "5", "--save"]
    assert main([*argv, str(gif), "--dpi", "20"]) == 0
    assert "world: circle (the agent's own)" in capsys.readouterr().out
