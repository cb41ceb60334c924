"""The reproduction report: ours beside the paper's, per figure and table.

`write_report(store_dir, out_dir)` runs every experiment function the store has runs for
(`onlineq.experiments.paper`), which write their PNG / JSON / markdown files into `out_dir`, and
assembles ``report.md`` and a self-contained ``report.html`` (images inlined as base64). Each
section gives the setting, our result, the paper's, and one sentence computed from the data
saying whether the paper's finding holds here. The header gives the package version, the sweep
config, the machine's cores and the wall time.

A store of a plain grid sweep (not the paper's experiments) gets a table of its runs instead.
"""

from __future__ import annotations

import base64
import html
import json
import os
import re
import time
from pathlib import Path
from typing import Any

from onlineq.experiments.paper import ExperimentResult, run_experiments
from onlineq.experiments.store import Store, atomic_write_bytes, package_version

__all__ = ["markdown_to_html", "write_report"]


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
        + (f"; this command {wall_time:.1f} s in total, report included" if wall_time else ""),
        f"- report written {time.strftime('%Y-%m-%d %H:%M:%S %z')}",
        *_config_lines(st),
        "",
    ]
    return "\n".join(lines)


def _summary_table(results: list[ExperimentResult]) -> str:
    rows = ["| experiment | finding holds here? |", "|---|---|"]
    for r in results:
        mark = {True: "yes", False: "no", None: "n/a"}[r.holds]
        rows.append(f"| {r.title} | {mark} |")
    return "\n".join(rows)


def _section(r: ExperimentResult) -> str:
    return (
        f"## {r.title}\n\n**Setting.** {r.setting}\n\n**Ours.**\n\n{r.ours}\n\n"
        f"**Paper.**\n\n{r.paper}\n\n**Verdict.** {r.verdict}\n"
    )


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
    names: list[str] | None = None,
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
        parts += ["## Summary", "", _summary_table(results), ""]
        parts += [_section(r) for r in results]
    else:
        parts.append(_grid_runs(st))
    md = "\n".join(parts)
    atomic_write_bytes(out / "report.md", md.encode("utf-8"))
    page = markdown_to_html(md, base=out, title="onlineq reproduction report")
    atomic_write_bytes(out / "report.html", page.encode("utf-8"))
    return out / "report.md"


# -- a small markdown renderer for the subset the report uses --------------------------------

_IMG = re.compile(r"!\[([^\]]*)\]\(([^)]+)\)")
_BOLD = re.compile(r"\*\*(.+?)\*\*")
_CODE = re.compile(r"`([^`]+)`")


def _inline(text: str, base: Path) -> str:
    out = html.escape(text, quote=False)

    def img(m: re.Match[str]) -> str:
        path = base / html.unescape(m.group(2))
        if path.is_file():
            data = base64.b64encode(path.read_bytes()).decode("ascii")
            src = f"data:image/png;base64,{data}"
        else:
            src = html.escape(m.group(2))
        return f'<img alt="{m.group(1)}" src="{src}" style="max-width:100%">'

    out = _IMG.sub(img, out)
    out = _BOLD.sub(r"<strong>\1</strong>", out)
    return _CODE.sub(r"<code>\1</code>", out)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def markdown_to_html(md: str, base: Path, title: str = "report") -> str:
    """HTML for the markdown subset of the report: headings, paragraphs, lists, tables, code,
    bold, inline code and images (PNG files under `base` inlined as base64 data URIs)."""
    body: list[str] = []
    lines = md.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("```"):
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            body.append("<pre>" + html.escape("\n".join(lines[i + 1 : j])) + "</pre>")
            i = j + 1
        elif line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            body.append(f"<h{level}>{_inline(line[level:].strip(), base)}</h{level}>")
            i += 1
        elif line.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                rows.append(lines[i])
                i += 1
            head, rest = _cells(rows[0]), [r for r in rows[1:] if not re.match(r"^\|[-|: ]+$", r)]
            t = ["<table><thead><tr>"] + [f"<th>{_inline(c, base)}</th>" for c in head]
            t.append("</tr></thead><tbody>")
            for r in rest:
                t.append("<tr>" + "".join(f"<td>{_inline(c, base)}</td>" for c in _cells(r)))
                t.append("</tr>")
            body.append("".join(t) + "</tbody></table>")
        elif line.startswith("- "):
            items = []
            while i < len(lines) and lines[i].startswith("- "):
                items.append(f"<li>{_inline(lines[i][2:], base)}</li>")
                i += 1
            body.append("<ul>" + "".join(items) + "</ul>")
        elif not line.strip():
            i += 1
        else:
            para = []
            while (
                i < len(lines)
                and lines[i].strip()
                and not lines[i].startswith(("#", "|", "- ", "```"))
            ):
                para.append(lines[i])
                i += 1
            body.append(f"<p>{_inline(' '.join(para), base)}</p>")
    style = (
        "body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;line-height:1.4}"
        "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;"
        "padding:0.2em 0.5em;font-size:0.9em}pre{background:#f4f4f4;padding:0.5em;"
        "overflow-x:auto;font-size:0.8em}"
    )
    return (
        f'<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>{html.escape(title)}'
        f"</title><style>{style}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n"
    )
