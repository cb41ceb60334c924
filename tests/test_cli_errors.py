"""Every error row of issue 14 as a CLI test: an unusable output location (a file where a
directory is wanted, a path under /dev/null, a directory that cannot be written), for every
command that writes, is exit code 2 and one line naming the path, with no traceback, before any
work and with nothing written; and the smaller traps (rooms --n 1000, a text file given as an
agent, plot on a grid store, report's default directory)."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import pytest

from onlineq.cli import main

TINY = {"trials": 8, "t_trials": 4, "world": {"max_steps": 15}}


@pytest.fixture(scope="module")
def stores(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A store of a registered experiment (figure_7, quick: one run) and one of a grid."""
    root = tmp_path_factory.mktemp("stores")
    exp = root / "exp"
    assert main(["sweep", "--experiment", "figure_7", "--quick", "--out", str(exp),
                 "--workers", "1", "--no-progress"]) == 0  # fmt: skip
    cfg = root / "grid.json"
    cfg.write_text(json.dumps({"base": TINY, "grid": {"lam": [0.0, 1.0]}}))
    grid = root / "grid"
    assert main(["sweep", str(cfg), "--out", str(grid), "--workers", "1", "--no-progress"]) == 0
    return {"exp": exp, "grid": grid}


def _unwritable() -> Path | None:
    """A directory this process cannot create files in, even as root (sysfs refuses new files),
    or None where there is none."""
    for d in (Path("/sys"), Path("/proc")):
        try:
            fd, name = tempfile.mkstemp(dir=d)
        except OSError:
            return d
        os.close(fd)  # pragma: no cover - a writable /sys
        os.unlink(name)  # pragma: no cover
    return None  # pragma: no cover


# (command, its output option, kind of location: "dir" or "file", extra arguments)
WRITERS = [
    ("train", "--out", "dir", ["--trials", "5", "--quiet"]),
    ("rooms", "--out", "file", ["--n", "2"]),
    ("sweep", "--out", "dir", ["--experiment", "figure_7", "--quick", "--workers", "1"]),
    ("reproduce", "--out", "dir", ["--experiment", "figure_7", "--quick", "--workers", "1"]),
    ("report", "--out", "dir", ["{exp}"]),
    ("plot", "--out", "dir", ["{exp}"]),
    ("bench", "--json", "file", ["--quick", "--repeat", "1", "--no-ray"]),
]


def _bad(where: str, kind: str, tmp: Path) -> tuple[str, str]:
    """(a bad output location, what the error must say about it)."""
    afile = tmp / "afile"
    afile.write_text("x")
    if where == "is a file":
        return (
            (str(afile), "is a regular file, not a directory")
            if kind == "dir"
            else (str(tmp), "is a directory, not a file that can be replaced")
        )
    if where == "under a file":
        return str(afile / "out"), f"{afile} is a regular file, not a directory"
    if where == "under /dev/null":
        return "/dev/null/out", "/dev/null is a character device, not a directory"
    d = _unwritable()
    if d is None:  # pragma: no cover
        pytest.skip("no unwritable directory here")
    return str(d / "onlineq-out"), f"cannot write in {d}"


def _listing(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


@pytest.mark.parametrize("where", ["is a file", "under a file", "under /dev/null", "unwritable"])
@pytest.mark.parametrize(
    ("command", "option", "kind", "extra"), WRITERS, ids=[w[0] for w in WRITERS]
)
def test_an_unusable_output_is_one_line_before_any_work(
    stores, tmp_path, capsys, monkeypatch, command, option, kind, extra, where
):
    monkeypatch.chdir(tmp_path)
    path, words = _bad(where, kind, tmp_path)
    before = _listing(tmp_path)
    store_before = _listing(stores["exp"])
    args = [a.format(exp=stores["exp"]) for a in extra]
    capsys.readouterr()
    assert main([command, *args, option, path]) == 2
    out, err = capsys.readouterr()
    assert err.startswith(f"onlineq {command}: error: {option} {path}: "), err
    assert words in err and err.count("\n") == 1, err
    assert out == ""
    assert _listing(tmp_path) == before and _listing(stores["exp"]) == store_before


def test_rooms_is_capped_before_drawing(tmp_path, capsys):
    out = tmp_path / "rooms.png"
    assert main(["rooms", "--n", "1000", "--out", str(out)]) == 2
    assert (
        capsys.readouterr().err
        == "onlineq rooms: error: --n: must be between 1 and 100 (got 1000)\n"
    )
    assert not out.exists()


def test_rooms_writes_its_picture_atomically(tmp_path, monkeypatch):
    """A picture that fails half-way leaves neither a truncated PNG nor a temporary file, and
    an older picture at the path is kept."""
    from matplotlib.figure import Figure

    out = tmp_path / "rooms.png"
    out.write_bytes(b"old picture")

    def broken(self, fname, **kw):
        Path(fname).write_bytes(b"\x89PNG half")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Figure, "savefig", broken)
    assert main(["rooms", "--n", "2", "--out", str(out)]) == 2
    assert out.read_bytes() == b"old picture"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rooms.png"]


@pytest.mark.parametrize(
    ("content", "words"),
    [
        (b"hello, not an agent\n", "a text file, not an onlineq agent file"),
        (b'{"weights": [1, 2]}', "a JSON file, not an onlineq agent file"),
        (b"", "an empty file, not an onlineq agent file"),
    ],
)
def test_a_file_that_is_not_an_agent_says_what_it_is(tmp_path, capsys, content, words):
    path = tmp_path / "agent.npz"
    path.write_bytes(content)
    assert main(["evaluate", str(path), "--rooms", "2"]) == 2
    err = capsys.readouterr().err
    assert err == f"onlineq evaluate: error: {path}: {words}\n"
    assert "pickle" not in err


def test_plot_on_a_grid_store_says_so_and_writes_nothing(stores, capsys):
    before = _listing(stores["grid"])
    assert main(["plot", str(stores["grid"])]) == 2
    err = capsys.readouterr().err
    assert "no registered experiment to plot" in err and err.count("\n") == 1
    assert _listing(stores["grid"]) == before and not (stores["grid"] / "report").exists()


def test_plot_into_a_directory_that_does_not_exist_yet_creates_it(stores, tmp_path):
    out = tmp_path / "new" / "sub"
    assert main(["plot", str(stores["exp"]), "--out", str(out)]) == 0
    assert (out / "figure_7.png").is_file() and (out / "figure_7.md").is_file()


def test_report_writes_into_the_store_by_default(stores, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    import shutil

    store = tmp_path / "store"
    shutil.copytree(stores["exp"], store)
    assert main(["report", str(store)]) == 0
    assert (store / "report" / "report.md").is_file()
    assert [p.name for p in tmp_path.iterdir()] == ["store"]  # nothing beside the store
