"""Ctrl-C during ``check -j 2``: exit 130 at once, no traceback, no worker left behind,
whether SIGINT reaches the process alone or its whole process group (as a terminal sends it)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

import avalint
from avalint.format import samples
from tests.security.safety_helpers import ENVIRONMENT

FILES = 1500  # a few seconds of work: the run is still going when it is interrupted
GUARD = 20  # seconds: ten times what an interrupted run may take
ATTEMPTS = 4


def children(pid: int) -> set[int]:
    """The live processes whose parent is ``pid``."""
    found = set()
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            state = _stat(int(entry))
            if state is not None and state[1] == pid and state[0] != "Z":
                found.add(int(entry))
    return found


def _stat(pid: int) -> tuple[str, int] | None:
    try:
        with open(f"/proc/{pid}/stat") as handle:
            fields = handle.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return fields[0], int(fields[1])


def alive(pid: int) -> bool:
    state = _stat(pid)
    return state is not None and state[0] != "Z"


def wait_until(condition, timeout: float) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.02)
    return condition()


@pytest.fixture(scope="module")
def workload(tmp_path_factory):
    folder = tmp_path_factory.mktemp("many")
    data = avalint.dumps(samples.grid(12, 12))
    for index in range(FILES):
        (folder / f"m{index:04d}.ava").write_bytes(data)
    return folder


@pytest.mark.slow
@pytest.mark.skipif(not os.path.isdir("/proc"), reason="finds the workers through /proc")
@pytest.mark.parametrize("target", ["process", "group"])
def test_ctrl_c_during_a_parallel_check(workload, target):
    for _ in range(ATTEMPTS):  # the failures were races: one in two runs or so
        interrupt_once(workload, target)


def interrupt_once(workload, target: str) -> None:
    environment = {k: v for k, v in os.environ.items() if k not in ENVIRONMENT}
    run = subprocess.Popen(
        [sys.executable, "-m", "avalint", "check", "--isolated", "--no-cache", "-j", "2", "."],
        cwd=workload, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=environment, start_new_session=True,
    )
    try:
        assert wait_until(lambda: len(children(run.pid)) >= 2 or run.poll() is not None, GUARD)
        workers = children(run.pid)
        assert run.poll() is None and len(workers) >= 2, "the run ended before it could be interrupted"
        if target == "group":
            os.killpg(run.pid, signal.SIGINT)
        else:
            os.kill(run.pid, signal.SIGINT)
        _, stderr = run.communicate(timeout=GUARD)
    finally:
        if run.poll() is None:
            os.killpg(run.pid, signal.SIGKILL)
            run.wait()
    assert run.returncode == 130, stderr
    assert b"Traceback" not in stderr and b"KeyboardInterrupt" not in stderr, stderr
    assert b"interrupted" in stderr
    assert wait_until(lambda: not any(alive(pid) for pid in workers), GUARD), "a worker outlived the run"
