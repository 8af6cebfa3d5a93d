"""One link policy for every walk (a directory on disk, a ``file://`` URL, an fsspec file system that
reports links); what a walk meets and does not check is said, never skipped in silence; URLs keep
their chain; a missing optional package is exit 2 naming the extra."""

from __future__ import annotations

import os
import sys

import pytest

from tests.cli.cli_helpers import ONLY, clean_bytes, end_id_bytes, write
from tests.walk.walk_helpers import findings, tar_of, zip_of

JSONL = [*ONLY, "--output-format", "json-lines"]


@pytest.fixture
def tree_with_a_leak(project):
    """``tree/inside.ava`` and ``tree/leak.ava``, a link to ``secret.ava`` outside the tree (both with a finding)."""
    write(project / "tree" / "inside.ava", end_id_bytes())
    write(project / "secret.ava", end_id_bytes())
    os.symlink(project / "secret.ava", project / "tree" / "leak.ava")
    return project / "tree"


def test_a_file_url_walk_never_reads_a_link_out_of_the_tree(tree_with_a_leak, invoke):
    url = f"file://{tree_with_a_leak}"
    result = invoke("check", *JSONL, url)
    assert [file for file, _, _ in findings(result)] == [f"{url}/inside.ava"]
    text = invoke("check", "--isolated", url)
    assert "leak" not in text.stdout and "secret" not in text.stdout


def test_a_file_url_walk_and_a_disk_walk_find_the_same_files(tree_with_a_leak, invoke):
    (tree_with_a_leak / "sub").mkdir()
    os.symlink(tree_with_a_leak / "inside.ava", tree_with_a_leak / "sub" / "again.ava")
    os.symlink(tree_with_a_leak.parent, tree_with_a_leak / "up")  # a directory link: never followed
    disk = invoke("check", *ONLY, "--show-files", str(tree_with_a_leak)).stdout.split()
    url = invoke("check", *ONLY, "--show-files", f"file://{tree_with_a_leak}").stdout.split()
    assert disk == [str(tree_with_a_leak / "inside.ava")]
    assert url == [f"file://{tree_with_a_leak}/inside.ava"]


def test_an_fsspec_file_system_reporting_links_has_them_kept_only_inside_the_walk(project, invoke, monkeypatch):
    import fsspec
    from fsspec.implementations.memory import MemoryFileSystem

    class Linking(MemoryFileSystem):
        """Memory files; those named ``*.link`` in ``LINKS`` report themselves links to their value."""

        protocol = "linking"
        LINKS = {"/root/out.ava": "../secret.ava", "/root/in.ava": "sub/real.ava", "/root/vague.ava": None}

        @classmethod
        def _strip_protocol(cls, path):
            return super()._strip_protocol(path.replace("linking://", "memory://", 1))

        def ls(self, path, detail=True, **kwargs):
            entries = super().ls(path, detail=True, **kwargs)
            for entry in entries:
                if entry["name"] in self.LINKS:
                    entry.update(islink=True, destination=self.LINKS[entry["name"]])
            return entries if detail else [entry["name"] for entry in entries]

    fsspec.register_implementation("linking", Linking, clobber=True)
    fs = Linking()
    for name in ("/root/out.ava", "/root/in.ava", "/root/vague.ava", "/root/sub/real.ava", "/secret.ava"):
        fs.pipe(name, end_id_bytes())
    result = invoke("check", *JSONL, "linking://root")
    assert [file for file, _, _ in findings(result)] == ["linking:///root/in.ava", "linking:///root/sub/real.ava"]


def test_a_file_met_by_its_name_and_a_link_is_checked_once_under_its_own_name(project, invoke):
    write(project / "tree" / "real.ava", end_id_bytes())
    os.symlink("real.ava", project / "tree" / "link.ava")
    result = invoke("check", *JSONL, "tree")
    assert [file for file, _, _ in findings(result)] == [os.path.join("tree", "real.ava")]
    assert "link.ava" not in result.stderr
    verbose = invoke("check", *JSONL, "-v", "tree")
    assert f"{os.path.join('tree', 'link.ava')} is a link to {os.path.join('tree', 'real.ava')}" in verbose.stderr


def test_a_fifo_named_ava_met_by_a_walk_is_ava100(project, invoke):
    write(project / "tree" / "a.ava", clean_bytes())
    os.mkfifo(project / "tree" / "pipe.ava")  # nothing ever writes to it: reading it would wait for ever
    result = invoke("check", *JSONL, "tree")
    assert result.exit_code == 1
    [(file, code, message)] = findings(result)
    assert (file, code) == (os.path.join("tree", "pipe.ava"), "AVA100") and "FIFO" in message


def test_archives_a_walk_meets_are_named_in_a_warning(project, invoke):
    (project / "assets").mkdir()
    zip_of(project / "assets" / "a.zip", [("m.ava", end_id_bytes())])
    tar_of(project / "assets" / "b.tar", [("m.ava", end_id_bytes())])
    tar_of(project / "assets" / "c.tar.gz", [("m.ava", end_id_bytes())], "w:gz")
    result = invoke("check", *JSONL, "assets")
    assert result.exit_code == 0 and result.stdout == ""
    names = ", ".join(os.path.join("assets", name) for name in ("a.zip", "b.tar", "c.tar.gz"))
    assert f"avalint: warning: 3 archives not opened ({names})" in result.stderr
    assert "name an archive to check its members" in result.stderr


def test_a_chained_url_keeps_its_chain_for_each_member(project, invoke):
    path = zip_of(project / "a.zip", [("models/m.ava", end_id_bytes()), ("ok.ava", clean_bytes())])
    url = f"zip://::file://{path}"
    result = invoke("check", *JSONL, url)
    assert result.exit_code == 1
    assert [(file, code) for file, code, _ in findings(result)] == [(f"zip://models/m.ava::file://{path}", "AVA105")]


@pytest.mark.parametrize(("url", "blocked", "install"), [
    ("s3://bucket/models", "s3fs", "pip install 'avalint[s3]'"),
    ("memory://x/m.ava", "fsspec", "pip install 'avalint[remote]'"),
])
def test_a_missing_optional_package_is_exit_2_naming_the_extra(project, invoke, monkeypatch, url, blocked, install):
    monkeypatch.setitem(sys.modules, blocked, None)  # as if it were not installed
    result = invoke("check", *JSONL, url)
    assert result.exit_code == 2
    assert result.stdout == ""
    [line] = result.stderr.splitlines()
    assert install in line and url in line
