"""`onlineq.train(resume=, checkpoint=, checkpoint_every=)` (issue 14): a run continued from a
shorter run of the same config, or from any of its checkpoints, is the uninterrupted run bit for
bit; the checkpoints come where asked; a `resume` that cannot continue is refused."""

from __future__ import annotations

import numpy as np
import pytest

import onlineq

COLUMNS = ("payoff", "outcome", "steps", "updates", "temperature")


def _cfg(trials: int, **kw) -> onlineq.TrainConfig:
    return onlineq.TrainConfig(trials=trials, t_trials=40, seed=9, world={"max_steps": 40}, **kw)


def _same(a: onlineq.TrainResult, b: onlineq.TrainResult) -> None:
    for k in COLUMNS:
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k), err_msg=k)
    assert a.agent.updates == b.agent.updates
    for k, v in a.agent.weights.items():
        np.testing.assert_array_equal(v, b.agent.weights[k], err_msg=k)


@pytest.mark.parametrize("mode", ["online", "replay"])
def test_resume_from_a_shorter_run_is_the_uninterrupted_run(mode):
    whole = onlineq.train(_cfg(70, mode=mode))
    part = onlineq.train(_cfg(25, mode=mode))
    before = part.payoff.copy()
    res = onlineq.train(_cfg(70, mode=mode), resume=part)
    _same(whole, res)
    assert res.completed and res.trials == 70
    np.testing.assert_array_equal(part.payoff, before)  # resume itself is not changed
    # the continued run can be continued again, and a callback sees only the new trials
    seen = []
    more = onlineq.train(_cfg(90, mode=mode), resume=res, callback=seen.append, every=7)
    _same(onlineq.train(_cfg(90, mode=mode)), more)
    assert seen[0].start == 70 and seen[-1].done == 90


def test_every_checkpoint_is_a_run_that_resumes_to_the_same_end():
    taken: list[onlineq.TrainResult] = []
    whole = onlineq.train(_cfg(50), checkpoint=taken.append, checkpoint_every=12)
    assert [c.trials for c in taken] == [12, 24, 36, 48]
    assert all(not c.completed for c in taken)
    for c in taken:
        _same(whole, onlineq.train(_cfg(50), resume=c))


def test_a_callback_stopped_run_resumes_to_the_uninterrupted_run():
    stopped = onlineq.train(_cfg(60), callback=lambda b: b.done < 20, every=10)
    assert stopped.stopped_by == "callback" and stopped.trials == 20
    _same(onlineq.train(_cfg(60)), onlineq.train(_cfg(60), resume=stopped))


@pytest.mark.parametrize(
    ("change", "words"),
    [
        ({"eta": 2.0}, "a run of another config (eta"),
        ({"trials": 10}, "holds 30 trials, more than trials = 10"),
    ],
)
def test_a_resume_that_cannot_continue_is_refused(change, words):
    part = onlineq.train(_cfg(30))
    cfg = _cfg(change.pop("trials", 60), **change)
    with pytest.raises(ValueError, match=words.replace("(", r"\(")):
        onlineq.train(cfg, resume=part)


def test_checkpoint_arguments_come_together():
    with pytest.raises(ValueError, match="checkpoint_every"):
        onlineq.train(_cfg(5), checkpoint=lambda r: None)
    with pytest.raises(ValueError, match="checkpoint: give the function"):
        onlineq.train(_cfg(5), checkpoint_every=2)
    with pytest.raises(ValueError, match="must be an integer from 1 to 100,000,000"):
        onlineq.train(_cfg(5), checkpoint=lambda r: None, checkpoint_every=0)
