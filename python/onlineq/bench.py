"""`onlineq bench`: how fast the hot path is, measured (issues 5 and 13). Prints a table and the
project's speed goals (docs/performance.md); `--json` writes the same figures. Each figure is
measured `--repeat` times; the table shows the median and the spread (min-max). Nothing here
is asserted anywhere: these are measurements, not tests.

Rows:
- world step: one step with sensing and coding (random actions), in Rust.
- learner step: one on-line transition or one replayed pair, per rule x mode, on random inputs.
- training step: a whole `train` run divided by its updates (world + learner + bookkeeping).
- training step per rule x mode (every rule of `config.Rule`): the Rust `train` alone, and of it
  the world's part (world + sensing + coding + one room generation per trial), measured by
  replaying that run's actions in its rooms without the learner; the rest is the learner and
  the per-trial bookkeeping.
- NumPy reference: the reference world + reference agent doing the same training work.
- peak RSS: of a training process at two trial counts (flat = O(weights)).
- sweep throughput: training runs per second with 1 and 2 worker processes.
- Ray overhead: the same small sweep (`run_sweep`, 2 workers) on Ray vs local processes; the
  Ray figure includes starting and stopping the local Ray instance, which is reported apart.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import time
import typing
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from . import _core
from .config import Mode, Rule, TrainConfig, WorldConfig

__all__ = ["main", "measure"]


def _stats(values: list[float]) -> dict[str, float]:
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def _world_ns(steps: int) -> float:
    ns, n = _core.bench_world(WorldConfig().to_core_json(), steps, 0)
    return ns / n


def _learner_ns(rule: str, mode: str, steps: int) -> float:
    cfg = {"rule": rule, "mode": mode, "eta": 1.0, "lam": 0.5, "gamma": 0.99}
    ns, updates = _core.bench_learner(json.dumps(cfg), steps, 50, 0)
    return ns / updates


def _train_ns(trials: int) -> tuple[float, int]:
    from .training import train

    cfg = TrainConfig(rule="mcql", eta=2.0, lam=0.25, trials=trials, seed=1)
    t0 = time.perf_counter()
    res = train(cfg)
    return (time.perf_counter() - t0) * 1e9 / res.total_updates, res.total_updates


def _train_split(rule: str, mode: str, trials: int) -> tuple[float, float]:
    """(ns per step of the Rust `train`, ns per step of its world part replayed alone)."""
    cfg = TrainConfig(rule=rule, mode=mode, eta=2.0, lam=0.25, trials=trials, seed=1)
    train_ns, world_ns, _trials, steps, _updates = _core.bench_train(cfg.to_core_json())
    return train_ns / steps, world_ns / steps


def _rules_modes() -> list[tuple[str, str]]:
    """Every (rule, mode) the config accepts, on-line MCQ-L first (the reference of issue 13)."""
    pairs = [(r, m) for m in typing.get_args(Mode) for r in typing.get_args(Rule)]
    return sorted(pairs, key=lambda p: p != ("mcql", "online"))


def _reference_ns(updates: int) -> float:
    """The NumPy reference world + agent on the training task, ns per update."""
    from . import reference
    from .reference import world as rw

    cfg = TrainConfig(rule="mcql", eta=2.0, lam=0.25, seed=1)
    wj = cfg.world.to_core_json()
    rcfg = rw.make_config(cfg.world.model_dump(mode="json"))  # the world the core trains in
    agent = reference.Agent(rule="mcql", eta=2.0, lam=0.25, rng=np.random.default_rng(1))
    done, k = 0, 0
    t0 = time.perf_counter()
    while done < updates:
        room = json.loads(_core.generate_room(wj, 1, k))
        k += 1
        reference.run_trial(agent, rw.World(rcfg, room), temperature=0.05)
        done = agent.updates
    return (time.perf_counter() - t0) * 1e9 / done


_RSS_SCRIPT = """
import resource, onlineq
onlineq.train(onlineq.TrainConfig(trials={trials}, seed=2))
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def _peak_rss_kib(trials: int) -> int:
    out = subprocess.run(
        [sys.executable, "-c", _RSS_SCRIPT.format(trials=trials)],
        capture_output=True,
        text=True,
        check=True,
    )
    return int(out.stdout.strip().splitlines()[-1])


def _one_run(seed: int, trials: int) -> int:
    from .training import train

    return train(TrainConfig(trials=trials, seed=seed)).total_updates


def _sweep_seconds(workers: int, runs: int, trials: int) -> float:
    with ProcessPoolExecutor(max_workers=workers) as pool:
        list(pool.map(_one_run, [0], [10]))  # warm the workers (imports) before timing
        t0 = time.perf_counter()
        list(pool.map(_one_run, range(runs), [trials] * runs))
        return time.perf_counter() - t0


