"""Figure 7: the Table 3 robot's trajectory in a training room and in the circle world.

Choices where the paper is open (also in docs/experiments.md): the first test room (index 0, 1,
...) in which the robot reaches the goal, and the same for the circle world (500 steps allowed
there: the room is 2.5 times larger); the figure's title says which index it is. The verdict uses
the goal rates over as many rooms as Table 3: it holds if the robot reaches at least 90 % of
training-like goals and, in the circle world, at least 0.8 times that rate.

# References
Rummery & Niranjan (1994), §5.4, Fig. 7.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from onlineq import paper_data
from onlineq.experiments.analysis.cells import CIRCLE_STEPS, TABLE3_CELL, TABLE3_RUNS, circle_world
from onlineq.experiments.analysis.experiment_result import (
    ExperimentResult,
    StoreLike,
    claims,
    find_runs,
    load_agent,
    md_table,
    open_store,
    write_result,
)
from onlineq.experiments.sweeps.registry import experiment
from onlineq.experiments.sweeps.store import Store
from onlineq.plots import animate_trajectories, draw_room, new_figure, save, save_animation

if TYPE_CHECKING:
    from onlineq.training import Trajectory

__all__ = ["figure_7"]

TITLE = "Figure 7: trajectories in a training room and in the circle world"
PAPER = paper_data.CLAIMS["figure_7"]
ANIMATION_FRAMES = 60
"""Most poses per path in the animated figure (`figure_7.gif`; a longer path is thinned evenly,
`onlineq.plots.trajectory_frames`), which keeps the report's inlined GIF small."""
ANIMATION_FPS = 10
"""Frames per second of `figure_7.gif` (the environment's ``render_fps``)."""


FIRST_GOAL_TRIES = 50
"""Test rooms searched for the first one in which the robot reaches the goal (room 0 is shown
if it reaches the goal in none of them)."""


def _first_goal(
    agent: Any, world: Any, seed: int, max_steps: int, tries: int = FIRST_GOAL_TRIES
) -> tuple[int, Trajectory]:
    """(index, path) of the first test room whose path reaches the goal (else room 0)."""
    import onlineq

    first = None
    for index in range(tries):
        traj = onlineq.trajectory(
            agent, world=world, seed=seed, index=index, temperature=0.0, max_steps=max_steps
        )
        if first is None:
            first = (index, traj)
        if traj.outcome == onlineq.Outcome.GOAL:
            return index, traj
    assert first is not None
    return first


