"""Every member of an archive is checked, in the archive's order, each once: a name held twice is
checked twice (the later one shown NAME~2) and the run is told which one extraction keeps; a
compressed tar is decompressed once however its names repeat; a GNU sparse member is refused by name."""

from __future__ import annotations

import shutil
import subprocess

import pytest

from tests.cli.cli_helpers import ONLY, clean_bytes, end_id_bytes
from tests.walk.walk_helpers import findings, tar_of, zip_of

JSONL = [*ONLY, "--output-format", "json-lines"]


@pytest.mark.parametrize(("name", "mode"), [("a.tar", "w"), ("a.tar.gz", "w:gz"), ("a.tar.xz", "w:xz"),
                                            ("a.zip", None)])
@pytest.mark.parametrize("bad_first", [True, False])
def test_a_name_held_twice_is_checked_twice_and_the_one_extraction_keeps_is_said(project, invoke, name, mode,
                                                                                 bad_first):
    pair = [end_id_bytes(), clean_bytes()] if bad_first else [clean_bytes(), end_id_bytes()]
    members = [("m.ava", pair[0]), ("other.ava", clean_bytes()), ("m.ava", pair[1])]
    zip_of(project / name, members) if mode is None else tar_of(project / name, members, mode)
    result = invoke("check", *JSONL, name)
    assert result.exit_code == 1
    bad = f"{name}!m.ava" if bad_first else f"{name}!m.ava~2"
    assert [(file, code) for file, code, _ in findings(result)] == [(bad, "AVA105")]
    assert f"{name} holds 1 member name(s) more than once (m.ava 2 times)" in result.stderr
    assert "extraction keeps the last of each" in result.stderr
    shown = invoke("check", *ONLY, "--show-files", name)
    assert shown.stdout.split() == [f"{name}!m.ava", f"{name}!other.ava", f"{name}!m.ava~2"]


def test_names_repeated_in_reverse_order_decompress_no_more_than_unique_ones(project, invoke, inflated):
    """500 names, then the same names in reverse order (1000 members): each read went back to the
    start of the stream. Counted in bytes decompressed: no more than twice the unique archive's."""
    data = clean_bytes()
    names = [f"m{index:04d}.ava" for index in range(500)]
    tar_of(project / "unique.tar.gz", [(f"u{index:04d}.ava", data) for index in range(1000)], "w:gz")
    tar_of(project / "repeated.tar.gz", [(n, data) for n in names + names[::-1]], "w:gz")
    unique = invoke("check", *JSONL, "unique.tar.gz")
    once = inflated[0]
    inflated[0] = 0
    repeated = invoke("check", *JSONL, "repeated.tar.gz")
    assert unique.exit_code == repeated.exit_code == 0
    assert inflated[0] <= 2 * once
    shown = invoke("check", *ONLY, "--show-files", "repeated.tar.gz").stdout.split()
    assert len(shown) == 1000 and shown[500] == "repeated.tar.gz!m0499.ava~2"


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_members_read_with_workers_are_each_the_one_listed(project, invoke, jobs):
    members = [("m.ava", end_id_bytes() if index % 2 else clean_bytes()) for index in range(20)]
    tar_of(project / "same.tar.gz", members, "w:gz")
    result = invoke("check", *JSONL, "-j", jobs, "same.tar.gz")
    assert [file for file, _, _ in findings(result)] == [f"same.tar.gz!m.ava~{index + 1}"
                                                         for index in range(20) if index % 2]


@pytest.mark.parametrize("pax", [False, True])
def test_a_gnu_sparse_member_is_refused_by_name(project, invoke, pax):
    """``tar -x`` fills a sparse member's holes; its stored bytes (with what follows them) are not its
    contents: refused by name, as a link member is, never read as stored."""
    tar = shutil.which("tar")
    assert tar is not None, "GNU tar is needed to make a sparse member"
    with open(project / "holes.ava", "wb") as sparse:
        sparse.seek(1_000_000)
        sparse.write(end_id_bytes())
    (project / "after.ava").write_bytes(end_id_bytes())
    form = ["--format=pax"] if pax else ["--format=gnu"]
    subprocess.run([tar, "-cSf", "sparse.tar", *form, "holes.ava", "after.ava"], cwd=project, check=True)
    result = invoke("check", *JSONL, "sparse.tar")
    reported = findings(result)
    assert [(file, code) for file, code, _ in reported] == [("sparse.tar!holes.ava", "AVA100"),
                                                            ("sparse.tar!after.ava", "AVA105")]
    assert "a GNU sparse member" in reported[0][2]
