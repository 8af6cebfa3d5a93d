"""The fuzz target's archive inputs: seeds of every archive kind (zip, tar, tar.gz, tar.xz, the
overlapping-entry zip, duplicate names, links, a long name), mutated as the corpus files are. However
damaged, an archive ends in sources (members, or the archive's AVA100) and a member read ends in its
bytes or an ``OSError``: never another exception, never more than the caps allow."""

from __future__ import annotations

import io
import random
import tarfile
import zipfile
from pathlib import Path

from cli_helpers import clean_bytes, end_id_bytes
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from walk_helpers import overlapping_zip, tar_of, zip_of

from avalint.workspace import archives
from avalint.workspace.sources import iter_members, read_member
from tests.fuzz.fuzz_inputs import mutate

BUDGET = 4_000_000
LIMIT = 1_000_000


def _seeds(directory: Path) -> dict[str, bytes]:
    members = [("a.ava", end_id_bytes()), ("b/c.ava", clean_bytes()), ("a.ava", clean_bytes()),
               ("notes.txt", b"x" * 300), ("../up.ava", end_id_bytes())]
    made = {
        "s.zip": zip_of(directory / "s.zip", members),
        "s.tar": tar_of(directory / "s.tar", members),
        "s.tar.gz": tar_of(directory / "s.tar.gz", members, "w:gz"),
        "s.tar.xz": tar_of(directory / "s.tar.xz", members, "w:xz"),
        "bomb.zip": overlapping_zip(directory / "bomb.zip", entries=4, kernel=2_000_000),
    }
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w", format=tarfile.GNU_FORMAT) as archive:
        link = tarfile.TarInfo("l.ava")
        link.type, link.linkname = tarfile.SYMTYPE, "a.ava"
        archive.addfile(link)
        long = tarfile.TarInfo("n" * 150 + ".ava")
        long.size = 4
        archive.addfile(long, io.BytesIO(b"BAVA"))
    (directory / "gnu.tar").write_bytes(buffer.getvalue())
    made["gnu.tar"] = directory / "gnu.tar"
    return {name: path.read_bytes() for name, path in made.items()}


def _check_archive(path: Path) -> None:
    read = 0
    for source in iter_members(str(path), path.name, BUDGET):
        assert source.display.startswith(path.name)
        if not isinstance(source.member, archives.Member) or source.error is not None:
            continue
        try:
            read += len(read_member(source.member, LIMIT))
        except OSError:
            pass
        assert read <= BUDGET + LIMIT


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.integers(0, 2**32 - 1))
def test_mutated_archives_end_in_sources_and_bounded_reads(tmp_path, seed):
    seeds = _seeds_in(tmp_path)
    rng = random.Random(seed)
    name = rng.choice(sorted(seeds))
    edits = [(rng.randrange(4), rng.randrange(1 << 16), rng.randrange(1 << 16)) for _ in range(rng.randrange(1, 5))]
    path = tmp_path / f"mutated-{name}"
    path.write_bytes(mutate(seeds[name], edits, rng.choice(list(seeds.values()))))
    _check_archive(path)
    archives._current.clear()


def test_every_seed_as_it_is(tmp_path):
    for name in _seeds_in(tmp_path):
        _check_archive(tmp_path / "seeds" / name)


_made: dict[Path, dict[str, bytes]] = {}


def _seeds_in(tmp_path: Path) -> dict[str, bytes]:
    """The seeds, made once per test directory."""
    if tmp_path not in _made:
        (tmp_path / "seeds").mkdir(exist_ok=True)
        _made[tmp_path] = _seeds(tmp_path / "seeds")
    return _made[tmp_path]


def test_the_seeds_are_the_archives_they_claim_to_be(tmp_path):
    seeds = _seeds_in(tmp_path)
    assert zipfile.is_zipfile(io.BytesIO(seeds["s.zip"])) and zipfile.is_zipfile(io.BytesIO(seeds["bomb.zip"]))
    for name in ("s.tar", "s.tar.gz", "s.tar.xz", "gnu.tar"):
        with tarfile.open(fileobj=io.BytesIO(seeds[name])) as archive:
            assert archive.getnames()
