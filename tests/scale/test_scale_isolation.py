"""One bad file never stops a batch: internal errors, --timeout, --max-memory, crashes, recycling, Ctrl-C.

Faults come from the test hook ``AVALINT_TEST_FAULT`` ("hang:NAME" blocks in a read of a FIFO
nobody writes, so the worker really must be killed; "crash:NAME", "error:NAME", "memory:NAME").
"""

from __future__ import annotations

import json
import os
import signal
import sys
import tempfile
from pathlib import Path

import pytest

from avalint.workspace import isolation
from tests.cli.cli_helpers import ONLY, end_id_bytes, write
from tests.scale.scale_helpers import files_of, hanging_environment, hung, run_avalint, session

JSONL = [*ONLY, "--output-format", "json-lines"]


def models(project, count: int) -> list[str]:
    names = [f"m{index:02d}.ava" for index in range(count)]
    for name in names:
        write(project / name, end_id_bytes())
    return names


def fault(kind: str, name: str) -> dict:
    return {isolation.FAULT_HOOK: f"{kind}:{name}"}


@pytest.mark.slow
@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_file_that_hangs_is_abandoned_and_the_rest_of_its_batch_checked(project, jobs):
    names = models(project, 40)  # batches of several files: the hung file's batch mates must be checked
    result = run_avalint("check", *JSONL, "-j", jobs, "--timeout", "2", ".", cwd=project,
                         env=fault("hang", "m05.ava"), timeout=120)
    assert result.returncode == 2
    assert files_of(result.stdout.decode()) == [name for name in names if name != "m05.ava"]
    assert result.stderr.decode().splitlines() == [
        "avalint: error: m05.ava: not checked (timeout): still running after 2 s"
    ]


@pytest.mark.slow
def test_the_summary_line_names_the_status(project):
    models(project, 3)
    result = run_avalint("check", *ONLY, "--output-format", "concise", "--timeout", "1", ".", cwd=project,
                         env=fault("hang", "m01.ava"), timeout=120)
    assert result.returncode == 2
    assert result.stdout.decode().splitlines()[-1].endswith(" 1 file could not be checked: timeout.")


@pytest.mark.slow
def test_timeout_from_the_configuration(project):
    models(project, 2)
    (project / "avalint.toml").write_text('select = ["AVA105"]\ntimeout = 1\n')
    result = run_avalint("check", "--output-format", "json-lines", ".", cwd=project,
                         env=fault("hang", "m00.ava"), timeout=120)
    assert result.returncode == 2
    assert files_of(result.stdout.decode()) == ["m01.ava"]
    assert "m00.ava: not checked (timeout)" in result.stderr.decode()


@pytest.mark.parametrize("value", ["0", "-1", '"soon"'])
def test_bad_timeout_in_the_configuration_is_exit_2(project, invoke, value):
    models(project, 1)
    (project / "avalint.toml").write_text(f"timeout = {value}\n")
    result = invoke("check", ".")
    assert result.exit_code == 2
    assert "timeout: must be a number of seconds above 0" in result.stderr


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_an_internal_error_in_one_file_is_reported_and_exit_zero_does_not_hide_it(project, jobs):
    names = models(project, 12)
    result = run_avalint("check", *JSONL, "--exit-zero", "-j", jobs, ".", cwd=project,
                         env=fault("error", "m03.ava"))
    assert result.returncode == 2
    assert files_of(result.stdout.decode()) == [name for name in names if name != "m03.ava"]
    assert result.stderr.decode().splitlines() == [
        "avalint: error: m03.ava: not checked (error): internal error: RuntimeError: test fault in m03.ava"
    ]


@pytest.mark.parametrize("limits", [["-j", "2", "--timeout", "60"], ["-j", "2"], ["-j", "1", "--timeout", "60"]])
def test_a_file_that_kills_its_worker_is_crashed_and_the_rest_checked(project, limits):
    names = models(project, 30)
    result = run_avalint("check", *JSONL, *limits, "--exit-zero", ".", cwd=project,
                         env=fault("crash", "m07.ava"), timeout=120)
    assert result.returncode == 2, result.stderr
    assert result.stdout, result.stderr
    assert files_of(result.stdout.decode()) == [name for name in names if name != "m07.ava"]
    assert "m07.ava: not checked (crashed)" in result.stderr.decode()


def test_max_memory_stops_a_file_that_allocates_without_bound(project):
    names = models(project, 6)
    result = run_avalint("check", *JSONL, "--max-memory", "300", ".", cwd=project,
                         env=fault("memory", "m02.ava"), timeout=120)
    assert result.returncode == 2
    assert files_of(result.stdout.decode()) == [name for name in names if name != "m02.ava"]
    assert "m02.ava: not checked (memory)" in result.stderr.decode()


@pytest.mark.slow
def test_sarif_carries_the_status_as_a_tool_execution_notification(project):
    models(project, 2)
    result = run_avalint("check", *ONLY, "--output-format", "sarif", "--timeout", "1", ".", cwd=project,
                         env=fault("hang", "m01.ava"), timeout=120)
    assert result.returncode == 2
    invocation = json.loads(result.stdout)["runs"][0]["invocations"][0]
    assert invocation["executionSuccessful"] is False
    [notification] = invocation["toolExecutionNotifications"]
    assert notification["descriptor"] == {"id": "timeout"}
    assert notification["locations"][0]["physicalLocation"]["artifactLocation"]["uri"] == "m01.ava"


