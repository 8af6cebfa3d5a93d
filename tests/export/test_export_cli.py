"""``avalint export`` (SPEC §10): where it writes, what it refuses, its exit status."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest

import avalint
from avalint.format import samples
from avalint.workspace import isolation
from tests.export.export_helpers import CORPUS, Glb

CUBE = CORPUS / "valid" / "cube.ava"
CUT = CORPUS / "invalid" / "AVA103_cut_in_end_id.ava"


def test_writes_beside_each_input_with_the_api_bytes(project, invoke):
    shutil.copy(CUBE, project / "cube.ava")
    result = invoke("export", "cube.ava")
    assert result.exit_code == 0, result.stderr
    assert (project / "cube.glb").read_bytes() == avalint.export(CUBE, name="cube.ava")


def test_a_directory_is_walked_and_jobs_change_nothing(project, invoke):
    (project / "models" / "deep").mkdir(parents=True)
    shutil.copy(CUBE, project / "models" / "a.ava")
    shutil.copy(CORPUS / "valid" / "textured_cube.ava", project / "models" / "deep" / "b.ava")
    (project / "models" / "notes.txt").write_text("not a model")
    assert invoke("export", "models", "--tessellation", "3").exit_code == 0
    first = {p: p.read_bytes() for p in sorted((project / "models").rglob("*.glb"))}
    assert [p.name for p in first] == ["a.glb", "b.glb"]
    assert invoke("export", "models", "--tessellation", "3", "--force", "-j", "2").exit_code == 0
    assert {p: p.read_bytes() for p in sorted((project / "models").rglob("*.glb"))} == first


def test_a_file_that_kills_its_worker_is_named_and_the_others_are_exported(project, invoke, monkeypatch):
    # Export runs in the run's watched workers, as check and fix do (the fault hook is theirs).
    (project / "models").mkdir()
    for name in ("a", "b", "c", "d"):
        shutil.copy(CUBE, project / "models" / f"{name}.ava")
    monkeypatch.setenv(isolation.FAULT_HOOK, "crash:models/b.ava")
    result = invoke("export", "models", "-j", "2")
    assert result.exit_code == 2
    assert "models/b.ava: not exported (crashed)" in result.stderr
    assert sorted(p.name for p in (project / "models").glob("*.glb")) == ["a.glb", "c.glb", "d.glb"]


def test_output_file_suffix_picks_the_container(project, invoke):
    assert invoke("export", str(CUBE), "-o", "cube.gltf").exit_code == 0
    assert (project / "cube.gltf").read_bytes() == avalint.export(CUBE, name=str(CUBE), container="gltf")
    result = invoke("export", str(CUBE), "-o", "cube.obj")
    assert result.exit_code == 2 and ".glb or .gltf" in result.stderr


def test_output_directory(project, invoke):
    result = invoke("export", str(CUBE), str(CORPUS / "valid" / "skeleton.ava"), "-o", "out/")
    assert result.exit_code == 0, result.stderr
    assert sorted(p.name for p in (project / "out").iterdir()) == ["cube.glb", "skeleton.glb"]
    result = invoke("export", str(CUBE), str(CORPUS / "valid" / "skeleton.ava"), "-o", "one.glb")
    assert result.exit_code == 2 and "-o DIR/" in result.stderr


def test_a_file_that_does_not_decode_fully_is_refused(project, invoke):
    result = invoke("export", str(CUT), "-o", "cut.glb")
    assert result.exit_code == 2
    assert "fix --salvage" in result.stderr and "AVA103" in result.stderr
    assert not (project / "cut.glb").exists()
    with pytest.raises(avalint.ModelError, match="fix --salvage"):
        avalint.export(CUT)


def test_an_undrawable_patch_is_left_out_and_named(project, invoke):
    model = samples.grid(3, 1)
    model.patches.corners[1, 2] = 99
    model.patches.controls[2, 4] = np.nan
    (project / "holes.ava").write_bytes(avalint.dumps(model))
    result = invoke("export", "holes.ava")
    assert result.exit_code == 1
    assert "patch 1 left out: corner 2 is vertex 99, but the file has 8 vertices" in result.stderr
    assert "patch 2 left out: p7 is (nan, " in result.stderr
    glb = Glb((project / "holes.glb").read_bytes())
    assert len(glb.attribute(glb.primitives()[0], "POSITION")) == 1 * 9 ** 2


def test_an_existing_output_is_kept_without_force(project, invoke):
    shutil.copy(CUBE, project / "cube.ava")
    (project / "cube.glb").write_bytes(b"mine")
    result = invoke("export", "cube.ava")
    assert result.exit_code == 2 and "--force" in result.stderr
    assert (project / "cube.glb").read_bytes() == b"mine"
    assert invoke("export", "cube.ava", "--force").exit_code == 0
    assert (project / "cube.glb").read_bytes()[:4] == b"glTF"


def test_links_and_fifos_are_never_written_through(project, invoke):
    shutil.copy(CUBE, project / "cube.ava")
    (project / "elsewhere.glb").write_bytes(b"keep")
    os.symlink("elsewhere.glb", project / "cube.glb")
    result = invoke("export", "cube.ava", "--force")
    assert result.exit_code == 2 and "symbolic link" in result.stderr
    assert (project / "elsewhere.glb").read_bytes() == b"keep"
    os.symlink("missing.glb", project / "dangling.glb")
    assert invoke("export", "cube.ava", "-o", "dangling.glb").exit_code == 2
    assert not (project / "missing.glb").exists()
    os.mkfifo(project / "pipe.glb")
    result = invoke("export", "cube.ava", "-o", "pipe.glb", "--force")
    assert result.exit_code == 2 and "FIFO" in result.stderr


def test_a_file_changed_meanwhile_is_not_replaced(project, monkeypatch):
    """--force replaces the output only if it is still what was looked at."""
    from avalint.cli import export as command
    from avalint.core.errors import WriteError

    target = project / "out.glb"
    target.write_bytes(b"old")
    taken = command.snapshot

    def snapshot_then_edit(path, *args, **kwargs):
        state = taken(path, *args, **kwargs)
        target.write_bytes(b"edited meanwhile")
        return state

    monkeypatch.setattr(command, "snapshot", snapshot_then_edit)
    with pytest.raises(WriteError, match="changed"):
        command.write_export(str(target), b"new", force=True)
    assert target.read_bytes() == b"edited meanwhile"


def test_bad_tessellation_is_a_usage_error(project, invoke):
    assert invoke("export", str(CUBE), "--tessellation", "65").exit_code == 2
    assert invoke("export", str(CUBE), "--tessellation", "0").exit_code == 2
    with pytest.raises(avalint.ArgumentError):
        avalint.export(CUBE, tessellation=65)
    with pytest.raises(avalint.ArgumentError):
        avalint.export(CUBE, container="obj")


def test_the_pictures_draw_the_export_surface():
    """One evaluation of R15: the pictures' tessellation is avalint.format.surface's."""
    from avalint.format import surface
    from avalint.reporting.picture import tessellate

    assert tessellate.surface is surface.surface and tessellate.control_grids is surface.control_grids


def test_an_export_too_large_for_gltf_is_refused_before_anything_is_allocated(project, invoke):
    """22 500 patches at tessellation 64 would need about 4.5 GiB: more than a GLB's 32-bit length."""
    (project / "big.ava").write_bytes(avalint.dumps(samples.grid(150, 150)))
    result = invoke("export", "big.ava", "--tessellation", "64")
    assert result.exit_code == 2 and "4 GiB" in result.stderr and "--tessellation" in result.stderr
    assert not (project / "big.glb").exists()
    with pytest.raises(avalint.ModelError, match="4 GiB"):
        avalint.export(samples.grid(150, 150), tessellation=64)


