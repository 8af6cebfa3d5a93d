"""The fuzz target's archive inputs: the seeds in tests/fuzz/seeds/archives (zip, tar, tar.gz, tar.xz
with a repeated name and a climbing one, the overlapping-entry zip, a GNU tar with a link and a long
name, GNU and pax sparse members), mutated as the corpus files are. However damaged, an archive ends
in sources (members, or the archive's AVA100) and a member read ends in its bytes or an ``OSError``:
never another exception, never more than the caps allow."""

from __future__ import annotations

import random
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from avalint.workspace import archives
from avalint.workspace.archives import iter_members
from avalint.workspace.sources import read_member
from tests.fuzz.fuzz_inputs import mutate

SEEDS = Path(__file__).resolve().parents[1] / "fuzz" / "seeds" / "archives"
ARCHIVES = {path.name: path.read_bytes() for path in sorted(SEEDS.iterdir())}
BUDGET = 4_000_000
LIMIT = 1_000_000


def _outcome(path: Path) -> list[tuple[str, str | None]]:
    """Each source's name and why it was not read (None: read), every read within the caps."""
    outcome, read = [], 0
    for source in iter_members(str(path), path.name, BUDGET):
        assert source.display.startswith(path.name)
        error = source.error
        if isinstance(source.member, archives.Member) and error is None:
            try:
                read += len(read_member(source.member, LIMIT))
            except OSError as refused:
                error = refused
        assert read <= BUDGET + LIMIT
        outcome.append((source.display[len(path.name):], None if error is None else error.strerror))
    archives._current.clear()
    return outcome


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.integers(0, 2**32 - 1))
def test_mutated_archives_end_in_sources_and_bounded_reads(tmp_path, seed):
    rng = random.Random(seed)
    name = rng.choice(sorted(ARCHIVES))
    edits = [(rng.randrange(4), rng.randrange(1 << 16), rng.randrange(1 << 16)) for _ in range(rng.randrange(1, 5))]
    path = tmp_path / f"mutated-{name}"
    path.write_bytes(mutate(ARCHIVES[name], edits, rng.choice(list(ARCHIVES.values()))))
    _outcome(path)


def test_every_seed_as_it_is(tmp_path):
    outcomes = {}
    for name, data in ARCHIVES.items():
        (tmp_path / name).write_bytes(data)
        outcomes[name] = _outcome(tmp_path / name)
    climbing = "a member named outside the archive, not followed"
    for name in ("s.zip", "s.tar", "s.tar.gz", "s.tar.xz"):
        assert outcomes[name] == [("!a.ava", None), ("!b/c.ava", None), ("!a.ava~2", None), ("!../up.ava", climbing)]
    [(shown, overlap)] = outcomes["bomb.zip"]
    assert shown == "" and "overlap" in str(overlap)
    assert outcomes["gnu.tar"] == [("!l.ava", "a link member, not followed"), ("!" + "n" * 150 + ".ava", None)]
    for name in ("sparse.tar", "sparse-pax.tar"):
        [(shown, sparse)] = outcomes[name]
        assert shown == "!holes.ava" and "a GNU sparse member" in str(sparse)
