"""The run directory and agent file fuzzer (issue 33): random damage to a finished `onlineq train`
run directory and its agent file (`rundir_fuzz`), then ``train --resume``, ``evaluate`` and
`Agent.load`, each under an alarm.

Invariants, checked for every case:

1. nothing hangs (each command answers within `TIMEOUT` s) and nothing raises: no traceback, no
   exception but `Agent.load`'s one-line `ValueError`;
2. nothing outside the run directory is read or written: the canary directory (the targets of
   every symbolic and hard link planted) is unchanged byte for byte;
3. the resume exits 0, or 2 with one line; a mutation that must be refused (a link, a hard link,
   a FIFO, a device, a directory, a damaged agent or log, an edited run record or summary
   config) is refused;
4. a refused resume writes nothing (the run directory is as it was, but for a dead writer's
   temporary files, which any start removes);
5. a resume that went on gives the uninterrupted run bit for bit (its log and its weights: no
   mixed seeds), with no temporary file left and metrics.csv a regular file equal to the log;
6. ``evaluate`` exits 0, or 2 with one line, and 2 (with `Agent.load` refusing) whenever the agent
   file itself is malformed.

By default (CI) 60 cases with seed 33 (a few seconds); ``ONLINEQ_FUZZ_CASES`` and
``ONLINEQ_FUZZ_SEED`` change them (``--fuzz-long`` or ``ONLINEQ_FUZZ_LONG=1``: 2,000 cases). The
figures are printed (``-s`` shows them); docs/reliability.md gives a long run's.
"""

from __future__ import annotations

import csv
import os
import random
import shutil
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rundir_fuzz
from rundir_fuzz import Case, run_cli, run_load, snapshot

import onlineq
from onlineq.experiments.sweeps.store import read_log

CASES = 60
LONG_CASES = 2000
SEED = 33
TIMEOUT = 20
TRIALS, MORE = 300, 340
"""The pristine run's trials, and the resume's."""
INVARIANTS = 6


def _n_cases(config: pytest.Config) -> int:
    if os.environ.get("ONLINEQ_FUZZ_CASES"):
        return int(os.environ["ONLINEQ_FUZZ_CASES"])
    long = config.getoption("--fuzz-long") or os.environ.get("ONLINEQ_FUZZ_LONG") == "1"
    return LONG_CASES if long else CASES


def _scratch(tmp_path: Path) -> Path:
    """The fuzzer's directory: pytest's, on disk. Not /dev/shm: a regression that followed a
    planted link or read a sparse 64 GiB member would fill the machine's memory there."""
    return tmp_path


def _run_args(out: Path, trials: int) -> list[str]:
    return ["train", "--trials", str(trials), "--seed", "7", "--out", str(out), "--quiet"]


def _pristine(work: Path) -> tuple[Path, dict[str, np.ndarray], np.ndarray]:
    """A finished run of `TRIALS` trials, and the log and weights of one of `MORE`."""
    run, ref = work / "pristine" / "run", work / "reference" / "run"
    assert run_cli(_run_args(run, TRIALS), TIMEOUT)["rc"] == 0
    assert run_cli(_run_args(ref, MORE), TIMEOUT)["rc"] == 0
    return run, read_log(ref / "log.parquet"), onlineq.Agent.load(ref / "agent.npz")._core.params()


def _new_case(pristine: Path, work: Path, seed: int, i: int) -> Case:
    case = Case(random.Random(f"{seed}-{i}"), work / "run", work / "canary")
    shutil.copytree(pristine, case.run, symlinks=True)
    case.canary.mkdir()
    (case.canary / "precious.txt").write_text("the user's")
    want = case.rng.choices([1, 2, 3], weights=[60, 25, 15])[0]
    for _ in range(30):
        if len(case.effect.done) >= want:
            break
        rundir_fuzz.mutate(case)
    return case


def _one_line(res: dict[str, Any], command: str) -> str | None:
    lines = res["err"].strip().splitlines()
    if len(lines) != 1 or not lines[0].startswith(f"onlineq {command}: error: "):
        return f"{command} exit {res['rc']} without one error line: {res['err'][:400]!r}"
    return None


def _is_leftover(name: str) -> bool:
    return ".onlineq-" in name and name.startswith(".")


