"""Live metrics of a training run, written while it runs: callbacks for `onlineq.train`.

- `MetricsCsv`: one row per trial (``trial, payoff, outcome, steps, updates, temperature``: the
  per-trial log's columns, ``outcome`` by label, ``temperature`` the exploration parameter, T or
  ε), flushed after every batch, so ``tail -f metrics.csv`` follows a run. Floats are written
  with ``repr`` (round-trip exact): the file read back equals the run's log.
- `TensorBoard`: one TensorBoard event file (through tensorboardX, ``pip install
  'onlineq[tensorboard]'``), one point per batch at step = environment steps done: the
  batch's mean payoff, its goal / crash / timeout fractions, mean steps and updates per trial,
  T or ε and the trials done; the run's config as hparams and text. On a resume it rewrites
  the run so far into one new file (the stream continues, one file). ``tensorboard --logdir
  DIR`` shows the curves while the run goes on.

`onlineq train` writes ``metrics.csv`` beside its log (and, with ``--tensorboard``, event files
in ``tensorboard/``); a sweep writes each run's stream into its run directory (see
docs/experiments.md).

>>> import io, onlineq
>>> from onlineq.metrics import MetricsCsv
>>> buf = io.StringIO()
>>> res = onlineq.train(onlineq.TrainConfig(trials=3, seed=1), callback=MetricsCsv(buf))
>>> buf.getvalue().splitlines()[0]
'trial,payoff,outcome,steps,updates,temperature'
>>> len(buf.getvalue().splitlines())
4
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, TYPE_CHECKING

import numpy as np

from . import _core
from .outcome import Outcome

if TYPE_CHECKING:
    from .training import TrainResult, TrialBatch

__all__ = [
    "CSV_COLUMNS",
    "MetricsCsv",
    "TensorBoard",
    "TensorBoardMissingError",
    "chain",
    "event_files",
    "flat_config",
]

CSV_COLUMNS: tuple[str, ...] = ("trial", *(name for name, _ in _core.TRIAL_LOG_COLUMNS))
"""The columns of `MetricsCsv`: ``trial``, then the per-trial log's (the core's
`_core.TRIAL_LOG_COLUMNS`)."""

_LABELS = np.array([o.label for o in sorted(Outcome)], dtype=object)
"""Outcome label by code."""


def _rows(
    start: int,
    payoff: np.ndarray,
    outcome: np.ndarray,
    steps: np.ndarray,
    updates: np.ndarray,
    temperature: np.ndarray,
) -> str:
    return "".join(
        f"{start + i},{p!r},{o},{s},{u},{t!r}\n"
        for i, (p, o, s, u, t) in enumerate(
            zip(
                payoff.tolist(),
                _LABELS[outcome.astype(np.intp)],
                steps.tolist(),
                updates.tolist(),
                temperature.tolist(),
                strict=True,
            )
        )
    )


def _open_own(path: Path) -> IO[str]:
    """`path` opened for writing from scratch, never through a link: a symbolic link, a FIFO, a
    device or a file with another name (a hard link) is refused (`OSError` naming it) before a
    byte is written, and opening never waits for a FIFO's reader (issue 33)."""
    flags = os.O_WRONLY | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags | getattr(os, "O_CLOEXEC", 0), 0o666)
    except OSError as e:
        why = "a symbolic link (not followed)" if os.path.islink(path) else e.strerror
        raise OSError(e.errno, f"cannot write: {why}", str(path)) from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode) or st.st_nlink > 1:
            what = "has other names (hard links)" if stat.S_ISREG(st.st_mode) else "not a file"
            raise OSError(errno.EEXIST, f"cannot write: {what}; remove it", str(path))
        os.ftruncate(fd, 0)
        if hasattr(os, "set_blocking"):
            os.set_blocking(fd, True)
        return open(fd, "w", encoding="utf-8", newline="", closefd=True)
    except BaseException:
        os.close(fd)
        raise


class MetricsCsv:
    """A `train` callback writing each trial as a CSV row to `target` (a path, or an open text
    file), flushed after every batch.

    A path is created with a header (never written through a link: `_open_own`); with `resume`
    (the `TrainResult` a run continues from) it is first rewritten with that run's trials, so
    the file always equals the run's log.
    """

    def __init__(self, target: str | os.PathLike[str] | IO[str], resume: TrainResult | None = None):
        self._own = not hasattr(target, "write")
        if self._own:
            self._file: IO[str] = _open_own(Path(target))  # type: ignore[arg-type]
        else:
            self._file = target  # type: ignore[assignment]
        self._file.write(",".join(CSV_COLUMNS) + "\n")
        if resume is not None:
            self._file.write(
                _rows(
                    0,
                    resume.payoff,
                    resume.outcome,
                    resume.steps,
                    resume.updates,
                    resume.temperature,
                )
            )
        self._file.flush()

    def __call__(self, batch: TrialBatch) -> None:
        self._file.write(
            _rows(
                batch.start,
                batch.payoff,
                batch.outcome,
                batch.steps,
                batch.updates,
                batch.temperature,
            )
        )
        self._file.flush()

    def close(self) -> None:
        """Closes the file (if this object opened it)."""
        if self._own:
            self._file.close()


class TensorBoardMissingError(ImportError):
    """TensorBoard output was asked for without tensorboardX installed."""


def tensorboard_writer_class() -> type:
    """tensorboardX's `SummaryWriter`; `TensorBoardMissingError` (saying how to install it) if
    the optional extra is not installed."""
    try:
        from tensorboardX import SummaryWriter
    except ImportError:
        raise TensorBoardMissingError(
            "TensorBoard output needs tensorboardX: pip install 'onlineq[tensorboard]'"
        ) from None
    return SummaryWriter  # type: ignore[no-any-return]


