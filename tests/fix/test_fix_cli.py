"""``avalint fix`` on the command line (SPEC §4, §7): in place, -o, stdin, --check, --diff, --backup, failures."""

from __future__ import annotations

import os
import stat
import types
from dataclasses import replace

import pytest
from click.testing import CliRunner

from avalint.analysis.engine import check_bytes
from avalint.analysis.registry import RuleEntry, rules
from avalint.analysis.rule import Problem, Rule
from avalint.cli import cli
from avalint.core.diagnostics import Applicability, Severity
from avalint.format.decode import loads
from avalint.format.encode import dumps
from tests.fix.fix_defects import boned_cube, end_id, rle_noop, trailing

CLEAN = dumps(boned_cube())


@pytest.fixture
def here(project):
    """The clean working directory of tests/conftest.py."""
    return project


def run_fix(*args, input=None):
    return CliRunner().invoke(cli, ["fix", *args], input=input, catch_exceptions=False)


def codes(data: bytes) -> set[str]:
    return {d.code for d in check_bytes(data)}


def leftovers(directory) -> list[str]:
    return sorted(name for name in os.listdir(directory) if name.endswith(".tmp"))


def test_fixes_in_place_and_keeps_the_mode(here):
    path = here / "model.ava"
    path.write_bytes(end_id())
    path.chmod(0o604)
    result = run_fix("--isolated", "model.ava")
    assert result.exit_code == 0, result.output
    assert path.read_bytes() == CLEAN
    assert stat.S_IMODE(path.stat().st_mode) == 0o604
    assert "Fixed model.ava" in result.stderr and "AVA105" in result.stderr
    assert leftovers(here) == []


def test_a_file_without_changes_is_never_rewritten(here):
    path = here / "model.ava"
    path.write_bytes(CLEAN)
    os.utime(path, ns=(1_000_000_000, 1_000_000_000))
    before = path.stat()
    result = run_fix("--isolated", "model.ava")
    assert result.exit_code == 0
    after = path.stat()
    assert (after.st_mtime_ns, after.st_ino) == (before.st_mtime_ns, before.st_ino)


def test_fixing_twice_changes_nothing(here):
    path = here / "model.ava"
    path.write_bytes(rle_noop())
    assert run_fix("--isolated", "model.ava").exit_code == 0
    first = path.read_bytes()
    assert "AVA302" not in codes(first)
    stamp = path.stat().st_mtime_ns
    assert run_fix("--isolated", "model.ava").exit_code == 0
    assert path.read_bytes() == first and path.stat().st_mtime_ns == stamp


def test_directories_are_searched(here):
    (here / "sub").mkdir()
    (here / "sub" / "a.ava").write_bytes(end_id())
    (here / "b.ava").write_bytes(end_id())
    (here / "c.txt").write_bytes(end_id())
    assert run_fix("--isolated", ".").exit_code == 0
    assert (here / "sub" / "a.ava").read_bytes() == CLEAN == (here / "b.ava").read_bytes()
    assert (here / "c.txt").read_bytes() == end_id()


def test_check_writes_nothing_and_exits_1_when_something_would_change(here):
    path = here / "model.ava"
    path.write_bytes(end_id())
    result = run_fix("--isolated", "--check", "model.ava")
    assert result.exit_code == 1
    assert "Would fix model.ava" in result.stderr
    assert path.read_bytes() == end_id()
    path.write_bytes(CLEAN)
    assert run_fix("--isolated", "--check", "model.ava").exit_code == 0


def test_diff_shows_fields_old_and_new_and_writes_nothing(here):
    path = here / "model.ava"
    path.write_bytes(end_id())
    result = run_fix("--isolated", "--diff", "model.ava")
    assert result.exit_code == 1
    lines = result.stdout.splitlines()
    assert lines[0].startswith("--- model.ava") and lines[1].startswith("+++ model.ava")
    assert any(line.startswith("AVA105 end-id-mismatch [safe]") for line in lines)
    assert "  /end_id: 58585858 -> 41564131" in lines
    assert lines[1] == f"+++ model.ava (fixed, {len(CLEAN)} bytes)"
    assert path.read_bytes() == end_id()


