"""Side runs (`onlineq.experiments.sweeps.side_runs`): computed once, kept with the store,
recomputed when their spec or their file changes, the same bits for any number of workers, failures
reported after the others are kept."""

from __future__ import annotations

import importlib
import json
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from onlineq.experiments.sweeps.backends import InlineBackend
from onlineq.experiments.sweeps.side_runs import (
    MissingSideRunsError,
    SideBatch,
    SideRun,
    SideRunError,
    load_batch,
    load_side,
    run_side,
    side_compute,
    side_dir,
)
from onlineq.experiments.sweeps.spec import SweepConfig
from onlineq.experiments.sweeps.store import Store, StoreError

CALLS: list[str] = []


def square(spec: dict[str, Any], store_dir: Path) -> dict[str, np.ndarray]:
    """A side function that counts its calls (inline runs only)."""
    CALLS.append(spec["name"])
    if spec.get("fail"):
        raise RuntimeError(f"{spec['name']} fails")
    x = np.arange(spec["n"], dtype=np.float64)
    return {"x": x, "square": x**2, "total": np.asarray(float((x**2).sum()))}


@pytest.fixture
def store(tmp_path: Path) -> Store:
    return Store.create_or_open(tmp_path / "store", SweepConfig(cells=[{"trials": 2}]))


def _runs(*ns: int) -> list[SideRun]:
    return [SideRun(f"r{n}", {"name": f"r{n}", "n": n}) for n in ns]


def test_side_runs_are_computed_once_and_kept_with_the_store(store: Store) -> None:
    CALLS.clear()
    out = run_side(store, "toy", _runs(3, 4), square, workers=1)
    assert CALLS == ["r3", "r4"]
    assert np.array_equal(out["r4"]["square"], [0.0, 1.0, 4.0, 9.0]) and out["r4"]["total"] == 14.0
    assert out["r4"]["total"].shape == ()  # 0-d arrays stay 0-d
    d = side_dir(store, "toy")
    assert sorted(p.name for p in d.iterdir()) == ["r3.json", "r3.npz", "r4.json", "r4.npz"]
    record = json.loads((d / "r3.json").read_text())
    assert record["spec"] == {"name": "r3", "n": 3} and len(record["sha256"]) == 64
    again = run_side(Store.open(store.path), "toy", _runs(3, 4, 5), square, workers=1)
    assert CALLS == ["r3", "r4", "r5"]  # only the new one
    assert np.array_equal(again["r3"]["x"], out["r3"]["x"])


def test_a_changed_spec_or_file_is_recomputed_never_reused(store: Store) -> None:
    CALLS.clear()
    run_side(store, "toy", _runs(3), square, workers=1)
    d = side_dir(store, "toy")
    # another spec under the same key: recomputed
    changed = [SideRun("r3", {"name": "r3", "n": 5})]
    assert len(run_side(store, "toy", changed, square, workers=1)["r3"]["x"]) == 5
    # a flipped byte in the result: recomputed
    data = bytearray((d / "r3.npz").read_bytes())
    data[-10] ^= 0xFF
    (d / "r3.npz").write_bytes(bytes(data))
    with pytest.raises(StoreError, match="stale"):
        load_side(d, changed[0])
    run_side(store, "toy", changed, square, workers=1)
    # a result without its record (interrupted before the commit marker): recomputed
    (d / "r3.json").unlink()
    run_side(store, "toy", changed, square, workers=1)
    assert CALLS == ["r3", "r3", "r3", "r3"]
    assert load_side(d, changed[0])["total"] == 30.0


def test_failures_are_reported_after_the_others_are_kept(store: Store) -> None:
    CALLS.clear()
    runs = [*_runs(2), SideRun("bad", {"name": "bad", "n": 1, "fail": True}), *_runs(6)]
    with pytest.raises(SideRunError, match=r"1 side run.*bad: RuntimeError: bad fails"):
        run_side(store, "toy", runs, square, workers=1)
    assert CALLS == ["r2", "bad", "r6"]
    CALLS.clear()
    out = run_side(store, "toy", _runs(2, 6), square, workers=1)
    assert CALLS == [] and out["r6"]["total"] == 55.0


