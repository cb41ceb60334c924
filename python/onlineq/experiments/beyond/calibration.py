"""The calibration study (issue 10): every choice the paper leaves open, measured on the paper's
own task observables, and the world chosen by the rule of docs/calibration.md §1.

Each *candidate* is a set of changes to the v0.1 world (or, for learner-side choices, to the
learner), one axis at a time (stage 1) or in combinations (stage 2). Every candidate is measured
on the same *calibration cells*: the three rules, on-line and with backward replay, at (η, λ) =
(2, 0.25) and (1, 0.5), 50,000 trials, ≥ 5 seeds. Per candidate the study reports

- O1: the mean steps of the goal trials in the final window of the on-line runs (pooled over the
  rules and the two cells; target 53.3, the mean of Table 2's trial lengths);
- O2: the crash and time-out rates of the Table 3 robot (on-line MCQ-L, η = 2, λ = 0.25), frozen,
  greedy, 200 steps, on its seed's 1,000 test rooms (targets 0.5 % and 1.5 %);
- the score |O1/53.3 − 1|/0.10 + |crash − 0.005|/0.010 + |time-out − 0.015|/0.020, each with a
  95 % interval over seeds (`stats.INTERVAL_METHOD`: Student t since issue 31);
- descriptions of the task that are not scored: the on-line runs' goal / crash / time-out mix over
  the final window (pooled over rules), the replay runs' trial length.

No success count and no comparison between rules or modes is computed here: those are held out
(docs/calibration.md §1) and measured afterwards on the chosen world.

# References
Rummery & Niranjan (1994), §5.1-5.2 (the task), Tables 1-2 (trial lengths), Table 3 (failure mix).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from onlineq import paper_data
from onlineq.config import V0_1_WORLD
from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    md_table,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.observables import (
    ANATOMY_KINDS,
    CALIBRATION_CELLS,
    RULES,
    TABLE3_ETA_LAM,
    TARGETS,
    TEST_STEPS,
    per_seed,
    score,
)
from onlineq.experiments.analysis.stats import Estimate, mean_over_seeds, seed_bootstrap
from onlineq.experiments.sweeps.registry import Runs, experiment

__all__ = [
    "BASE_PRESET",
    "CALIBRATION_CELLS",
    "CANDIDATES",
    "STAGE_1",
    "STAGE_2",
    "TARGETS",
    "Candidate",
    "calibration",
    "choose",
    "measure",
    "score",
]

TITLE = "Calibration: the world's open choices against the paper's task observables"
BASE_PRESET = "v0.1"
"""The world every candidate changes (the guesses of version 0.1, frozen by name)."""
SEEDS = 5
"""Least replicates per calibration cell (docs/calibration.md §1)."""
FINALIST_SEEDS = 10
"""Seeds a finalist needs before the choice is final."""
NEAR = 0.5
"""Candidates within this score of the best are finalists; the simplest of them is chosen."""


@dataclass(frozen=True)
class Candidate:
    """One candidate: changes (cell keys) to the v0.1 world or to the learner.

    `axis` groups candidates in the tables; `learner` marks learner-side choices, which are
    measured but never chosen (docs/calibration.md §1).
    """

    axis: str
    label: str
    changes: dict[str, Any] = field(default_factory=dict)
    learner: bool = False
    online_only: bool = False
    """An on-line-only option (`prev_q`): the candidate has no replay runs."""

    @property
    def key(self) -> str:
        """A unique name: ``"axis = label"``."""
        return f"{self.axis} = {self.label}"

    @property
    def n_params(self) -> int:
        """Parameters changed from v0.1 (a min/max pair counts once)."""
        names = {k.removesuffix("_min").removesuffix("_max") for k in self.changes}
        return len(names)

    def cells(self, modes: Sequence[str], rules: Sequence[str], cells: Sequence[tuple]) -> list:
        """The calibration cells of this candidate, pinned to the v0.1 world."""
        if self.online_only:
            modes = [m for m in modes if m == "online"]
        return [
            {"world": BASE_PRESET, **self.changes, "mode": m, "rule": r, "eta": eta, "lam": lam}
            for m in modes
            for r in rules
            for eta, lam in cells
        ]


def _w(axis: str, label: str, **changes: Any) -> Candidate:
    return Candidate(axis, label, {f"world.{k.replace('__', '.')}": v for k, v in changes.items()})


BASELINE = Candidate("v0.1", "as in version 0.1")
STAGE_1: tuple[Candidate, ...] = (
    BASELINE,
    *(_w("robot radius", f"{r:g}", robot_radius=r) for r in (0.0, 0.05, 0.1, 0.3)),
    *(_w("move distance d", f"{d:g}", move_distance=d) for d in (0.1, 0.15, 0.2, 0.35)),
    *(_w("room size", f"{s:g}", room_size=s) for s in (7.5, 15.0)),
    *(_w("goal radius", f"{g:g}", goal_radius=g) for g in (0.25, 1.0)),
    *(_w("min start-goal distance", f"{m:g}", min_start_goal=m) for m in (0.0, 4.0)),
    *(_w("start clearance", f"{c:g}", start_clearance=c) for c in (0.25, 0.5)),
    _w("goal clearance", "1", goal_clearance=1.0),
    _w("obstacle count", "1-3", obstacles__count_min=1, obstacles__count_max=3),
    _w("obstacle count", "6-9", obstacles__count_min=6, obstacles__count_max=9),
    _w("obstacle size", "0.25-0.75", obstacles__radius_min=0.25, obstacles__radius_max=0.75),
    _w("obstacle size", "1-2", obstacles__radius_min=1.0, obstacles__radius_max=2.0),
    _w("obstacles may overlap", "no", obstacles__overlap=False),
    _w("obstacles may cross walls", "no", obstacles__overlap_walls=False),
    _w("range coding centres", "×0.5", coding__range_centres=[0.25, 0.5, 1.0]),
    _w("range coding centres", "×2", coding__range_centres=[1.0, 2.0, 4.0]),
    _w("goal-angle coding scale", "5°", coding__angle_scale_deg=5.0),
    _w("goal-angle coding scale", "20°", coding__angle_scale_deg=20.0),
    *(
        Candidate("initial weight range", f"{r:g}", {"init_range": r}, learner=True)
        for r in (0.01, 0.5)
    ),
    Candidate(
        "Q subtracted in Fig. 1 step 4",
        "recomputed with w_{t−1}",
        {"prev_q": "updated"},
        learner=True,
        online_only=True,
    ),
)
"""Stage 1: one axis at a time around v0.1 (docs/calibration.md §1)."""


def _combo(radius: float, room: float, d: float) -> Candidate:
    changes: dict[str, Any] = {"robot_radius": radius, "room_size": room}
    if d != _V01_MOVE:
        changes["move_distance"] = d
    label = f"radius {radius:g}, room {room:g}, d {d:g}"
    return replace(_w("stage 2", label, **changes), online_only=True)


_V01_MOVE = float(V0_1_WORLD["move_distance"])
"""v0.1's move distance d (a stage-2 point with this d leaves d as it is)."""
STAGE_2: tuple[Candidate, ...] = tuple(
    _combo(r, room, d) for r in (0.0, 0.05) for room in (12.5, 15.0) for d in (_V01_MOVE, 0.3)
)
"""Stage 2: combinations of the axes that stage 1 shows to move O1 or O2 (docs/calibration.md
§2): robot radius x room size x move distance, 8 points, on-line runs only (the replay runs are
not scored)."""
CANDIDATES: tuple[Candidate, ...] = STAGE_1 + STAGE_2
FINALISTS: tuple[str, ...] = (
    "stage 2 = radius 0, room 12.5, d 0.25",
    "stage 2 = radius 0, room 15, d 0.25",
    "stage 2 = radius 0, room 15, d 0.3",
)
"""Keys of the finalists (within `NEAR` of the best score after stages 1-2, docs/calibration.md
§3): their on-line runs get `FINALIST_SEEDS` seeds."""

