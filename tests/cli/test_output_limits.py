"""What a run holds of its findings and what it says of the rest: --max-findings, the counts of the
findings a format does not list, JUnit's times, reviewdog's rdjson, and file names that are not UTF-8."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import avalint as api
from avalint.analysis.engine import Keep, Settings, capped, check_bytes
from avalint.format.model import Model
from avalint.reporting.reporters import FORMATS, PIECE, FileReport, Report, pieces, render, spelled
from tests.cli.cli_helpers import avalint, end_id_bytes, write

UNUSED = ["--isolated", "--no-cache", "--select", "AVA205"]


def crowd(count: int) -> bytes:
    """``count`` vertices at one position and no patch: ``count`` AVA205 and ``count - 1`` AVA206 findings."""
    return api.dumps(Model(vertices=np.zeros((count, 3), np.float32)))


@pytest.fixture
def many(project):
    write(project / "many.ava", crowd(30))
    return project


def test_max_findings_lists_n_per_file_and_counts_the_rest(many, invoke):
    listed = invoke("check", *UNUSED, "--max-findings", "4", "--output-format", "json", "many.ava")
    assert listed.exit_code == 0, listed.stderr  # AVA205 is a warning
    assert [d["pointer"] for d in json.loads(listed.stdout)] == [f"/vertices/{i}" for i in range(4)]
    assert "26 findings counted but not listed (--max-findings 4 per file)" in listed.stderr

    text = invoke("check", *UNUSED, "--max-findings", "4", "many.ava").stdout
    assert text.count("AVA205 unused-vertex  at") == 4
    assert "… and 26 more AVA205 unused-vertex in this file" in text
    assert "Found 30 findings (30 warnings) in 1 of 1 file." in text  # counted whole
    assert "the report is truncated" in text


def test_a_truncated_report_says_so_in_sarif_report_and_junit(many, invoke):
    args = ("check", *UNUSED, "--max-findings", "3", "--output-format")
    sarif = json.loads(invoke(*args, "sarif", "many.ava").stdout)["runs"][0]
    assert len(sarif["results"]) == 3
    properties = sarif["properties"]
    assert (properties["truncated"], properties["findingsOmitted"], properties["maxFindings"]) == (True, 27, 3)
    document = json.loads(invoke(*args, "report", "many.ava").stdout)
    assert document["summary"]["truncated"] is True and document["summary"]["omitted"] == 27
    (file,) = document["files"]
    assert len(file["diagnostics"]) == 3 and file["omitted"] == 27 and file["counts"]["warning"] == 30
    import jsonschema

    from avalint.reporting.reporters.report import schema

    jsonschema.validate(document, schema())
    junit = invoke(*args, "junit", "many.ava").stdout
    assert '<property name="truncated" value="true"/>' in junit and '<property name="omitted" value="27"/>' in junit


def test_without_a_cap_nothing_is_truncated(many, invoke):
    sarif = json.loads(invoke("check", *UNUSED, "--output-format", "sarif", "many.ava").stdout)["runs"][0]
    assert len(sarif["results"]) == 30 and "truncated" not in sarif.get("properties", {})


def test_a_cached_result_is_capped_as_a_fresh_one(many, invoke):
    args = ["check", "--isolated", "--select", "AVA205", "--output-format", "json", "many.ava"]
    assert len(json.loads(invoke(*args).stdout)) == 30  # fills the cache with every finding
    capped_run = invoke(*args, "--max-findings", "2")
    assert len(json.loads(capped_run.stdout)) == 2 and "28 findings counted" in capped_run.stderr
    assert len(json.loads(invoke(*args).stdout)) == 30  # a capped run stored nothing partial


def test_the_engine_holds_what_keep_says_and_counts_the_rest():
    data = crowd(50)
    every = check_bytes(data)
    kept = check_bytes(data, _with(Keep(per_code=5)))
    first_of_each = [d for d in every if d.code == "AVA205"][:5] + [d for d in every if d.code == "AVA206"][:5]
    assert list(kept) == sorted(first_of_each, key=lambda d: d.sort_key())
    assert {(t.code, t.count) for t in kept.omitted} == {("AVA205", 45), ("AVA206", 44)}
    first = check_bytes(data, _with(Keep(per_file=7)))
    assert list(first) == every[:7]
    assert sum(t.count for t in first.omitted) == len(every) - 7
    assert list(capped(every, Keep(per_file=7))) == every[:7]  # a whole result capped afterwards: the same
    assert capped(every, Keep(per_file=7)).omitted == first.omitted
    nothing = check_bytes(data, _with(Keep(per_code=0)))  # -qq, --statistics: only counts
    assert list(nothing) == [] and sum(t.count for t in nothing.omitted) == len(every)


def _with(keep: Keep) -> Settings:
    from dataclasses import replace

    return replace(Settings.default(), keep=keep)


def test_statistics_and_the_summary_count_what_is_not_held(many, invoke):
    rows = json.loads(invoke("check", *UNUSED, "--statistics", "--output-format", "json", "many.ava").stdout)
    assert [(row["code"], row["count"], row["fixable"]) for row in rows] == [("AVA205", 30, 0)]
    quiet = invoke("check", "--isolated", "--no-cache", "-qq", "--select", "AVA105", "bad.ava")
    assert quiet.stdout == ""


def test_exit_status_counts_findings_left_out(project, invoke):
    write(project / "bad.ava", end_id_bytes())  # one error (AVA105)
    write(project / "many.ava", crowd(5))
    args = ("check", "--isolated", "--no-cache", "--select", "AVA105,AVA205", "--max-findings", "1", "bad.ava")
    assert invoke(*args).exit_code == 1
    assert invoke(*args, "-qq").exit_code == 1  # held or only counted, the error fails the run


def test_junit_gives_each_case_and_suite_a_time(many, invoke):
    junit = invoke("check", *UNUSED, "--output-format", "junit", "many.ava").stdout
    cases = re.findall(r'<testcase [^>]*time="([0-9]+\.[0-9]{3})"', junit)
    assert len(cases) == 30
    suite = re.search(r'<testsuite name="avalint" [^>]*time="([0-9]+\.[0-9]{3})"', junit)
    assert suite is not None and float(suite.group(1)) >= 0
    from xml.etree import ElementTree

    ElementTree.fromstring(junit)


def _reviewdog() -> str:
    """The reviewdog binary: on PATH, else where ``go install`` puts it (``.ci/run`` installs it)."""
    found = shutil.which("reviewdog")
    if found:
        return found
    gopath = subprocess.run(["go", "env", "GOPATH"], capture_output=True, text=True, check=True).stdout.strip()
    candidate = Path(gopath) / "bin" / "reviewdog"
    assert candidate.is_file(), (
        "reviewdog is missing: go install github.com/reviewdog/reviewdog/cmd/reviewdog@v0.20.3"
    )
    return str(candidate)


def test_reviewdog_reads_rdjson(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "good.ava", crowd(1)[:0] or api.dumps(Model(vertices=np.zeros((0, 3), np.float32))))
    out = invoke("check", "--isolated", "--no-cache", "--select", "AVA105", "--output-format", "rdjson", ".")
    document = json.loads(out.stdout)
    assert [d["code"]["value"] for d in document["diagnostics"]] == ["AVA105"]
    reviewed = subprocess.run(
        [_reviewdog(), "-f=rdjson", "-reporter=local", "-filter-mode=nofilter", "-fail-level=error"],
        input=out.stdout, capture_output=True, text=True, cwd=project, timeout=120,
    )
    assert reviewed.returncode == 1, reviewed.stderr  # one error found
    assert 'path:"bad.ava"' in reviewed.stdout and "AVA105" in reviewed.stdout and "end-id-mismatch" in reviewed.stdout
    clean = invoke("check", "--isolated", "--no-cache", "--select", "AVA105", "--output-format", "rdjson", "good.ava")
    assert json.loads(clean.stdout)["diagnostics"] == []
    passed = subprocess.run([_reviewdog(), "-f=rdjson", "-reporter=local", "-filter-mode=nofilter",
                             "-fail-level=error"], input=clean.stdout, capture_output=True, text=True, cwd=project,
                            timeout=120)
    assert passed.returncode == 0, passed.stderr


NAME = os.fsdecode(b"bad\xff.ava")


def test_a_name_that_is_not_utf8_is_spelled_once_with_its_bytes_in_every_json_format():
    from avalint.core.diagnostics import Diagnostic, Severity

    d = Diagnostic(NAME, "AVA105", "end-id-mismatch", Severity.ERROR, "m", 1, 4, "/end_id", None)
    file = FileReport(NAME, NAME, 10, [d])
    from avalint.cli.check import rule_infos

    report = Report(files=[file], rules=rule_infos(), version="0")
    assert spelled(NAME) == {"file": "bad\\xff.ava", "path_bytes": b"bad\xff.ava".hex()}
    assert spelled("plain.ava") == {"file": "plain.ava"}
    outputs = {name: render(name, report) for name in ("json", "json-lines", "gitlab", "report", "rdjson")}
    for name, text in outputs.items():
        text.encode("utf-8")  # no lone surrogate anywhere: a valid UTF-8 document
        assert "\\ud" not in text, name  # json.dumps's spelling of one
    objects = [json.loads(outputs["json"])[0], json.loads(outputs["json-lines"])]
    gitlab = json.loads(outputs["gitlab"])[0]["location"]
    document = json.loads(outputs["report"])["files"][0]
    for entry in [*objects, document["diagnostics"][0]]:
        assert entry["file"] == "bad\\xff.ava" and bytes.fromhex(entry["path_bytes"]) == b"bad\xff.ava"
    assert gitlab["path"] == document["path"] == "bad\\xff.ava"
    assert bytes.fromhex(gitlab["path_bytes"]) == bytes.fromhex(document["path_bytes"]) == b"bad\xff.ava"


def test_every_format_is_declared_once_with_its_properties():
    from avalint.reporting import reporters

    assert reporters.MACHINE_FORMATS == {name for name, entry in FORMATS.items() if entry.machine}
    assert set(reporters.STATISTICS_FORMATS) == {"text", "concise", "json", "json-lines"}
    assert reporters.PROVENANCE_FORMATS == {"sarif", "report"}
    for entry in FORMATS.values():  # every declared format renders
        import importlib

        assert callable(getattr(importlib.import_module(entry.module), entry.function))


@pytest.mark.slow
def test_a_million_coincident_vertices_cost_little_with_q(tmp_path):
    """Issue figures: 2 000 000 findings took 45-59 s and 2.3 GB with -q; bounds here are generous guards
    (the benchmark row measures it)."""
    write(tmp_path / "crowd.ava", crowd(1_000_000))
    script = (
        "import re, runpy, sys\n"
        "sys.argv = ['avalint', 'check', '-q', '--isolated', '--no-cache', 'crowd.ava']\n"
        "try:\n    runpy.run_module('avalint', run_name='__main__')\n"
        "except SystemExit as exit:\n"
        # VmHWM: this process's own peak (ru_maxrss would carry the parent's over across exec)
        "    status = open('/proc/self/status').read()\n"
        "    print('peak', re.search(r'VmHWM:\\s+(\\d+)', status).group(1), file=sys.stderr)\n"
        "    raise\n"
    )
    done = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "… and 999980 more AVA205" in done.stdout
    peak_kb = int(done.stderr.split("peak")[-1].split()[0])
    assert peak_kb < 600 * 1024, peak_kb


@pytest.mark.parametrize("output_format", ["json", "json-lines", "gitlab", "report", "sarif", "rdjson"])
def test_a_named_non_utf8_file_and_a_missing_one_leave_no_lone_surrogate(project, output_format):
    bad = os.fsdecode(b"bad\xff.ava")
    try:
        (project / bad).write_bytes(end_id_bytes())
    except (OSError, UnicodeError):
        pytest.fail("this file system does not take non-UTF-8 names")
    done = avalint("check", "--isolated", "--no-cache", "--select", "AVA100,AVA105", "--output-format",
                   output_format, bad, os.fsdecode(b"gone\xfe.ava"), cwd=project)
    assert done.returncode == 1, done.stderr
    text = done.stdout.decode("utf-8")  # strictly UTF-8
    assert "\\ud" not in text  # no JSON-escaped lone surrogate either
    assert "\\\\xff" in text  # the name as the text formats spell it
    if output_format in ("json", "json-lines", "gitlab", "report"):
        assert b"bad\xff.ava".hex() in text  # and its bytes, recoverable


def test_max_findings_holds_with_a_baseline_too(many, invoke):
    write(Path("old.ava"), end_id_bytes())
    written = invoke("check", "--isolated", "--no-cache", "--select", "AVA105", "--write-baseline", "old.ava")
    assert written.exit_code == 0
    args = ("check", *UNUSED[:-1], "AVA105,AVA205", "--max-findings", "4", "--output-format", "json", ".")
    result = invoke(*args)
    listed = json.loads(result.stdout)
    assert [d["file"] for d in listed] == ["many.ava"] * 4  # old.ava's finding is accepted
    assert "26 findings counted but not listed" in result.stderr


@pytest.mark.parametrize("name", ["concise", "json", "json-lines"])
def test_a_streamed_format_is_handed_over_in_pieces_never_whole(name):
    """concise, json and json-lines are made a finding at a time (``fix`` prints what remains in
    concise): a report of 20 000 findings comes in pieces of about ``PIECE`` characters, and they join
    into what ``render`` writes."""
    found = check_bytes(crowd(10_000))
    report = Report(files=[FileReport("many.ava", "many.ava", 0, found)], rules={}, version="0", quiet=1)
    parts = list(pieces(name, report))
    assert FORMATS[name].streamed is not None
    assert len(parts) > 10 and max(len(part) for part in parts) < 2 * PIECE
    assert "".join(parts) == render(name, report)
