"""The store fuzzer's parts (issue 15): the mutations, the child that runs ``load``, ``report``
and a resume on a mutated store, and the zygote process that forks one child per case under a
timeout.
`test_store_fuzz.py` drives them and checks the invariants.

A *case* copies a small finished store, applies 1-3 random mutations to it (`MUTATORS`), and sets
up a *canary* directory beside it (the targets of the links pointing out of the store: copies of
the store's own files and directories, byte for byte, so that a link followed would find data
that looks right). Each mutation says what it may legitimately change (`Effect`): which runs it
touched, which must not be reported complete, whether the store as a whole may be refused, which
runs' locks are unusable. The invariants are checked against that.

The zygote is a fresh interpreter that imports onlineq once and forks a child per case (fast, and
no thread of the test process is ever forked). The child limits its address space, runs the
three commands, and writes what they returned as JSON; the zygote kills it if it outlives the
timeout (a hang).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import random
import shutil
import signal
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

RUN_FILES = ("summary.json", "log.parquet", "agent.npz")
LINK_OPS = ("link_inside", "link_outside", "link_dangling", "dev_zero")
"""Operations that put a symbolic link into the store (counted as "links refused")."""


@dataclass
class Effect:
    """What the mutations of one case may legitimately change."""

    touched: set[str] = field(default_factory=set)
    """Runs whose files, directory, manifest entry or lock were mutated."""
    not_complete: set[str] = field(default_factory=set)
    """Runs that must not be reported complete (their data is damaged or behind a link)."""
    store_level: bool = False
    """The store itself may be refused (manifest, own directories, store lock)."""
    sweep_refusal: bool = False
    """The resume (only) may be refused: the store lock is held."""
    lock_broken: set[str] = field(default_factory=set)
    """Runs whose lock cannot be taken (not a regular file, or held by a live process)."""
    links: int = 0
    """Symbolic links planted."""
    done: list[str] = field(default_factory=list)
    """A readable account of each mutation (for a failure's message)."""


@dataclass
class Case:
    """One fuzz case's paths and its random generator."""

    rng: random.Random
    store: Path
    canary: Path
    runs: list[str]
    effect: Effect = field(default_factory=Effect)
    held: list[int] = field(default_factory=list)
    """File descriptors holding live locks during the commands (closed after)."""


# ---- mutations -------------------------------------------------------------------------------


def _clear(p: Path) -> None:
    if p.is_symlink() or (p.exists() and not p.is_dir()):
        p.unlink()
    elif p.is_dir():
        shutil.rmtree(p)


def _real_path(case: Case, rel: str) -> Path | None:
    """`store/rel` if no component of it below the store is a link (a mutation never writes
    through one: the canary must only change if the code under test changes it)."""
    p = case.store
    for part in Path(rel).parts:
        if p.is_symlink() or (p != case.store and not p.is_dir()):
            return None
        p = p / part
    return p


def _outside_copy(case: Case, p: Path) -> Path:
    """A copy of `p` (file or directory) in the canary, under a fresh name."""
    dest = case.canary / f"{len(list(case.canary.iterdir()))}-{p.name}"
    if p.is_dir() and not p.is_symlink():
        shutil.copytree(p, dest, symlinks=True)
    elif p.is_file() and not p.is_symlink():
        shutil.copy2(p, dest)
    else:
        dest.write_bytes(b"not the original")
    return dest


def _deep_text(rng: random.Random) -> str:
    n = rng.choice([100_000, rng.randint(70, 900)])
    if rng.random() < 0.5:
        return "[" * n + "]" * n
    return '{"a": ' * n + "1" + "}" * n


def mutate_file(case: Case, rel: str, op: str) -> bool:
    """Applies `op` to the file `store/rel`; False if it cannot apply (then nothing changed)."""
    p = _real_path(case, rel)
    if p is None:
        return False
    rng = case.rng
    exists = p.is_file() and not p.is_symlink()
    if op in ("truncate", "extend", "flip") and not (exists and p.stat().st_size > 0):
        return False
    if op == "truncate":
        data = p.read_bytes()
        p.write_bytes(data[: rng.randrange(len(data))])
    elif op == "extend":
        with open(p, "ab") as f:
            f.write(rng.randbytes(rng.randint(1, 2000)))
    elif op == "flip":
        data = bytearray(p.read_bytes())
        for _ in range(rng.randint(1, 8)):
            data[rng.randrange(len(data))] ^= rng.randint(1, 255)
        p.write_bytes(bytes(data))
    elif op == "delete":
        if not os.path.lexists(p):
            return False
        _clear(p)
    elif op == "link_inside":
        others = [q for q in case.store.rglob("*") if q.is_file() and not q.is_symlink() and q != p]
        if not others:
            return False
        target = rng.choice(others)
        _clear(p)
        p.symlink_to(os.path.relpath(target, p.parent))
    elif op == "link_outside":
        target = _outside_copy(case, p)
        _clear(p)
        p.symlink_to(target)
    elif op == "link_dangling":
        _clear(p)
        p.symlink_to(case.canary / f"never-created-{rng.randrange(10**6)}")
    elif op == "dev_zero":
        _clear(p)
        p.symlink_to("/dev/zero")
    elif op == "fifo":
        _clear(p)
        os.mkfifo(p)
    elif op == "directory":
        _clear(p)
        p.mkdir()
        if rng.random() < 0.5:
            (p / "inside").write_text("x")
    elif op == "deep":
        _clear(p)
        p.write_text(_deep_text(rng))
    elif op == "stale":  # the record of a holder long dead, and no lock held
        _clear(p)
        dead = {"pid": 4_000_000 + rng.randrange(10**6), "host": "gone", "command": "x",
                "since": "2001-01-01T00:00:00"}  # fmt: skip
        p.write_text(json.dumps(dead))
    else:
        raise AssertionError(op)
    return True


def mutate_dir(case: Case, rel: str, op: str) -> bool:
    """Applies `op` to the directory `store/rel`."""
    p = _real_path(case, rel)
    if p is None or not (p.is_dir() and not p.is_symlink()):
        return False
    rng = case.rng
    if op == "delete":
        shutil.rmtree(p)
    elif op == "link_outside":
        target = _outside_copy(case, p)
        shutil.rmtree(p)
        p.symlink_to(target, target_is_directory=True)
    elif op == "link_inside":
        others = [q for q in p.parent.iterdir() if q.is_dir() and not q.is_symlink() and q != p]
        if not others:
            return False
        shutil.rmtree(p)
        p.symlink_to(rng.choice(others).name, target_is_directory=True)
    elif op == "file":
        shutil.rmtree(p)
        p.write_text("not a directory")
    elif op == "fifo":
        shutil.rmtree(p)
        os.mkfifo(p)
    elif op == "swap":
        others = [q for q in p.parent.iterdir() if q.is_dir() and not q.is_symlink() and q != p]
        if not others:
            return False
        q = rng.choice(others)
        tmp = p.with_name(".swap")
        p.rename(tmp)
        q.rename(p)
        tmp.rename(q)
        case.effect.touched.add(q.name)  # may be swapped back later: judged by its data
    else:
        raise AssertionError(op)
    return True


FILE_OPS = ("truncate", "extend", "flip", "delete", "fifo", "directory", "deep", *LINK_OPS)
DIR_OPS = ("delete", "link_outside", "link_inside", "file", "fifo", "swap")


def _manifest_edit(case: Case) -> bool:
    """Edits one field of a valid manifest (the JSON stays valid)."""
    p = _real_path(case, "manifest.json")
    if p is None or not p.is_file() or p.is_symlink():
        return False
    try:
        m = json.loads(p.read_text())
        runs = m["runs"]
    except (ValueError, KeyError, TypeError, RecursionError):
        return False
    rng, eff = case.rng, case.effect
    i, j = rng.sample(range(len(runs)), 2)
    edit = rng.choice(["eta", "seed", "cell", "swap", "duplicate", "rename", "drop", "sweep",
                       "version", "extra", "deep value"])  # fmt: skip
    rid = runs[i]["run_id"]
    eff.touched |= {rid, runs[j]["run_id"]}
    if edit == "eta":
        runs[i]["config"]["eta"] = runs[i]["config"]["eta"] + 0.25
    elif edit == "seed":
        runs[i]["seed"] += 1
    elif edit == "cell":
        runs[i]["cell"]["lam"] = 0.5
    elif edit == "swap":
        runs[i]["config"], runs[j]["config"] = runs[j]["config"], runs[i]["config"]
        eff.not_complete.add(runs[j]["run_id"])
    elif edit == "duplicate":
        runs[j] = json.loads(json.dumps(runs[i]))
    elif edit == "rename":
        runs[i]["run_id"] = f"renamed-{rng.randrange(1000)}"
        eff.not_complete.add(runs[i]["run_id"])
    elif edit == "drop":
        del runs[i]
    elif edit == "sweep":
        m["sweep"]["base"]["eta"] = 3.0
    elif edit == "version":
        m["format_version"] = rng.choice([0, 3, "1", None])
    elif edit == "extra":
        m["extra"] = {"x": 1}
    else:
        runs[i]["cell"]["lam"] = json.loads("[" * 300 + "]" * 300)
    if edit in ("eta", "seed", "cell", "swap"):
        eff.not_complete.add(rid)
    eff.done.append(f"manifest: {edit} of {rid}")
    p.write_text(json.dumps(m))
    return True


def _live_lock(case: Case, rel: str) -> bool:
    """Holds an flock on `store/rel` (a regular file or absent) from this process, with a holder
    record like onlineq's, for as long as the commands run."""
    import fcntl

    p = _real_path(case, rel)
    if p is None or (os.path.lexists(p) and not (p.is_file() and not p.is_symlink())):
        return False
    if not p.parent.is_dir() or p.parent.is_symlink():
        return False
    fd = os.open(p, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o666)
    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    record = {"pid": os.getpid(), "host": "fuzz", "command": "fuzz", "since": "now"}
    os.ftruncate(fd, 0)
    os.pwrite(fd, json.dumps(record).encode(), 0)
    case.held.append(fd)
    return True


def mutate(case: Case) -> bool:
    """One random mutation of the case's store; records its effect. False if none applied."""
    rng, eff, runs = case.rng, case.effect, case.runs
    kind = rng.choices(
        ["run_file", "run_dir", "own_dir", "manifest", "manifest_edit", "session", "run_lock",
         "store_lock"],
        weights=[40, 12, 6, 8, 10, 6, 12, 6],
    )[0]  # fmt: skip
    rid = rng.choice(runs)
    if kind == "run_file":
        name, op = rng.choice(RUN_FILES), rng.choice(FILE_OPS)
        if op == "deep" and name != "summary.json":
            op = "flip"
        ok = mutate_file(case, f"runs/{rid}/{name}", op)
        if ok:
            eff.touched.add(rid)
            eff.not_complete.add(rid)
            eff.links += op in LINK_OPS
            eff.done.append(f"runs/{rid}/{name}: {op}")
        return ok
    if kind == "run_dir":
        op = rng.choice(DIR_OPS)
        ok = mutate_dir(case, f"runs/{rid}", op)
        if ok:
            eff.touched.add(rid)
            if op != "swap":
                eff.not_complete.add(rid)
            eff.links += op.startswith("link")
            eff.done.append(f"runs/{rid}: {op}")
        return ok
    if kind == "own_dir":
        name, op = rng.choice(["runs", "locks", "sessions"]), rng.choice(DIR_OPS[:5])
        ok = mutate_dir(case, name, op)
        if ok:
            if name == "runs":
                eff.touched |= set(runs)
                eff.not_complete |= set(runs)
            if op != "delete":
                eff.store_level = True
            eff.links += op.startswith("link")
            eff.done.append(f"{name}/: {op}")
        return ok
    if kind == "manifest":
        op = rng.choice(FILE_OPS)
        ok = mutate_file(case, "manifest.json", op)
        if ok:
            eff.store_level = True
            eff.links += op in LINK_OPS
            eff.done.append(f"manifest.json: {op}")
        return ok
    if kind == "manifest_edit":
        ok = _manifest_edit(case)
        if ok:
            eff.store_level = True
        return ok
    if kind == "session":
        sessions = _real_path(case, "sessions")
        if sessions is None or not sessions.is_dir():
            return False
        names = [q.name for q in sessions.iterdir()] or ["new.json"]
        rel, op = f"sessions/{rng.choice(names)}", rng.choice(FILE_OPS)
        ok = mutate_file(case, rel, op)
        if ok:
            eff.links += op in LINK_OPS
            eff.done.append(f"{rel}: {op}")
        return ok
    if kind == "run_lock":
        rel = f"locks/{rid}.lock"
        op = rng.choice([*FILE_OPS, "live", "live", "stale"])
        ok = _live_lock(case, rel) if op == "live" else mutate_file(case, rel, op)
        if ok:
            if op in ("live", "fifo", "directory", *LINK_OPS):
                eff.lock_broken.add(rid)
            eff.links += op in LINK_OPS
            eff.done.append(f"{rel}: {op}")
        return ok
    op = rng.choice([*FILE_OPS, "live", "stale"])
    ok = _live_lock(case, ".lock") if op == "live" else mutate_file(case, ".lock", op)
    if ok:
        eff.sweep_refusal |= op == "live"
        eff.store_level |= op in ("fifo", "directory", *LINK_OPS)
        eff.links += op in LINK_OPS
        eff.done.append(f".lock: {op}")
    return ok


# ---- snapshots ----------------------------------------------------------------------------------


def snapshot(root: Path) -> dict[str, Any]:
    """Every entry below `root` (links not followed): kind, bytes or link target, mtime, mode."""
    out: dict[str, Any] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            st = os.lstat(p)
            rel = str(p.relative_to(root))
            if p.is_symlink():
                out[rel] = ("link", os.readlink(p))
            elif p.is_dir():
                out[rel] = ("dir", st.st_mode)
            elif p.is_file():
                out[rel] = ("file", p.read_bytes(), st.st_mtime_ns, st.st_mode)
            else:
                out[rel] = ("special", st.st_mode, st.st_mtime_ns)
    return out


# ---- the child: load, report, resume ------------------------------------------------------------


def _rows(df: Any) -> dict[str, dict[str, Any]]:
    """``results.load``'s rows as JSON-able dicts (NaN as None)."""
    import math

    out = {}
    for rec in df.to_dict(orient="records"):
        row = {}
        for k, v in rec.items():
            if hasattr(v, "item"):
                v = v.item()
            if isinstance(v, float) and math.isnan(v):
                v = None
            row[k] = v
        out[str(rec["run_id"])] = row
    return out


def load_rows(store: str) -> dict[str, Any]:
    """``onlineq.results.load(store)``: its rows, or the exception it raised."""
    import onlineq.results

    try:
        return {"ok": True, "rows": _rows(onlineq.results.load(store))}
    except Exception as e:
        return {
            "ok": False,
            "error": [c.__name__ for c in type(e).__mro__],
            "message": str(e),
            "traceback": traceback.format_exc(),
        }


def _cli(argv: list[str]) -> dict[str, Any]:
    from onlineq.cli import main

    out, err = io.StringIO(), io.StringIO()
    escaped = None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc: int | None = main(argv)
        except SystemExit as e:
            rc = e.code if isinstance(e.code, int) else 2
        except BaseException:
            rc, escaped = None, traceback.format_exc()
    return {"rc": rc, "out": out.getvalue(), "err": err.getvalue(), "escaped": escaped}


class _InProcess:
    """A serial backend in the child itself (a local pool costs a forkserver per case)."""

    name = "in-process"
    workers = 1

    def run(self, store_dir: Any, specs: Any, train_fn: Any, on_done: Any, **kw: Any) -> None:
        from onlineq.experiments.sweeps.backends import _error
        from onlineq.experiments.sweeps.job import run_one

        for spec in specs:
            try:
                summary = run_one(store_dir, spec, train_fn, **kw)
            except Exception as e:
                on_done(spec, None, _error(e))
            else:
                on_done(spec, summary, None)


def run_case(req: dict[str, Any]) -> dict[str, Any]:
    """The three commands on a mutated store (in the forked child)."""
    import onlineq.experiments.sweeps.runner as runner

    runner.make_backend = lambda *a, **k: _InProcess()  # type: ignore[assignment]
    sweep = ["sweep", req["cfg"], "--out", req["store"], "--no-progress"]
    if "--lock-timeout" in _cli(["sweep", "--help"])["out"]:  # (not before issue 15)
        sweep += ["--lock-timeout", "0.2"]
    return {
        "load": load_rows(req["store"]),
        "report": _cli(["report", req["store"], "--out", req["out"]]),
        "sweep": _cli(sweep),
        "after": load_rows(req["store"]),
    }


# ---- the zygote ----------------------------------------------------------------------------


def zygote() -> None:  # pragma: no cover - runs in its own process
    """Reads one JSON request per line; forks a child per request; answers one JSON line."""
    import resource

    import onlineq.cli
    import onlineq.experiments.sweeps.runner
    import onlineq.results  # noqa: F401 - imported once, before any fork

    for line in sys.stdin:
        req = json.loads(line)
        pid = os.fork()
        if pid == 0:
            code = 0
            try:
                os.setsid()
                limit = 3 << 30
                resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
                res = run_case(req)
                Path(req["result"]).write_text(json.dumps(res))
            except BaseException:
                Path(req["result"]).write_text(json.dumps({"crashed": traceback.format_exc()}))
                code = 1
            os._exit(code)
        deadline = time.monotonic() + req["timeout"]
        status = "hung"
        while time.monotonic() < deadline:
            done, code = os.waitpid(pid, os.WNOHANG)
            if done:
                status = "done" if os.WIFEXITED(code) else f"signal {os.WTERMSIG(code)}"
                break
            time.sleep(0.002)
        else:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        print(json.dumps({"status": status}), flush=True)


if __name__ == "__main__":  # pragma: no cover
    zygote()
