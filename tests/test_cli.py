"""Smoke tests of the CLI entry points with tiny budgets; they check the files they write."""

from __future__ import annotations

import json
import subprocess
import sys

import pyarrow.parquet as pq
import pytest

import onlineq
from onlineq.cli import build_parser, main


def test_rooms_writes_a_picture(tmp_path):
    out = tmp_path / "rooms.png"
    assert main(["rooms", "--n", "4", "--out", str(out)]) == 0
    from matplotlib.image import imread

    img = imread(out)
    assert img.shape[0] > 200 and img.shape[1] > 400
    assert img[..., :3].std() > 0.05  # not blank


def test_train_writes_agent_log_and_summary(tmp_path, capsys):
    out = tmp_path / "run"
    args = ["train", "--trials", "40", "--max-steps", "30", "--eta", "2", "--lambda", "0.25"]
    assert main([*args, "--out", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    log = pq.read_table(out / "log.parquet").to_pandas()
    summary = json.loads((out / "summary.json").read_text())
    assert len(log) == 40 and summary["trials"] == 40
    assert summary["total_updates"] == int(log["updates"].sum())
    # the store's measure: over the final window, 20 % of a run shorter than 50,000 trials
    assert summary["final_window"] == 8 and summary["completed"] is True
    assert summary["final_payoff"] == pytest.approx(log["payoff"][-8:].mean())
    assert f"{summary['final_payoff']:.4f}" in printed
    assert (out / "agent.npz").exists()
    assert main(["evaluate", str(out / "agent.npz"), "--rooms", "20", "--max-steps", "30"]) == 0
    ev = json.loads(capsys.readouterr().out)
    assert ev["goal"] + ev["crash"] + ev["timeout"] == 20


def test_every_option_documents_its_default():
    """Each option with a default says so in its own help line (not one "default" anywhere in
    the command's help), with the value the parser really uses."""
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    checked = 0
    for name, p in sub.choices.items():
        formatter = p._get_formatter()
        for action in p._actions:
            if action.default in (None, False, "==SUPPRESS==") or not action.help:
                continue
            line = formatter._expand_help(action)
            assert "default" in line, f"{name} {action.option_strings}: {line!r}"
            assert str(action.default) in line, f"{name} {action.option_strings}: {line!r}"
            checked += 1
    assert checked >= 10, checked  # the options of train alone are more


def test_cli_reports_bad_input_cleanly(tmp_path):
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "onlineq.cli",
            "train",
            "--eta",
            "-1",
            "--trials",
            "2",
            "--out",
            str(tmp_path / "x"),
            "--quiet",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert "eta" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "x").exists()


def test_version_flag():
    r = subprocess.run(
        [sys.executable, "-m", "onlineq.cli", "--version"], capture_output=True, text=True
    )
    import onlineq

    assert r.returncode == 0 and r.stdout == f"onlineq {onlineq.__version__}\n"


def _run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "onlineq", *args], capture_output=True, text=True, cwd=cwd
    )


def test_options_are_never_taken_by_prefix_and_a_typo_gets_a_suggestion(tmp_path):
    out = tmp_path / "x"
    r = _run("train", "--tri", "20", "--out", str(out), "--quiet")
    assert r.returncode == 2 and not out.exists()
    assert r.stderr == "onlineq train: error: unknown option --tri (did you mean --trials?)\n"
    r = _run("train", "--lamda", "0.3", "--out", str(out))
    assert "did you mean --lambda?" in r.stderr and r.returncode == 2
    r = _run("reproduce", "--quik")
    assert (
        r.stderr.strip()
        == "onlineq reproduce: error: unknown option --quik (did you mean --quick?)"
    )


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (["--lambda", "1.5"], "--lambda: must be <= 1 (got 1.5)"),
        (["--hidden", "0"], "--hidden: must be >= 1 (got 0)"),
        (["--eta", "x"], "--eta: expected a number (got 'x')"),
        (["--max-steps", "0"], "--max-steps: must be >= 1 (got 0)"),
        (["--world", "nowhere"], "--world: unknown world preset 'nowhere'; known: 'paper'"),
        (["--robot-radius", "8"], "--robot-radius = 8.0 must be < --room-size/2"),
    ],
)
def test_a_bad_value_is_one_line_in_cli_terms_and_nothing_is_written(tmp_path, args, line):
    out = tmp_path / "x"
    r = _run("train", *args, "--trials", "2", "--out", str(out), "--quiet")
    assert r.returncode == 2 and not out.exists()
    assert r.stderr.startswith(f"onlineq train: error: {line}"), r.stderr
    assert r.stderr.count("\n") == 1
    for internal in ("lam ", "n_hidden", "WorldConfig", "TrainConfig", "pydantic", "http"):
        assert internal not in r.stderr


