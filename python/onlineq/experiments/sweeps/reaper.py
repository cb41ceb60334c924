"""A watchdog that ends the processes a sweep started once the sweep itself is gone.

A private local Ray instance (`backends.RayBackend` without an address) is a tree of daemons
under the sweep: the GCS, the raylet, ``ray::DashboardAgent``, ``ray::RuntimeEnvAgent``, the
workers. ``ray.shutdown()`` stops them, but a SIGKILLed sweep never calls it; the raylet then
goes, while the agents lingered for about two minutes (issue 15) and workers could finish a run.

Run as a script (``python -I reaper.py SWEEP_PID``, started by the backend before ``ray.init``)
it takes note of the sweep's children that already exist (they are not its business), prints
``ready``, then every `POLL` seconds records the sweep's new descendants. When the sweep's pid is
gone (or reused: start times are compared) it SIGKILLs every recorded process still alive
(matched by pid and start time, so a reused pid is never hit), every process started since
with the sweep's tag in its environment (`tagged`: a Ray daemon started after the last look and
orphaned when the raylet died with the sweep is no longer anyone's descendant), and their
descendants, then exits.
The backend terminates it after a normal ``ray.shutdown()``. It runs in its own session, so a
signal to the sweep's process group does not stop it before it has cleaned up.

Linux only (it reads ``/proc``); elsewhere it exits at once. It imports nothing from onlineq:
the backend runs this file directly, so starting it costs no package import.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import time

POLL = 0.2
"""Seconds between two looks at the sweep's process tree."""

Proc = tuple[int, int]
"""(pid, start time in clock ticks since boot): a process, even after its pid is reused."""


def _stat(pid: int) -> tuple[int, int] | None:
    """(parent pid, start time) of a live process, None if it is gone."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            data = f.read()
    except OSError:
        return None
    fields = data[data.rindex(b")") + 2 :].split()  # after "pid (comm) "
    if fields[0] == b"Z":  # a zombie is dead already
        return None
    return int(fields[1]), int(fields[19])


def _table() -> dict[int, tuple[int, int]]:
    """pid -> (parent pid, start time) of every live process."""
    out = {}
    for name in os.listdir("/proc"):
        if name.isdigit():
            st = _stat(int(name))
            if st is not None:
                out[int(name)] = st
    return out


def descendants(roots: set[Proc], table: dict[int, tuple[int, int]]) -> set[Proc]:
    """Every live process below one of `roots` (not the roots themselves)."""
    children: dict[int, list[int]] = {}
    for pid, (ppid, _) in table.items():
        children.setdefault(ppid, []).append(pid)
    found: set[Proc] = set()
    stack = [pid for pid, start in roots if table.get(pid, (0, start))[1] == start]
    while stack:
        for child in children.get(stack.pop(), ()):
            proc = (child, table[child][1])
            if proc not in found:
                found.add(proc)
                stack.append(child)
    return found


TAG_ENV = "ONLINEQ_REAPED_BY"
"""The environment variable that marks a process as started under a sweep's reaper: the backend
sets it (`tag_of` the sweep) while it starts a private Ray, whose daemons pass it on to every
process they start."""


def tag(sweep: Proc) -> str:
    """The tag of the processes started under `sweep`'s reaper: its pid and start time (unique
    even after the pid is reused)."""
    return f"{sweep[0]}-{sweep[1]}"


def tag_of(pid: int) -> str | None:
    """`tag` of the live process `pid`; None if it is gone."""
    st = _stat(pid)
    return None if st is None else tag((pid, st[1]))


def _environ_has(pid: int, item: bytes) -> bool:
    """Whether process `pid` was started with `item` (``NAME=value``) in its environment."""
    try:
        with open(f"/proc/{pid}/environ", "rb") as f:
            return item in f.read().split(b"\0")
    except OSError:  # gone, or not ours to read
        return False


def tagged(mark: str, table: dict[int, tuple[int, int]], since: int) -> set[Proc]:
    """Every live process started at or after `since` (clock ticks) with `TAG_ENV` = `mark`:
    what the sweep started through Ray, found even when orphaned (a raylet started after the
    last look and killed with the sweep leaves its agents and workers to init). A process that
    has since rewritten its environment area (``setproctitle``, as Ray's agents do soon after
    they start) is not found this way; it is found as a descendant once seen."""
    item = f"{TAG_ENV}={mark}".encode()
    return {
        (pid, start)
        for pid, (_, start) in table.items()
        if start >= since and _environ_has(pid, item)
    }


def reap(sweep_pid: int, poll: float = POLL) -> set[Proc]:
    """Watches `sweep_pid` until it is gone, then kills what it started; returns what it killed."""
    table = _table()
    if sweep_pid not in table:
        return set()
    sweep: Proc = (sweep_pid, table[sweep_pid][1])
    me: Proc = (os.getpid(), table[os.getpid()][1])
    before = descendants({sweep}, table) | {me}
    print("ready", flush=True)
    known: set[Proc] = set()
    while True:
        table = _table()
        if table.get(sweep_pid, (0, -1))[1] != sweep[1]:
            break
        known |= descendants({sweep}, table) - before
        time.sleep(poll)
    table = _table()
    doomed = {p for p in known if table.get(p[0], (0, -1))[1] == p[1]}
    doomed |= tagged(tag(sweep), table, me[1]) - before
    doomed |= descendants(doomed, table)
    for pid, _ in doomed:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    return doomed


def main(argv: list[str]) -> int:
    """``reaper.py SWEEP_PID``: see the module docstring."""
    if not sys.platform.startswith("linux") or not os.path.isdir("/proc"):
        print("ready", flush=True)
        return 0
    reap(int(argv[1]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
