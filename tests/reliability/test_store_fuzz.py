"""The store fuzzer (issue 15): random damage to a small finished store, then ``load``, ``report``
and a resume, each case in a forked child under a timeout (`store_fuzz`).

Invariants, checked for every case:

1. nothing hangs (the child ends within `TIMEOUT` s) and nothing crashes;
2. nothing outside the store is read, written or deleted: the canary directory beside it (the
   targets of every link planted) is unchanged byte for byte, and a run behind a link is never
   reported complete (so the link was not followed);
3. every mutated run is reported corrupt (partial, missing) or redone, never presented as
   complete with wrong data: a run ``load`` calls complete has exactly the pristine row (every
   summary field and config column), and after a resume every run not reported failed is
   complete with the pristine log, weights and summary;
4. every untouched run is kept as it was: complete on ``load``, and after the resume its three
   files are the pristine bytes (never recomputed);
5. exit codes and messages are clean: no traceback anywhere; ``report`` exits 0, or 2 with one
   line when the store itself is refused (only after a mutation of the manifest, an own directory
   or the store lock); the resume exits 0, 2 with one line (same condition, or the store lock
   held: and then the store is unchanged), or 1 naming only runs whose lock is unusable.

By default 200 cases (about 300 mutations, under a minute); ``--fuzz-long`` (or
``ONLINEQ_FUZZ_LONG=1``) runs 3,000. ``ONLINEQ_FUZZ_SEED`` changes the seed,
``ONLINEQ_FUZZ_CASES`` the number of cases. The figures of the run are printed (``-s`` shows them).
"""

from __future__ import annotations

import hashlib
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import store_fuzz
from exp_helpers import tiny
from store_fuzz import RUN_FILES, Case, snapshot

from onlineq.experiments.sweeps.runner import run_sweep
from onlineq.experiments.sweeps.spec import SweepConfig

CASES = 200
"""Cases per ordinary run (1-3 mutations each)."""
LONG_CASES = 3000
"""Cases with ``--fuzz-long``."""
SEED = 15
TIMEOUT = 30.0
"""Seconds a case's three commands may take before the case counts as a hang."""
VOLATILE = ("wall_time", "attempt", "files", "summary_sha256")


def _sweep() -> SweepConfig:
    return SweepConfig(
        base=tiny(trials=8, max_steps=15), grid={"lam": [0.0, 1.0], "eta": [0.5, 1.0]}
    )


def _fingerprint(run: Path) -> dict[str, Any]:
    """What must be equal in a redone run: log bytes, weights, summary but its volatile fields."""
    summary = json.loads((run / "summary.json").read_text())
    with np.load(run / "agent.npz", allow_pickle=False) as z:
        params = z["params"].tobytes()
    return {
        "log": hashlib.sha256((run / "log.parquet").read_bytes()).hexdigest(),
        "params": hashlib.sha256(params).hexdigest(),
        "summary": {k: v for k, v in summary.items() if k not in VOLATILE},
    }


