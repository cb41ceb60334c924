"""Backends: local 1 vs 2 workers and Ray vs local give the same bits; divergence and failures."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from exp_helpers import assert_same_store, tiny

import onlineq
from onlineq.config import TrainConfig
from onlineq.experiments.sweeps.backends import LocalBackend, make_backend
from onlineq.experiments.sweeps.runner import SweepError, run_sweep
from onlineq.experiments.sweeps.spec import SweepConfig
from onlineq.experiments.sweeps.store import Store


def _cfg() -> SweepConfig:
    return SweepConfig(
        base=tiny(trials=30), grid={"mode": ["online", "replay"], "rule": ["mcql", "qlambda"]}
    )


def test_one_and_two_local_workers_give_identical_stores(tmp_path: Path) -> None:
    run_sweep(_cfg(), tmp_path / "w1", workers=1, progress=False)
    run_sweep(_cfg(), tmp_path / "w2", workers=2, progress=False)
    assert_same_store(tmp_path / "w1", tmp_path / "w2")


def test_ray_and_local_give_identical_stores(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    run_sweep(_cfg(), tmp_path / "local", backend="local", workers=2, progress=False)
    rep = run_sweep(_cfg(), tmp_path / "ray", backend="ray", workers=2, progress=False)
    assert len(rep.ran) == 4
    assert_same_store(tmp_path / "local", tmp_path / "ray")
    import ray

    assert not ray.is_initialized()  # the private local instance was shut down
    sessions = Store.open(tmp_path / "ray").sessions()
    assert sessions[-1]["backend"] == "ray" and sessions[-1]["workers"] == 2


def diverging_train(cfg: TrainConfig) -> Any:
    """Real training, with lam = 1 runs reported as diverged at trial 10 (arrays cut there)."""
    res = onlineq.train(cfg)
    if cfg.lam == 1.0:
        for name in ("payoff", "outcome", "steps", "updates", "temperature"):
            setattr(res, name, getattr(res, name)[:10])
        res.diverged_at = 10
    return res


def failing_train(cfg: TrainConfig) -> Any:
    """Real training, except that eta = 3 raises."""
    if cfg.eta == 3.0:
        raise FloatingPointError("boom at eta 3")
    return onlineq.train(cfg)


def test_diverged_runs_are_recorded_and_the_sweep_goes_on(tmp_path: Path) -> None:
    cfg = SweepConfig(base=tiny(), grid={"lam": [0.0, 1.0, 0.5]})
    rep = run_sweep(cfg, tmp_path / "s", workers=2, progress=False, train_fn=diverging_train)
    assert rep.diverged == [("lam1-s0", 10)]
    st = Store.open(tmp_path / "s")
    s = st.summary("lam1-s0")
    assert (s["status"], s["diverged_at"], s["trials"], s["successful"]) == (
        "diverged",
        10,
        10,
        False,
    )
    assert s["final_payoff"] is None
    assert [st.summary(r)["status"] for r in ("lam0-s0", "lam0.5-s0")] == ["ok", "ok"]
    # a diverged run is complete: a re-run keeps it
    assert run_sweep(cfg, tmp_path / "s", workers=1, progress=False).ran == []


def test_a_failing_run_is_reported_the_others_complete_and_a_rerun_retries_it(
    tmp_path: Path,
) -> None:
    cfg = SweepConfig(base=tiny(), grid={"eta": [1.0, 3.0, 2.0]})
    with pytest.raises(SweepError, match="FAILED eta3-s0: FloatingPointError: boom at eta 3"):
        run_sweep(cfg, tmp_path / "s", workers=2, progress=False, train_fn=failing_train)
    st = Store.open(tmp_path / "s")
    assert {k: v.state for k, v in st.scan().items()} == {
        "eta1-s0": "complete",
        "eta3-s0": "missing",
        "eta2-s0": "complete",
    }
    rep = run_sweep(cfg, tmp_path / "s", workers=2, progress=False)
    assert rep.ran == ["eta3-s0"] and sorted(rep.skipped) == ["eta1-s0", "eta2-s0"]
    failed = [s for s in Store.open(tmp_path / "s").sessions() if s["failed"]]
    assert failed and failed[0]["failed"][0][0] == "eta3-s0"


def test_backend_arguments_are_checked() -> None:
    with pytest.raises(ValueError, match="workers = 0"):
        LocalBackend(0)
    with pytest.raises(ValueError, match="backend = 'slurm'"):
        make_backend("slurm")
    with pytest.raises(ValueError, match="address: only for backend 'ray'"):
        make_backend("local", address="10.0.0.1:6379")


def test_summaries_match_between_backends_in_every_field_but_timing(tmp_path: Path) -> None:
    """Every run's stored summary, from one and from two workers, equals the summary of the same
    config trained directly (`summarise_run`), field by field, wall time aside."""
    from onlineq.summary import RunSummary, summarise_run

    run_sweep(_cfg(), tmp_path / "a", workers=1, progress=False)
    run_sweep(_cfg(), tmp_path / "b", workers=2, progress=False)
    fields = set(RunSummary.model_fields) - {"wall_time"}
    for spec in Store.open(tmp_path / "a").runs:
        direct = summarise_run(onlineq.train(spec.config), spec.config.trials).model_dump()
        for store in ("a", "b"):
            stored = json.loads((tmp_path / store / f"runs/{spec.run_id}/summary.json").read_text())
            assert {k: stored[k] for k in fields} == {k: direct[k] for k in fields}, (
                store,
                spec.run_id,
            )
            assert stored["config"] == spec.config.model_dump(mode="json")
    assert len(fields) >= 15  # every measure, not two of them
