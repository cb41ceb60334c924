"""Robustness across worlds (issue 10, point 7): every finding of the paper × three plausible
worlds, each cell the verdict over ≥ 5 seeds.

The worlds: the calibrated one (the default, "paper" = v0.2: its cells are the paper
experiments' own), version 0.1's (`world = "v0.1"`), and one more from the calibration study:
v0.1 with the calibrated room (15 × 15) but v0.1's 0.2 disc, the best single change of stage 1
(docs/calibration.md §2: O1 on target, crashes left). It was picked before any finding was
measured on it, to separate the room's effect from the robot's.

Each world's findings are measured by `findings.measure_findings` on that world's runs (the same
Δ, intervals and verdict rule as docs/results.md). A finding that holds in one world only is
reported as such; the experiment's verdict lists the findings by how many worlds they hold in.

# References
Rummery & Niranjan (1994), §5.3-§6.3, Figs. 4-8, Tables 1-3; docs/calibration.md.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    md_table,
    open_store,
    write_result,
)
from onlineq.experiments.analysis.paper_findings import (
    FINDINGS,
    MIN_SEEDS,
    World,
    measure_findings,
    measure_replay_findings,
)
from onlineq.experiments.analysis.verdicts import holds
from onlineq.experiments.sweeps.registry import REGISTRY, Runs, experiment

__all__ = ["FROZEN", "SEEDS", "WORLDS", "held_in", "measure", "robustness"]

TITLE = "Robustness across worlds: the paper's findings on three plausible worlds"
NAME = "robustness"
SEEDS = 5
"""Least replicates per cell (the issue asks for ≥ 5)."""
WORLDS: dict[str, World] = {
    "calibrated (v0.2)": None,
    "v0.1": {"world": "v0.1"},
    "v0.1 with a 15 × 15 room": {"world": "v0.1", "world.room_size": 15.0},
}
"""label -> where the findings are measured (`findings.World`); None is the default world's own
cells (the paper experiments' runs)."""
USES = ("figure_4", "figure_5", "table_3", "figure_8")
"""The experiments whose cells the findings read (those of `findings`)."""
FROZEN = {"replay_targets": "frozen"}
"""The replay protocol of issue 18: the replay findings (`findings.REPLAY_KEYS`) are also
measured with these replay cells, where the store has them (the `replay_targets` experiment's
runs, on the calibrated world and v0.1's); elsewhere the row says "not run"."""


def _cells(quick: bool) -> tuple[dict[str, Any], ...]:
    base = [c for name in USES for c in REGISTRY[name].cells(quick)]
    out: list[dict[str, Any]] = []
    for pin in WORLDS.values():
        out += [c if pin is None else {**pin, **c} for c in base]
    return tuple(out)


RUNS = Runs(full=_cells(False), quick=_cells(True), seeds=SEEDS)


def _cell(r: dict[str, Any]) -> str:
    """A table cell: the verdict and Δ [95 % interval] of one judged finding, then its
    Holm-adjusted verdict (over its world's family) when that differs, and the verdict of the
    rule of 2026-12-15 when that differs (each in bold: a verdict that changed)."""
    text = f"{r['verdict']}: {r['estimate'].text(2)}"
    if r["holm_verdict"] != r["verdict"]:
        text += f"; **Holm: {r['holm_verdict']}**"
    if r["old_verdict"] != r["verdict"]:
        text += f"; **2026-12-15 rule: {r['old_verdict']}**"
    return text


def _keyed(m: dict[str, Any]) -> dict[str, Any]:
    """Verdicts (revised rule, Holm-adjusted, the rule of 2026-12-15) and estimates of one
    measurement's results, by finding key (the JSON)."""
    res = m["results"]
    return {
        "verdicts": {r["finding"].key: r["verdict"] for r in res},
        "holm_verdicts": {r["finding"].key: r["holm_verdict"] for r in res},
        "old_verdicts": {r["finding"].key: r["old_verdict"] for r in res},
        "p": {r["finding"].key: r["p"] for r in res},
        "p_holm": {r["finding"].key: r["p_holm"] for r in res},
        "estimates": {r["finding"].key: r["estimate"].as_dict() for r in res},
    }


def _frozen_rows(frozen: dict[str, dict[str, Any] | None], labels: list[str]) -> list[list[str]]:
    """The replay findings again with frozen replay targets (issue 18), one row each; a world
    whose store has no frozen runs reads "not run"."""
    claims = {f.key: f.claim for f in FINDINGS}
    keys = next((m["results"] for m in frozen.values() if m is not None), [])
    rows = []
    for i, r0 in enumerate(keys):
        key = r0["finding"].key
        cells = []
        for label in labels:
            m = frozen[label]
            if m is None:
                cells.append("not run")
                continue
            cells.append(_cell(m["results"][i]))
        rows.append([f"{key}′", f"{claims[key]}, replay with frozen targets", *cells])
    return rows


def _frozen_verdict(frozen: dict[str, dict[str, Any] | None]) -> str:
    """One clause: findings 6 and 7 with frozen replay targets, per world that has them."""
    parts = []
    for label, m in frozen.items():
        if m is not None:
            v = _keyed(m)["verdicts"]
            parts.append(f"{label}: 6′ {v['6']}, 7′ {v['7']} ({m['seeds']} seeds)")
    return f" With frozen replay targets: {'; '.join(parts)}." if parts else ""


def _frozen_data(frozen: dict[str, dict[str, Any] | None]) -> dict[str, Any]:
    return {
        label: None if m is None else {"seeds": m["seeds"], **_keyed(m)}
        for label, m in frozen.items()
    }


@experiment(NAME, TITLE, group="calibration", runs=RUNS, paper=FINDINGS)
def robustness(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Every finding's verdict on each of `WORLDS`."""
    st, out = open_store(store), Path(out)
    measured, frozen = measure(st)
    return write_result(out, NAME, _result(measured, frozen, held_in(measured)))


def measure(st: Any) -> tuple[dict[str, dict[str, Any]], dict[str, dict[str, Any] | None]]:
    """Per world: every finding measured (`findings.measure_findings`), and the replay findings
    again with frozen replay targets (None where the store has no such runs)."""
    measured = {label: measure_findings(st, world=w, learning=False) for label, w in WORLDS.items()}
    frozen = {label: measure_replay_findings(st, w, FROZEN) for label, w in WORLDS.items()}
    return measured, frozen


def held_in(measured: dict[str, dict[str, Any]], key: str = "verdict") -> dict[str, list[str]]:
    """Finding key -> the worlds where it holds by the verdict `key` (``"verdict"`` or
    ``"holm_verdict"``; findings that hold nowhere are left out)."""
    held: dict[str, list[str]] = {}
    for i, f in enumerate(FINDINGS):
        for label, m in measured.items():
            if holds(m["results"][i][key]):
                held.setdefault(f.key, []).append(label)
    return held


def _by_worlds(held: dict[str, list[str]]) -> str:
    """``"in every world: …; in some worlds only: …; in none: …"``."""
    n = len(WORLDS)
    everywhere = [k for k, w in held.items() if len(w) == n]
    some = [k for k, w in held.items() if 0 < len(w) < n]
    nowhere = [f.key for f in FINDINGS if f.key not in held]
    partly = ", ".join(f"{k} ({'; '.join(held[k])})" for k in some) or "none"
    return (
        f"in every world: {', '.join(everywhere) or 'none'}; in some worlds only: {partly};"
        f" in none: {', '.join(nowhere) or 'none'}"
    )


def _verdict(
    seeds: int,
    held: dict[str, list[str]],
    frozen: dict[str, Any],
    held_holm: dict[str, list[str]] | None = None,
) -> str:
    """The findings by the number of worlds they hold in (the revised rule, then Holm-adjusted
    per world), then the frozen-target clause."""
    holm = "" if held_holm is None else f" Holm-adjusted per world, holds {_by_worlds(held_holm)}."
    return (
        f"Over {seeds} seed(s) per world, holds {_by_worlds(held)}"
        + (" (fewer than 5 seeds: not judged)." if seeds < MIN_SEEDS else ".")
        + holm
        + _frozen_verdict(frozen)
    )


def _table(measured: dict[str, dict[str, Any]], frozen: dict[str, Any]) -> str:
    """A row per finding (a column per world), then the frozen-target rows."""
    labels = list(WORLDS)
    rows = [
        [f.key, f.claim, *(_cell(measured[label]["results"][i]) for label in labels)]
        for i, f in enumerate(FINDINGS)
    ]
    rows += _frozen_rows(frozen, labels)
    return md_table(["#", "finding", *labels], rows)


SETTING = (
    "The runs of Figs. 4, 5 and 8 and Table 3 on each world (the calibrated world's are "
    f"the paper experiments' own), ≥ {SEEDS} seeds per cell; each cell: verdict and Δ "
    '[95 % interval, Student t] by the revised rule of docs/results.md ("The revised verdict '
    "rules\"), then, where they differ, its Holm-adjusted verdict over the world's family and the "
    "verdict of the rule of 2026-12-15 (percentile bootstrap), in bold. "
    "The rows marked ′ measure the replay findings again with the replay cells of "
    '`replay_targets = "frozen"` (issue 18; the `replay_targets` experiment\'s runs), '
    "beside the same on-line cells."
)


def _result(
    measured: dict[str, dict[str, Any]], frozen: dict[str, Any], held: dict[str, list[str]]
) -> ExperimentResult:
    """The section and its JSON."""
    seeds = min(m["seeds"] for m in measured.values())
    data = {
        "seeds": seeds,
        "worlds": {label: w for label, w in WORLDS.items()},
        "verdicts": {label: _keyed(m)["verdicts"] for label, m in measured.items()},
        "estimates": {label: _keyed(m)["estimates"] for label, m in measured.items()},
        "frozen": _frozen_data(frozen),
        "families": [f"robustness, {label}" for label in WORLDS]
        + [f"robustness, {label}, frozen replay targets" for label in WORLDS],
    }
    paper = "The claims of §5.3-§6.3, on the paper's one (unspecified) world."
    verdict = _verdict(seeds, held, frozen, held_in(measured, "holm_verdict"))
    return ExperimentResult(
        NAME, TITLE, SETTING, _table(measured, frozen), paper, verdict, None, [], data
    )
