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


def _first_goal(
    agent: Any, world: Any, seed: int, max_steps: int, tries: int = 50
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


@experiment("figure_7", TITLE, runs=TABLE3_RUNS, paper=PAPER)
def figure_7(store: StoreLike, out: str | os.PathLike[str]) -> ExperimentResult:
    """Fig. 7: the Table 3 robot's trajectory in a training room and in the circle world."""
    import onlineq

    st, out = open_store(store), Path(out)
    run = find_runs(st, dict(TABLE3_CELL))[0]
    agent = load_agent(st, run.run_id)
    world = run.config.world
    circle = circle_world(world)
    fig = new_figure(11, 6)
    axes = fig.subplots(1, 2)
    shown, paths, titles = {}, [], []
    outcome_names = {1: "goal", 2: "crash", 3: "timeout"}
    for ax, (label, w, steps) in zip(
        axes,
        [("training room", world, world.max_steps), ("circle world", circle, CIRCLE_STEPS)],
        strict=True,
    ):
        index, traj = _first_goal(agent, w, run.seed, steps)
        poses = np.asarray(traj.poses)
        draw_room(
            ax,
            traj.room,
            pose=tuple(poses[-1]) if len(poses) else None,
            robot_radius=w.robot_radius,
            goal_radius=w.goal_radius,
            trail=poses[:, :2] if len(poses) else None,
            title=f"{label}: test room {index}, {outcome_names.get(traj.outcome)}"
            f" in {max(0, len(poses) - 1)} steps",
            start=True,
        )
        shown[label] = {
            "index": index,
            "outcome": int(traj.outcome),
            "payoff": traj.payoff,
            "steps": max(0, len(poses) - 1),
        }
        paths.append([traj])
        titles.append([f"{label}, test room {index}"])
    fig.legend(
        handles=axes[0].get_legend_handles_labels()[0],
        loc="outside lower center",
        ncol=4,
        fontsize=8,
        frameon=False,
    )
    save(fig, out / "figure_7.png")
    _animate(out / "figure_7.gif", paths, titles)
    rooms = 100 if st.config.quick else paper_data.TABLE_3_ROOMS
    ev = onlineq.evaluate(
        agent, rooms=rooms, max_steps=CIRCLE_STEPS, temperature=0.0, world=circle, seed=run.seed
    )
    ev_train = onlineq.evaluate(
        agent, rooms=rooms, max_steps=world.max_steps, temperature=0.0, world=world, seed=run.seed
    )
    rate, rate_train = ev.goal / rooms, ev_train.goal / rooms
    holds = rate_train >= 0.9 and rate >= 0.8 * rate_train
    verdict = (
        f"{'Holds' if holds else 'Does not hold'} here: the robot reaches the goal in "
        f"{rate_train:.0%} of {rooms} training-like rooms and {rate:.0%} of {rooms} circle-world "
        f"rooms (greedy, {CIRCLE_STEPS} steps there; 'holds' = at least 90 % in training rooms "
        "and at least 0.8 times that rate in circle rooms); the figure shows the first test "
        "room of each where it reaches the goal (index in the titles)."
    )
    data = {
        "run_id": run.run_id,
        "shown": shown,
        "circle_goal_rate": rate,
        "training_goal_rate": rate_train,
        "rooms": rooms,
        "circle": {"goal": ev.goal, "crash": ev.crash, "timeout": ev.timeout},
    }
    return write_result(
        out,
        "figure_7",
        ExperimentResult(
            "figure_7",
            TITLE,
            f"The Table 3 robot ({run.run_id}); circle world: room {circle.room_size:g} wide "
            "(2.5 times the training room), circular obstacles, no further training.",
            "![figure_7.png](figure_7.png)\n\n"
            "The same two paths step by step (every step of a path up to "
            f"{ANIMATION_FRAMES}, else {ANIMATION_FRAMES} evenly spaced):\n\n"
            "![figure_7.gif](figure_7.gif)\n\n"
            + md_table(
                ["world", "goal rate (greedy)", "shown room", "outcome", "steps"],
                [
                    [
                        k,
                        f"{(rate_train if k == 'training room' else rate):.0%} of {rooms}",
                        str(v["index"]),
                        str(outcome_names.get(v["outcome"])),
                        str(v["steps"]),
                    ]
                    for k, v in shown.items()
                ],
            ),
            claims(PAPER),
            verdict,
            holds,
            ["figure_7.png", "figure_7.gif"],
            data,
        ),
    )