def test_keys_and_names_are_checked() -> None:
    with pytest.raises(ValueError, match="key"):
        SideRun("../x", {})
    with pytest.raises(ValueError, match="key"):
        SideRun(".hidden", {})


def test_duplicate_keys_are_refused(store: Store) -> None:
    with pytest.raises(ValueError, match="duplicate"):
        run_side(store, "toy", [*_runs(2), *_runs(2)], square, workers=1)


def test_the_same_bits_for_one_and_two_workers(tmp_path: Path) -> None:
    """Real side runs (tiny continuing learners) in a process pool and inline."""
    cw = importlib.import_module("onlineq.experiments.beyond.continuing_world")
    import onlineq

    runs = [
        SideRun(
            f"{rule}-s{seed}",
            {
                "config": onlineq.TrainConfig(rule=rule, seed=seed).model_dump(mode="json"),
                "steps": 1500,
                "window": 500,
                "t_steps": 600,
                "continuing": cw.CONTINUING,
            },
        )
        for rule in ("mcql", "standard")
        for seed in (1, 2)
    ]
    got = []
    for k, workers in enumerate((1, 2)):
        st = Store.create_or_open(tmp_path / f"s{k}", SweepConfig(cells=[{"trials": 2}]))
        got.append(run_side(st, "cw", runs, cw._learn, workers=workers))
    for key in got[0]:
        for name in ("goals", "crashes", "payoff", "updates"):
            assert np.array_equal(got[0][key][name], got[1][key][name]), (key, name)
    assert not np.array_equal(got[0]["mcql-s1"]["payoff"], got[0]["standard-s1"]["payoff"])


def test_nothing_is_read_through_a_link(store: Store, tmp_path: Path) -> None:
    from onlineq.experiments.sweeps.store import LayoutError

    CALLS.clear()
    run_side(store, "toy", _runs(3), square, workers=1)
    d = side_dir(store, "toy")
    # a result replaced by a link to a planted file with the same bytes: stale, recomputed
    planted = tmp_path / "planted.npz"
    planted.write_bytes((d / "r3.npz").read_bytes())
    (d / "r3.npz").unlink()
    (d / "r3.npz").symlink_to(planted)
    with pytest.raises(StoreError, match="stale"):
        load_side(d, _runs(3)[0])
    run_side(store, "toy", _runs(3), square, workers=1)
    assert CALLS == ["r3", "r3"] and not (d / "r3.npz").is_symlink()
    assert planted.read_bytes()  # the link's target untouched
    # an experiment's directory that is a link out of the store: refused
    outside = tmp_path / "outside"
    outside.mkdir()
    (store.path / "side" / "linked").symlink_to(outside)
    with pytest.raises(LayoutError, match="not a directory of the store"):
        run_side(store, "linked", _runs(2), square, workers=1)
    assert not any(outside.iterdir())


_SLOW_MODULE = """
import time
import numpy as np

def nap(spec, store_dir):
    time.sleep(spec["sleep"])
    return {"slept": np.asarray(float(spec["sleep"]))}
"""

_SIDE_CHILD = """
import sys
from onlineq.experiments.sweeps.registry import Runs, experiment
from onlineq.experiments.sweeps.runner import run_sweep
from onlineq.experiments.sweeps.side_runs import SideBatch, SideRun
from onlineq.experiments.sweeps.spec import SweepConfig
from slow_side import nap
runs = [SideRun("quick", {{"sleep": 0}})]
runs += [SideRun(f"slow{{k}}", {{"sleep": 600}}) for k in range(6)]
experiment(
    "naps", "naps", group="beyond", runs=Runs(full=(), quick=()),
    side=lambda st: [SideBatch("naps", nap, tuple(runs))],
)(lambda st, out: None)
try:
    run_sweep(SweepConfig(experiments=["naps"], quick=True), {out!r}, workers=2, progress=False)
except KeyboardInterrupt as e:
    print(f"interrupted: {{type(e).__name__}}", flush=True)
    sys.exit(130)
"""


