"""The run directory and agent file fuzzer's parts (issue 33): the mutations of a finished `onlineq
train` run directory and of its agent file, and the three commands run on the result.

A *case* copies a small finished run directory, applies 1-3 random mutations (`MUTATORS`) and
sets up a *canary* directory beside it: the targets of every link planted (symbolic links and
hard links), copies of the run's own files, byte for byte, so a link followed would find data
that looks right. Each mutation says whether the resume must refuse it (`Effect.must_refuse`:
a link, a hard link, a FIFO, a device, an edited run record, a malformed agent) or may go on
(a deleted or damaged metrics.csv, a deleted summary, a dead writer's temporary file).

The commands: ``onlineq train --resume DIR --trials N``, ``onlineq evaluate DIR/agent.npz`` and
`onlineq.Agent.load`, in this process, each under an alarm (a hang is a failure);
`test_rundir_fuzz.py` checks the invariants.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import random
import shutil
import signal
import traceback
import zipfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

RUN_FILES = ("agent.npz", "log.parquet", "summary.json", "metrics.csv")


@dataclass
class Effect:
    """What the mutations of one case may legitimately change."""

    must_refuse: bool = False
    """The resume must be refused (exit 2, one line) and write nothing."""
    agent_bad: bool = False
    """`Agent.load` must refuse the agent file (one ValueError line)."""
    agent_edited: bool = False
    """The agent file's members were rewritten (once per case)."""
    links: int = 0
    """Symbolic and hard links planted."""
    kinds: list[str] = field(default_factory=list)
    """The mutations applied, by kind (for the counts)."""
    done: list[str] = field(default_factory=list)
    """A readable account of each mutation (for a failure's message)."""


@dataclass
class Case:
    """One fuzz case's paths and its random generator."""

    rng: random.Random
    run: Path
    canary: Path
    effect: Effect = field(default_factory=Effect)


# ---- the agent file's members ------------------------------------------------------------------


def read_members(path: Path) -> tuple[dict[str, Any], bytes]:
    """(meta as a dict, the raw ``params.npy`` member) of a valid agent file."""
    with zipfile.ZipFile(path) as z:
        meta = json.loads(str(np.load(io.BytesIO(z.read("meta.npy")))))
        return meta, z.read("params.npy")


def write_members(path: Path, meta_text: str | bytes, params: bytes, extra: bool = False) -> None:
    """An agent file of these members (``meta_text`` JSON text, or a raw ``.npy`` member)."""
    if isinstance(meta_text, str):
        b = io.BytesIO()
        np.save(b, np.array(meta_text))
        meta_raw = b.getvalue()
    else:
        meta_raw = meta_text
    path.unlink(missing_ok=True)
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("meta.npy", meta_raw)
        z.writestr("params.npy", params)
        if extra:
            z.writestr("code.pkl", b"\x80\x04K\x01.")


AGENT_EDITS = (
    "updates -1", "updates 2**70", "updates Infinity", "updates text", "updates 1.5",
    "updates null", "meta not json", "meta deep", "meta kind", "meta format", "meta list",
    "params paren", "params object", "params short", "params float32 more", "params header big",
    "extra member", "run trials text", "run trials negative", "run trials huge",
    "run wall NaN", "run seed", "run seed and checksum", "run config gone", "run list",
    "run checksum bad",
)  # fmt: skip
"""Edits of the agent file's members (each one must be refused on resume)."""
AGENT_LOAD_OK = {
    "run trials text", "run trials negative", "run trials huge", "run wall NaN", "run seed",
    "run seed and checksum", "run config gone", "run checksum bad",
}  # fmt: skip
"""Edits of the run record only: the agent itself still loads (`Agent.load` ignores it)."""


