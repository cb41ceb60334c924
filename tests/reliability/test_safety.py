"""Safety (issue 6): agent and result files load without running code (no pickle); paths in
configs and run ids cannot escape the output directory; the Ray backend starts a private local
instance bound to 127.0.0.1 without the dashboard unless an address is given.

Also part of this row:
``tests/experiments/test_exp_store.py::test_run_paths_never_escape_the_store``.
"""

from __future__ import annotations

import json
import pickle
import re
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from exp_helpers import tiny
from hypothesis import given, settings
from hypothesis import strategies as st

import onlineq
import onlineq.results
from onlineq.experiments.sweeps import backends
from onlineq.experiments.sweeps.runner import run_sweep
from onlineq.experiments.sweeps.spec import SweepConfig, make_run_id
from onlineq.experiments.sweeps.store import Store, StoreError, check_run, run_dir, sha256_file

REPO = Path(__file__).resolve().parents[2]


class _Planted:
    """An object whose unpickling would leave a mark: proof that a loader ran code."""

    def __init__(self, mark: Path) -> None:
        self.mark = mark

    def __reduce__(self) -> tuple[Any, ...]:
        return (Path.write_text, (self.mark, "code ran"))


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("safety") / "store"
    run_sweep(SweepConfig(base=tiny(), grid={"lam": [0.0, 1.0]}), path, workers=1, progress=False)
    return path


@pytest.fixture
def no_pickle(monkeypatch: pytest.MonkeyPatch) -> None:
    """Any use of pickle to load fails the test."""

    def refuse(*_a: Any, **_k: Any) -> Any:
        raise AssertionError("pickle was used to load a file")

    monkeypatch.setattr(pickle, "load", refuse)
    monkeypatch.setattr(pickle, "loads", refuse)
    monkeypatch.setattr(pickle, "Unpickler", refuse)


def test_agent_and_result_files_load_without_pickle(store: Path, no_pickle: None) -> None:
    st_ = Store.open(store)
    df, logs = onlineq.results.load(store, logs=True)
    assert set(df.state) == {"complete"} and len(logs) == 2
    for spec in st_.runs:
        agent = onlineq.Agent.load(st_.agent_path(spec.run_id))
        assert (agent.config["lam"], agent.config["eta"]) == (spec.config.lam, spec.config.eta)
        assert len(st_.log(spec.run_id)["payoff"]) == spec.config.trials