class Pristine:
    """The finished store every case copies, with what the invariants compare against."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.cfg = path.parent / "sweep.json"
        path.parent.mkdir(parents=True)
        self.cfg.write_text(json.dumps(_sweep().canonical()))
        run_sweep(_sweep(), path, workers=1, progress=False)
        loaded = store_fuzz.load_rows(str(path))
        assert loaded["ok"]
        self.rows: dict[str, dict[str, Any]] = loaded["rows"]
        self.runs = list(self.rows)
        self.fingerprints = {r: _fingerprint(path / "runs" / r) for r in self.runs}
        self.bytes = {
            r: {n: (path / "runs" / r / n).read_bytes() for n in RUN_FILES} for r in self.runs
        }


class Zygote:
    """The process that forks one child per case (see `store_fuzz.zygote`)."""

    def __init__(self) -> None:
        here = str(Path(__file__).parent)
        code = f"import sys; sys.path[:0] = [{here!r}]; import store_fuzz; store_fuzz.zygote()"
        self.proc = subprocess.Popen(
            [sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )

    def run(self, req: dict[str, Any]) -> str:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(json.dumps(req) + "\n")
        self.proc.stdin.flush()
        return str(json.loads(self.proc.stdout.readline())["status"])

    def close(self) -> None:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.close()
        self.proc.wait(timeout=30)
        self.proc.stdout.close()


def _clean(res: dict[str, Any], what: str) -> list[str]:
    text = res["out"] + res["err"]
    if res["escaped"] is not None:
        return [f"{what}: an exception escaped the CLI:\n{res['escaped']}"]
    if "Traceback" in text:
        return [f"{what}: a traceback in its output:\n{text}"]
    return []


def _one_line(res: dict[str, Any], what: str) -> list[str]:
    lines = res["err"].strip().splitlines()
    if len(lines) != 1 or not lines[0].startswith(f"onlineq {what}: error: "):
        return [f"{what}: exit 2 without exactly one error line: {res['err']!r}"]
    return []


def _report_states(out: Path) -> dict[str, str]:
    rows = {}
    for line in (out / "report.md").read_text().splitlines():
        cells = [c.strip() for c in line.split("|")]
        if len(cells) > 3 and cells[1] and not cells[1].startswith(("run", "---")):
            rows[cells[1]] = cells[2]
    return rows


def check(
    case: Case,
    pristine: Pristine,
    res: dict[str, Any],
    canary: dict[str, Any],
    store: dict[str, Any],
    out: Path,
) -> list[str]:
    """Every violated invariant of one case (see the module docstring)."""
    eff, v = case.effect, []
    now = snapshot(case.canary)
    if now != canary:
        changed = sorted(k for k in set(now) | set(canary) if now.get(k) != canary.get(k))
        v.append(
            f"the canary beside the store changed (written or deleted through a link): {changed}"
        )
    load = res["load"]
    if not load["ok"]:
        if "StoreError" not in load["error"]:
            v.append(f"load raised {load['error'][0]}: {load['message']}\n{load['traceback']}")
        elif not eff.store_level:
            v.append(f"load refused the store after no store-level mutation: {load['message']}")
        elif "\n" in load["message"]:
            v.append(f"load's message is not one line: {load['message']!r}")
    else:
        rows = load["rows"]
        for rid, row in rows.items():
            if row["state"] != "complete":
                continue
            if row != pristine.rows.get(rid):
                ref = pristine.rows.get(rid, {})
                wrong = {k: (row.get(k), ref.get(k)) for k in row if row.get(k) != ref.get(k)}
                v.append(f"load presents {rid} as complete with wrong data: {wrong}")
            if rid in eff.not_complete:
                v.append(f"load presents {rid} as complete although it was damaged or linked")
        for rid in set(pristine.runs) - eff.touched:
            if rid in rows and rows[rid]["state"] != "complete":
                v.append(f"untouched run {rid} is {rows[rid]['state']}: {rows[rid]['reason']}")
            if rid not in rows and not eff.store_level:
                v.append(f"untouched run {rid} is gone from load")
    rep = res["report"]
    v += _clean(rep, "report")
    if rep["rc"] == 0:
        if not load["ok"]:
            v.append("report wrote a report of a store that load refused")
        else:
            states = {
                r: ("complete" if s in ("ok", "diverged") else s)
                for r, s in _report_states(out).items()
            }
            want = {r: row["state"] for r, row in load["rows"].items()}
            if states != want:
                v.append(f"report's states {states} are not load's {want}")
    elif rep["rc"] == 2:
        v += _one_line(rep, "report")
        if load["ok"]:
            v.append(f"report refused a store that load read: {rep['err']}")
    else:
        v.append(f"report exit code {rep['rc']}: {rep['err']}")
    v += _check_sweep(case, pristine, res, store)
    return v


def _check_sweep(
    case: Case, pristine: Pristine, res: dict[str, Any], before: dict[str, Any]
) -> list[str]:
    eff, sw, v = case.effect, res["sweep"], []
    v += _clean(sw, "sweep")
    rc = sw["rc"]
    failed = {
        line.split()[1].rstrip(":")
        for line in sw["err"].splitlines()
        if line.strip().startswith("FAILED ")
    }
    if rc == 2:
        v += _one_line(sw, "sweep")
        if not (eff.store_level or eff.sweep_refusal):
            v.append(f"the resume refused the store after no store-level mutation: {sw['err']}")
        if snapshot(case.store) != before:
            v.append("the resume refused the store but changed it")
        return v
    if rc == 1:
        if not failed or not failed <= eff.lock_broken:
            locks = sorted(eff.lock_broken)
            v.append(f"the resume failed {sorted(failed)} (unusable locks: {locks}): {sw['err']}")
    elif rc != 0:
        return [*v, f"the resume exit code {rc}: {sw['err']}"]
    after = res["after"]
    if not after["ok"]:
        return [*v, f"load after the resume raised: {after['message']}"]
    for rid in pristine.runs:
        state = after["rows"].get(rid, {}).get("state")
        if rid in failed:
            continue
        if state != "complete":
            v.append(f"after the resume {rid} is {state}")
            continue
        run = case.store / "runs" / rid
        if _fingerprint(run) != pristine.fingerprints[rid]:
            v.append(f"after the resume {rid} differs from the pristine run")
        if rid not in eff.touched and rid not in eff.lock_broken:
            kept = {n: (run / n).read_bytes() for n in RUN_FILES}
            if kept != pristine.bytes[rid]:
                v.append(f"untouched run {rid} was rewritten by the resume")
    leftovers = [p.name for p in case.store.glob("runs/*/.*")]
    if leftovers:
        v.append(f"temporary files left behind: {leftovers}")
    return v


def _scratch(tmp_path: Path) -> Path:
    """Where the cases live: a fresh directory in ``/dev/shm`` when there is one (a resume
    fsyncs every file it writes; in memory that costs nothing), else `tmp_path`."""
    shm = Path("/dev/shm")
    if shm.is_dir() and os.access(shm, os.W_OK):
        return Path(tempfile.mkdtemp(prefix="onlineq-store-fuzz-", dir=shm))
    return tmp_path


def _n_cases(config: pytest.Config) -> int:
    if os.environ.get("ONLINEQ_FUZZ_CASES"):
        return int(os.environ["ONLINEQ_FUZZ_CASES"])
    long = config.getoption("--fuzz-long") or os.environ.get("ONLINEQ_FUZZ_LONG") == "1"
    return LONG_CASES if long else CASES


def _new_case(pristine: Pristine, work: Path, seed: int, i: int) -> Case:
    """A copy of the pristine store with 1-3 random mutations, and its canary."""
    case = Case(random.Random(f"{seed}-{i}"), work / "store", work / "canary", pristine.runs)
    shutil.copytree(pristine.path, case.store, symlinks=True)
    case.canary.mkdir()
    (case.canary / "precious.txt").write_text("the user's")
    want = case.rng.choices([1, 2, 3], weights=[60, 25, 15])[0]
    for _ in range(20):
        if len(case.effect.done) >= want:
            break
        store_fuzz.mutate(case)
    return case


def _run(zygote: Zygote, case: Case, pristine: Pristine, work: Path) -> tuple[list[str], Any]:
    """Runs one case's commands in a child; returns the violated invariants and the results."""
    canary, before = snapshot(case.canary), snapshot(case.store)
    req = {
        "store": str(case.store),
        "cfg": str(pristine.cfg),
        "out": str(work / "out"),
        "result": str(work / "result.json"),
        "timeout": TIMEOUT,
    }
    try:
        status = zygote.run(req)
    finally:
        for fd in case.held:
            os.close(fd)
    if status != "done":
        return [f"the commands did not finish: {status} (after {TIMEOUT:g} s: a hang)"], None
    res = json.loads(Path(req["result"]).read_text())
    if "crashed" in res:
        return [f"the child crashed: {res['crashed']}"], None
    return check(case, pristine, res, canary, before, work / "out"), res