def test_diff_names_texture_and_bone_changes(here):
    path = here / "model.ava"
    path.write_bytes(rle_noop())
    out = run_fix("--isolated", "--diff", "model.ava").stdout.splitlines()
    assert any(line.startswith("AVA302 rle-noop [safe]") for line in out)
    assert any(line.startswith("  /patches/0/texture: ") and "pixels unchanged" in line for line in out)
    flagged = boned_cube()
    flagged.bones[0] = replace(flagged.bones[0], stored_flags=(4, 0))
    path.write_bytes(dumps(flagged))
    out = run_fix("--isolated", "--diff", "model.ava").stdout.splitlines()
    assert "  /bones/0/progeny: 4 -> 1" in out


def test_output_file_leaves_the_input_alone(here):
    (here / "model.ava").write_bytes(end_id())
    result = run_fix("--isolated", "-o", "fixed.ava", "model.ava")
    assert result.exit_code == 0
    assert (here / "fixed.ava").read_bytes() == CLEAN
    assert (here / "model.ava").read_bytes() == end_id()


def test_output_file_takes_one_input(here):
    (here / "a.ava").write_bytes(end_id())
    (here / "b.ava").write_bytes(end_id())
    result = run_fix("--isolated", "-o", "fixed.ava", "a.ava", "b.ava")
    assert result.exit_code == 2
    assert "exactly one input" in result.stderr
    assert not (here / "fixed.ava").exists() and (here / "a.ava").read_bytes() == end_id()


def test_output_dash_is_standard_output(here):
    (here / "model.ava").write_bytes(end_id())
    result = run_fix("--isolated", "-o", "-", "model.ava")
    assert result.exit_code == 0 and result.stdout_bytes == CLEAN


def test_backup_keeps_the_original(here):
    path = here / "model.ava"
    path.write_bytes(end_id())
    path.chmod(0o640)
    assert run_fix("--isolated", "--backup", "model.ava").exit_code == 0
    backup = here / "model.ava.orig"
    assert backup.read_bytes() == end_id() and path.read_bytes() == CLEAN
    assert stat.S_IMODE(backup.stat().st_mode) == 0o640
    path.write_bytes(CLEAN)
    backup.unlink()
    assert run_fix("--isolated", "--backup", "model.ava").exit_code == 0
    assert not backup.exists()  # nothing changed, nothing to keep


def test_standard_input_to_standard_output(here):
    result = run_fix("--isolated", "-", input=end_id())
    assert result.exit_code == 0
    assert result.stdout_bytes == CLEAN
    assert "Fixed -" in result.stderr
    clean = run_fix("--isolated", "-", input=CLEAN)
    assert clean.exit_code == 0 and clean.stdout_bytes == CLEAN


def test_standard_input_findings_go_to_stderr(here):
    result = run_fix("--isolated", "-", input=trailing())
    assert result.exit_code == 0
    assert result.stdout_bytes == trailing()
    assert "AVA106" in result.stderr and "--unsafe-fixes" in result.stderr


def test_a_read_only_file_is_an_error_and_untouched(here):
    path = here / "model.ava"
    path.write_bytes(end_id())
    path.chmod(0o444)
    result = run_fix("--isolated", "model.ava")
    assert result.exit_code == 2
    assert "read-only" in result.stderr
    assert path.read_bytes() == end_id() and leftovers(here) == []


def test_a_file_that_vanished_before_writing_is_not_recreated(here, monkeypatch):
    path = here / "model.ava"
    path.write_bytes(end_id())
    import avalint.repair.fixer as fixer

    real = fixer.fix_bytes

    def vanishing(*args, **kwargs):
        result = real(*args, **kwargs)
        path.unlink()
        return result

    monkeypatch.setattr(fixer, "fix_bytes", vanishing)
    result = run_fix("--isolated", "model.ava")
    assert result.exit_code == 2
    assert "removed while it was being fixed" in result.stderr
    assert not path.exists() and leftovers(here) == []


def test_a_failed_rename_leaves_the_original(here, monkeypatch):
    path = here / "model.ava"
    path.write_bytes(end_id())

    def no_rename(*args):
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(os, "replace", no_rename)
    result = run_fix("--isolated", "model.ava")
    monkeypatch.undo()
    assert result.exit_code == 2
    assert "Input/output error" in result.stderr
    assert path.read_bytes() == end_id() and leftovers(here) == []


def test_a_missing_file_is_ava100(here):
    result = run_fix("--isolated", "missing.ava")
    assert result.exit_code == 1
    assert "AVA100" in result.stdout


def test_a_file_that_does_not_decode_is_refused(here):
    path = here / "model.ava"
    path.write_bytes(end_id()[:-2])
    result = run_fix("--isolated", "--unsafe-fixes", "model.ava")
    assert result.exit_code == 1
    assert "not fixed" in result.stderr and "AVA103" in result.stderr
    assert path.read_bytes() == end_id()[:-2]


