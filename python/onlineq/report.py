"""The reproduction report: ours beside the paper's, per figure and table.

`write_report(store_dir, out_dir)` runs the analysis of every registered experiment the store has
runs for (`onlineq.experiments.run_experiments`), which write their PNG / JSON / markdown files
into `out_dir`, and assembles ``report.md`` and a self-contained ``report.html`` (Markdown to HTML
by markdown-it-py, images inlined as base64: the PNG figures and Fig. 7's animated GIF). Each
section gives the setting, our result, the paper's, and one sentence computed from the data
saying whether the paper's finding holds here. The header gives the package version, the sweep
config, the machine's cores and the wall time.

A store of a plain grid sweep (not experiments) gets a table of its runs instead.

`onlineq.reproduce` (the layer above) sweeps a selection of the registry and then calls
`write_report`.
"""

from __future__ import annotations

import base64
import dataclasses
import html
import json
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from onlineq.atomic import atomic_write_bytes
from onlineq.experiments import ExperimentResult, run_experiments
from onlineq.experiments.analysis.experiment_result import section
from onlineq.experiments.moved import forward
from onlineq.experiments.sweeps.side_runs import side_compute
from onlineq.experiments.sweeps.store import Store, package_version

__all__ = ["INLINED_IMAGES", "markdown_to_html", "write_report"]


def _changed(d: dict[str, Any], default: dict[str, Any], prefix: str = "") -> list[str]:
    out = []
    for k, v in d.items():
        if isinstance(v, dict) and isinstance(default.get(k), dict):
            out += _changed(v, default[k], f"{prefix}{k}.")
        elif default.get(k) != v:
            out.append(f"{prefix}{k} = {json.dumps(v)}")
    return out


def _config_lines(st: Store) -> list[str]:
    from onlineq.config import TrainConfig

    cfg = st.config.canonical()
    base = st.config.run_base().model_dump(mode="json")
    changed = _changed(base, TrainConfig().model_dump(mode="json"))
    what = (
        f"experiments {', '.join(st.config.experiment_names)}"
        if st.config.experiments
        else f"grid {json.dumps(cfg['grid'])}"
    )
    lines = [
        f"- sweep `{cfg['name']}`: {what}; quick = {cfg['quick']}; seeds = {cfg['seeds']}",
        "- every run: the paper's defaults (`TrainConfig()`)"
        + (f", except {'; '.join(changed)}" if changed else "")
        + "; the run's own seed is derived from its cell (full configs: `manifest.json`)",
    ]
    if st.config.quick:
        lines.append(
            "- **quick mode**: a smoke test. Robots get far too few trials to learn the task, "
            "so the verdicts below say nothing about the paper; run the full `reproduce`."
        )
    return lines


def _header(st: Store, wall_time: float | None) -> str:
    sessions = st.sessions()
    sweep_time = sum(float(s.get("wall_time", 0.0)) for s in sessions)
    compute = 0.0
    for r in st.runs:
        chk = st.check(r.run_id)
        if chk.summary is not None:
            compute += float(chk.summary.get("wall_time", 0.0))
    side_runs, side_time = side_compute(st)
    states: dict[str, int] = {}
    for chk in st.scan().values():
        states[chk.state] = states.get(chk.state, 0) + 1
    last = sessions[-1] if sessions else {}
    lines = [
        "# onlineq: reproduction of Rummery & Niranjan (1994)",
        "",
        f"- onlineq version: {package_version()} (store written by "
        f"{st.manifest.get('onlineq_version')}, store format {st.manifest.get('format_version')})",
        f"- machine: {os.cpu_count()} cores; last sweep: backend {last.get('backend', '?')}, "
        f"{last.get('workers', '?')} workers",
        f"- runs: {len(st.runs)} ({', '.join(f'{v} {k}' for k, v in sorted(states.items()))})",
        f"- wall time: sweeps {sweep_time:.1f} s over {len(sessions)} invocation(s); training "
        f"compute {compute:.1f} s (sum over runs)"
        + (f"; side runs {side_time:.1f} s (sum over {side_runs})" if side_runs else "")
        + (f"; this command {wall_time:.1f} s in total, report included" if wall_time else ""),
        f"- report written {time.strftime('%Y-%m-%d %H:%M:%S %z')}",
        *_config_lines(st),
        "",
    ]
    return "\n".join(lines)


QUICK_VERDICT = (
    "Not judged (quick run: the robots get far too few trials to learn the task). As measured: "
)
"""What a quick store's report puts before each experiment's verdict: a smoke test judges
nothing about the paper."""


def _mark(r: ExperimentResult, quick: bool, seeds: int) -> str:
    """The summary's answer for `r`: yes / no, or *not judged* where nothing was judged (a quick
    run; a finding-by-finding result, holds None, with fewer than `MIN_SEEDS` seeds)."""
    from onlineq.experiments.analysis.paper_findings import MIN_SEEDS

    measured = {True: "yes", False: "no", None: None}[r.holds]
    if quick:
        return "not judged (quick run" + (f"; as measured: {measured})" if measured else ")")
    if measured is not None:
        return measured
    if seeds < MIN_SEEDS:
        return f"not judged ({seeds} seed(s); {MIN_SEEDS} needed)"
    return "per finding (see its table)"


