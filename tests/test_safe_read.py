"""`onlineq.safe_read`: only regular files are read, links are refused where asked, sizes are
capped before reading, and JSON nesting is capped without recursion (issue 15)."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from onlineq.safe_read import (
    MAX_JSON_DEPTH,
    FileReadError,
    check_depth,
    loads_json,
    read_bytes,
    read_json,
    sha256,
    size_text,
)


def test_a_regular_file_is_read_and_hashed(tmp_path: Path) -> None:
    import hashlib

    f = tmp_path / "f"
    f.write_bytes(b"x" * 3000)
    assert read_bytes(f, 3000) == b"x" * 3000
    assert sha256(f, 3000) == hashlib.sha256(b"x" * 3000).hexdigest()


@pytest.mark.parametrize("kind", ["fifo", "directory", "/dev/zero", "/dev/null"])
def test_anything_but_a_regular_file_is_refused_without_blocking(tmp_path: Path, kind: str) -> None:
    p = tmp_path / "p"
    if kind == "fifo":
        os.mkfifo(p)  # opening it for reading would block without O_NONBLOCK
        want = "FIFO"
    elif kind == "directory":
        p.mkdir()
        want = "directory"
    else:
        p = Path(kind)
        want = "character device"
    for read in (read_bytes, sha256):
        with pytest.raises(FileReadError, match=f"is a {want}"):
            read(p, 1 << 20, follow=True)


def test_a_link_is_refused_unless_followed(tmp_path: Path) -> None:
    target = tmp_path / "target"
    target.write_text("{}")
    link = tmp_path / "link"
    link.symlink_to(target)
    with pytest.raises(FileReadError, match="symbolic link"):
        read_json(link, 100)
    assert read_json(link, 100, follow=True) == {}
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    with pytest.raises(FileReadError, match="symbolic link"):
        read_bytes(tmp_path / "dangling", 100)
    assert not (tmp_path / "nowhere").exists()


def test_the_size_cap_is_checked_before_reading(tmp_path: Path) -> None:
    f = tmp_path / "big"
    with open(f, "wb") as fh:
        fh.truncate(5 << 30)  # a sparse 5 GiB file: reading it would take all memory
    with pytest.raises(FileReadError, match=r"is 5\.0 GiB, more than the 1\.0 MiB allowed"):
        read_bytes(f, 1 << 20)
    assert size_text(1023) == "1023 bytes" and size_text(1536) == "1.5 KiB"


def _nested(depth: int, leaf: Any, kinds: list[bool]) -> Any:
    value = leaf
    for i in range(depth):
        value = {"k": value} if kinds[i % len(kinds)] else [value]
    return value


@settings(max_examples=150, deadline=None)
@given(
    depth=st.integers(0, 3 * MAX_JSON_DEPTH),
    kinds=st.lists(st.booleans(), min_size=1, max_size=5),
    leaf=st.one_of(st.integers(), st.text(max_size=5), st.none()),
)
def test_json_is_accepted_exactly_up_to_the_depth_cap(
    depth: int, kinds: list[bool], leaf: Any
) -> None:
    obj = _nested(depth, leaf, kinds)
    text = json.dumps(obj)
    if depth <= MAX_JSON_DEPTH:
        assert loads_json(text, "x") == obj
        assert check_depth(obj, "x") is obj
    else:
        with pytest.raises(FileReadError, match=f"x: nested more than {MAX_JSON_DEPTH} levels"):
            loads_json(text, "x")


@pytest.mark.parametrize(
    "text", ["[" * 100_000 + "]" * 100_000, '{"a":' * 100_000 + "1" + "}" * 100_000]
)
def test_json_too_deep_for_the_parser_is_a_file_read_error(text: str) -> None:
    with pytest.raises(FileReadError, match="nested more than"):
        loads_json(text, "deep.json")


@pytest.mark.parametrize("data", [b"\xff\xfe", b"{trunc", b""])
def test_bad_json_is_a_file_read_error_naming_the_file(data: bytes) -> None:
    with pytest.raises(FileReadError, match=r"^f\.json: not valid JSON"):
        loads_json(data, "f.json")