def test_unsafe_fixes_are_held_back_and_counted(here):
    path = here / "model.ava"
    path.write_bytes(trailing())
    result = run_fix("--isolated", "model.ava")
    assert result.exit_code == 0  # AVA106 is a warning: below the default fail-on
    assert "1 more finding fixable with `avalint fix --unsafe-fixes`" in result.stderr
    assert path.read_bytes() == trailing()
    assert run_fix("--isolated", "--fail-on", "warning", "model.ava").exit_code == 1
    result = run_fix("--isolated", "--unsafe-fixes", "model.ava")
    assert result.exit_code == 0 and "--unsafe-fixes" not in result.stderr
    assert path.read_bytes() == CLEAN


def test_unsafe_fixes_from_the_configuration(here):
    (here / "avalint.toml").write_text("unsafe-fixes = true\n")
    path = here / "model.ava"
    path.write_bytes(trailing())
    assert run_fix("model.ava").exit_code == 0
    assert path.read_bytes() == CLEAN
    path.write_bytes(trailing())
    assert run_fix("--no-unsafe-fixes", "model.ava").exit_code == 0
    assert path.read_bytes() == trailing()


def test_select_and_ignore_choose_the_fixes(here):
    flagged = boned_cube()
    flagged.bones[0] = replace(flagged.bones[0], stored_flags=(2, 0))
    data = dumps(replace(flagged, end_id=b"XXXX"))
    path = here / "model.ava"
    path.write_bytes(data)
    assert run_fix("--isolated", "--select", "AVA105", "model.ava").exit_code == 0
    assert codes(path.read_bytes()) == {"AVA501"}
    path.write_bytes(data)
    assert run_fix("--isolated", "--ignore", "AVA105", "model.ava").exit_code == 0  # AVA105 is not checked
    assert codes(path.read_bytes()) == {"AVA105"}
    assert run_fix("--isolated", "--select", "AVA999", "model.ava").exit_code == 2


def test_exit_non_zero_on_fix(here):
    path = here / "model.ava"
    path.write_bytes(end_id())
    assert run_fix("--isolated", "--exit-non-zero-on-fix", "model.ava").exit_code == 1
    assert path.read_bytes() == CLEAN
    assert run_fix("--isolated", "--exit-non-zero-on-fix", "model.ava").exit_code == 0


def test_errors_left_after_fixing_exit_1(here):
    model = boned_cube()
    vertices = model.vertices.copy()
    vertices[0, 0] = float("nan")  # AVA202: no fix
    path = here / "model.ava"
    path.write_bytes(dumps(replace(model, vertices=vertices, end_id=b"XXXX")))
    result = run_fix("--isolated", "model.ava")
    assert result.exit_code == 1
    assert codes(path.read_bytes()) == {"AVA202"}
    assert "AVA202" in result.stdout


@pytest.mark.parametrize("args", [["--diff", "-o", "x.ava"], ["--check", "--backup"], ["-o", "x.ava", "--backup"]])
def test_conflicting_options(here, args):
    (here / "model.ava").write_bytes(end_id())
    result = run_fix("--isolated", *args, "model.ava")
    assert result.exit_code == 2
    assert (here / "model.ava").read_bytes() == end_id() and not (here / "x.ava").exists()


def test_a_fix_that_fails_verification_exits_2_naming_the_rule(here, monkeypatch):
    def check(ctx):
        return [Problem("/end_id", "always")]

    def fix(model, problems, ctx):
        return replace(model, vertices=model.vertices + 1, layout=None, decoder_anomalies=[])

    rule = Rule(
        code="AVA198", name="fake-rule", severity=Severity.WARNING, fix_applicability=Applicability.SAFE, summary="fake"
    )
    entry = RuleEntry(rule, types.SimpleNamespace(__name__="fake", __doc__="", RULE=rule, check=check, fix=fix))
    catalog = {**rules(), "AVA198": entry}
    monkeypatch.setattr("avalint.analysis.registry.rules", lambda: catalog)
    path = here / "model.ava"
    path.write_bytes(end_id())
    result = run_fix("--isolated", "--extend-select", "AVA198", "model.ava")
    assert result.exit_code == 2
    assert "AVA198" in result.stderr and "was not written" in result.stderr
    assert path.read_bytes() == end_id()