class Stats:
    """The figures of one fuzz run (printed at the end, and in docs/reliability.md)."""

    def __init__(self) -> None:
        self.cases = self.mutations = self.links = self.redone = self.refused = 0
        self.kinds: dict[str, int] = {}
        self.failures: list[str] = []

    def add(self, case: Case, res: Any) -> None:
        self.cases += 1
        self.mutations += len(case.effect.done)
        self.links += case.effect.links
        self.redone += res["sweep"]["out"].count("redoing ")
        self.refused += res["sweep"]["rc"] == 2
        for m in case.effect.done:
            op = m.split(": ")[-1].split(" of ")[0]
            self.kinds[op] = self.kinds.get(op, 0) + 1

    def text(self, seed: int, seconds: float) -> str:
        total = self.cases + len(self.failures)
        return (
            f"store fuzz (seed {seed}, {seconds:.0f} s): {total} cases; in the {self.cases} that "
            f"passed, {self.mutations} mutations, all {INVARIANTS} invariants held, "
            f"{self.links} links refused, {self.redone} runs redone, {self.refused} "
            "resumes refused (store-level damage)\n  mutations by kind: "
            + ", ".join(f"{k} {n}" for k, n in sorted(self.kinds.items()))
        )


INVARIANTS = 5
"""The invariants of the module docstring, each checked in every case."""


def test_the_store_survives_random_damage(
    tmp_path: Path, pytestconfig: pytest.Config, capsys: pytest.CaptureFixture[str]
) -> None:
    seed = int(os.environ.get("ONLINEQ_FUZZ_SEED", SEED))
    keep_going = os.environ.get("ONLINEQ_FUZZ_KEEP_GOING") == "1"
    pristine = Pristine(tmp_path / "pristine" / "store")
    zygote = Zygote()
    stats = Stats()
    t0 = time.monotonic()
    scratch = _scratch(tmp_path)
    try:
        for i in range(_n_cases(pytestconfig)):
            work = scratch / f"case{i}"
            case = _new_case(pristine, work, seed, i)
            violations, res = _run(zygote, case, pristine, work)
            if violations:
                what = f"case {i} (seed {seed}): " + "; ".join(case.effect.done)
                stats.failures.append(f"{what}:\n" + "\n".join(violations))
                if not keep_going:
                    break
            else:
                stats.add(case, res)
            shutil.rmtree(work)
    finally:
        zygote.close()
        if scratch != tmp_path:
            shutil.rmtree(scratch, ignore_errors=True)
    with capsys.disabled():
        print("\n" + stats.text(seed, time.monotonic() - t0))
        if keep_going:
            print(f"  {len(stats.failures)} failing cases; first lines:")
            for f in stats.failures:
                print("   ", " | ".join(f.splitlines()[:2])[:300])
    assert not stats.failures, stats.failures[0]
    assert stats.links > 0 and stats.redone > 0
