"""Ctrl-C and SIGTERM for the command line: one stop, one line, never swallowed.

A `KeyboardInterrupt` raised by Python's default SIGINT handler can land anywhere, including in a
``__del__`` method or a weakref callback, where Python prints "Exception ignored in: ..." and
goes on (issue 33: a Ctrl-C during `reproduce`'s report was swallowed that way, the report was
written and the command exited 0). `handler` therefore also *records* the signal: inside
`checkpoints` (the report phase) every atomic write (`onlineq.atomic`) raises again while one is
pending, so a swallowed interrupt stops the work at its next file, and the command line turns a
pending one into exit 130 when the command would have succeeded. The handler raises only while
`raising` is on (the command line turns it off while it reports the stop), so a second Ctrl-C
cannot escape the clean exit.

`call_interruptibly` runs a long call into the Rust core that does not check for signals
(`onlineq.evaluate` of millions of rooms) in a worker thread, so the main thread can take the
signal at once (issue 33: ``evaluate --rooms 100000000`` ran 8 minutes after its SIGTERM); the
command line then leaves the process without waiting for that thread.

Nothing here is active unless `install` was called (the command line does): the library keeps
Python's own behaviour.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator
from types import FrameType
from typing import Any, ClassVar, TypeVar

__all__ = [
    "abandoned",
    "call_interruptibly",
    "check",
    "checkpoint",
    "checkpoints",
    "handler",
    "install",
    "pending",
    "reset",
    "restore",
    "stop_raising",
]

_T = TypeVar("_T")


class _State:
    installed = False
    signal: int | None = None
    raising = True
    checkpoints = False
    abandoned: ClassVar[list[threading.Thread]] = []


def reset() -> None:
    """Forgets a recorded signal (the start of a command) and raises again on the next one."""
    _State.signal = None
    _State.raising = True
    _State.abandoned = [t for t in _State.abandoned if t.is_alive()]


def pending() -> int | None:
    """The signal recorded since `reset` (SIGINT or SIGTERM), or None."""
    return _State.signal


def check() -> None:
    """Raises `KeyboardInterrupt` if a signal is pending (see the module)."""
    if _State.installed and _State.signal is not None and _State.raising:
        raise KeyboardInterrupt


def checkpoint() -> None:
    """`check`, inside `checkpoints` only (called by `onlineq.atomic.atomic_write`: outside a
    report phase a write after a handled Ctrl-C, e.g. the partial run `train` saves, must go
    on)."""
    if _State.checkpoints:
        check()


@contextlib.contextmanager
def checkpoints() -> Iterator[None]:
    """While the block runs, every `checkpoint` (every atomic write) raises `KeyboardInterrupt`
    if a signal is pending: the report phase of `reproduce`, `report` and `plot`."""
    before = _State.checkpoints
    _State.checkpoints = True
    try:
        check()
        yield
        check()
    finally:
        _State.checkpoints = before


def stop_raising() -> None:
    """From now on a signal is recorded, never raised (while a stop is being reported)."""
    _State.raising = False


def handler(signum: int, frame: FrameType | None) -> None:
    """The handler of SIGINT and SIGTERM: records the signal, raises `KeyboardInterrupt`."""
    _State.signal = signum
    if _State.raising:
        raise KeyboardInterrupt


def install() -> dict[int, Any]:
    """Installs `handler` for SIGINT and SIGTERM (main thread only); returns the previous
    handlers (to give to `restore`). A SIGINT that was ignored (a command started with ``&``
    by a non-interactive shell) stays ignored, as Python leaves it."""
    if threading.current_thread() is not threading.main_thread():
        return {}
    previous = {}
    for sig in (signal.SIGINT, signal.SIGTERM):
        old = signal.getsignal(sig)
        if sig == signal.SIGINT and old == signal.SIG_IGN:
            continue
        previous[sig] = signal.signal(sig, handler)
    _State.installed = True
    return previous


def restore(previous: dict[int, Any]) -> None:
    """Puts back the handlers `install` replaced."""
    for sig, old in previous.items():
        signal.signal(sig, old)
    _State.installed = False


def call_interruptibly(fn: Callable[..., _T], *args: Any, **kwargs: Any) -> _T:
    """`fn(*args, **kwargs)` in a daemon thread, the main thread waiting in steps of 50 ms, so a
    signal stops the wait at once (`fn` must release the GIL: the core's long calls do). On an
    interrupt the thread is left to finish alone (`abandoned`); its result is discarded."""
    if threading.current_thread() is not threading.main_thread():
        return fn(*args, **kwargs)
    box: dict[str, Any] = {}

    def work() -> None:
        try:
            box["value"] = fn(*args, **kwargs)
        except BaseException as e:  # handed to the main thread
            box["error"] = e

    t = threading.Thread(target=work, name="onlineq-interruptible", daemon=True)
    t.start()
    try:
        while t.is_alive():
            t.join(0.05)
            check()
    except KeyboardInterrupt:
        _State.abandoned.append(t)
        raise
    if "error" in box:
        raise box["error"]
    return box["value"]  # type: ignore[no-any-return]


def abandoned() -> bool:
    """True if a `call_interruptibly` thread is still running after an interrupt."""
    return any(t.is_alive() for t in _State.abandoned)