_QUICK = (BASELINE, STAGE_1[2])


def _full_cells() -> tuple[dict[str, Any], ...]:
    return tuple(
        cell for c in CANDIDATES for cell in c.cells(("online", "replay"), RULES, CALIBRATION_CELLS)
    )


def _quick_cells() -> tuple[dict[str, Any], ...]:
    cells: list[dict[str, Any]] = []
    for c in _QUICK:
        cells += c.cells(("online",), RULES, (TABLE3_ETA_LAM,))
        cells += c.cells(("replay",), ("mcql",), (TABLE3_ETA_LAM,))
    return tuple(cells)


def _finalist_cells() -> tuple[tuple[dict[str, Any], int], ...]:
    by_key = {c.key: c for c in CANDIDATES}
    return tuple(
        (cell, FINALIST_SEEDS)
        for key in FINALISTS
        for cell in by_key[key].cells(("online",), RULES, CALIBRATION_CELLS)
    )


CALIBRATION_RUNS = Runs(
    full=_full_cells(), quick=_quick_cells(), seeds=SEEDS, more_seeds=_finalist_cells()
)


# -- measuring one candidate ------------------------------------------------------------------


def _measure(st: Any, cand: Candidate, quick: bool, rooms: int) -> dict[str, Any]:
    """Per-seed O1, O2 and the descriptive numbers of one candidate."""
    cal = (TABLE3_ETA_LAM,) if quick else CALIBRATION_CELLS
    replay_rules = ("mcql",) if quick else RULES
    seeds, train, t3 = per_seed(
        st,
        cand.cells(("online",), RULES, cal),
        cand.cells(("replay",), replay_rules, cal),
        cand.cells(("online",), ("mcql",), (TABLE3_ETA_LAM,))[0],
        rooms,
    )
    o1 = [x["length"] for x in train]
    goal, crash, timeout = ([x[k] for x in t3] for k in ("goal", "crash", "timeout"))
    sc = seed_bootstrap(
        [o1, crash, timeout],
        lambda a, b, c, axis: score(
            np.mean(a, axis=axis), np.mean(b, axis=axis), np.mean(c, axis=axis)
        ),
    )
    return {
        "candidate": cand,
        "seeds": len(seeds),
        "per_seed": {"length": o1, "goal": goal, "crash": crash, "timeout": timeout},
        "length": mean_over_seeds(o1),
        "goal": mean_over_seeds(goal),
        "crash": mean_over_seeds(crash),
        "timeout": mean_over_seeds(timeout),
        "score": sc,
        "training_mix": {
            k: mean_over_seeds([x["mix"][k] for x in train]) for k in ("goal", "crash", "timeout")
        },
        "replay_length": mean_over_seeds([x["replay_length"] for x in train]),
        "anatomy": {k: float(np.mean([x[k] for x in t3])) for k in ANATOMY_KINDS},
    }


