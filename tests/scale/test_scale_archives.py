"""Archives as inputs: .zip, .tar, .tar.gz and .tar.xz members checked in memory, named archive!member."""

from __future__ import annotations

import io
import json
import tarfile
import zipfile
from typing import Literal

import pytest

from tests.cli.cli_helpers import ONLY, clean_bytes, end_id_bytes, write
from tests.scale.scale_helpers import checked_in_workers, files_of, first_event, last_event

JSONL = [*ONLY, "--output-format", "json-lines"]


def zip_of(path, members: dict[str, bytes]):
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return path


def tar_of(path, members: dict[str, bytes], mode: Literal["w", "w:gz", "w:xz"] = "w"):
    with tarfile.open(path, mode) as archive:
        for name, data in members.items():
            info = tarfile.TarInfo(name)
            info.size = len(data)
            archive.addfile(info, io.BytesIO(data))
    return path


def findings(result) -> list[tuple[str, str, str]]:
    return [(d["file"], d["code"], d["message"]) for d in map(json.loads, result.stdout.splitlines())]


@pytest.mark.parametrize(("name", "mode"), [
    ("assets.zip", None), ("assets.tar", "w"), ("assets.tar.gz", "w:gz"), ("assets.tar.xz", "w:xz"),
])
def test_members_are_checked_and_named_archive_bang_member(project, invoke, name, mode):
    members = {"models/robot.ava": end_id_bytes(), "notes.txt": b"not a model", "clean.ava": clean_bytes()}
    zip_of(project / name, members) if mode is None else tar_of(project / name, members, mode)
    result = invoke("check", *JSONL, name)
    assert result.exit_code == 1
    assert [(file, code) for file, code, _ in findings(result)] == [(f"{name}!models/robot.ava", "AVA105")]
    text = invoke("check", *ONLY, name)
    assert f"{name}!models/robot.ava" in text.stdout and "2 files checked" not in text.stdout


def test_every_format_names_the_member(project, invoke):
    zip_of(project / "a.zip", {"m.ava": end_id_bytes()})
    for output_format in ("text", "concise", "json", "sarif", "github"):
        result = invoke("check", *ONLY, "--output-format", output_format, "a.zip")
        assert "a.zip!m.ava" in result.stdout or "a.zip%21m.ava" in result.stdout, output_format


def test_a_member_over_max_archive_member_is_ava100_measured_not_trusted(project, invoke):
    bomb = b"\0" * 5_000_000  # compresses to a few kB
    zip_of(project / "bomb.zip", {"bomb.ava": bomb, "ok.ava": end_id_bytes()})
    (project / "avalint.toml").write_text('select = ["AVA100", "AVA105"]\nmax-archive-member = 100000\n')
    result = invoke("check", "--output-format", "json-lines", "bomb.zip")
    assert result.exit_code == 1
    assert findings(result)[0][:2] == ("bomb.zip!bomb.ava", "AVA100")
    assert "member too large (over 100000 bytes" in findings(result)[0][2]
    assert findings(result)[1][:2] == ("bomb.zip!ok.ava", "AVA105")


def test_a_header_that_lies_about_the_size_is_still_measured(project, invoke):
    path = zip_of(project / "liar.zip", {"big.ava": b"\1" * 300_000})
    data = bytearray(path.read_bytes())
    # The central directory's uncompressed size of the only member, set to 10 bytes.
    central = data.rfind(b"PK\x01\x02")
    data[central + 24:central + 28] = (10).to_bytes(4, "little")
    path.write_bytes(bytes(data))
    (project / "avalint.toml").write_text('select = ["AVA100"]\nmax-archive-member = 1000\n')
    result = invoke("check", "--output-format", "json-lines", "liar.zip")
    assert result.exit_code == 1
    [(file, code, message)] = findings(result)
    assert file == "liar.zip!big.ava" and code == "AVA100"


def test_climbing_names_and_links_are_reported_by_name_never_followed(project, invoke):
    write(project / "outside.ava", end_id_bytes())
    tar = project / "links.tar"
    with tarfile.open(tar, "w") as archive:
        for name, kind in (("sym.ava", tarfile.SYMTYPE), ("hard.ava", tarfile.LNKTYPE)):
            info = tarfile.TarInfo(name)
            info.type, info.linkname = kind, "../outside.ava"
            archive.addfile(info)
        data = end_id_bytes()
        info = tarfile.TarInfo("../outside.ava")
        info.size = len(data)
        archive.addfile(info, io.BytesIO(data))
    result = invoke("check", *JSONL, "links.tar")
    assert [(file, code) for file, code, _ in findings(result)] == [
        ("links.tar!sym.ava", "AVA100"), ("links.tar!hard.ava", "AVA100"), ("links.tar!../outside.ava", "AVA100"),
    ]
    messages = [message for _, _, message in findings(result)]
    assert "a link member, not followed" in messages[0] and "a link member, not followed" in messages[1]
    assert "a member named outside the archive, not followed" in messages[2]


