"""Smoke test of `onlineq bench` with tiny workloads: every figure is produced, positive and
finite, and every row of issues 5's and 13's tables appears. (No assertion on speed: that is the
bench's job, not a test's.)"""

from __future__ import annotations

import math
import typing

from onlineq import bench
from onlineq.config import Mode, Rule


def test_bench_pieces_measure_and_the_table_has_every_row():
    m = {
        "repeat": 1,
        "quick": True,
        "cores": 2,
        "world_step_ns": bench._stats([bench._world_ns(2000)]),
        "learner_step_ns": {
            f"{mode}-{rule}": bench._stats([bench._learner_ns(rule, mode, 2000)])
            for mode in ("online", "replay")
            for rule in ("standard", "mcql", "qlambda")
        },
        "train_step_ns": bench._stats([bench._train_ns(20)[0]]),
        "train_split": {
            f"{mode}-{rule}": {
                "train_step_ns": bench._stats([t]),
                "world_step_ns": bench._stats([w]),
                "world_share": w / t,
            }
            for rule, mode in bench._rules_modes()
            for t, w in [bench._train_split(rule, mode, 8)]
        },
        "reference_step_ns": bench._stats([bench._reference_ns(50)]),
        "peak_rss_kib": {"100": bench._peak_rss_kib(100)},
        "ray": {
            "runs": 2,
            "trials": 10,
            "local_s": 1.0,
            "ray_s": 1.5,
            "ray_init_s": 0.4,
            "overhead": 0.5,
            "overhead_excluding_init": 0.1,
        },
    }
    # the sweep figures measured as `measure` does (two tiny runs per pool), not typed in
    s1, s2 = bench._sweep_seconds(1, 2, 10), bench._sweep_seconds(2, 2, 10)
    m["sweep_runs_per_s"] = {"1": 2 / s1, "2": 2 / s2}
    m["parallel_efficiency"] = s1 / (2 * s2)
    m["speedup_vs_reference"] = m["reference_step_ns"]["median"] / m["train_step_ns"]["median"]
    values = [m["world_step_ns"]["median"], m["train_step_ns"]["median"], s1, s2]
    values += [s["median"] for s in m["learner_step_ns"].values()]
    for v in m["train_split"].values():
        values += [v["train_step_ns"]["median"], v["world_step_ns"]["median"], v["world_share"]]
    assert all(math.isfinite(v) and v > 0 for v in values)
    # Every rule x mode of the config is measured, on-line MCQ-L (the reference) first.
    assert next(iter(m["train_split"])) == "online-mcql"
    assert len(m["train_split"]) == len(typing.get_args(Rule)) * len(typing.get_args(Mode))
    assert m["speedup_vs_reference"] > 1  # the NumPy oracle is the slow one
    assert m["peak_rss_kib"]["100"] > 10_000  # a real process: at least the interpreter
    table = bench.format_table(m)
    for row in (
        "world step",
        "on-line step, mcql",
        "replayed pair, qlambda",
        "training step",
        "training step, on-line standard (Rust `train`",
        "training step, replay qlambda (Rust `train`",
        "of which world + sensing + coding + room generation",
        "Speed goals (docs/performance.md)",
        "training step, on-line mcql (26-3-1 ×6) ≤ 250 ns",
        "every other rule and mode ≤ 1.3× on-line mcql",
        "start-up included, ≤ +15%",
        "NumPy reference",
        "speed-up",
        "peak RSS",
        "sweep throughput",
        "parallel efficiency",
    ):
        assert row in table, row
    # the table shows the figures it was given, not others (the Ray figures are typed in:
    # measuring Ray is the bench's job, too slow for a test)
    for w, r in m["sweep_runs_per_s"].items():
        assert f"| sweep throughput, {w} worker(s) | {r:.2f} runs/s |" in table
    assert f"| {100 * m['parallel_efficiency']:.0f}% |" in table
    assert "+50% (1.5 s vs 1.0 s) | +10% without Ray's start-up (0.4 s)" in table
    t = m["train_split"]["online-mcql"]["train_step_ns"]["median"]
    assert f"| training step, on-line mcql (26-3-1 ×6) ≤ 250 ns | {t:.0f} ns |" in table
    # --quick figures are shown, not judged; a full run's are judged against the goal
    assert "not judged (--quick)" in table and "missed" not in table
    full = bench.format_table({**m, "quick": False})
    assert "not judged" not in full
    verdict = "within" if t <= 250 else "above the goal"
    assert f"| training step, on-line mcql (26-3-1 ×6) ≤ 250 ns | {t:.0f} ns | {verdict} |" in full
