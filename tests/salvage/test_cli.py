"""``avalint fix --salvage`` on the command line (SPEC §9): where it writes, what it refuses, its exit status."""

from __future__ import annotations

import json
import os

import pytest
from click.testing import CliRunner

import avalint
from avalint.cli import cli
from avalint.cli.common import CommonOptions, resolve
from avalint.core.errors import VerificationError
from avalint.format import samples
from avalint.repair.fixer import FixRound
from avalint.workspace.fixing import FixFlags, Kind, Said, fix_all
from tests.salvage.models import tied_bones
from tests.salvage.oracle import Layout, with_i32

CUBE = avalint.dumps(samples.cube())
BAD_COUNT = with_i32(CUBE, Layout.of(samples.cube()).patch_count, -3)  # restored whole: exit 0
CUT = CUBE[:700]  # inside patch 2: records dropped, exit 1


@pytest.fixture
def here(project):
    """The clean working directory of tests/conftest.py."""
    return project


def salvage(*args, input=None):
    return CliRunner().invoke(cli, ["fix", "--salvage", "--isolated", *args], input=input, catch_exceptions=False)


def test_writes_name_salvaged_ava_beside_the_input_and_leaves_the_input(here):
    (here / "robot.ava").write_bytes(BAD_COUNT)
    result = salvage("robot.ava")
    assert result.exit_code == 0, result.output
    assert (here / "robot.salvaged.ava").read_bytes() == CUBE
    assert (here / "robot.ava").read_bytes() == BAD_COUNT
    assert "corrected: /patches (0x6d) -3 -> 6" in result.stderr
    assert "1 damaged file salvaged." in result.stderr


def test_a_cut_file_exits_1_and_reports_what_was_kept_and_dropped(here):
    (here / "robot.ava").write_bytes(CUT)
    result = salvage("robot.ava")
    assert result.exit_code == 1, result.output
    out = avalint.loads((here / "robot.salvaged.ava").read_bytes())
    assert out.complete and len(out.vertices) == 8 and len(out.patches) == 2
    assert "kept: 8 vertices, 2 patches, 0 textures, 0 bones" in result.stderr
    assert "dropped: 0 vertices, 4 patches" in result.stderr


def test_refuses_when_the_salvaged_file_exists_or_is_a_link(here):
    (here / "robot.ava").write_bytes(CUT)
    (here / "robot.salvaged.ava").write_bytes(b"precious")
    result = salvage("robot.ava")
    assert result.exit_code == 2 and "already exists" in result.stderr
    assert (here / "robot.salvaged.ava").read_bytes() == b"precious"
    (here / "robot.salvaged.ava").unlink()
    os.symlink(here / "elsewhere.ava", here / "robot.salvaged.ava")  # dangling: O_EXCL must not follow it
    result = salvage("robot.ava")
    assert result.exit_code == 2 and not (here / "elsewhere.ava").exists()


def test_dash_o_writes_elsewhere_and_in_place_replaces_the_input(here):
    (here / "robot.ava").write_bytes(BAD_COUNT)
    assert salvage("robot.ava", "-o", "out.ava").exit_code == 0
    assert (here / "out.ava").read_bytes() == CUBE and not (here / "robot.salvaged.ava").exists()
    result = salvage("--in-place", "--backup", "robot.ava")
    assert result.exit_code == 0, result.output
    assert (here / "robot.ava").read_bytes() == CUBE
    assert (here / "robot.ava.orig").read_bytes() == BAD_COUNT


def test_standard_input_goes_to_standard_output(here):
    result = salvage("-", input=CUT)
    assert result.exit_code == 1
    assert avalint.loads(result.stdout_bytes).complete and result.stdout_bytes.startswith(b"B")


def test_diff_writes_nothing_and_shows_what_would_be_kept(here):
    (here / "robot.ava").write_bytes(CUT)
    result = salvage("--diff", "robot.ava")
    assert "+++ robot.ava (salvaged," in result.stdout and "kept: 8 vertices, 2 patches" in result.stdout
    assert sorted(os.listdir(here)) == ["robot.ava"]


def test_a_header_cut_writes_nothing(here):
    (here / "robot.ava").write_bytes(CUBE[:5])
    result = salvage("robot.ava")
    assert result.exit_code == 1 and "nothing" in result.stderr
    assert sorted(os.listdir(here)) == ["robot.ava"]


def test_a_file_fix_does_not_refuse_gets_the_ordinary_fixes_exactly(here):
    damaged = avalint.dumps(samples.cube())[:-4] + b"XXXX"  # AVA105: the end id differs
    (here / "a.ava").write_bytes(damaged)
    (here / "b.ava").write_bytes(damaged)
    plain = CliRunner().invoke(cli, ["fix", "--isolated", "a.ava"], catch_exceptions=False)
    salvaged = salvage("b.ava")
    assert (plain.exit_code, (here / "a.ava").read_bytes()) == (salvaged.exit_code, (here / "b.ava").read_bytes())
    assert (here / "b.ava").read_bytes() == CUBE and not (here / "b.salvaged.ava").exists()


def test_in_place_needs_salvage(here):
    (here / "robot.ava").write_bytes(CUT)
    result = CliRunner().invoke(cli, ["fix", "--in-place", "robot.ava"])
    assert result.exit_code == 2 and "--salvage" in result.output