def test_a_broken_archive_is_ava100(project, invoke):
    (project / "broken.zip").write_bytes(b"PK not really")
    result = invoke("check", *JSONL, "broken.zip")
    assert [(file, code) for file, code, _ in findings(result)] == [("broken.zip", "AVA100")]


def test_many_members_with_jobs_keep_their_order(project, invoke):
    members = {f"m{index:03d}.ava": end_id_bytes() for index in range(60)}
    tar_of(project / "many.tar.gz", members, "w:gz")
    result = invoke("check", *JSONL, "-j", "2", "many.tar.gz")
    assert files_of(result.stdout) == [f"many.tar.gz!{name}" for name in members]


def test_shard_of_members_by_their_shown_name(project, invoke):
    from avalint.workspace.selection import in_shard

    members = {f"m{index:02d}.ava": end_id_bytes() for index in range(20)}
    zip_of(project / "a.zip", members)
    result = invoke("check", *JSONL, "--shard", "2/3", "a.zip")
    assert files_of(result.stdout) == [f"a.zip!{n}" for n in members if in_shard(f"a.zip!{n}", 2, 3)]


def test_fix_refuses_archives(project, invoke):
    path = zip_of(project / "a.zip", {"m.ava": end_id_bytes()})
    before = path.read_bytes()
    result = invoke("fix", *ONLY, "a.zip")
    assert result.exit_code == 2
    assert "never into an archive or a URL (a.zip)" in result.stderr
    assert path.read_bytes() == before


def test_a_tar_is_read_in_one_pass_listing_and_members_alike(project, invoke, monkeypatch):
    """A plain tar's members are read in place, a compressed one's on from the listing's own pass: one
    pass over each stream (it was three for a .tar.gz: the listing, an index of every header, a rewind)."""
    from collections import Counter

    from avalint.workspace import archives

    members = {f"m{index}.ava": end_id_bytes() for index in range(3)}
    tar_of(project / "plain.tar", members)
    tar_of(project / "packed.tar.gz", members, "w:gz")
    monkeypatch.setattr(archives, "PASSES", Counter())
    plain = invoke("check", *JSONL, "plain.tar")
    assert files_of(plain.stdout) == [f"plain.tar!{name}" for name in members]
    packed = invoke("check", *JSONL, "packed.tar.gz")
    assert files_of(packed.stdout) == [f"packed.tar.gz!{name}" for name in members]
    assert archives.PASSES == {"plain.tar": 1, "packed.tar.gz": 1}


def test_a_plain_tar_member_over_the_limit_or_cut_short_is_ava100(project, invoke):
    tar_of(project / "big.tar", {"big.ava": b"\1" * 300_000, "ok.ava": end_id_bytes()})
    (project / "avalint.toml").write_text('select = ["AVA100", "AVA105"]\nmax-archive-member = 100000\n')
    result = invoke("check", "--output-format", "json-lines", "big.tar")
    assert [(file, code) for file, code, _ in findings(result)] == [("big.tar!big.ava", "AVA100"),
                                                                    ("big.tar!ok.ava", "AVA105")]
    assert "member too large (over 100000 bytes" in findings(result)[0][2]
    (project / "avalint.toml").write_text('select = ["AVA100", "AVA105"]\n')
    data = (project / "big.tar").read_bytes()
    (project / "big.tar").write_bytes(data[:100_000])  # the first member's header claims more than is left
    cut = invoke("check", "--output-format", "json-lines", "big.tar")
    assert [code for _, code, _ in findings(cut)][:1] == ["AVA100"]


def test_a_named_archive_that_git_ignores_is_checked_as_a_named_file_is(project, invoke):
    """Archives are often ignored by git; named on the command line, one is still checked (members
    included), and --force-exclude leaves it out as it leaves out a named file git ignores."""
    import subprocess

    subprocess.run(["git", "init", "-q"], cwd=project, check=True)
    (project / ".gitignore").write_text("*.tar\n")
    tar_of(project / "assets.tar", {"robot.ava": end_id_bytes()})
    result = invoke("check", *JSONL, "assets.tar")
    assert result.exit_code == 1
    assert [(file, code) for file, code, _ in findings(result)] == [("assets.tar!robot.ava", "AVA105")]
    excluded = invoke("check", *JSONL, "--force-exclude", "assets.tar")
    assert excluded.exit_code == 0 and excluded.stdout == ""


@pytest.fixture
def listing(monkeypatch):
    """Events of a run: each tar header read ("list") and each member read ("read", with -j 1), in order."""
    from avalint.workspace import sources

    events: list[tuple[str, str]] = []
    real_next, real_read = tarfile.TarFile.next, sources.read_member

    def next_header(self):
        info = real_next(self)
        events.append(("list", "" if info is None else info.name))
        return info

    def read(member, *args):
        events.append(("read", member.name))
        return real_read(member, *args)

    monkeypatch.setattr(tarfile.TarFile, "next", next_header)
    monkeypatch.setattr(sources, "read_member", read)
    return events