def _animate(path: Path, paths: list[list[Trajectory]], titles: list[list[str]]) -> None:
    """`figure_7.gif`: the robot moving along the figure's two paths, side by side."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8, 4.2))
    anim = animate_trajectories(
        fig, paths, titles, fps=ANIMATION_FPS, max_frames=ANIMATION_FRAMES, hold=1.5
    )
    save_animation(anim, path, fps=ANIMATION_FPS, dpi=60)


_OUTCOME_NAMES = {1: "goal", 2: "crash", 3: "timeout"}


def measure(st: Store) -> dict[str, Any]:
    """The Table 3 robot's first goal-reaching path in a training room and in the circle world,
    and its greedy goal rates over as many new rooms of each as Table 3."""
    import onlineq

    run = find_runs(st, dict(TABLE3_CELL))[0]
    agent = load_agent(st, run.run_id)
    world = run.config.world
    circle = circle_world(world)
    worlds = [("training room", world, world.max_steps), ("circle world", circle, CIRCLE_STEPS)]
    paths = [(label, w, *_first_goal(agent, w, run.seed, steps)) for label, w, steps in worlds]
    rooms = 100 if st.config.quick else paper_data.TABLE_3_ROOMS
    ev = onlineq.evaluate(
        agent, rooms=rooms, max_steps=CIRCLE_STEPS, temperature=0.0, world=circle, seed=run.seed
    )
    ev_train = onlineq.evaluate(
        agent, rooms=rooms, max_steps=world.max_steps, temperature=0.0, world=world, seed=run.seed
    )
    shown = {
        label: {
            "index": index,
            "outcome": int(traj.outcome),
            "payoff": traj.payoff,
            "steps": max(0, len(traj.poses) - 1),
        }
        for label, _, index, traj in paths
    }
    return {
        "run_id": run.run_id,
        "circle_size": circle.room_size,
        "paths": paths,
        "shown": shown,
        "rooms": rooms,
        "rate": ev.goal / rooms,
        "rate_train": ev_train.goal / rooms,
        "circle": {"goal": ev.goal, "crash": ev.crash, "timeout": ev.timeout},
    }


def draw(m: dict[str, Any], out: Path) -> list[str]:
    """The two paths side by side (``figure_7.png``) and animated (``figure_7.gif``)."""
    fig = new_figure(11, 6)
    axes = fig.subplots(1, 2)
    for ax, (label, w, index, traj) in zip(axes, m["paths"], strict=True):
        poses = np.asarray(traj.poses)
        draw_room(
            ax,
            traj.room,
            pose=tuple(poses[-1]) if len(poses) else None,
            robot_radius=w.robot_radius,
            goal_radius=w.goal_radius,
            trail=poses[:, :2] if len(poses) else None,
            title=f"{label}: test room {index}, {_OUTCOME_NAMES.get(traj.outcome)}"
            f" in {max(0, len(poses) - 1)} steps",
            start=True,
        )
    fig.legend(
        handles=axes[0].get_legend_handles_labels()[0],
        loc="outside lower center",
        ncol=4,
        fontsize=8,
        frameon=False,
    )
    save(fig, out / "figure_7.png")
    paths = [[traj] for _, _, _, traj in m["paths"]]
    titles = [[f"{label}, test room {index}"] for label, _, index, _ in m["paths"]]
    _animate(out / "figure_7.gif", paths, titles)
    return ["figure_7.png", "figure_7.gif"]


def judge(m: dict[str, Any]) -> tuple[str, bool]:
    """Holds if the robot reaches >= 90 % of training-like goals and >= 0.8 times that rate in
    the circle world (the module docstring)."""
    rate, rate_train, rooms = m["rate"], m["rate_train"], m["rooms"]
    holds = rate_train >= 0.9 and rate >= 0.8 * rate_train
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: the robot reaches the goal in "
        f"{rate_train:.0%} of {rooms} training-like rooms and {rate:.0%} of {rooms} circle-world "
        f"rooms (greedy, {CIRCLE_STEPS} steps there; 'holds' = at least 90 % in training rooms "
        f"and at least 0.8 times that rate in circle rooms). {_shown_text(m['shown'])}"
    )
    return verdict, holds


def _shown_text(shown: dict[str, dict[str, Any]]) -> str:
    """What the figure shows of each world: the first test room where the robot reaches the
    goal, or, where it reaches it in none of the first `FIRST_GOAL_TRIES`, room 0 and how the
    robot failed there."""
    parts = []
    for label, v in shown.items():
        how = f"{_OUTCOME_NAMES.get(v['outcome'])} after {v['steps']} steps"
        if v["outcome"] == 1:
            parts.append(
                f"in the {label}, test room {v['index']}, the first reaching the goal ({how})"
            )
        else:
            parts.append(
                f"in the {label}, test room {v['index']} ({how}; the robot reaches the goal in "
                f"none of the first {FIRST_GOAL_TRIES} test rooms)"
            )
    return "Shown: " + "; ".join(parts) + "."


def ours(m: dict[str, Any]) -> str:
    """The figure, the animation and the table of the two shown rooms."""
    rows = [
        [
            k,
            f"{(m['rate_train'] if k == 'training room' else m['rate']):.0%} of {m['rooms']}",
            str(v["index"]),
            str(_OUTCOME_NAMES.get(v["outcome"])),
            str(v["steps"]),
        ]
        for k, v in m["shown"].items()
    ]
    return (
        "![figure_7.png](figure_7.png)\n\n"
        "The same two paths step by step (every step of a path up to "
        f"{ANIMATION_FRAMES}, else {ANIMATION_FRAMES} evenly spaced):\n\n"
        "![figure_7.gif](figure_7.gif)\n\n"
        + md_table(["world", "goal rate (greedy)", "shown room", "outcome", "steps"], rows)
    )


@experiment("figure_7", TITLE, runs=TABLE3_RUNS, paper=PAPER)
def figure_7(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Fig. 7: the Table 3 robot's trajectory in a training room and in the circle world."""
    st, out = open_store(store), Path(out)
    m = measure(st)
    files = draw(m, out)
    verdict, holds = judge(m)
    data = {
        "run_id": m["run_id"],
        "shown": m["shown"],
        "circle_goal_rate": m["rate"],
        "training_goal_rate": m["rate_train"],
        "rooms": m["rooms"],
        "circle": m["circle"],
    }
    setting = (
        f"The Table 3 robot ({m['run_id']}); circle world: room {m['circle_size']:g} wide "
        "(2.5 times the training room), circular obstacles, no further training."
    )
    return write_result(
        out,
        "figure_7",
        ExperimentResult(
            "figure_7", TITLE, setting, ours(m), claims(PAPER), verdict, holds, files, data
        ),
    )