EVENTS_MARK = ".out.tfevents."
"""What every TensorBoard event file's name holds (``events.out.tfevents.<time>.<host>...``)."""


def event_files(logdir: str | os.PathLike[str]) -> list[Path]:
    """The TensorBoard event files in `logdir` (regular files only), oldest name first."""
    d = Path(logdir)
    if not d.is_dir():
        return []
    return sorted(p for p in d.iterdir() if EVENTS_MARK in p.name and not p.is_symlink())


def _hparam(value: object) -> int | float | str | bool:
    return value if isinstance(value, bool | int | float | str) else str(value)


def flat_config(config: dict[str, object], prefix: str = "") -> dict[str, int | float | str | bool]:
    """A config's fields as TensorBoard hparams: ``world.obstacles.count_max`` for nested fields,
    a list or None as its text."""
    out: dict[str, int | float | str | bool] = {}
    for key, value in config.items():
        if isinstance(value, dict):
            out.update(flat_config(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = _hparam(value)
    return out


class TensorBoard:
    """A `train` callback writing one point per batch to one TensorBoard event file in `logdir`
    (created): ``payoff/mean``, ``outcome/goal``, ``outcome/crash``, ``outcome/timeout``
    (fractions of the batch), ``steps/mean``, ``updates/mean``, ``exploration/temperature``
    (or ``exploration/epsilon``) and ``time/trials`` (trials done), at step = **environment
    steps** done (every action of every trial so far: Stable-Baselines3's ``num_timesteps``).
    Flushed after every batch.

    `config` (the run's config as JSON values) is written first, as the hparams of the run
    (its scalar fields, nested ones dotted: ``world.max_steps``) and as the text ``config``
    (`config_text`, e.g. the run's config.toml). With `resume` (the run a training continues),
    the run's trials so far are written first, in batches of `every` trials, into the new file,
    and the event files already in `logdir` are removed once that is done: one event file holds
    the whole run, as an uninterrupted run's would (the step of every point is the same; only
    the wall times differ).
    """

    def __init__(
        self,
        logdir: str | os.PathLike[str],
        *,
        config: dict[str, object] | None = None,
        config_text: str | None = None,
        resume: TrainResult | None = None,
        every: int = 1000,
    ) -> None:
        import time

        old = event_files(logdir)
        self._writer = tensorboard_writer_class()(
            logdir=str(logdir), flush_secs=1, filename_suffix=f".{time.time_ns()}"
        )
        self._env_steps = 0
        if config is not None:
            self._write_config(config, config_text)
        if resume is not None:
            self._replay(resume, every)
        self._writer.flush()
        for p in old:  # superseded by the new file, which now holds their points
            with contextlib.suppress(FileNotFoundError):
                p.unlink()

    def _write_config(self, config: dict[str, object], text: str | None) -> None:
        from tensorboardX.summary import hparams

        metrics = {"payoff/mean": 0.0, "outcome/goal": 0.0}  # tags shown beside the hparams
        exp, ssi, sei = hparams(flat_config(config), metrics)
        fw = self._writer._get_file_writer()
        for summary in (exp, ssi, sei):
            fw.add_summary(summary)
        shown = text if text is not None else repr(config)
        self._writer.add_text("config", "\n".join("    " + line for line in shown.splitlines()), 0)

    def _replay(self, run: TrainResult, every: int) -> None:
        from .training import TrialBatch

        exploration = run.config.exploration
        for start in range(0, run.trials, max(1, every)):
            end = min(run.trials, start + max(1, every))
            self(
                TrialBatch(
                    start=start,
                    payoff=run.payoff[start:end],
                    outcome=run.outcome[start:end],
                    steps=run.steps[start:end],
                    updates=run.updates[start:end],
                    temperature=run.temperature[start:end],
                    exploration=exploration,
                    total=run.config.trials,
                )
            )

    def __call__(self, batch: TrialBatch) -> None:
        if not len(batch):
            return
        self._env_steps += int(np.sum(batch.steps, dtype=np.int64))
        w, step = self._writer, self._env_steps
        w.add_scalar("payoff/mean", float(np.mean(batch.payoff)), step)
        for o in (Outcome.GOAL, Outcome.CRASH, Outcome.TIMEOUT):
            w.add_scalar(f"outcome/{o.label}", float(np.mean(batch.outcome == o)), step)
        w.add_scalar("steps/mean", float(np.mean(batch.steps)), step)
        w.add_scalar("updates/mean", float(np.mean(batch.updates)), step)
        name = "epsilon" if batch.exploration == "epsilon" else "temperature"
        w.add_scalar(f"exploration/{name}", float(batch.temperature[-1]), step)
        w.add_scalar("time/trials", float(batch.done), step)
        w.flush()

    def close(self) -> None:
        """Flushes and closes the event file."""
        self._writer.close()


def chain(
    callbacks: Sequence[Callable[[TrialBatch], object] | None],
) -> Callable[[TrialBatch], bool]:
    """One callback calling each of `callbacks` (None skipped) in order; stops the run if any
    returns False (not None)."""
    live = [c for c in callbacks if c is not None]

    def call(batch: TrialBatch) -> bool:
        go_on = True
        for c in live:
            answer = c(batch)
            go_on = go_on and (answer is None or bool(answer))
        return go_on

    return call


def close_all(writers: Sequence[object]) -> None:
    """Closes every writer that has a ``close`` (errors of one do not stop the others)."""
    for w in writers:
        with contextlib.suppress(Exception):
            w.close()  # type: ignore[attr-defined]