def check(
    case: Case,
    res: dict[str, Any],
    canary: dict[str, Any],
    before: dict[str, Any],
    reference: tuple[dict[str, np.ndarray], np.ndarray],
) -> list[str]:
    """The invariants (see the module) violated by one case."""
    eff, v = case.effect, []
    for name in ("resume", "evaluate"):
        if res[name]["problem"]:
            v.append(f"{name}: {res[name]['problem']}")
        if "Traceback" in res[name]["err"]:
            v.append(f"{name}: a traceback: {res[name]['err'][-400:]}")
    if res["load"]["result"] not in ("ok", "refused"):
        v.append(f"Agent.load: {res['load']['result']}: {res['load']['line']}")
    elif res["load"]["result"] == "refused" and "\n" in res["load"]["line"]:
        v.append(f"Agent.load: a multi-line error: {res['load']['line']!r}")
    if snapshot(case.canary) != canary:
        v.append("the canary (a link's target) changed: written through a link")
    rc = res["resume"]["rc"]
    if rc not in (0, 2):
        v.append(f"resume exit {rc}")
    if rc == 2:
        problem = _one_line(res["resume"], "train")
        v += [problem] if problem else []
        after = {k: x for k, x in snapshot(case.run).items() if not _is_leftover(k)}
        if after != {k: x for k, x in before.items() if not _is_leftover(k)}:
            v.append("a refused resume changed the run directory")
    elif eff.must_refuse:
        v.append("the resume went on although it must be refused")
    if rc == 0:
        log, params = reference
        mine = read_log(case.run / "log.parquet")
        if any(not np.array_equal(mine[k], log[k]) for k in log):
            v.append("the resumed log differs from the uninterrupted run's")
        if not np.array_equal(onlineq.Agent.load(case.run / "agent.npz")._core.params(), params):
            v.append("the resumed weights differ from the uninterrupted run's")
        with open(case.run / "metrics.csv", newline="") as f:
            rows = list(csv.reader(f))
        if len(rows) != MORE + 1 or (case.run / "metrics.csv").is_symlink():
            v.append(f"metrics.csv: {len(rows)} rows, not the run's {MORE} + header")
        left = [p.name for p in case.run.iterdir() if _is_leftover(p.name)]
        if left:
            v.append(f"temporary files left behind: {left}")
    erc = res["evaluate"]["rc"]
    if erc not in (0, 2):
        v.append(f"evaluate exit {erc}")
    elif erc == 2:
        problem = _one_line(res["evaluate"], "evaluate")
        v += [problem] if problem else []
    if eff.agent_bad and (erc != 2 or res["load"]["result"] != "refused"):
        v.append(f"a malformed agent file was used (evaluate exit {erc}, load {res['load']})")
    return v


class Stats:
    """The figures of one fuzz run (printed, and in docs/reliability.md)."""

    def __init__(self) -> None:
        self.cases = self.mutations = self.links = self.refused = self.resumed = 0
        self.agents_refused = 0
        self.kinds: dict[str, int] = {}
        self.failures: list[str] = []

    def add(self, case: Case, res: dict[str, Any]) -> None:
        self.cases += 1
        self.mutations += len(case.effect.done)
        self.links += case.effect.links
        self.refused += res["resume"]["rc"] == 2
        self.resumed += res["resume"]["rc"] == 0
        self.agents_refused += res["load"]["result"] == "refused"
        for k in case.effect.kinds:
            self.kinds[k] = self.kinds.get(k, 0) + 1

    def text(self, seed: int, seconds: float) -> str:
        total = self.cases + len(self.failures)
        kinds = ", ".join(f"{k} {n}" for k, n in sorted(self.kinds.items()))
        return (
            f"run directory fuzz (seed {seed}, {seconds:.0f} s): {total} cases; in the "
            f"{self.cases} that passed, {self.mutations} mutations, all {INVARIANTS} invariants "
            f"held, {self.links} links planted, {self.refused} resumes refused in one line, "
            f"{self.resumed} resumed bit-identical, {self.agents_refused} agent files refused "
            f"by Agent.load\n  mutations by kind: {kinds}"
        )


def test_the_run_directory_fuzzer_finds_no_violation(
    tmp_path: Path, pytestconfig: pytest.Config
) -> None:
    seed = int(os.environ.get("ONLINEQ_FUZZ_SEED", SEED))
    n = _n_cases(pytestconfig)
    scratch = _scratch(tmp_path)
    t0 = time.perf_counter()
    stats = Stats()
    try:
        pristine, *reference = _pristine(scratch)
        for i in range(n):
            work = scratch / f"case-{i}"
            work.mkdir()
            case = _new_case(pristine, work, seed, i)
            canary, before = snapshot(case.canary), snapshot(case.run)
            res = {
                "load": run_load(case.run / "agent.npz", TIMEOUT),
                "evaluate": run_cli(
                    ["evaluate", str(case.run / "agent.npz"), "--rooms", "3"], TIMEOUT
                ),
                "resume": run_cli(
                    ["train", "--resume", str(case.run), "--trials", str(MORE), "--quiet"],
                    TIMEOUT,
                ),
            }
            problems = check(case, res, canary, before, (reference[0], reference[1]))
            if problems:
                stats.failures.append(f"case {i} ({'; '.join(case.effect.done)}): {problems}")
            else:
                stats.add(case, res)
            shutil.rmtree(work)
    finally:
        if scratch != tmp_path:
            shutil.rmtree(scratch, ignore_errors=True)
    print("\n" + stats.text(seed, time.perf_counter() - t0))
    assert not stats.failures, "\n".join(stats.failures[:10])
    assert stats.cases == n
    # the fuzz reached what it is for: links refused, edited records refused, resumes going on
    assert stats.links and stats.refused and stats.resumed and stats.agents_refused