def test_ctrl_c_stops_a_sweeps_side_runs_at_once_and_keeps_the_finished(tmp_path: Path) -> None:
    """Ctrl-C (the process group's SIGINT) during the side runs of a sweep stops their workers
    as it stops the sweep's runs, instead of waiting for every queued one (6 × 600 s here): a
    hang fails by the timeout; the sweep says it was interrupted (`SweepInterrupted`), the side
    run that finished is kept, the interrupted ones are not complete, the store's lock is free."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from onlineq.experiments.sweeps.side_runs import side_state

    (tmp_path / "slow_side.py").write_text(_SLOW_MODULE)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))
    out = tmp_path / "sweep"
    child = subprocess.Popen(
        [sys.executable, "-c", _SIDE_CHILD.format(out=str(out))],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    quick = SideRun("quick", {"sleep": 0})
    d = out / "side" / "naps"
    deadline = time.monotonic() + 120
    while not d.is_dir() or side_state(d, quick)[0] != "complete":
        if child.poll() is not None:
            pytest.fail(f"the child ended early: {child.stderr.read()}")
        assert time.monotonic() < deadline, "the quick side run never completed"
        time.sleep(0.1)
    os.killpg(child.pid, signal.SIGINT)  # as a terminal's Ctrl-C
    try:
        stdout, err = child.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, signal.SIGKILL)
        child.communicate()
        pytest.fail("side runs did not stop within 60 s of Ctrl-C")
    assert child.returncode == 130 and "interrupted: SweepInterrupted" in stdout, err
    assert "Traceback" not in err, err  # the workers end quietly
    assert side_state(d, quick)[0] == "complete"
    assert all(
        side_state(d, SideRun(f"slow{k}", {"sleep": 600}))[0] != "complete" for k in range(6)
    )
    with _toy_experiment("naps", lambda st: []), Store.open(out).lock():
        pass  # the sweep's lock was released: taken here without waiting


@contextmanager
def _toy_experiment(name: str, side: Any) -> Iterator[None]:
    """`name` registered for the test's length: no store runs, the side runs of `side`, an
    analysis that only reads them."""
    from onlineq.experiments.analysis.experiment_result import ExperimentResult
    from onlineq.experiments.sweeps.registry import REGISTRY, Runs, experiment

    def analyse(st: Store, out: Path) -> ExperimentResult:
        for batch in side(st):
            load_batch(st, batch)
        return ExperimentResult(name, name, "", "", "", "read", None, [], {})

    experiment(name, name, group="beyond", runs=Runs(full=(), quick=()), side=side)(analyse)
    try:
        yield
    finally:
        REGISTRY.pop(name, None)


def _cw_runs(n: int) -> tuple[SideRun, ...]:
    """Tiny continuing learners (a side function of the package: importable by any worker)."""
    cw = importlib.import_module("onlineq.experiments.beyond.continuing_world")
    import onlineq

    return tuple(
        SideRun(
            f"mcql-s{seed}",
            {
                "config": onlineq.TrainConfig(seed=seed).model_dump(mode="json"),
                "steps": 600,
                "window": 200,
                "t_steps": 240,
                "continuing": cw.CONTINUING,
            },
        )
        for seed in range(n)
    )


def _cw_batches(st: Store) -> list[SideBatch]:
    cw = importlib.import_module("onlineq.experiments.beyond.continuing_world")
    return [SideBatch("side_toy", cw._learn, _cw_runs(3))]


class _Spy(InlineBackend):
    """The inline backend, noting the jobs it is given."""

    def __init__(self) -> None:
        self.labels: list[str] = []

    def run_jobs(self, jobs: Any, on_done: Any) -> None:
        self.labels += [j.label for j in jobs]
        super().run_jobs(jobs, on_done)


@pytest.mark.parametrize("backend", ["spy", "local", "ray"])
def test_a_sweep_computes_the_declared_side_runs_on_its_backend(
    tmp_path: Path, backend: str
) -> None:
    """`run_sweep` hands the side runs an experiment declares to its own backend (the spy sees
    them as its jobs; local processes and Ray compute the same bits); a second sweep and the
    analysis compute nothing."""
    if backend == "ray":
        pytest.importorskip("ray")
    from onlineq.experiments.analysis.analyse import run_experiments
    from onlineq.experiments.sweeps.runner import run_sweep

    runner: Any = _Spy() if backend == "spy" else backend
    with _toy_experiment("side_toy", _cw_batches):
        cfg = SweepConfig(experiments=["side_toy"], quick=True)
        rep = run_sweep(cfg, tmp_path / "s", backend=runner, workers=2, progress=False)
        assert rep.total == 0 and rep.side_failed == []
        st = Store.open(tmp_path / "s")
        if backend == "spy":
            assert runner.labels == [f"side_toy/mcql-s{k}" for k in range(3)]
        d = side_dir(st, "side_toy")
        got = {r.key: load_side(d, r) for r in _cw_runs(3)}
        inline = run_side(
            Store.create_or_open(tmp_path / "inline", cfg),
            "side_toy",
            _cw_runs(3),
            _cw_batches(st)[0].fn,
            workers=1,
        )
        for key, arrays in inline.items():
            assert np.array_equal(arrays["payoff"], got[key]["payoff"]), key
        records = {p: p.stat().st_mtime_ns for p in d.glob("*.json")}
        again = run_sweep(cfg, tmp_path / "s", backend=_Spy(), progress=False)
        assert again.side_failed == []
        run_experiments(st, tmp_path / "out")
        assert {p: p.stat().st_mtime_ns for p in d.glob("*.json")} == records


def test_an_analysis_of_missing_side_runs_raises_and_computes_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """`onlineq plot` of a store whose side runs the sweep has not computed (here: a store of
    `tabular_rules`, created, never swept): one line naming the missing run and the command,
    the exit code of a store error, and no side run computed or directory made."""
    from onlineq.cli import main
    from onlineq.experiments import REGISTRY, experiment_sweep

    tr = importlib.import_module("onlineq.experiments.beyond.tabular_rules")
    path = tmp_path / "store"
    st = Store.create_or_open(path, experiment_sweep([REGISTRY["tabular_rules"]], quick=True))
    capsys.readouterr()
    assert main(["plot", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert "side run tabular_rules/" in err and "is missing" in err and "onlineq sweep" in err
    assert not (path / "side").exists()
    with pytest.raises(MissingSideRunsError, match=r"tabular_rules/.* is missing"):
        tr.tabular_rules(st, tmp_path / "out")
    assert not (path / "side").exists() and not (tmp_path / "out" / "tabular_rules.md").exists()


def test_side_compute_sums_the_recorded_wall_times_of_every_experiment(store: Store) -> None:
    assert side_compute(store) == (0, 0.0)  # no side directory yet
    run_side(store, "toy", _runs(3, 4), square, workers=1)
    run_side(store, "other", _runs(2), square, workers=1)
    records = [*side_dir(store, "toy").glob("*.json"), *side_dir(store, "other").glob("*.json")]
    walls = [json.loads(p.read_text())["wall_time"] for p in records]
    count, seconds = side_compute(store)
    assert count == 3 and seconds == pytest.approx(sum(walls)) and seconds > 0
    # a record that does not parse is not counted; the header's report says what it sums
    (side_dir(store, "toy") / "r3.json").write_text("{")
    assert side_compute(store)[0] == 2