# -- the choice -------------------------------------------------------------------------------


def _closeness(cand: Candidate, world: dict[str, Any]) -> float:
    """Σ |v / v0.1 − 1| over the changed numeric world parameters (|v| where v0.1's is 0; 1 for
    a changed list or name)."""
    total = 0.0
    for key, v in cand.changes.items():
        if not key.startswith("world."):
            continue
        b: Any = world
        for p in key.removeprefix("world.").split("."):
            b = b[p]
        if isinstance(v, int | float) and isinstance(b, int | float):
            total += abs(v / b - 1.0) if b else abs(v)
        elif v != b:
            total += 1.0
    return total


def choose(measured: Sequence[dict[str, Any]], base_world: dict[str, Any]) -> dict[str, Any]:
    """The rule of docs/calibration.md §1: the lowest mean score among world candidates; within
    `NEAR` of it, the fewest parameters changed, then the closest to v0.1. Returns the chosen
    entry, the finalists, and whether every finalist has `FINALIST_SEEDS` seeds."""
    worlds = [m for m in measured if not m["candidate"].learner and math.isfinite(m["score"].value)]
    best = min(m["score"].value for m in worlds)
    finalists = [m for m in worlds if m["score"].value <= best + NEAR]
    chosen = min(
        finalists,
        key=lambda m: (
            m["candidate"].n_params,
            _closeness(m["candidate"], base_world),
            m["score"].value,
        ),
    )
    return {
        "chosen": chosen,
        "finalists": finalists,
        "final": all(m["seeds"] >= FINALIST_SEEDS for m in finalists),
    }