def mutate_agent(case: Case, edit: str) -> bool:
    """Rewrites ``agent.npz`` with one malformed member or an edited run record."""
    path = case.run / "agent.npz"
    if path.is_symlink() or not path.is_file() or case.effect.agent_edited:
        return False  # one edit of the members per case: a rewrite would undo the one before
    try:
        meta, params = read_members(path)
    except Exception:  # already damaged by another mutation
        return False
    if not isinstance(meta, dict) or not isinstance(meta.get("updates"), int):
        return False  # edited already ("meta list", an update count)
    rng = case.rng
    text = json.dumps(meta)
    extra = False
    run = meta.get("run")
    if edit.startswith("updates "):
        value = {"-1": "-1", "2**70": str(2**70), "Infinity": "Infinity", "text": '"5"',
                 "1.5": "1.5", "null": "null"}[edit.split()[1]]  # fmt: skip
        text = text.replace(f'"updates": {meta["updates"]}', f'"updates": {value}')
    elif edit == "meta not json":
        text = text[: rng.randrange(1, len(text) - 1)]
    elif edit == "meta deep":
        text = text.replace('"rng": ', '"rng": ' + "[" * 5000 + "]" * 5000 + ', "x": ', 1)
    elif edit == "meta kind":
        text = text.replace('"onlineq-agent"', '"onlineq-agentX"')
    elif edit == "meta format":
        bad = rng.choice(["3", "true", "2.0", '"2"'])
        text = text.replace('"format": 2', f'"format": {bad}')
    elif edit == "meta list":
        text = json.dumps([meta])
    elif edit == "params paren":
        params = params.replace(b"'shape': (", b"'shape': ((", 1)
    elif edit == "params object":
        b = io.BytesIO()
        np.save(b, np.array([1, "x"], dtype=object), allow_pickle=True)
        params = b.getvalue()
    elif edit == "params short":
        params = params[: rng.randrange(10, len(params))]
    elif edit == "params float32 more":
        b = io.BytesIO()
        np.save(b, np.zeros(10**5, dtype=np.float32))
        params = b.getvalue()
    elif edit == "params header big":
        params = params.replace(b"'shape': (", b"'shape': (4611686018427387904, ", 1)
    elif edit == "extra member":
        extra = True
    elif isinstance(run, dict) and isinstance(run.get("config"), dict):
        if edit == "run trials text":
            run["trials"] = "x"
        elif edit == "run trials negative":
            run["trials"] = -1
        elif edit == "run trials huge":
            run["trials"] = 10**30
        elif edit == "run wall NaN":
            run["wall_time"] = float("nan")
        elif edit == "run seed":
            run["config"]["seed"] = 999
        elif edit == "run seed and checksum":  # a careful editor: only summary.json tells
            run["config"]["seed"] = 999
            run.pop("config_sha256", None)
        elif edit == "run config gone":
            run.pop("config")
        elif edit == "run checksum bad":
            run["config_sha256"] = "0" * 64
        elif edit == "run list":
            meta["run"] = [run]
        text = json.dumps(meta, allow_nan=True)
    else:
        return False
    write_members(path, text, params, extra)
    case.effect.agent_edited = True
    case.effect.must_refuse = True
    case.effect.agent_bad |= edit not in AGENT_LOAD_OK
    case.effect.kinds.append(f"agent: {edit}")
    case.effect.done.append(f"agent.npz: {edit}")
    return True


# ---- the run directory's entries ---------------------------------------------------------------


def _outside_copy(case: Case, p: Path) -> Path:
    """A byte-for-byte copy of `p` in the canary directory (a link's target)."""
    target = case.canary / f"{p.name}.{case.rng.randrange(10**6)}"
    if p.is_dir() and not p.is_symlink():
        shutil.copytree(p, target)
    elif p.is_file() and not p.is_symlink() and p.stat().st_size <= 1 << 24:
        shutil.copyfile(p, target)
    else:  # never copy a sparse oversized file: it would fill the disk (or memory, in /dev/shm)
        target.write_bytes(b"canary")
    return target


FILE_OPS = (
    "symlink outside", "hard link outside", "fifo", "dev zero", "directory", "dangling",
    "truncate", "flip", "delete", "oversize", "leftover",
)  # fmt: skip
REFUSED_OPS = {"symlink outside", "hard link outside", "fifo", "dev zero", "directory", "dangling"}
"""Entries the resume must refuse whatever the file (nothing is read or written through them)."""


def mutate_file(case: Case, name: str, op: str) -> bool:
    """One damage to one run file (or a temporary file left beside them)."""
    p = case.run / name
    if not p.is_file() or p.is_symlink():
        return False
    if op in ("truncate", "flip") and p.stat().st_size > 1 << 24:
        return False  # made oversized (sparse) by an earlier mutation
    rng, eff = case.rng, case.effect
    if op in ("symlink outside", "hard link outside"):
        target = _outside_copy(case, p)
        p.unlink()
        if op == "symlink outside":
            p.symlink_to(target)
        else:
            os.link(target, p)
        eff.links += 1
    elif op == "fifo":
        p.unlink()
        os.mkfifo(p)
    elif op == "dev zero":
        p.unlink()
        p.symlink_to("/dev/zero")
        eff.links += 1
    elif op == "directory":
        p.unlink()
        p.mkdir()
        (p / "x").write_text("x")
    elif op == "dangling":
        p.unlink()
        p.symlink_to(case.canary / "nowhere")
        eff.links += 1
    elif op == "truncate":
        data = p.read_bytes()
        p.write_bytes(data[: rng.randrange(len(data))])
    elif op == "flip":
        data = bytearray(p.read_bytes())
        data[rng.randrange(len(data))] ^= 1 << rng.randrange(8)
        p.write_bytes(bytes(data))
    elif op == "delete":
        p.unlink()
    elif op == "oversize":  # sparse: past every size cap, costs no disk
        with open(p, "r+b") as f:
            f.truncate(64 << 30)
    elif op == "leftover":
        dead = 4_000_000 + rng.randrange(100_000)  # above pid_max's default: never alive
        (case.run / f".{name}.onlineq-{dead}-{rng.randrange(10**8):08d}.tmp").write_bytes(b"x")
    else:  # pragma: no cover
        raise AssertionError(op)
    # a damaged metrics.csv or summary.json, or a deleted summary, may be resumed (rewritten);
    # a damaged agent or log may not (their data is gone)
    # a flipped bit in the log may fall on bytes no value depends on (statistics, padding):
    # then the resume may go on, and invariant 5 checks that its log is the run's, bit for bit
    flip_in_log = name == "log.parquet" and op == "flip"
    if op in REFUSED_OPS or (
        name in ("agent.npz", "log.parquet") and op != "leftover" and not flip_in_log
    ):
        eff.must_refuse = True
    if name == "agent.npz" and op in ("truncate", "flip", "oversize", "fifo", "directory",
                                      "dev zero", "dangling", "delete"):  # fmt: skip
        eff.agent_bad = True
    if name == "summary.json" and op in ("truncate", "flip"):
        pass  # unreadable or another config: refused, or the record's config holds
    eff.kinds.append(op)
    eff.done.append(f"{name}: {op}")
    return True