def _sweep_backend_seconds(backend: str, runs: int, trials: int) -> float:
    import tempfile

    from .experiments.sweeps.runner import run_sweep
    from .experiments.sweeps.spec import SweepConfig

    base = TrainConfig(trials=trials, t_trials=trials // 2)
    sweep = SweepConfig(name="bench", base=base, grid={"eta": [0.5 + k for k in range(runs)]})
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        run_sweep(sweep, d, backend=backend, workers=2, progress=False)
        return time.perf_counter() - t0


def _ray_init_seconds() -> float:
    import ray

    t0 = time.perf_counter()
    ray.init(
        num_cpus=2,
        include_dashboard=False,
        _node_ip_address="127.0.0.1",
        log_to_driver=False,
        configure_logging=False,
    )
    ray.shutdown()
    return time.perf_counter() - t0


def measure(repeat: int = 5, quick: bool = False, ray: bool = True) -> dict[str, Any]:
    """Every figure of the table, as a dict (see the module docstring)."""
    scale = 0.2 if quick else 1.0
    n_world = int(400_000 * scale)
    n_learn = int(400_000 * scale)
    out: dict[str, Any] = {"repeat": repeat, "quick": quick, "cores": os.cpu_count()}
    out["world_step_ns"] = _stats([_world_ns(n_world) for _ in range(repeat)])
    learner = {}
    for mode in ("online", "replay"):
        for rule in ("standard", "mcql", "qlambda"):
            learner[f"{mode}-{rule}"] = _stats(
                [_learner_ns(rule, mode, n_learn) for _ in range(repeat)]
            )
    out["learner_step_ns"] = learner
    trials = int(5000 * scale) or 500
    train_ns = [_train_ns(trials) for _ in range(repeat)]
    out["train_step_ns"] = _stats([t for t, _ in train_ns])
    # Round-robin over the rules and modes, so that a busy spell of the machine hits them alike.
    pairs = _rules_modes()
    split_runs: dict[tuple[str, str], list[tuple[float, float]]] = {p: [] for p in pairs}
    for _ in range(repeat):
        for rule, mode in pairs:
            split_runs[rule, mode].append(_train_split(rule, mode, trials))
    split: dict[str, Any] = {}
    for (rule, mode), runs in split_runs.items():
        split[f"{mode}-{rule}"] = {
            "train_step_ns": _stats([t for t, _ in runs]),
            "world_step_ns": _stats([w for _, w in runs]),
            "world_share": statistics.median(w / t for t, w in runs),
        }
    out["train_split"] = split
    ref_updates = int(4000 * scale) or 1000
    ref = [_reference_ns(ref_updates) for _ in range(max(1, repeat // 2))]
    out["reference_step_ns"] = _stats(ref)
    out["speedup_vs_reference"] = (
        out["reference_step_ns"]["median"] / out["train_step_ns"]["median"]
    )
    out["peak_rss_kib"] = {
        str(t): _peak_rss_kib(t) for t in ((1000, 10_000) if quick else (1000, 50_000))
    }
    runs, tr = (4, int(3000 * scale) or 600), None
    tr = runs[1]
    s1 = [_sweep_seconds(1, runs[0], tr) for _ in range(max(1, repeat // 2))]
    s2 = [_sweep_seconds(2, runs[0], tr) for _ in range(max(1, repeat // 2))]
    out["sweep_runs_per_s"] = {
        "1": runs[0] / statistics.median(s1),
        "2": runs[0] / statistics.median(s2),
    }
    out["parallel_efficiency"] = statistics.median(s1) / (2 * statistics.median(s2))
    if ray:
        try:
            import ray as _ray  # noqa: F401
        except ImportError:
            ray = False
    if ray:
        n_runs, n_trials = (6, 2000) if quick else (8, 50_000)
        local = [_sweep_backend_seconds("local", n_runs, n_trials) for _ in range(2)]
        on_ray = [_sweep_backend_seconds("ray", n_runs, n_trials) for _ in range(2)]
        init = statistics.median([_ray_init_seconds() for _ in range(2)])
        lo, ra = statistics.median(local), statistics.median(on_ray)
        out["ray"] = {
            "runs": n_runs,
            "trials": n_trials,
            "local_s": lo,
            "ray_s": ra,
            "ray_init_s": init,
            "overhead": ra / lo - 1,
            "overhead_excluding_init": (ra - init) / lo - 1,
        }
    out["ru_maxrss_self_kib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return out


def _row(name: str, s: dict[str, float], unit: str = "ns") -> str:
    return f"| {name} | {s['median']:.1f} {unit} | {s['min']:.1f}–{s['max']:.1f} |"


def _split_rows(split: dict[str, Any]) -> list[str]:
    ref = split.get("online-mcql", {}).get("train_step_ns", {}).get("median")
    lines = []
    for k, v in split.items():
        mode, rule = k.split("-")
        what = "on-line" if mode == "online" else "replay"
        t = v["train_step_ns"]
        ratio = f"; {t['median'] / ref:.2f}× on-line mcql" if ref else ""
        lines.append(_row(f"training step, {what} {rule} (Rust `train`{ratio})", t))
        lines.append(
            _row(
                f"  of which world + sensing + coding + room generation "
                f"({100 * v['world_share']:.0f}%)",
                v["world_step_ns"],
            )
        )
    return lines


def _targets(m: dict[str, Any]) -> list[str]:
    """The project's speed goals (docs/performance.md) that one `onlineq bench` measures,
    against their figures: "within" or "above" the goal, "not judged" under ``--quick`` (its
    runs are too short to time the goals; their figures are shown, not judged)."""

    def verdict(ok: bool) -> str:
        if m.get("quick"):
            return "not judged (--quick)"
        return "within" if ok else "above the goal"

    lines = ["", "Speed goals (docs/performance.md)", "", "| goal | measured | |", "|---|---|---|"]
    split = m.get("train_split", {})
    ref = split.get("online-mcql")
    if ref:
        t = ref["train_step_ns"]["median"]
        lines.append(
            f"| training step, on-line mcql (26-3-1 ×6) ≤ 250 ns | {t:.0f} ns | "
            f"{verdict(t <= 250)} |"
        )
        worst = max(
            (v["train_step_ns"]["median"] / t, k) for k, v in split.items() if k != "online-mcql"
        )
        lines.append(
            f"| every other rule and mode ≤ 1.3× on-line mcql | worst {worst[0]:.2f}× "
            f"({worst[1]}) | {verdict(worst[0] <= 1.3)} |"
        )
    if "ray" in m:
        r = m["ray"]
        lines.append(
            f"| Ray at {r['runs']} runs × {r['trials']:,} trials, start-up included, ≤ +15% | "
            f"{100 * r['overhead']:+.0f}% | {verdict(r['overhead'] <= 0.15)} |"
        )
    return lines


def format_table(m: dict[str, Any]) -> str:
    """The figures as a markdown table, then the speed goals (`_targets`)."""
    lines = [
        f"onlineq bench (median of {m['repeat']}, spread min–max, {m['cores']} cores)",
        "",
        "| what | median | spread |",
        "|---|---|---|",
        _row("world step + sensing + coding", m["world_step_ns"]),
    ]
    for k, s in m["learner_step_ns"].items():
        mode, rule = k.split("-")
        what = "replayed pair" if mode == "replay" else "on-line step"
        lines.append(_row(f"learner {what}, {rule}", s))
    lines.append(_row("training step, on-line mcql (world + learner)", m["train_step_ns"]))
    lines += _split_rows(m.get("train_split", {}))
    lines.append(_row("NumPy reference, same training work", m["reference_step_ns"]))
    lines.append(f"| speed-up over the NumPy reference | {m['speedup_vs_reference']:.0f}× | |")
    for t, kib in m["peak_rss_kib"].items():
        lines.append(f"| peak RSS of a {int(t):,}-trial run | {kib / 1024:.1f} MiB | |")
    for w, r in m["sweep_runs_per_s"].items():
        lines.append(f"| sweep throughput, {w} worker(s) | {r:.2f} runs/s | |")
    lines.append(
        f"| parallel efficiency, 2 workers vs 1 | {100 * m['parallel_efficiency']:.0f}% | |"
    )
    if "ray" in m:
        r = m["ray"]
        lines.append(
            f"| Ray overhead vs local, {r['runs']} runs × {r['trials']:,} trials, 2 workers | "
            f"{100 * r['overhead']:+.0f}% ({r['ray_s']:.1f} s vs {r['local_s']:.1f} s) | "
            f"{100 * r['overhead_excluding_init']:+.0f}% without Ray's start-up "
            f"({r['ray_init_s']:.1f} s) |"
        )
    return "\n".join(lines + _targets(m))


def main(args: argparse.Namespace) -> int:
    """`onlineq bench`."""
    if args.repeat < 1:
        raise ValueError(f"--repeat = {args.repeat}: must be >= 1")
    m = measure(repeat=args.repeat, quick=args.quick, ray=not args.no_ray)
    print(format_table(m))
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump(m, f, indent=2)
        print(f"wrote {args.json_out}")
    return 0