# -- the experiment ---------------------------------------------------------------------------


def _pct(e: Estimate) -> str:
    return e.text(1, 100.0)


def _row(m: dict[str, Any], chosen: bool) -> list[str]:
    c = m["candidate"]
    mix = m["training_mix"]
    mark = " **(chosen)**" if chosen else (" (learner)" if c.learner else "")
    return [
        f"{c.axis}",
        f"{c.label}{mark}",
        m["length"].text(1),
        _pct(m["crash"]),
        _pct(m["timeout"]),
        m["score"].text(2),
        f"{100 * mix['goal'].value:.1f} / {100 * mix['crash'].value:.1f} / "
        f"{100 * mix['timeout'].value:.1f}",
        m["replay_length"].text(1),
        str(m["seeds"]),
    ]


def _figure(measured: Sequence[dict[str, Any]], chosen_key: str, out: Path) -> str:
    from onlineq.plots import forest, new_figure, save

    names = [f"{m['candidate'].axis}: {m['candidate'].label}" for m in measured]
    highlight = [m["candidate"].key == chosen_key for m in measured]
    panels = [
        (
            "O1: trial length (steps)",
            [m["length"] for m in measured],
            1.0,
            TARGETS.length,
            TARGETS.length * TARGETS.tol_length,
        ),
        (
            "O2: crashes (% of rooms)",
            [m["crash"] for m in measured],
            100.0,
            100 * TARGETS.crash,
            100 * TARGETS.tol_crash,
        ),
        (
            "O2: time-outs (% of rooms)",
            [m["timeout"] for m in measured],
            100.0,
            100 * TARGETS.timeout,
            100 * TARGETS.tol_timeout,
        ),
        ("score (lower is better)", [m["score"] for m in measured], 1.0, 0.0, 1.0),
    ]
    fig = new_figure(15, 0.28 * len(measured) + 1.6)
    axes = fig.subplots(1, len(panels), gridspec_kw={"width_ratios": [1.6, 1, 1, 1]})
    for k, (ax, (title, ests, scale, target, tol)) in enumerate(zip(axes, panels, strict=True)):
        forest(
            ax,
            names,
            ests,
            scale=scale,
            target=target,
            tolerance=tol,
            highlight=highlight,
            labels=k == 0,
        )
        ax.set_title(title, fontsize=9)
    fig.suptitle(
        "Calibration candidates (mean over seeds, 95 % Student-t interval); green band: target ± "
        "tolerance; the chosen world in bold",
        fontsize=10,
    )
    save(fig, out / "calibration.png")
    return "calibration.png"