def _worker_pid(task: int) -> int:
    return os.getpid()


@pytest.mark.parametrize("limits", [isolation.Limits(timeout=60), isolation.Limits()], ids=["timeout", "bulk"])
def test_workers_are_recycled_after_a_number_of_files(monkeypatch, limits):
    monkeypatch.setattr(isolation, "RECYCLE_FILES", 3)
    supervisor = isolation.Supervisor(_worker_pid, 1, limits)
    pids: dict[int, int] = {}  # task -> the process that ran it
    supervisor.run([[(number, (number,)) for number in range(first, first + 5)] for first in range(0, 20, 5)],
                   pids.__setitem__)
    assert sorted(pids) == list(range(20))
    # 20 tasks in batches of 5 for one worker: a fresh worker for each batch after the first.
    assert supervisor.started == 4
    assert [len({pids[number] for number in range(first, first + 5)}) for first in range(0, 20, 5)] == [1] * 4
    assert len(set(pids.values())) == 4


def _children(pid: int) -> set[int]:
    found: set[int] = set()
    for task in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{task}/children") as listing:
            found.update(int(child) for child in listing.read().split())
    return found


@pytest.mark.parametrize("limits", [["--timeout", "300"], []])
def test_ctrl_c_while_a_file_hangs_exits_130_without_traceback_or_orphans(project, limits):
    models(project, 8)
    scratch = Path(tempfile.mkdtemp(prefix="hang-"))
    environment = {**hanging_environment(scratch), **fault("hang", "m00.ava")}
    command = [sys.executable, "-m", "avalint", "check", *ONLY, "-j", "2", *limits, "."]
    with session(command, cwd=project, env=environment) as process:
        assert hung(scratch)  # m00.ava is being checked, and blocks
        workers = _children(process.pid)
        assert len(workers) >= 2
        os.killpg(process.pid, signal.SIGINT)
        _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130
    assert b"Traceback" not in stderr
    assert "interrupted" in stderr.decode()
    for pid in workers:
        assert not os.path.exists(f"/proc/{pid}") or open(f"/proc/{pid}/stat").read().split()[2] == "Z"


class _Named:
    def __init__(self, display: str) -> None:
        self.display = self.path = display


def _dies_on_f07(source):
    if source.display == "f07":
        os.kill(os.getpid(), signal.SIGKILL)
    return source.display


def test_reports_sent_just_before_a_worker_dies_are_kept():
    for _ in range(5):  # the report of f06 and f07's death reach the supervisor together, or not
        numbered = [(index, (_Named(f"f{index:02d}"),)) for index in range(12)]
        got: dict = {}
        supervisor = isolation.Supervisor(_dies_on_f07, 2, isolation.Limits(timeout=60))
        supervisor.run([numbered[start:start + 3] for start in range(0, 12, 3)], got.__setitem__)
        assert sorted(got) == list(range(12))
        assert got[7].status == "crashed"
        assert [got[index] for index in range(12) if index != 7] == [f"f{i:02d}" for i in range(12) if i != 7]


@pytest.mark.slow
def test_the_report_format_carries_the_status_and_validates(project):
    import jsonschema

    from avalint.reporting.reporters.report import schema

    models(project, 3)
    result = run_avalint("check", *ONLY, "--output-format", "report", "--timeout", "1", ".", cwd=project,
                         env=fault("hang", "m01.ava"), timeout=120)
    assert result.returncode == 2
    document = json.loads(result.stdout)
    jsonschema.validate(document, schema())
    statuses = {entry["path"]: entry["status"] for entry in document["files"]}
    assert statuses == {"m00.ava": "checked", "m01.ava": "timeout", "m02.ava": "checked"}
    assert document["summary"]["not_checked"] == 1
    assert document["summary"]["checked"] == 2


def _named(source, factor):
    return (source.display, factor)


def test_pickled_reports_come_as_the_bytes_of_a_whole_batch_and_a_crash_still_as_a_status(monkeypatch):
    """What a Dask worker hands on to the client without unpickling it: a bulk batch's reports as the
    child pickled them; a batch whose child dies is split as ever, the file that kills it a status."""
    from avalint.workspace.discovery import Source
    from avalint.workspace.isolation import FAULT_HOOK, Limits, Supervisor, unpickled

    monkeypatch.setenv(FAULT_HOOK, "crash:f2")
    batch = [(number, (Source(f"f{number}", f"f{number}"), number)) for number in range(4)]
    got: list = []
    Supervisor(_named, 1, Limits(), pickled=True).run([batch], lambda number, report: got.append((number, report)))
    reports: dict = {}
    for number, report in got:
        if number is None:
            assert isinstance(report, bytes)
            reports.update(unpickled(report))
        else:
            reports[number] = report
    assert sorted(reports) == [0, 1, 2, 3]
    assert [reports[number] for number in (0, 1, 3)] == [("f0", 0), ("f1", 1), ("f3", 3)]
    assert reports[2].status == "crashed"
    whole: list = []
    Supervisor(_named, 1, Limits(), pickled=True).run([batch[:2]], lambda number, report: whole.append(number))
    assert whole == [None]  # one message for the whole batch