def test_the_fixed_file_decodes_to_the_clean_model(here):
    path = here / "model.ava"
    path.write_bytes(end_id())
    run_fix("--isolated", "model.ava")
    assert loads(path.read_bytes()) == loads(CLEAN)


def test_standard_input_through_a_real_pipe(here):
    import subprocess
    import sys

    done = subprocess.run(
        [sys.executable, "-m", "avalint", "fix", "--isolated", "-"],
        input=end_id(), capture_output=True, timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout == CLEAN


def test_nothing_is_written_for_a_refused_file_but_a_filter_passes_it_through(here):
    (here / "model.ava").write_bytes(end_id()[:-2])
    result = run_fix("--isolated", "-o", "fixed.ava", "model.ava")
    assert result.exit_code == 1 and not (here / "fixed.ava").exists()
    piped = run_fix("--isolated", "-", input=end_id()[:-2])
    assert piped.exit_code == 1 and piped.stdout_bytes == end_id()[:-2]
    assert "not fixed" in piped.stderr


def test_no_backup_is_left_for_a_read_only_file(here):
    path = here / "model.ava"
    path.write_bytes(end_id())
    path.chmod(0o444)
    result = run_fix("--isolated", "--backup", "model.ava")
    assert result.exit_code == 2 and "read-only" in result.stderr
    assert not (here / "model.ava.orig").exists() and path.read_bytes() == end_id()
    assert "fixed in 1 file" not in result.stderr


def test_diff_states_the_sizes_once(here):
    (here / "model.ava").write_bytes(trailing())
    out = run_fix("--isolated", "--unsafe-fixes", "--diff", "model.ava").stdout.splitlines()
    sizes = [line for line in out if line.strip().startswith("bytes:")]
    assert len(sizes) == 1 and sizes[0].startswith(f"  bytes: {len(trailing())} -> "), out


def test_diff_of_a_padded_texture_says_what_was_padded(here):
    from tests.fix.fix_defects import rle_truncated

    (here / "model.ava").write_bytes(rle_truncated())
    out = run_fix("--isolated", "--unsafe-fixes", "--diff", "model.ava").stdout.splitlines()
    texture = [line for line in out if line.startswith("  /patches/0/texture: ")]
    assert len(texture) == 1 and "padded with zeros" in texture[0], out
    assert ", pixels unchanged" not in texture[0]


def test_fix_runs_files_in_parallel_with_jobs(here):
    """``fix -j 2 DIR`` fixes every file, in worker processes, and says so in the files' order."""
    for name in ("a.ava", "b.ava", "c.ava"):
        (here / name).write_bytes(end_id())
    (here / "d.ava").write_bytes(CLEAN)
    result = run_fix("--isolated", "-j", "2", ".")
    assert result.exit_code == 0, result.output
    assert all(codes((here / name).read_bytes()) == codes(CLEAN) for name in ("a.ava", "b.ava", "c.ava"))
    fixed = [line.split(":")[0] for line in result.stderr.splitlines() if line.startswith("Fixed ")]
    assert fixed == ["Fixed a.ava", "Fixed b.ava", "Fixed c.ava"], result.stderr
    assert "3 findings fixed in 3 files" in result.stderr


def test_fix_in_parallel_reports_what_one_file_at_a_time_reports(here):
    for name in ("a.ava", "b.ava"):
        (here / name).write_bytes(trailing())
    dry = ("--isolated", "--unsafe-fixes", "--check", ".")
    assert run_fix(*dry, "-j", "2").stderr == run_fix(*dry).stderr


def test_fix_in_parallel_runs_each_file_in_a_worker(here):
    """A file that kills its worker is reported, not fixed; the others are fixed all the same."""
    import subprocess
    import sys

    from avalint.workspace.isolation import FAULT_HOOK

    for name in ("a.ava", "b.ava", "c.ava"):
        (here / name).write_bytes(end_id())
    result = subprocess.run(
        [sys.executable, "-m", "avalint", "fix", "--isolated", "-j", "2", "a.ava", "b.ava", "c.ava"],
        cwd=here, capture_output=True, text=True, env={**os.environ, FAULT_HOOK: "crash:b.ava"}, timeout=300,
    )
    assert result.returncode == 2, result.stderr
    assert "b.ava: not fixed (crashed)" in result.stderr
    assert (here / "b.ava").read_bytes() == end_id()
    assert codes((here / "a.ava").read_bytes()) == codes((here / "c.ava").read_bytes()) == codes(CLEAN)
