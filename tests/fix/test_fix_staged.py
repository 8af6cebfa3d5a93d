"""``avalint fix`` writing a file holds one model at a time (issue 14, fix's memory).

Each round's bytes go to a temporary file beside the target and are read back from it to be
decoded and verified; that file then replaces the target. The command hands the original bytes
over to the decoder and keeps, of the model before a safe fix, digests of its arrays: so no two
models, and no two copies of the file, are held at once. Counted with weak references and
tracemalloc (numpy reports its buffers to it), never timed.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tracemalloc
import types
import weakref
from dataclasses import replace

import pytest
from click.testing import CliRunner

import avalint.core.writing
from avalint.analysis.engine import Contents, Settings
from avalint.analysis.registry import RuleEntry, rules
from avalint.analysis.rule import Problem, Rule
from avalint.cli import cli
from avalint.cli.common import CommonOptions, resolve
from avalint.core.diagnostics import Applicability, Severity
from avalint.core.errors import VerificationError
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.repair.fixer import FixRound, fix_bytes
from avalint.workspace.fixing import FixFlags, Kind, Said, fix_all
from tests.fix.fix_defects import boned_cube

WHERE = [(), ("-o", "fixed.ava")]
WHERE_IDS = ["in place", "-o FILE"]


def large_end_id() -> bytes:
    """About 10 MB of geometry (40 000 patches) with one safe fix to make: a wrong end id (AVA105)."""
    model = samples.grid(200, 200)
    model.end_id = b"XXXX"
    return dumps(model)


def clean(data: bytes) -> bytes:
    return data[:-4] + b"AVA1"  # the end id rewritten as the header id


def run_fix(*args):
    return CliRunner().invoke(cli, ["fix", "--isolated", *args], catch_exceptions=False)


def written(project, where) -> bytes:
    return (project / ("fixed.ava" if where else "model.ava")).read_bytes()


def leftovers(directory) -> list[str]:
    return sorted(name for name in os.listdir(directory) if name.endswith(".tmp"))


class Decodes:
    """Sees each model a fix decodes (``fix_bytes``'s ``decoded``): what was then still alive of the models
    decoded before it, and how much memory was traced besides the new model's arrays (the bytes it was
    read from are still held)."""

    def __init__(self) -> None:
        self.models: list[list[weakref.ref]] = []
        self.alive_at: list[int] = []
        self.traced_at: list[int] = []

    def __call__(self, model) -> None:
        self.alive_at.append(sum(ref() is not None for refs in self.models for ref in refs))
        patches = model.patches
        arrays = (model.vertices, patches.corners, patches.controls, patches.attributes)
        traced = tracemalloc.get_traced_memory()[0] if tracemalloc.is_tracing() else 0
        self.traced_at.append(traced - sum(array.nbytes for array in arrays))
        self.models.append([weakref.ref(array) for array in arrays])


def fixed_watched(where, decodes: Decodes):
    """``fix --isolated [-o fixed.ava] model.ava`` as the command runs it, ``decodes`` seeing each model decoded:
    the ``FixRun`` and what it said."""
    said: list[Said] = []
    flags = FixFlags(output=where[1] if where else None)
    fixing = fix_all(resolve(CommonOptions(isolated=True)), ("model.ava",), flags, said.append, decoded=decodes)
    return fixing, said


@pytest.mark.parametrize("where", WHERE, ids=WHERE_IDS)
def test_the_model_before_a_fix_is_gone_when_the_fixed_bytes_are_decoded(project, where):
    data = large_end_id()
    (project / "model.ava").write_bytes(data)
    decodes = Decodes()
    fixing, said = fixed_watched(where, decodes)
    assert (fixing.failed, fixing.changed_files) == (0, 1), said
    assert written(project, where) == clean(data)
    assert decodes.alive_at == [0, 0], "no array of an earlier model is alive when the next is decoded"


@pytest.mark.parametrize("where", WHERE, ids=WHERE_IDS)
def test_the_bytes_being_decoded_are_about_all_that_is_held(project, where):
    # Holding the model before the fix when the fixed bytes were decoded took about twice the file
    # besides the new model (three times with the original bytes too); the bytes alone are one time.
    data = large_end_id()
    (project / "model.ava").write_bytes(data)
    decodes = Decodes()
    tracemalloc.start()
    try:
        fixing, said = fixed_watched(where, decodes)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert (fixing.failed, fixing.changed_files) == (0, 1), said
    assert len(decodes.traced_at) == 2
    for traced in decodes.traced_at:
        assert traced < 1.3 * len(data), f"{traced / len(data):.2f} times the file held besides the model decoded"
    # Two models and three copies of the bytes at once took 4.2 times the file; one of each, 2.2.
    assert peak < 3 * len(data), f"peak {peak / len(data):.2f} times the file's {len(data)} bytes"


@pytest.mark.parametrize("where", WHERE, ids=WHERE_IDS)
def test_the_file_that_replaces_the_target_is_the_one_read_back_and_verified(project, monkeypatch, where):
    data = large_end_id()
    (project / "model.ava").write_bytes(data)
    read_back: list[tuple[int, int]] = []
    real = avalint.core.writing.Staged.read

    def read(staged):
        info = os.fstat(staged.fd)
        read_back.append((info.st_dev, info.st_ino))
        return real(staged)

    monkeypatch.setattr(avalint.core.writing.Staged, "read", read)
    assert run_fix(*where, "model.ava").exit_code == 0
    info = (project / ("fixed.ava" if where else "model.ava")).stat()
    assert read_back == [(info.st_dev, info.st_ino)]
    assert written(project, where) == clean(data) and leftovers(project) == []


@pytest.mark.parametrize("where", WHERE, ids=WHERE_IDS)
def test_a_fix_that_fails_its_verification_leaves_no_temporary_file(project, where):
    data = large_end_id()
    (project / "model.ava").write_bytes(data)
    rounds: list[FixRound] = []

    def failing(done: FixRound) -> None:
        rounds.append(done)
        raise VerificationError(done.code, f"{done.name} is safe but changed the content: the vertices changed")

    said: list[Said] = []
    flags = FixFlags(output=where[1] if where else None)
    fixing = fix_all(resolve(CommonOptions(isolated=True)), ("model.ava",), flags, said.append, verify=failing)
    assert [done.code for done in rounds] == ["AVA105"], "the round was verified by the verifier given"
    assert fixing.failed == 1 and fixing.changed_files == 0
    assert any(s.kind is Kind.ERROR and "changed the content" in s.text for s in said), said
    assert sorted(os.listdir(project)) == ["model.ava"]
    assert (project / "model.ava").read_bytes() == data


def test_an_unchanged_file_written_with_o_is_read_again(project):
    data = clean(large_end_id())
    (project / "model.ava").write_bytes(data)
    result = run_fix("-o", "fixed.ava", "model.ava")
    assert result.exit_code == 0, result.output
    assert (project / "fixed.ava").read_bytes() == data and leftovers(project) == []


@pytest.mark.parametrize("where", WHERE, ids=WHERE_IDS)
def test_a_temporary_file_cut_short_leaves_the_file_and_says_why(project, where):
    """A real partial write of the temporary file (RLIMIT_FSIZE: write() fails with EFBIG part way):
    the bytes are then held in memory, and the write of them fails as it says."""
    model = samples.grid(10, 10)
    model.end_id = b"XXXX"
    data = dumps(model)
    assert len(data) > 8192
    (project / "model.ava").write_bytes(data)
    script = (
        "import resource, signal, sys\n"
        "from avalint.cli import cli\n"
        "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
        "resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))\n"
        "cli(sys.argv[1:])\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", script, "fix", "--isolated", *where, "model.ava"],
        cwd=project, capture_output=True, text=True, timeout=120,
    )
    assert out.returncode == 2, out.stderr
    assert "File too large" in out.stderr and "1 remaining" in out.stderr
    assert sorted(os.listdir(project)) == ["model.ava"]
    assert (project / "model.ava").read_bytes() == data


# -- the verification from a store says what it said from bytes held ----------------


class InMemory:
    """A ``fixer.Store`` holding the bytes in memory."""

    def write(self, pieces) -> None:
        self.data = b"".join(pieces)

    def read(self) -> bytes:
        return self.data


def _bumped(model, part: str):
    """The model with the first number of ``part`` (vertices, or a patch column) more (1, or 0.5)."""
    if part == "vertices":
        vertices = model.vertices.copy()
        vertices.reshape(-1)[0] += 0.5
        return replace(model, vertices=vertices, layout=None, decoder_anomalies=[])
    patches = model.patches.copy()
    column = getattr(patches, part).copy()
    column.reshape(-1)[0] += 1 if column.dtype.kind == "i" else 0.5
    setattr(patches, part, column)
    return replace(model, patches=patches, layout=None, decoder_anomalies=[])


@pytest.fixture
def content_changing_safe_fix(monkeypatch):
    """A safe rule (AVA198) whose fix changes the first number of a part of the content: settings with it."""

    def install(part: str) -> Settings:
        def first(model) -> float:
            array = model.vertices if part == "vertices" else getattr(model.patches, part)
            return float(array.reshape(-1)[0])

        start = first(loads(dumps(boned_cube())))

        def check(ctx):
            return [Problem("/end_id", "x")] if first(ctx.model) == start else []

        rule = Rule(code="AVA198", name="fake-rule", severity=Severity.WARNING,
                    fix_applicability=Applicability.SAFE, summary="a fake rule")
        module = types.SimpleNamespace(__name__="fake_AVA198", __doc__="", RULE=rule, check=check,
                                       fix=lambda model, problems, ctx: _bumped(model, part))
        catalog = {**rules(), "AVA198": RuleEntry(rule, module)}
        monkeypatch.setattr("avalint.analysis.registry.rules", lambda: catalog)
        return Settings(frozenset(code for code, entry in catalog.items() if entry.rule.default_enabled))

    return install


@pytest.mark.parametrize("part", ["vertices", "corners", "controls", "attributes"])
def test_a_safe_fix_changing_content_is_refused_alike_with_a_store(content_changing_safe_fix, part):
    settings = content_changing_safe_fix(part)
    data = dumps(boned_cube())
    with pytest.raises(VerificationError) as held:
        fix_bytes(data, settings)
    with pytest.raises(VerificationError) as stored:
        fix_bytes(Contents(data), settings, store=InMemory())
    assert "is safe but changed the content" in str(held.value)
    assert part in str(held.value) and str(stored.value) == str(held.value)


def test_the_command_refuses_a_safe_fix_that_changed_the_vertices(project, content_changing_safe_fix):
    content_changing_safe_fix("vertices")
    data = dumps(boned_cube())
    (project / "model.ava").write_bytes(data)
    result = run_fix("model.ava")
    assert result.exit_code == 2
    assert "is safe but changed the content: the vertices changed" in result.stderr
    assert sorted(os.listdir(project)) == ["model.ava"] and (project / "model.ava").read_bytes() == data


def test_a_result_from_a_store_has_the_sizes_of_one_from_bytes():
    data = large_end_id()
    held = fix_bytes(data)
    stored = fix_bytes(Contents(data), store=InMemory())
    assert stored.stored is not None and (stored.original, stored.data) == (b"", b"")
    assert (held.size_before, held.size_after, held.changed) == (len(data), len(data), True)
    assert (stored.size_before, stored.size_after, stored.changed) == (held.size_before, held.size_after, True)
    assert stored.remaining == held.remaining and [a.code for a in stored.applied] == ["AVA105"]
    assert stored.to_dict() == held.to_dict()