def _summary_table(results: list[ExperimentResult], quick: bool, seeds: int) -> str:
    rows = ["| experiment | finding holds here? |", "|---|---|"]
    for r in results:
        rows.append(f"| {r.title} | {_mark(r, quick, seeds)} |")
    return "\n".join(rows)


def _quick_section(r: ExperimentResult) -> str:
    """`r`'s section, its verdict marked as not judged (`QUICK_VERDICT`)."""
    verdict = (
        r.verdict if r.holds is None else QUICK_VERDICT + r.verdict[:1].lower() + r.verdict[1:]
    )
    return section(dataclasses.replace(r, verdict=verdict))


def _grid_runs(st: Store) -> str:
    rows = [
        "| run | status | final payoff | successful | updates (M) | wall (s) |",
        "|---|---|---|---|---|---|",
    ]
    for r in st.runs:
        chk = st.check(r.run_id)
        s = chk.summary
        if s is None:
            rows.append(f"| {r.run_id} | {chk.state} | | | | |")
            continue
        fp = "—" if s["final_payoff"] is None else f"{s['final_payoff']:.3f}"
        rows.append(
            f"| {r.run_id} | {s['status']} | {fp} | {s['successful']} | "
            f"{s['total_updates'] / 1e6:.3f} | {s['wall_time']:.2f} |"
        )
    return "## Runs\n\n" + "\n".join(rows) + "\n"


def write_report(
    store_dir: str | os.PathLike[str],
    out_dir: str | os.PathLike[str],
    wall_time: float | None = None,
    names: Sequence[str] | None = None,
) -> Path:
    """Writes ``report.md``, ``report.html`` and every experiment's files into `out_dir`.

    `wall_time`: seconds the caller spent before this call (e.g. `reproduce`'s sweep); the
    header shows it plus the time taken by the report. `names`:
    the experiments to include (default: all the store's). Returns the path of ``report.md``.
    """
    t0 = time.perf_counter()
    st = Store.open(store_dir)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    results = run_experiments(st, out, names) if st.config.experiments else []
    total = None if wall_time is None else wall_time + time.perf_counter() - t0
    parts = [_header(st, total)]
    if results:
        quick, seeds = bool(st.config.quick), int(st.config.canonical()["seeds"])
        parts += ["## Summary", "", _summary_table(results, quick, seeds), ""]
        parts += [_quick_section(r) if quick else section(r) for r in results]
    else:
        parts.append(_grid_runs(st))
    md = "\n".join(parts)
    atomic_write_bytes(out / "report.md", md.encode("utf-8"))
    page = markdown_to_html(md, base=out, title="onlineq reproduction report")
    atomic_write_bytes(out / "report.html", page.encode("utf-8"))
    return out / "report.md"


# -- Markdown to one self-contained HTML page (markdown-it-py) ----------------------------------

_STYLE = (
    "body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;line-height:1.4}"
    "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;"
    "padding:0.2em 0.5em;font-size:0.9em}pre{background:#f4f4f4;padding:0.5em;"
    "overflow-x:auto;font-size:0.8em}img{max-width:100%}"
)


INLINED_IMAGES = {".png": "image/png", ".gif": "image/gif"}
"""Image files that `markdown_to_html` inlines as data URIs (the figures, and Fig. 7's animated
GIF), by suffix, with their media type."""


def _data_uri(base: Path, src: str) -> str:
    path = base / src
    kind = INLINED_IMAGES.get(path.suffix.lower())
    if kind is not None and path.is_file():
        return f"data:{kind};base64," + base64.b64encode(path.read_bytes()).decode("ascii")
    return src


def markdown_to_html(md: str, base: Path, title: str = "report") -> str:
    """One self-contained HTML page of `md` (CommonMark + tables, via markdown-it-py); PNG and
    GIF images under `base` (`INLINED_IMAGES`) are inlined as base64 data URIs. Raw HTML in `md`
    is escaped."""
    from markdown_it import MarkdownIt

    parser = MarkdownIt("commonmark", {"html": False}).enable("table")
    tokens = parser.parse(md)
    for token in tokens:
        for child in token.children or ():
            if child.type == "image":
                child.attrSet("src", _data_uri(Path(base), str(child.attrGet("src"))))
    body = parser.renderer.render(tokens, parser.options, {})
    return (
        f'<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>{html.escape(title)}'
        f"</title><style>{_STYLE}</style></head><body>\n" + body + "</body></html>\n"
    )


def __getattr__(name: str) -> Any:
    """The functions that moved to `onlineq.reproduce` (`experiments.moved.RENAMED`), with a
    `DeprecationWarning`; the old names go in onlineq 1.2."""
    return forward(__name__, name)
