"""Side runs (`onlineq.experiments.sweeps.side_runs`): computed once, kept with the store,
recomputed when their spec or their file changes, the same bits for any number of workers, failures
reported after the others are kept."""

from __future__ import annotations

import importlib
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from onlineq.experiments.sweeps.side_runs import (
    SideRun,
    SideRunError,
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
from onlineq.experiments.sweeps.side_runs import SideRun, run_side
from onlineq.experiments.sweeps.store import Store
from slow_side import nap
runs = [SideRun("quick", {{"sleep": 0}})]
runs += [SideRun(f"slow{{k}}", {{"sleep": 600}}) for k in range(6)]
try:
    run_side(Store.open({store!r}), "naps", runs, nap, workers=2)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(130)
"""


def test_ctrl_c_stops_side_runs_at_once_and_keeps_the_finished(
    store: Store, tmp_path: Path
) -> None:
    """Ctrl-C (the process group's SIGINT) during side runs stops their workers instead of
    waiting for every queued run (6 × 600 s here): a hang fails by the timeout; the run that
    finished is kept, the interrupted ones are not complete."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from onlineq.experiments.sweeps.side_runs import side_state

    (tmp_path / "slow_side.py").write_text(_SLOW_MODULE)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), *sys.path]))
    code = _SIDE_CHILD.format(store=str(store.path))
    child = subprocess.Popen(
        [sys.executable, "-c", code],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    quick = SideRun("quick", {"sleep": 0})
    d = side_dir(store, "naps", create=True)
    deadline = time.monotonic() + 120
    while side_state(d, quick)[0] != "complete":
        if child.poll() is not None:
            pytest.fail(f"the child ended early: {child.stderr.read()}")
        assert time.monotonic() < deadline, "the quick side run never completed"
        time.sleep(0.1)
    os.killpg(child.pid, signal.SIGINT)  # as a terminal's Ctrl-C
    try:
        out, err = child.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(child.pid, signal.SIGKILL)
        child.communicate()
        pytest.fail("side runs did not stop within 60 s of Ctrl-C")
    assert child.returncode == 130 and "interrupted" in out, err
    assert "Traceback" not in err, err  # the workers end quietly
    assert side_state(d, quick)[0] == "complete"
    assert all(
        side_state(d, SideRun(f"slow{k}", {"sleep": 600}))[0] != "complete" for k in range(6)
    )


def test_default_workers_sets_the_pool_of_side_runs_that_ask_for_none(
    store: Store, monkeypatch: pytest.MonkeyPatch
) -> None:
    """`reproduce --workers 1` reaches the side runs: inside `default_workers(1)` they run inline
    (the counting function sees them), beating $ONLINEQ_SIDE_WORKERS; an explicit `workers`
    beats both; outside, the old default is back."""
    from onlineq.experiments.sweeps.side_runs import _workers, default_workers

    monkeypatch.setenv("ONLINEQ_SIDE_WORKERS", "2")
    CALLS.clear()
    with default_workers(1):
        run_side(store, "toy", _runs(3, 4), square)
        assert _workers(None, 10) == 1 and _workers(3, 10) == 3
        with default_workers(None):  # None changes nothing
            assert _workers(None, 10) == 1
    assert CALLS == ["r3", "r4"]
    assert _workers(None, 10) == 2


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