def mutate_tensorboard(case: Case) -> bool:
    """``tensorboard`` as a link out of the run directory, or a file."""
    p = case.run / "tensorboard"
    if os.path.lexists(p):
        return False
    if case.rng.random() < 0.5:
        target = case.canary / "tb"
        target.mkdir(exist_ok=True)
        p.symlink_to(target)
        case.effect.links += 1
        what = "symlink outside"
    else:
        p.write_text("not a directory")
        what = "file"
    case.effect.must_refuse = True
    case.effect.kinds.append(f"tensorboard {what}")
    case.effect.done.append(f"tensorboard: {what}")
    return True


def mutate_summary_seed(case: Case) -> bool:
    """summary.json's config edited (its seed): the agent's record and it disagree."""
    p = case.run / "summary.json"
    if p.is_symlink() or not p.is_file():
        return False
    try:
        s = json.loads(p.read_text())
        s["config"]["seed"] += 1
    except Exception:
        return False
    p.write_text(json.dumps(s))
    case.effect.must_refuse = True
    case.effect.kinds.append("summary seed")
    case.effect.done.append("summary.json: seed")
    return True


def mutate(case: Case) -> bool:
    """One random mutation; False if it did not apply (the case then draws another)."""
    rng = case.rng
    r = rng.random()
    if r < 0.4:
        return mutate_agent(case, rng.choice(AGENT_EDITS))
    if r < 0.85:
        return mutate_file(case, rng.choice(RUN_FILES), rng.choice(FILE_OPS))
    if r < 0.93:
        return mutate_tensorboard(case)
    return mutate_summary_seed(case)


# ---- running the commands ----------------------------------------------------------------------


class HangError(Exception):
    """A command outlived its alarm."""


@contextlib.contextmanager
def alarm(seconds: int) -> Iterator[None]:
    """Raises `HangError` in this thread after `seconds` (SIGALRM)."""

    def ring(signum: int, frame: Any) -> None:
        raise HangError(f"no answer after {seconds} s")

    previous = signal.signal(signal.SIGALRM, ring)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def run_cli(argv: list[str], timeout: int) -> dict[str, Any]:
    """``onlineq ARGV`` in this process: its exit code, stderr, and any exception."""
    from contextlib import redirect_stderr, redirect_stdout

    from onlineq.cli import main

    err, out = io.StringIO(), io.StringIO()
    rc: int | None = None
    problem = ""
    try:
        with alarm(timeout), redirect_stderr(err), redirect_stdout(out):
            try:
                rc = main(argv)
            except SystemExit as e:  # argparse's usage errors
                rc = int(e.code or 0)
    except HangError as e:
        problem = f"hang: {e}"
    except BaseException:
        problem = "exception: " + traceback.format_exc(limit=3)
    return {"rc": rc, "err": err.getvalue(), "problem": problem}


def run_load(path: Path, timeout: int) -> dict[str, Any]:
    """`Agent.load`: "ok", or the one line of its ValueError, or what else happened."""
    import onlineq

    try:
        with alarm(timeout):
            onlineq.Agent.load(path)
        return {"result": "ok"}
    except ValueError as e:
        return {"result": "refused", "line": str(e)}
    except HangError as e:
        return {"result": "hang", "line": str(e)}
    except BaseException:
        return {"result": "exception", "line": traceback.format_exc(limit=3)}


def snapshot(root: Path) -> dict[str, Any]:
    """Every entry below `root`: its kind and, for a regular file, its bytes' digest."""
    import hashlib

    out: dict[str, Any] = {}
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        for name in [*dirnames, *filenames]:
            p = Path(dirpath) / name
            st = os.lstat(p)
            rel = str(p.relative_to(root))
            if os.path.islink(p):
                out[rel] = ("link", os.readlink(p))
            elif p.is_file() and st.st_size < (1 << 26):
                out[rel] = ("file", hashlib.sha256(p.read_bytes()).hexdigest())
            else:
                out[rel] = ("other", st.st_mode & 0o170000, st.st_size)
    return out


MUTATORS: tuple[Callable[[Case], bool], ...] = (mutate,)