@pytest.mark.parametrize("member", ["meta", "params"])
def test_a_crafted_agent_file_with_an_object_array_is_refused_without_running_it(
    tmp_path: Path, member: str
) -> None:
    mark = tmp_path / "mark"
    good = onlineq.Agent(seed=0).save(tmp_path / "good.npz")
    with np.load(good, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    arrays[member] = np.array([_Planted(mark)], dtype=object)
    evil = tmp_path / "evil.npz"
    np.savez(evil, **arrays)  # np.savez pickles object arrays
    with pytest.raises(ValueError, match="agent file"):
        onlineq.Agent.load(evil)
    assert not mark.exists()
    # sanity: the planted object does run when unpickled, so the test can fail
    with np.load(evil, allow_pickle=True) as z:
        z[member]
    assert mark.read_text() == "code ran"


def test_a_store_whose_agent_file_was_swapped_for_a_pickle_never_runs_it(
    store: Path, tmp_path: Path
) -> None:
    path = tmp_path / "store"
    shutil.copytree(store, path)
    mark = tmp_path / "mark"
    rid = "lam1-s0"
    d = path / "runs" / rid
    np.savez(d / "agent.npz", meta=np.array([_Planted(mark)], dtype=object))
    # even with the checksum forged to match, loading refuses and runs nothing
    summary = json.loads((d / "summary.json").read_text())
    summary["files"]["agent.npz"] = sha256_file(d / "agent.npz")
    from onlineq.experiments.sweeps.store import write_summary

    write_summary(d, summary)
    assert check_run(path, rid).state == "complete"
    with pytest.raises(ValueError, match="agent file"):
        onlineq.Agent.load(Store.open(path).agent_path(rid))
    assert not mark.exists()


def test_no_loader_in_the_package_can_unpickle() -> None:
    """No ``allow_pickle=True``, ``pickle.load(s)``, ``eval``/``exec`` or unsafe YAML anywhere."""
    bad = re.compile(
        r"allow_pickle\s*=\s*True|pickle\.loads?\(|\bUnpickler\b|\beval\(|\bexec\(|yaml\.load\(|"
        r"read_pickle|joblib\.load|torch\.load|dill\."
    )
    hits = [
        f"{p.relative_to(REPO)}:{n}: {line.strip()}"
        for p in sorted((REPO / "python" / "onlineq").rglob("*.py"))
        for n, line in enumerate(p.read_text("utf-8").splitlines(), 1)
        if bad.search(line.split("#", 1)[0])
    ]
    assert not hits, "\n".join(hits)


# ---- paths cannot escape the output directory ------------------------------------------------


def _outside(tmp_path: Path) -> set[Path]:
    return {p for p in tmp_path.rglob("*") if "store" not in p.relative_to(tmp_path).parts[:1]}


def test_a_sweep_name_with_path_characters_writes_only_inside_the_store(tmp_path: Path) -> None:
    before = _outside(tmp_path)
    cfg = SweepConfig(name="../../escape/../x", base=tiny(trials=5), grid={"lam": [0.5]})
    run_sweep(cfg, tmp_path / "store", workers=1, progress=False)
    assert _outside(tmp_path) == before
    assert all(
        p.resolve().is_relative_to((tmp_path / "store").resolve())
        for p in (tmp_path / "store").rglob("*")
    )


@settings(max_examples=200, deadline=None)
@given(
    cell=st.dictionaries(
        st.text(min_size=1, max_size=12),
        st.one_of(st.text(max_size=12), st.floats(allow_nan=False), st.integers(), st.booleans()),
        min_size=1,
        max_size=4,
    ),
    replicate=st.integers(0, 10_000),
)
def test_run_ids_from_any_cell_are_plain_names_inside_the_store(
    cell: dict[str, Any], replicate: int
) -> None:
    rid = make_run_id(cell, replicate)
    assert re.fullmatch(r"[A-Za-z0-9._+-]+", rid) and rid not in (".", "..")
    root = Path("/nonexistent-store")
    assert run_dir(root, rid).parent == (root / "runs").resolve()


@pytest.mark.parametrize("bad", ["../../escape", "/etc", "a/../../b", "..", ".x"])
def test_a_tampered_manifest_with_an_escaping_run_id_is_refused_and_nothing_is_written(
    store: Path, tmp_path: Path, bad: str
) -> None:
    path = tmp_path / "store"
    shutil.copytree(store, path)
    m = json.loads((path / "manifest.json").read_text())
    m["runs"][0]["run_id"] = bad
    (path / "manifest.json").write_text(json.dumps(m))
    before = _outside(tmp_path)
    with pytest.raises(StoreError, match="run id"):
        onlineq.results.load(path)
    with pytest.raises(StoreError):
        run_sweep(SweepConfig(base=tiny(), grid={"lam": [0.0, 1.0]}), path, progress=False)
    assert _outside(tmp_path) == before


def test_a_summary_listing_a_file_outside_its_run_is_never_read(
    store: Path, tmp_path: Path
) -> None:
    path = tmp_path / "store"
    shutil.copytree(store, path)
    d = path / "runs" / "lam0-s0"
    secret = tmp_path / "secret"
    secret.write_text("not yours")
    summary = json.loads((d / "summary.json").read_text())
    summary["files"] = {"../../../secret": sha256_file(secret)}
    from onlineq.experiments.sweeps.store import write_summary

    write_summary(d, summary)
    chk = check_run(path, "lam0-s0")
    assert chk.state == "corrupt" and "missing" in chk.reason


def test_a_run_directory_symlinked_outside_the_store_is_never_followed(
    store: Path, tmp_path: Path
) -> None:
    """The link is the run's corrupt entry: reported, unlinked (its target untouched), redone."""
    path = tmp_path / "store"
    shutil.copytree(store, path)
    victim = tmp_path / "victim"
    shutil.copytree(path / "runs" / "lam1-s0", victim)  # a whole copy: following it would pass
    (victim / "precious.txt").write_text("mine")
    listing = {p.name: p.read_bytes() for p in victim.iterdir()}
    shutil.rmtree(path / "runs" / "lam1-s0")
    (path / "runs" / "lam1-s0").symlink_to(victim, target_is_directory=True)
    assert check_run(path, "lam1-s0").state == "corrupt"
    rep = run_sweep(
        SweepConfig(base=tiny(), grid={"lam": [0.0, 1.0]}), path, workers=1, progress=False
    )
    assert rep.ran == ["lam1-s0"] and rep.redone[0][:2] == ("lam1-s0", "corrupt")
    assert {p.name: p.read_bytes() for p in victim.iterdir()} == listing
    assert (path / "runs" / "lam1-s0").is_dir() and not (path / "runs" / "lam1-s0").is_symlink()


# ---- Ray starts private, local, without dashboard --------------------------------------------


class _FakeRay:
    def __init__(self) -> None:
        self.calls: list[dict[str, Any]] = []
        self.initialized = False

    def init(self, **kwargs: Any) -> None:
        self.calls.append(kwargs)
        self.initialized = True

    def is_initialized(self) -> bool:
        return self.initialized


@pytest.fixture
def fake_ray(monkeypatch: pytest.MonkeyPatch) -> _FakeRay:
    import sys

    fake = _FakeRay()
    monkeypatch.setitem(sys.modules, "ray", fake)
    monkeypatch.setenv("RAY_ADDRESS", "10.1.2.3:6379")  # must not be joined without an address
    return fake


def test_ray_without_an_address_starts_a_private_local_instance_on_localhost(
    fake_ray: _FakeRay,
) -> None:
    assert backends.RayBackend(workers=3)._init() is True  # it owns (and will shut down) Ray
    (kw,) = fake_ray.calls
    assert kw["address"] == "local"  # never $RAY_ADDRESS or a running `ray start` cluster
    assert kw["_node_ip_address"] == "127.0.0.1"
    assert kw["include_dashboard"] is False
    assert kw["num_cpus"] == 3
    assert not {"dashboard_host", "ray_client_server_port"} & set(kw)
    # the CLI without --address builds the same backend
    b = backends.make_backend("ray", workers=2)
    assert isinstance(b, backends.RayBackend) and b.address is None


def test_ray_with_an_address_connects_to_it_and_starts_nothing(fake_ray: _FakeRay) -> None:
    assert backends.RayBackend(address="ray://head:10001")._init() is True
    (kw,) = fake_ray.calls
    assert kw["address"] == "ray://head:10001"
    assert "num_cpus" not in kw and "_node_ip_address" not in kw and "include_dashboard" not in kw


def test_ray_already_initialised_is_used_as_it_is(fake_ray: _FakeRay) -> None:
    fake_ray.initialized = True
    assert backends.RayBackend()._init() is False  # not ours: not shut down after
    assert fake_ray.calls == []