@pytest.mark.parametrize("mode", ["w", "w:gz"])
def test_checking_starts_before_the_archive_is_listed_to_its_end(project, invoke, listing, mode):
    members = {f"m{index:02d}.ava": end_id_bytes() for index in range(30)}
    tar_of(project / "many.tar", members, mode)
    result = invoke("check", *JSONL, "many.tar")
    assert files_of(result.stdout) == [f"many.tar!{name}" for name in members]
    assert first_event(listing, "read") < last_event(listing, "list")
    assert listing.index(("read", "m00.ava")) < listing.index(("list", "m29.ava"))


def test_workers_get_an_archives_members_before_its_listing_ends(project, listing):
    members = {f"m{index:02d}.ava": end_id_bytes() for index in range(40)}
    tar_of(project / "many.tar", members)
    reports = checked_in_workers(["many.tar"], listing)
    assert [report.file for report in reports] == [f"many.tar!{name}" for name in members]
    assert {d.code for report in reports for d in report.diagnostics} == {"AVA105"}
    assert first_event(listing, "give") < last_event(listing, "list")


def test_files_named_around_an_archive_keep_their_order_and_gitignore(project, invoke):
    """The files named before an archive are reported before its members, those after it after them, and
    git still leaves out what it ignores of the walked directories on either side."""
    import subprocess

    subprocess.run(["git", "init", "-q"], cwd=project, check=True)
    (project / ".gitignore").write_text("ignored.ava\n*.tar\n")
    for directory in ("before", "after"):
        write(project / directory / "kept.ava", end_id_bytes())
        write(project / directory / "ignored.ava", end_id_bytes())
    tar_of(project / "assets.tar", {"b.ava": end_id_bytes(), "a.ava": end_id_bytes()})
    result = invoke("check", *JSONL, "before", "assets.tar", "after", "assets.tar")
    assert files_of(result.stdout) == ["before/kept.ava", "assets.tar!b.ava", "assets.tar!a.ava", "after/kept.ava"]
    shown = invoke("check", *ONLY, "--show-files", "before", "assets.tar", "after")
    assert shown.stdout.split() == ["before/kept.ava", "assets.tar!b.ava", "assets.tar!a.ava", "after/kept.ava"]


def test_an_archive_damaged_after_its_first_members_reports_them_then_the_damage(project, invoke):
    """As a URL whose listing fails: the members listed before the damage are checked, and the archive
    is AVA100 after them (it was one AVA100 for the whole archive, the intact members unreported)."""
    members = {f"m{index:02d}.ava": bytes(range(256)) * 40 + end_id_bytes() for index in range(20)}
    path = tar_of(project / "cut.tar.gz", members, "w:gz")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    result = invoke("check", *JSONL, "cut.tar.gz")
    assert result.exit_code == 1
    reported = findings(result)
    assert reported[-1][:2] == ("cut.tar.gz", "AVA100") and "not a readable archive" in reported[-1][2]
    # The members before the damage are read (each once, in order), not reported unreadable with it.
    assert reported[0][0].startswith("cut.tar.gz!m") and ("cut.tar.gz!m00.ava", "AVA100") not in (
        (file, code) for file, code, _ in reported)
    assert {file for file, _, _ in reported} <= {"cut.tar.gz", *(f"cut.tar.gz!{name}" for name in members)}


def test_a_member_name_is_unsafe_exactly_when_its_posix_path_climbs_out_or_is_absolute():
    import itertools
    from pathlib import PurePosixPath

    from avalint.workspace.archives import _unsafe

    def by_path(name):
        path = PurePosixPath(name.replace("\\", "/"))
        return path.is_absolute() or ".." in path.parts or (len(name) > 1 and name[1] == ":")

    pieces = ["a", ".", "..", "/", "\\", ":", "", "b.ava", " ", "..."]
    for count in range(1, 5):
        for parts in itertools.product(pieces, repeat=count):
            name = "".join(parts)
            assert _unsafe(name) == by_path(name), repr(name)


@pytest.mark.parametrize("mode", ["w:xz", "w:gz"])
def test_a_compressed_archive_corrupted_inside_is_ava100_never_an_internal_error(project, invoke, mode):
    import random

    noise = random.Random(7)
    members = {f"m{index:02d}.ava": noise.randbytes(3000) for index in range(30)}
    path = tar_of(project / "flip.tar", members, mode)
    data = bytearray(path.read_bytes())
    for index in range(len(data) // 2, len(data) // 2 + 40):
        data[index] ^= 0x55
    path.write_bytes(bytes(data))
    result = invoke("check", "--isolated", "--select", "AVA100", "--output-format", "json-lines", "flip.tar")
    assert "internal error" not in result.stderr
    assert result.exit_code in (0, 1)
    assert all(file == "flip.tar" or file.startswith("flip.tar!") for file, _, _ in findings(result))
