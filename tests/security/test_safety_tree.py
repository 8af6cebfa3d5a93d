"""A walked file is read only while it is still inside the walked tree: a directory or the file
itself swapped for a link out of the tree after discovery is refused, however the check is made."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from avalint.core import reading
from avalint.workspace.discovery import iter_sources


def _walked(top: Path) -> list:
    return [source for source in iter_sources([str(top)], (), top) if source.path is not None]


@pytest.fixture(params=["proc", "resolve"])
def way(request, monkeypatch) -> str:
    """Both ways of checking: the descriptor's own name (/proc/self/fd), and resolving the path again."""
    if request.param == "resolve":
        monkeypatch.setattr(reading, "PROC_FD", "/nonexistent-proc-fd")
    return request.param


def test_a_walked_file_still_inside_is_read(tmp_path, way):
    top = tmp_path / "tree"
    (top / "models").mkdir(parents=True)
    (top / "models" / "a.ava").write_bytes(b"inside")
    [source] = _walked(top)
    assert reading.read_regular(source.path, tree=source.tree)[0] == b"inside"


def test_a_directory_swapped_for_a_link_out_of_the_tree_is_refused(tmp_path, way):
    top = tmp_path / "tree"
    (top / "models").mkdir(parents=True)
    (top / "models" / "a.ava").write_bytes(b"inside")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (elsewhere / "a.ava").write_bytes(b"secret")
    [source] = _walked(top)
    (top / "models" / "a.ava").unlink()
    (top / "models").rmdir()
    (top / "models").symlink_to(elsewhere)  # after discovery
    with pytest.raises(reading.OutsideTree):
        reading.read_regular(source.path, tree=source.tree)


def test_a_file_swapped_for_a_link_out_of_the_tree_is_refused(tmp_path, way):
    top = tmp_path / "tree"
    top.mkdir()
    (top / "a.ava").write_bytes(b"inside")
    (tmp_path / "secret.ava").write_bytes(b"secret")
    [source] = _walked(top)
    os.unlink(source.path)
    os.symlink(tmp_path / "secret.ava", source.path)
    with pytest.raises(reading.OutsideTree):
        reading.read_regular(source.path, tree=source.tree)


def test_a_walk_resolves_each_directory_once_not_each_file(tmp_path, monkeypatch):
    top = tmp_path / "tree"
    for directory in ("a", "b"):
        (top / directory).mkdir(parents=True)
        for index in range(50):
            (top / directory / f"m{index}.ava").write_bytes(b"x")
    calls = []
    real = os.path.realpath
    monkeypatch.setattr(os.path, "realpath", lambda path, **kw: calls.append(path) or real(path, **kw))
    sources = _walked(top)
    assert len(sources) == 100
    assert len(calls) <= 5  # the tree, its three directories; never once a file
    assert all(source.resolved == real(source.path) for source in sources)
