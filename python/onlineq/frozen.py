"""The frozen test that ends `onlineq train`: the trained robot tested without learning.

The payoff a run reports (`RunSummary.final_payoff`) is measured while the robot explores and
learns, in the rooms it learns in. It can look trained when the frozen robot is not (issue 32: a
5,000-trial run's 0.93 while exploring, 5 goals in 1,000 rooms greedy: it "stays"). So `train`
ends with two short tests in `FROZEN_TEST_ROOMS` new rooms (the stream "test-rooms" of the run's
seed, the same rooms for both, in the run's own world and time-out), no learning:

- **greedy** (T = 0), what `onlineq evaluate` does by default;
- **at the final exploration** (the T, or ε, of the run's last trial), the policy the training
  payoff was measured under.

`FrozenTest.disagreeing` (the rule): a test disagrees with training when its mean payoff
differs from the training payoff by more than `DISAGREE` (0.1: a tenth of the goal payoff; with
300 rooms the test's standard error is about 0.03), or its goal fraction from the training
goal fraction (both over the final window) by more than `DISAGREE` (10 percentage points). The
goal fraction is needed: a time-out pays 0.3 and more (the payoff of the state reached), so a
greedy robot that "stays" in every room can match a learning one's payoff with no goal at all.

# References
Rummery & Niranjan (1994), §5.4 (testing the trained robots in new rooms, Table 3).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .training import EvalResult, TrainResult

__all__ = ["DISAGREE", "FROZEN_TEST_ROOMS", "FrozenLine", "FrozenTest", "frozen_test"]

FROZEN_TEST_ROOMS = 300
"""Rooms of each frozen test (`onlineq train --test-rooms`): a few hundred, well under a second
for a trained robot (`docs/cli.md` gives the measured times)."""

DISAGREE = 0.1
"""Largest difference of mean payoff between a frozen test and the training payoff that is not
a disagreement (payoff units: the goal pays 1)."""


@dataclass(frozen=True)
class FrozenLine:
    """One frozen test: its policy and what it measured."""

    policy: str
    """``"greedy"``, ``"T = 0.01"`` or ``"epsilon = 0.01"``."""
    mean_payoff: float
    goal: float
    """Fraction of the rooms where the robot reached the goal."""
    crash: float
    timeout: float

    @classmethod
    def of(cls, policy: str, ev: EvalResult) -> FrozenLine:
        n = ev.rooms
        return cls(policy, ev.mean_payoff, ev.goal / n, ev.crash / n, ev.timeout / n)

    def text(self) -> str:
        return (
            f"{self.policy}: {self.mean_payoff:.4f} (goal {100 * self.goal:.0f} %, crash "
            f"{100 * self.crash:.0f} %, time-out {100 * self.timeout:.0f} %)"
        )


@dataclass(frozen=True)
class FrozenTest:
    """The two frozen tests of a trained run, beside its training payoff."""

    rooms: int
    world: str
    """The world's preset name, or ``"custom"``."""
    seed: int
    """Seed of the test rooms (the stream "test-rooms"; the run's seed)."""
    training_payoff: float | None
    """Mean payoff over the run's final window (None if it diverged)."""
    training_goal: float
    """Fraction of goal trials in the run's final window."""
    greedy: FrozenLine
    final: FrozenLine
    """At the final T (or ε) of the run."""

    def disagreeing(self) -> list[FrozenLine]:
        """The tests whose mean payoff or goal fraction differs from training's by more than
        `DISAGREE` (all of them if the training payoff is not known: a diverged run)."""
        if self.training_payoff is None:
            return [self.greedy, self.final]
        pay = self.training_payoff
        return [
            t
            for t in (self.greedy, self.final)
            if abs(t.mean_payoff - pay) > DISAGREE or abs(t.goal - self.training_goal) > DISAGREE
        ]

    def to_json(self) -> dict[str, object]:
        """The record written as ``frozen_test`` in the run's summary.json."""
        return {**asdict(self), "disagree_above": DISAGREE}

    def lines(self) -> list[str]:
        """What `onlineq train` prints: the tests, then a warning if one disagrees."""
        out = [
            f"frozen test in {self.rooms:,} new rooms of the {self.world} world (no learning): "
            f"{self.greedy.text()}; {self.final.text()}"
        ]
        bad = self.disagreeing()
        if bad:
            pay = "n/a" if self.training_payoff is None else f"{self.training_payoff:.4f}"
            names = " and ".join(t.policy for t in bad)
            out.append(
                f"warning: the frozen test ({names}) disagrees with training (payoff {pay}, goal "
                f"{100 * self.training_goal:.0f} % over the final trials) by more than "
                f"{DISAGREE:g} in payoff or goal fraction: training was measured while "
                "exploring and learning, so do not read it as the trained robot's. onlineq "
                "evaluate tests greedy by default (--temperature T tests at T); a longer run "
                "(the paper's 50,000 trials) usually closes the gap"
            )
        return out


def frozen_test(res: TrainResult, rooms: int = FROZEN_TEST_ROOMS) -> FrozenTest:
    """The frozen tests of a trained run `res` (see the module): `rooms` new rooms of its
    world, greedy and at its final exploration."""
    from .config import preset_name
    from .training import evaluate

    cfg = res.config
    summary = res.summary()
    last = max(0, res.trials - 1)
    value = cfg.exploration_value(last)
    common = {"rooms": rooms, "world": cfg.world, "seed": cfg.seed}
    greedy = evaluate(res.agent, **common)
    if cfg.exploration == "epsilon":
        final, policy = evaluate(res.agent, epsilon=value, **common), f"epsilon = {value:g}"
    else:
        final, policy = evaluate(res.agent, temperature=value, **common), f"T = {value:g}"
    return FrozenTest(
        rooms=rooms,
        world=preset_name(cfg.world) or "custom",
        seed=cfg.seed,
        training_payoff=summary.final_payoff,
        training_goal=summary.goals_final / max(1, min(summary.final_window, res.trials)),
        greedy=FrozenLine.of("greedy", greedy),
        final=FrozenLine.of(policy, final),
    )