def test_every_config_field_is_an_option_and_a_new_field_becomes_one():
    from pydantic import Field

    from onlineq.cli.options import RENAMES, field_options
    from onlineq.config import TrainConfig, WorldConfig

    train = next(
        a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction"
    ).choices["train"]
    flags = {s for a in train._actions for s in a.option_strings}
    nested = {"world", "obstacles", "coding"}
    for model in (TrainConfig, WorldConfig):
        for name in model.model_fields:
            if name not in nested:
                assert f"--{RENAMES.get(name, name).replace('_', '-')}" in flags, name

    class Extended(TrainConfig):
        kappa: float = Field(0.5, ge=0, le=1, description="a new weight")
        exploration: str = Field("boltzmann", description="a new choice")

    made = {o.flags[0]: o for o, _, _ in field_options(Extended)}
    assert "--kappa" in made and "--exploration" in made
    assert made["--kappa"].path == ("kappa",)


def test_train_help_lists_every_option_with_its_default():
    train = next(
        a for a in build_parser()._actions if a.__class__.__name__ == "_SubParsersAction"
    ).choices["train"]
    text = " ".join(train.format_help().split())
    for opt, default in [
        ("--lambda NUMBER, --lam NUMBER TD parameter lambda (>= 0, <= 1)", "0.5"),
        ("--hidden INT, --n-hidden INT hidden units per network (>= 1, <= 4,096)", "3"),
        ("--trials INT number of trials (rooms) (>= 1, <= 100,000,000)", "50000"),
        ("--max-steps INT timeout: steps per trial (>= 1, <= 1,000,000)", "200"),
        ("--bootstrap-timeout, --no-bootstrap-timeout", "false"),
    ]:
        assert f"{opt}" in text and text.split(opt, 1)[1].split(")")[0].strip() in (
            f"(default: {default}",
            f"bootstrap from the last state on timeout (default: {default}",
        ), opt