def test_a_model_built_in_code_is_checked_first():
    """A bone whose parent comes after it is no tree a file can hold: refused, not exported wrongly."""
    model = samples.grid(1, 1)
    model.bones = [avalint.Bone(name=b"a", parent=1), avalint.Bone(name=b"b")]
    with pytest.raises(avalint.ModelError):
        avalint.export(model)


def test_a_missing_validator_fails_the_tests_instead_of_skipping_them(monkeypatch, tmp_path):
    from tests.export import export_helpers

    monkeypatch.setattr(export_helpers.shutil, "which", lambda name: None)
    with pytest.raises(pytest.fail.Exception, match="node is not on PATH"):
        export_helpers.validate([tmp_path / "any.glb"])
    monkeypatch.undo()
    monkeypatch.setattr(export_helpers, "TOOLS", tmp_path)
    with pytest.raises(pytest.fail.Exception, match="npm ci"):
        export_helpers.validate([tmp_path / "any.glb"])


def test_standard_input_with_an_output_file(project, invoke):
    result = invoke("export", "-", "-o", "in.glb", input=CUBE.read_bytes())
    assert result.exit_code == 0, result.stderr
    assert (project / "in.glb").read_bytes() == avalint.export(CUBE, name="-")
    result = invoke("export", "-", input=CUBE.read_bytes())
    assert result.exit_code == 2 and "-o FILE" in result.stderr
