"""`onlineq watch AGENT`: the GIF it writes (frames, the room in it), the window where there is a
display, and its bad input: one line on stderr, exit code 2, nothing written."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import onlineq
from onlineq.cli import main
from onlineq.cli import watch as watch_cli


@pytest.fixture(scope="module")
def agent_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("watch") / "agent.npz"
    onlineq.Agent(rule="mcql", mode="online", seed=5).save(path)
    return path


def test_watch_saves_a_gif_of_the_robot_in_its_rooms(agent_file, tmp_path, capsys):
    from PIL import Image

    out = tmp_path / "gifs" / "run.gif"  # the directory is made
    args = ["watch", str(agent_file), "--rooms", "2", "--max-steps", "12", "--dpi", "40"]
    assert main([*args, "--temperature", "0.05", "--save", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()
    paths = [
        onlineq.trajectory(onlineq.Agent.load(agent_file), index=k, temperature=0.05, max_steps=12)
        for k in range(2)
    ]
    for k, tr in enumerate(paths):
        assert printed[k].startswith(f"room {k}: {tr.outcome.name.lower()} after ")
    assert printed[-2] == "world: paper (no world recorded)"  # the agent file has no record
    assert printed[-1].startswith(f"wrote {out} (")
    with Image.open(out) as gif:
        assert gif.format == "GIF" and gif.n_frames > 1
        frame = np.asarray(gif.convert("RGB")).astype(int)
    # the room: its walls (black) and obstacles (grey 0.45 = 115) fill part of the picture
    assert (np.abs(frame - 115).max(axis=-1) <= 12).mean() > 0.005
    assert (frame.sum(axis=-1) < 60).mean() > 0.005
    assert sorted(p.name for p in out.parent.iterdir()) == ["run.gif"]


@pytest.mark.parametrize(
    ("save", "message"),
    [
        ("/dev/null/run.gif", "/dev/null is a character device, not a directory"),
        ("{tmp}/file.txt/run.gif", "file.txt is a regular file, not a directory"),
        ("{tmp}/run.png", "expected a file ending in .gif, .mp4 (got '.png')"),
        ("{tmp}", "is a directory; give a file name"),
    ],
)
def test_a_bad_save_path_is_one_line_and_exit_2(agent_file, tmp_path, capsys, save, message):
    (tmp_path / "file.txt").write_text("x")
    before = sorted(tmp_path.iterdir())
    assert main(["watch", str(agent_file), "--save", save.format(tmp=tmp_path)]) == 2
    err = capsys.readouterr()
    lines = err.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("onlineq watch: error: ") and message in lines[0]
    assert err.out == ""  # refused before any room was played
    assert sorted(tmp_path.iterdir()) == before


def test_mp4_without_ffmpeg_is_refused_with_the_gif_advice(
    agent_file, tmp_path, capsys, monkeypatch
):
    from matplotlib import animation

    monkeypatch.setattr(animation.writers, "is_available", lambda name: name != "ffmpeg")
    assert main(["watch", str(agent_file), "--save", str(tmp_path / "run.mp4")]) == 2
    err = capsys.readouterr().err
    assert "needs the ffmpeg program" in err and "save a .gif instead" in err
    assert list(tmp_path.iterdir()) == []


def test_out_of_range_options_are_one_line(agent_file, capsys):
    assert main(["watch", str(agent_file), "--rooms", "0", "--save", "x.gif"]) == 2
    assert "--rooms: must be between 1 and" in capsys.readouterr().err
    for option, value, message in [
        ("--temperature", "-1", "--temperature: must be a finite number >= 0 (got -1.0)"),
        ("--temperature", "nan", "--temperature: must be a finite number >= 0 (got nan)"),
    ]:
        assert main(["watch", str(agent_file), option, value, "--save", "x.gif"]) == 2
        assert capsys.readouterr().err.strip() == f"onlineq watch: error: {message}"
    for option, value, message in [
        ("--seed", "-1", "--seed: must be from 0 to 2**64 - 1 (got -1)"),
        ("--first", "-2", "--first: must be from 0 to 2**63 - 1 (got -2)"),
    ]:
        with pytest.raises(SystemExit) as e:
            main(["watch", str(agent_file), option, value, "--save", "x.gif"])
        assert e.value.code == 2
        assert capsys.readouterr().err.strip() == f"onlineq watch: error: {message}"
    with pytest.raises(SystemExit) as e:
        main(["watch", str(agent_file), "--fps", "0"])
    assert e.value.code == 2 and "--fps" in capsys.readouterr().err


def test_without_a_display_or_save_it_says_so(agent_file, tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["MPLBACKEND"] = "Agg"
    r = subprocess.run(
        [sys.executable, "-m", "onlineq", "watch", str(agent_file)],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
    )
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.strip() == (
        "onlineq watch: error: no display to open a window on; save the animation with "
        "--save run.gif"
    )
    assert list(tmp_path.iterdir()) == []


def test_with_a_display_it_plays_in_a_window(agent_file, monkeypatch, capsys):
    import matplotlib.pyplot as plt

    shown = []

    def show() -> None:  # a window's first draw starts the animation
        plt.gcf().canvas.draw()
        shown.append(plt.gcf())

    monkeypatch.setattr(watch_cli, "has_display", lambda: True)
    monkeypatch.setattr(plt, "show", show)
    assert main(["watch", str(agent_file), "--rooms", "1", "--max-steps", "5"]) == 0
    (fig,) = shown
    assert fig.axes and fig.axes[0].get_title().startswith("room 0: ")
    assert capsys.readouterr().out.startswith("room 0: ")
    plt.close(fig)


def _robot_centre(frame: np.ndarray) -> np.ndarray | None:
    """(row, col) centre of the robot's orange marker (`onlineq.render.ROBOT_STYLE`, tab:orange
    = 255, 127, 14) in an RGB frame, or None if no pixel is that colour."""
    near = np.abs(frame - np.array([255, 127, 14])).max(axis=-1) <= 40
    rows, cols = np.nonzero(near)
    return np.array([rows.mean(), cols.mean()]) if len(rows) >= 4 else None


def test_the_gif_shows_the_robot_moving_and_counts_its_own_frames(agent_file, tmp_path, capsys):
    """The robot's marker is in every frame of the GIF and moves the way its path does (x to the
    right, y up); the printed frame count is the file's (Pillow merges identical frames, such as
    the held end of each room, so the file has fewer frames than the animation drew)."""
    from PIL import Image, ImageSequence

    out = tmp_path / "run.gif"
    args = ["watch", str(agent_file), "--rooms", "1", "--max-steps", "12", "--dpi", "60"]
    assert main([*args, "--temperature", "0.05", "--save", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()[-1]
    path = onlineq.trajectory(
        onlineq.Agent.load(agent_file), index=0, temperature=0.05, max_steps=12
    ).poses
    with Image.open(out) as gif:
        frames = [np.asarray(f.convert("RGB")).astype(int) for f in ImageSequence.Iterator(gif)]
    assert printed == f"wrote {out} ({len(frames)} frames, 10 steps per second)"
    assert len(frames) < len(path) + 10  # the animation drew every pose + 1 s held at the end
    centres = [_robot_centre(f) for f in frames]
    assert all(c is not None for c in centres)
    (r0, c0), (r1, c1) = centres[0], centres[-1]
    dx, dy = path[-1, 0] - path[0, 0], path[-1, 1] - path[0, 1]
    assert np.hypot(dx, dy) > 0.5 and np.hypot(r1 - r0, c1 - c0) > 3
    if abs(dx) > 0.3:
        assert np.sign(c1 - c0) == np.sign(dx)  # x grows to the right
    if abs(dy) > 0.3:
        assert np.sign(r0 - r1) == np.sign(dy)  # y grows upwards (rows downwards)
    # the rays (tab:red = 214, 39, 40) are drawn from the robot in every frame
    assert all((np.abs(f - np.array([214, 39, 40])).max(axis=-1) <= 50).sum() > 3 for f in frames)