def test_a_config_file_toml_or_json_with_options_on_top(tmp_path):
    from onlineq.cli import train as train_cli

    (tmp_path / "run.toml").write_text(
        'trials = 20\nlam = 0.25\nrule = "qlambda"\n[world]\nmax_steps = 30\nrobot_radius = 0.3\n'
    )
    (tmp_path / "run.json").write_text(
        json.dumps(
            {
                "trials": 20,
                "lam": 0.25,
                "rule": "qlambda",
                "world": {"max_steps": 30, "robot_radius": 0.3},
            }
        )
    )
    parser = build_parser()
    configs = []
    for name in ("run.toml", "run.json"):
        args = parser.parse_args(["train", "--config", str(tmp_path / name), "--eta", "2"])
        configs.append(train_cli.train_config(args, args.options))
    assert configs[0] == configs[1]
    cfg = configs[0]
    assert (cfg.trials, cfg.lam, cfg.rule, cfg.eta) == (20, 0.25, "qlambda", 2.0)
    assert (cfg.world.max_steps, cfg.world.robot_radius) == (30, 0.3)
    # an option overrides the file; a world preset replaces the file's world, options on top
    args = parser.parse_args(
        ["train", "--config", str(tmp_path / "run.toml"), "--world", "circle", "--max-steps", "50"]
    )
    cfg = train_cli.train_config(args, args.options)
    circle = onlineq.WorldConfig.preset("circle")
    assert (cfg.world.room_size, cfg.world.max_steps, cfg.world.robot_radius) == (
        circle.room_size,
        50,
        circle.robot_radius,
    )
    # errors in the file name the file and its key
    (tmp_path / "bad.toml").write_text("lam = 5\netaa = 1\n")
    r = _run("train", "--config", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and not (tmp_path / "o").exists()
    assert f"{tmp_path / 'bad.toml'}: lam: must be <= 1 (got 5)" in r.stderr
    assert "etaa: unknown setting" in r.stderr
    (tmp_path / "broken.toml").write_text("lam = \n")
    r = _run("train", "--config", str(tmp_path / "broken.toml"))
    assert r.returncode == 2 and "not valid TOML" in r.stderr


def test_a_sweep_config_may_be_toml(tmp_path, capsys):
    from onlineq.experiments import Store

    (tmp_path / "s.toml").write_text(
        'name = "t"\nseeds = 2\n[base]\ntrials = 10\nt_trials = 5\n'
        "[base.world]\nmax_steps = 20\n[grid]\nlam = [0.0, 1.0]\n"
    )
    out = tmp_path / "store"
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--workers", "1"]) == 0
    st = Store.open(out)
    assert [r.run_id for r in st.runs] == ["lam0-s0", "lam0-s1", "lam1-s0", "lam1-s1"]
    assert st.config.base.world.max_steps == 20 and st.config.name == "t"


def test_the_registry_and_the_sweep_load_without_matplotlib():
    code = (
        "import sys\nimport onlineq.experiments as e\nfrom onlineq.cli import build_parser\n"
        "e.SweepConfig(experiments=['all'], quick=True).expand()\nbuild_parser()\n"
        "paper = {'figure_4', 'figure_5', 'table_1', 'table_2', 'figure_6', 'table_3', "
        "'figure_7', 'figure_8', 'statistics'}\n"
        "print('matplotlib' in sys.modules, paper <= set(e.REGISTRY))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.stdout.split() == ["False", "True"], r.stderr


def test_python_dash_m_onlineq_runs_the_cli():
    r = _run("--version")
    assert r.returncode == 0 and r.stdout.startswith("onlineq ")
    r = _run("reproduce", "--help")
    for name in ("figure_4", "table_3", "statistics", "--beyond", "--baselines", "--world"):
        assert name in r.stdout


def test_a_sweep_config_in_toml_is_the_same_sweep_as_in_json(tmp_path, capsys):
    from onlineq.experiments import Store

    toml = (
        'name = "t"\nseeds = 2\n[base]\ntrials = 10\nt_trials = 5\nlam = 0.25\n'
        "[base.world]\nmax_steps = 20\nray_angles_deg = [-30.0, 0.0, 30.0]\n"
        "[grid]\neta = [0.5, 2.0]\n"
    )
    data = {
        "name": "t",
        "seeds": 2,
        "base": {
            "trials": 10,
            "t_trials": 5,
            "lam": 0.25,
            "world": {"max_steps": 20, "ray_angles_deg": [-30.0, 0.0, 30.0]},
        },
        "grid": {"eta": [0.5, 2.0]},
    }
    (tmp_path / "s.toml").write_text(toml)
    (tmp_path / "s.json").write_text(json.dumps(data))
    stores = []
    for name in ("s.toml", "s.json"):
        out = tmp_path / f"store-{name}"
        assert main(["sweep", str(tmp_path / name), "--out", str(out), "--workers", "1"]) == 0
        stores.append(Store.open(out))
    a, b = stores
    assert a.config == b.config and a.config.base.world.ray_angles_deg == [-30.0, 0.0, 30.0]
    assert [r.run_id for r in a.runs] == [r.run_id for r in b.runs]
    for r in a.runs:  # the same runs, trained the same
        pd_a, pd_b = (pq.read_table(s.run_dir(r.run_id) / "log.parquet") for s in stores)
        assert pd_a.equals(pd_b)
    # a mistake in either names the file and the setting
    (tmp_path / "bad.toml").write_text("[base]\nlam = 3\n[grid]\neta = [1.0]\n")
    assert main(["sweep", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert f"error: {tmp_path / 'bad.toml'}: base.lam: must be <= 1 (got 3)" in err
    assert not (tmp_path / "x").exists()


def test_the_logs_of_a_store_join_in_one_read(tmp_path):
    """A store's logs carry run_id and trial, outcome labelled; `log_files` lists them (the
    agent files are not in the list), so one read_parquet gives every trial of the sweep."""
    import pandas as pd

    import onlineq

    cfg = tmp_path / "s.json"
    cfg.write_text(json.dumps({"base": {"trials": 12, "t_trials": 5}, "grid": {"lam": [0, 1]}}))
    out = tmp_path / "store"
    assert main(["sweep", str(cfg), "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    files = onlineq.results.log_files(out)
    assert len(files) == 2 and all(f.endswith("log.parquet") for f in files)
    trials = pd.read_parquet(files)
    assert len(trials) == 24
    assert trials.groupby("run_id", observed=True)["trial"].max().tolist() == [11, 11]
    assert isinstance(trials["outcome"].dtype, pd.CategoricalDtype)
    assert set(trials["outcome"].astype(str)) <= {"goal", "crash", "timeout"}
    df = onlineq.results.load(out)
    joined = trials.merge(df, on="run_id")
    assert sorted(set(joined["lam"])) == [0.0, 1.0] and len(joined) == 24
    pd.testing.assert_frame_equal(
        onlineq.results.logs(out).reset_index(drop=True),
        trials.reset_index(drop=True),
        check_categorical=False,
    )


def test_a_reader_that_goes_away_is_no_error(tmp_path):
    """``onlineq evaluate ... | head -1``: stdout closed before the JSON is written ends the
    command quietly (exit 141, as a shell reports SIGPIPE), with nothing on stderr."""
    out = tmp_path / "run"
    assert main(["train", "--trials", "5", "--max-steps", "20", "--out", str(out), "--quiet"]) == 0
    cmd = [sys.executable, "-m", "onlineq", "evaluate", str(out / "agent.npz"), "--rooms", "20"]
    child = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    child.stdout.close()  # the reader is gone before anything is written
    err = child.stderr.read()
    child.stderr.close()
    assert child.wait(timeout=120) == 141 and err == "", err