@experiment("calibration", TITLE, group="calibration", runs=CALIBRATION_RUNS, paper=TARGETS)
def calibration(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """The calibration study: O1, O2 and the score of every candidate, and the chosen world."""
    st, out = open_store(store), Path(out)
    measured, rooms = measure(st)
    pick = _choose(measured)
    png = _figure(measured, pick["chosen"]["candidate"].key, out)
    return write_result(out, "calibration", _result(st, measured, pick, rooms, png))


def measure(st: Any) -> tuple[list[dict[str, Any]], int]:
    """Every candidate measured (`_measure`; quick: the quick candidates on 100 test rooms),
    and the number of test rooms."""
    quick = st.config.quick
    rooms = 100 if quick else paper_data.TABLE_3_ROOMS
    cands = _QUICK if quick else CANDIDATES
    return [_measure(st, c, quick, rooms) for c in cands], rooms


def _choose(measured: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """`choose` against the v0.1 world."""
    from onlineq.config import world_from

    return choose(measured, world_from(BASE_PRESET).model_dump(mode="json"))


HEADER = [
    "axis",
    "value",
    "O1 trial length",
    "O2 crash %",
    "O2 time-out %",
    "score",
    "training goal / crash / time-out % (final window, on-line)",
    "replay trial length",
    "seeds",
]


def _ours(measured: Sequence[dict[str, Any]], chosen: dict[str, Any], png: str) -> str:
    """The figure, the candidates' table and the Table 3 robot's failures by kind."""
    table = md_table(HEADER, [_row(m, m is chosen) for m in measured])
    anatomy = md_table(
        ["axis", "value", *(k.replace("_", " ") for k in ANATOMY_KINDS)],
        [
            [m["candidate"].axis, m["candidate"].label]
            + [f"{100 * m['anatomy'][k]:.1f}" for k in ANATOMY_KINDS]
            for m in measured
        ],
    )
    return (
        f"![{png}]({png})\n\n{table}\n\nThe Table 3 robot's failures by kind (% of the test "
        "rooms, mean over seeds; `onlineq.anatomy`, definitions in docs/world.md): crashes are "
        "head-on, outside the arc or between rays, and some of them are wall or early "
        "crashes; time-outs are in a loop or not.\n\n" + anatomy
    )


def _verdict(pick: dict[str, Any], baseline: dict[str, Any]) -> tuple[str, bool]:
    """The verdict sentence, and whether the chosen world scores better than v0.1."""
    chosen = pick["chosen"]
    better = chosen["score"].value < baseline["score"].value
    status = (
        "final"
        if pick["final"]
        else (f"provisional: the finalists need {FINALIST_SEEDS} seeds each")
    )
    verdict = (
        f"Chosen ({status}): {chosen['candidate'].key}, score {chosen['score'].text(2)} "
        f"(O1 {chosen['length'].text(1)} steps, crashes {_pct(chosen['crash'])} %, time-outs "
        f"{_pct(chosen['timeout'])} %), against v0.1's {baseline['score'].text(2)}; finalists "
        f"(within {NEAR} of the best): "
        + ", ".join(f"{m['candidate'].key} ({m['score'].value:.2f})" for m in pick["finalists"])
        + (
            ". It matches the paper's observables better than v0.1."
            if better
            else ". v0.1 matches at least as well; the default stays."
        )
    )
    return verdict, better


def _candidate_json(m: dict[str, Any]) -> dict[str, Any]:
    return {
        "axis": m["candidate"].axis,
        "label": m["candidate"].label,
        "changes": m["candidate"].changes,
        "learner": m["candidate"].learner,
        "seeds": m["seeds"],
        "per_seed": m["per_seed"],
        **{k: m[k].as_dict() for k in ("length", "goal", "crash", "timeout", "score")},
        "training_mix": {k: v.as_dict() for k, v in m["training_mix"].items()},
        "replay_length": m["replay_length"].as_dict(),
        "anatomy": m["anatomy"],
    }


def _result(
    st: Any, measured: Sequence[dict[str, Any]], pick: dict[str, Any], rooms: int, png: str
) -> ExperimentResult:
    """The section and its JSON."""
    chosen = pick["chosen"]
    verdict, better = _verdict(pick, measured[0])
    data = {
        "targets": TARGETS.__dict__,
        "chosen": chosen["candidate"].key,
        "chosen_changes": chosen["candidate"].changes,
        "final": pick["final"],
        "better_than_v0.1": better,
        "finalists": [m["candidate"].key for m in pick["finalists"]],
        "candidates": [_candidate_json(m) for m in measured],
    }
    setting = (
        f"Every candidate changes the v0.1 world (or the learner) as listed; each is trained at "
        f"(η, λ) ∈ {{(2, 0.25), (1, 0.5)}} for the three rules, on-line and with replay, "
        f"{st.config.run_base().trials} trials, ≥ {SEEDS} seeds; the Table 3 robot is tested "
        f"frozen and greedy on {rooms} new rooms of {TEST_STEPS} steps. Intervals: 95 % "
        "percentile bootstrap over seeds (SciPy). The rule: docs/calibration.md §1."
    )
    paper = (
        f"- Trial length of the successful on-line robots: 57.8 / 52.6 / 49.6 steps "
        f"(Table 2; target {TARGETS.length:.1f}).\n- The Table 3 robot at 200 steps, greedy: "
        "980 goals, 5 crashes, 15 time-outs of 1,000."
    )
    ours = _ours(measured, chosen, png)
    return ExperimentResult("calibration", TITLE, setting, ours, paper, verdict, None, [png], data)
