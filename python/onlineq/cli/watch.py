"""`onlineq watch AGENT`: the robot animated, room after room, acting without learning.

A saved agent (the ``agent.npz`` of `onlineq train`, or a run's in a results store) drives the
robot through new rooms of the "test-rooms" stream of ``--seed`` (`onlineq.trajectory`, as in
Table 3 and Fig. 7), greedy unless ``--temperature`` is given. The animation opens in a window
where matplotlib has an interactive backend (a display); ``--save FILE`` writes it instead:
``.gif`` through Pillow (a matplotlib dependency, always there), ``.mp4`` through ffmpeg, only if
the ``ffmpeg`` program is on PATH (without it an ``.mp4`` is refused, in one line and before any
work, with the advice to save a ``.gif``). With no display and no ``--save``, one line says so.

# References
Rummery & Niranjan (1994), §5.4, Fig. 7 (a trained robot's path in new rooms).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from .parser import CliError, add_agent_world_option, bounded_int, positive_int, seed_int
from .paths import check_out_file, check_text, removed_if_failed

__all__ = ["MAX_DPI", "MAX_WATCH_ROOMS", "register"]

MAX_WATCH_ROOMS = 50
"""Most rooms one `watch` plays (a GIF of 50 rooms at 200 steps each is already ~10,000 frames)."""

MAX_FIRST = 2**63 - 1
"""Largest ``--first`` (a room index of the core's u64 stream, with room for ``--rooms``)."""
MIN_DPI, MAX_DPI = 10, 300
"""``--dpi`` range: a 5 x 5.3 inch frame is 1,500 x 1,590 pixels at 300 dpi (issue 33: 100,000
ran out of memory in the C++ of the image writer)."""
MAX_FPS = 1000
"""Largest ``--fps``."""
MAX_FRAMES = 100_000
"""Largest ``--frames`` per room."""

_NON_INTERACTIVE = {"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"}
"""matplotlib's built-in backends that draw to files only (no window)."""


def has_display() -> bool:
    """True if matplotlib's backend (after pyplot resolves the automatic choice) opens windows."""
    import matplotlib
    import matplotlib.pyplot  # resolves the automatic backend

    backend = matplotlib.get_backend().lower()
    return backend not in _NON_INTERACTIVE and not backend.startswith("module://matplotlib_inline")


def check_save_path(path: Path) -> None:
    """`CliError` (one line, naming the path) unless `path` can take the animation: a known
    suffix whose writer is there (`onlineq.plots.animation_writer`), not a directory, under a
    directory that exists (or can be made) and is writable."""
    from onlineq.plots import animation_writer

    check_text(path, "--save")
    if path.is_dir() and not path.is_symlink():
        raise CliError(f"--save: {path} is a directory; give a file name (e.g. run.gif)")
    try:
        animation_writer(path)
    except ValueError as e:
        raise CliError(f"--save: {e}") from None
    # a link, a FIFO, a device, or a directory that cannot take a file (/proc): tried, one line
    check_out_file(path, "--save")


def _trajectories(args: argparse.Namespace, agent: Any, world: Any) -> list[Any]:
    import onlineq

    return [
        onlineq.trajectory(
            agent,
            world=world,
            seed=args.seed,
            index=k,
            temperature=args.temperature,
            max_steps=args.max_steps,
        )
        for k in range(args.first, args.first + args.rooms)
    ]


def _watch(args: argparse.Namespace) -> int:
    from onlineq.config import preset_name
    from onlineq.plots import animate_trajectories, save_animation, saved_frames
    from onlineq.training import as_agent

    from .train import agent_world

    if not 1 <= args.rooms <= MAX_WATCH_ROOMS:
        raise CliError(f"--rooms: must be between 1 and {MAX_WATCH_ROOMS} (got {args.rooms})")
    if not (math.isfinite(args.temperature) and args.temperature >= 0):
        raise CliError(f"--temperature: must be a finite number >= 0 (got {args.temperature})")
    save = Path(args.save) if args.save is not None else None
    if save is not None:
        check_save_path(save)
    elif not has_display():
        raise CliError("no display to open a window on; save the animation with --save run.gif")
    agent = as_agent(check_text(args.agent, "agent"))
    world, source = agent_world(agent, args.world)
    name = preset_name(world) or "custom"
    why = {"given": "--world", "agent": "the agent's own", "default": "no world recorded"}
    paths = _trajectories(args, agent, world)
    titles = [f"room {args.first + k}" for k in range(len(paths))]
    for title, tr in zip(titles, paths, strict=True):
        steps = len(tr.poses) - 1
        print(f"{title}: {tr.outcome.name.lower()} after {steps} steps, payoff {tr.payoff:.3f}")
    print(f"world: {name} ({why[source]})")
    if save is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(6, 6.3))
        shown = animate_trajectories(fig, [paths], [titles], fps=args.fps, max_frames=args.frames)
        plt.show()
        del shown
        return 0
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5, 5.3))
    animation = animate_trajectories(fig, [paths], [titles], fps=args.fps, max_frames=args.frames)
    with removed_if_failed(save.parent):
        save.parent.mkdir(parents=True, exist_ok=True)
        save_animation(animation, save, fps=args.fps, dpi=args.dpi)
    print(f"wrote {save} ({saved_frames(save, animation)} frames, {args.fps} steps per second)")
    return 0


def register(sub: Any) -> None:
    """Adds `watch` to the subcommands."""
    p = sub.add_parser(
        "watch",
        help="animate a saved agent in new rooms (a window, or --save run.gif / .mp4)",
        description="Animates a saved agent in new rooms of the test-rooms stream, without "
        "learning: in a window where there is a display, else into --save FILE (.gif through "
        "Pillow; .mp4 only where ffmpeg is on PATH).",
    )
    p.add_argument("agent", help="agent file (agent.npz) written by train or a sweep")
    p.add_argument(
        "--rooms",
        type=int,
        default=3,
        help=f"rooms played one after another (1 to {MAX_WATCH_ROOMS})",
    )
    p.add_argument(
        "--first",
        type=bounded_int(0, MAX_FIRST, "2**63 - 1"),
        default=0,
        help="index of the first test room (0 to 2**63 - 1)",
    )
    p.add_argument(
        "--seed", type=seed_int, default=0, help="seed of the test rooms (0 to 2**64 - 1)"
    )
    add_agent_world_option(p)
    p.add_argument(
        "--max-steps",
        type=positive_int,
        default=None,
        help="maximum trial length (if omitted: the world's)",
    )
    p.add_argument("--temperature", type=float, default=0.0, help="T (0 = greedy)")
    p.add_argument(
        "--fps",
        type=bounded_int(1, MAX_FPS),
        default=10,
        help=f"frames (steps) per second (1 to {MAX_FPS})",
    )
    p.add_argument(
        "--frames",
        type=bounded_int(1, MAX_FRAMES),
        default=None,
        help=f"at most this many frames per room, evenly spaced (1 to {MAX_FRAMES:,}; if "
        "omitted: every step)",
    )
    p.add_argument(
        "--dpi",
        type=bounded_int(MIN_DPI, MAX_DPI),
        default=80,
        help=f"resolution of a saved animation ({MIN_DPI} to {MAX_DPI} dots per inch)",
    )
    p.add_argument(
        "--save",
        default=None,
        metavar="FILE",
        help="write the animation to FILE (.gif, or .mp4 if ffmpeg is on PATH) instead of a window",
    )
    p.set_defaults(func=_watch)
