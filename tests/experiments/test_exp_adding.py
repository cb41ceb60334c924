"""Adding an experiment: the example of docs/experiments.md, registered as it is written there,
runs through `onlineq reproduce --quick` and gets its section; groups select from the registry."""

from __future__ import annotations

import json
import re
import sys
import types
from collections.abc import Iterator
from pathlib import Path

import pytest

from onlineq.cli import main
from onlineq.experiments import REGISTRY, SweepConfig

DOC = Path(__file__).parents[2] / "docs" / "experiments.md"


def _example() -> str:
    text = DOC.read_text("utf-8")
    section = text.split("## Adding an experiment", 1)[1]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)  # type: ignore[union-attr]


@pytest.fixture
def toy() -> Iterator[types.ModuleType]:
    """The documented example, registered for the test (and unregistered after)."""
    module = types.ModuleType("onlineq_doc_robot_size")
    sys.modules[module.__name__] = module
    try:
        exec(compile(_example(), str(DOC), "exec"), module.__dict__)
        yield module
    finally:
        REGISTRY.pop("robot_size", None)
        sys.modules.pop(module.__name__, None)


def test_the_documented_experiment_runs_through_reproduce_quick(
    toy: types.ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    exp = REGISTRY["robot_size"]
    assert exp.group == "beyond" and list(REGISTRY)[-1] == "robot_size"
    out = tmp_path / "rep"
    args = ["reproduce", "--quick", "--experiment", "robot_size", "--out", str(out)]
    assert main([*args, "--workers", "2", "--no-progress"]) == 0
    assert "4 runs, 0 already complete, 4 run now" in capsys.readouterr().out
    md = (out / "report.md").read_text()
    assert md.count("**Verdict.**") == 1 and "## Beyond the paper: robot size and crashes" in md
    assert "Figure 4" not in md  # with --experiment, only the named ones
    assert json.loads((out / "robot_size.json").read_text()) == {}  # no data, its table only
    # its runs: the declared cells, 2 seeds each (its minimum), with the base override in the id
    manifest = json.loads((out / "store" / "manifest.json").read_text())
    ids = [r["run_id"] for r in manifest["runs"]]
    assert ids == [
        "trials20-max_steps30-robot_radius0.1-s0",
        "trials20-max_steps30-robot_radius0.1-s1",
        "trials20-max_steps30-robot_radius0.4-s0",
        "trials20-max_steps30-robot_radius0.4-s1",
    ]
    assert {r["config"]["world"]["robot_radius"] for r in manifest["runs"]} == {0.1, 0.4}
    assert all(r["config"]["trials"] == 20 for r in manifest["runs"])
    # the table counts the crashes of the store's runs
    crashes = {}
    for r in manifest["runs"]:
        summary = json.loads((out / "store" / "runs" / r["run_id"] / "summary.json").read_text())
        key = r["config"]["world"]["robot_radius"]
        crashes[key] = crashes.get(key, 0) + summary["crashes"]
    for radius, n in crashes.items():
        assert f"| {radius:g} | {n} |" in md


def test_groups_select_from_the_registry(
    toy: types.ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # --beyond adds the toy to the paper's experiments: one sweep with both their runs
    cfg = SweepConfig(experiments=["all", "robot_size"], quick=True)
    assert "robot_size" in cfg.experiment_names and len(cfg.expand()) == 57 + 4
    # the CLI runs the toy alone (an unknown --group is exit 2 there: issue 33, point 10)
    out = tmp_path / "toy"
    args = ["reproduce", "--quick", "--experiment", "robot_size"]
    assert main([*args, "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    assert "Beyond the paper: robot size" in (out / "report.md").read_text()


def test_a_group_with_nothing_registered_selects_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "none"
    # the CLI refuses a group it does not know (issue 33, point 10); Python selects nothing
    assert main(["reproduce", "--quick", "--group", "nothing_here", "--experiment", "x"]) == 2
    assert "--group: unknown group 'nothing_here'" in capsys.readouterr().err
    from onlineq.reproduce import reproduce

    assert reproduce(out, quick=True, groups=["nothing_here"], progress=False) is None
    printed = capsys.readouterr().out
    assert "no experiment registered in group 'nothing_here'" in printed
    assert "nothing selected" in printed and not out.exists()


def test_registering_checks_the_declaration() -> None:
    from onlineq.experiments.sweeps.registry import Runs, experiment

    runs = Runs(full=({"eta": 1.0},), quick=({"eta": 1.0},))
    with pytest.raises(ValueError, match="exactly one of runs and uses"):
        experiment("x_study", "X", runs=runs, uses=["figure_4"])
    with pytest.raises(ValueError, match="lowercase"):
        experiment("X-Study", "X", runs=runs)
    with pytest.raises(ValueError, match="not registered"):
        experiment("x_study", "X", uses=["figure_99"])
    with pytest.raises(ValueError, match="registered twice"):
        experiment("figure_4", "again", runs=runs)(lambda store, out: None)
    with pytest.raises(ValueError, match="seeds"):
        Runs(full=(), quick=(), seeds=0)
    assert "x_study" not in REGISTRY


def test_reproduce_flags_and_the_default_output_directory() -> None:
    from onlineq.cli import build_parser
    from onlineq.cli.experiments import _selection
    from onlineq.reproduce import default_out

    def selection(*argv: str) -> tuple[list[str], list[str], list[str]]:
        return _selection(build_parser().parse_args(["reproduce", *argv]))

    assert selection() == (["paper"], [], [])
    assert selection("--beyond", "--baselines") == (
        ["paper", "beyond", "baselines"],
        [],
        ["beyond", "baselines"],
    )
    assert selection("--experiment", "table_3") == ([], ["table_3"], ["table_3"])
    assert selection("--group", "calibration") == (["paper", "calibration"], [], ["calibration"])
    assert default_out() == Path("out/reproduce")
    assert default_out(True, "circle", ["beyond"]) == Path("out/reproduce-quick-circle-beyond")


def test_more_seeds_gives_the_named_full_cells_more_replicates() -> None:
    from onlineq.experiments.sweeps.registry import Runs, experiment

    a, b = {"lam": 0.0}, {"lam": 1.0}
    runs = Runs(full=(a, b), quick=(a,), seeds=2, base={"trials": 20}, more_seeds=((b, 3),))
    assert runs.cell_seeds(False) == [({"trials": 20, **a}, 2), ({"trials": 20, **b}, 3)]
    assert runs.cell_seeds(True) == [({"trials": 20, **a}, 2)]  # quick: the least only
    with pytest.raises(ValueError, match="not one of the full cells"):
        Runs(full=(a,), quick=(a,), more_seeds=((b, 3),))
    with pytest.raises(ValueError, match="must be >= seeds"):
        Runs(full=(a,), quick=(a,), seeds=2, more_seeds=((a, 1),))
    try:
        experiment("more_seeds_toy", "toy", group="beyond", runs=runs)(lambda st, out: None)
        reps = [r.replicate for r in SweepConfig(experiments=["more_seeds_toy"]).expand()]
        assert reps == [0, 1, 0, 1, 2]
        # a sweep's own --seeds still raises every cell
        assert len(SweepConfig(experiments=["more_seeds_toy"], seeds=4).expand()) == 8
    finally:
        REGISTRY.pop("more_seeds_toy", None)