def test_the_api_report_is_plain_data():
    result = avalint.fix(CUT, salvage=True)
    report = json.loads(json.dumps(result.salvage.to_dict()))
    assert report["outcome"] == "cut" and report["kept"]["patches"] == 2
    assert report["damage"][0]["code"] == "AVA104"
    assert avalint.loads(result.data).complete


def test_check_writes_nothing_and_exits_1_when_a_file_would_be_salvaged(here):
    (here / "robot.ava").write_bytes(BAD_COUNT)
    result = salvage("--check", "robot.ava")
    assert result.exit_code == 1 and "Would salvage robot.ava: restored" in result.stderr
    assert sorted(os.listdir(here)) == ["robot.ava"]


def test_bytes_that_fail_verification_are_never_written(here):
    # A bad version and a wrong end id: what salvage rebuilt gets the fix of AVA105, whose round fails here.
    damaged = CUBE[:5] + (7).to_bytes(4, "little") + CUBE[9:-4] + b"XXXX"
    (here / "robot.ava").write_bytes(damaged)
    rounds: list[str] = []

    def failing(done: FixRound) -> None:
        rounds.append(done.code)
        raise VerificationError(done.code, f"{done.name} failed this test's verification")

    said: list[Said] = []
    run = resolve(CommonOptions(isolated=True))
    fixing = fix_all(run, ("robot.ava",), FixFlags(salvage=True), said.append, verify=failing)
    assert rounds == ["AVA105"], "the salvaged file's round was verified by the verifier given"
    assert fixing.failed == 1 and fixing.salvaged == 0  # failed: the command exits 2
    assert any(s.kind is Kind.ERROR and "failed this test's verification" in s.text for s in said), said
    assert sorted(os.listdir(here)) == ["robot.ava"] and (here / "robot.ava").read_bytes() == damaged


def test_one_salvage_pass_reaches_the_fixed_point_of_the_safe_fixes(here):
    # A bad version and a wrong end id: salvage rewrites the version, the safe fix of AVA105 the end id.
    damaged = CUBE[:5] + (7).to_bytes(4, "little") + CUBE[9:-4] + b"XXXX"
    (here / "robot.ava").write_bytes(damaged)
    result = salvage("robot.ava")
    assert result.exit_code == 0, result.output
    assert (here / "robot.salvaged.ava").read_bytes() == CUBE
    assert "AVA105" in result.stderr and "remaining" not in result.stderr
    assert avalint.check(CUBE) == []
    fixed = avalint.fix(damaged, salvage=True)
    assert fixed.data == CUBE and [a.code for a in fixed.applied] == ["AVA105"] and fixed.remaining == ()


def test_nothing_is_reported_as_written_that_was_not(here):
    (here / "robot.ava").write_bytes(CUT)
    first = salvage("robot.ava")
    size = len((here / "robot.salvaged.ava").read_bytes())
    assert f"robot.salvaged.ava ({size} bytes written)" in first.stderr
    second = salvage("robot.ava")
    assert second.exit_code == 2 and "already exists; not overwritten" in second.stderr
    assert "bytes written" not in second.stderr and "1 damaged file salvaged" not in second.stderr


def rigged_tie() -> tuple[bytes, int]:
    """The tied rig of test_counts (a root vertex count read as 7 or 8, one finding each), count -1."""
    model = tied_bones()
    offset = Layout.of(model).bone_count_fields[0]
    return with_i32(avalint.dumps(model), offset, -1), offset


def test_the_working_candidates_and_their_findings_are_in_the_text_and_json_reports(here):
    (here / "rig.ava").write_bytes(rigged_tie()[0])
    text = salvage("rig.ava")
    assert text.exit_code == 1
    assert "rig.ava: working candidates: 7 (1 finding), 8 (1 finding)" in text.stderr
    assert "the fewest findings (1) are shared by 7, 8: ambiguous" in text.stderr
    (here / "rig.salvaged.ava").unlink()
    document = json.loads(salvage("--output-format", "json", "rig.ava").stdout)
    entry = document["files"][0]
    assert entry["written"] is True and entry["salvage"]["outcome"] == "cut"
    assert entry["salvage"]["search"]["candidates"] == [
        {"value": 7, "findings": 1, "at_least": False}, {"value": 8, "findings": 1, "at_least": False}]


def test_the_api_result_carries_the_working_candidates():
    result = avalint.fix(rigged_tie()[0], salvage=True)
    assert [(c.value, c.findings) for c in result.salvage.candidates] == [(7, 1), (8, 1)]
    assert result.to_dict()["salvage"]["search"]["candidates"][1] == {"value": 8, "findings": 1, "at_least": False}


def test_diff_shows_the_fixes_after_salvage(here):
    (here / "robot.ava").write_bytes(CUBE[:5] + (7).to_bytes(4, "little") + CUBE[9:-4] + b"XXXX")
    result = salvage("--diff", "robot.ava")
    assert "rewritten: /header/version: 7 -> 1" in result.stdout and "then fixed: 1 finding (AVA105" in result.stdout
    assert sorted(os.listdir(here)) == ["robot.ava"]
