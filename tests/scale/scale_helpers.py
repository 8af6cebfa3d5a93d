"""Helpers of the scale tests: a real process, the files a report names."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from typing import Any

from avalint.cli.common import CommonOptions, resolve
from avalint.workspace.pipeline import check_sources
from tests.cli.cli_helpers import ENVIRONMENT


def files_of(stdout: str) -> list[str]:
    """The files of a json-lines report, in order, each once."""
    seen: list[str] = []
    for line in stdout.splitlines():
        name = json.loads(line)["file"]
        if name not in seen:
            seen.append(name)
    return seen


def first_event(events: list[tuple[str, str]], kind: str) -> int:
    """The position of the first ``(kind, name)`` in ``events``."""
    return min(index for index, (seen, _) in enumerate(events) if seen == kind)


def last_event(events: list[tuple[str, str]], kind: str) -> int:
    """The position of the last ``(kind, name)`` in ``events``."""
    return max(index for index, (seen, _) in enumerate(events) if seen == kind)


def checked_in_workers(paths: list[str], events: list[tuple[str, str]], jobs: int = 2) -> list:
    """The reports of ``check -j JOBS --isolated --select AVA100,AVA105 PATHS``, checked as the command checks
    them (its run's sources, as they come, through ``check_sources``); each batch a worker is given appends
    ``("give", its first file)`` to ``events``."""
    run = resolve(CommonOptions(select=("AVA100", "AVA105"), isolated=True, jobs=jobs))
    return check_sources(run, run.iter_sources(paths), jobs=jobs,
                         on_batch=lambda sources: events.append(("give", sources[0].display)))


def hanging_environment(scratch) -> dict[str, str]:
    """The environment of a run whose fault hook's "hang" FIFOs are made under ``scratch`` (``hung``)."""
    return {**os.environ, "TMPDIR": str(scratch)}


def hung(scratch, timeout: float = 60) -> bool:
    """Wait (at most ``timeout`` seconds) until a file of the run blocks in its fault hook's FIFO."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if any(scratch.glob("*/never-written")):
            return True
        time.sleep(0.05)
    return False


def run_avalint(*args, cwd, input: bytes | None = None, env: dict | None = None, timeout: float = 300):
    """``python -m avalint ARGS`` as a real process."""
    environment = {k: v for k, v in os.environ.items() if k not in ENVIRONMENT}
    environment.update(env or {})
    return subprocess.run(
        [sys.executable, "-m", "avalint", *map(str, args)],
        cwd=cwd, input=input, capture_output=True, env=environment, timeout=timeout,
    )


@contextmanager
def session(args: list[str], **options: Any) -> Iterator[subprocess.Popen]:
    """A command in a session of its own; whatever the test's outcome, nothing of it outlives the test
    (a run left hanging on a failed assertion would keep its cluster and a CPU busy)."""
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
                               **options)
    try:
        yield process
    finally:
        if process.poll() is None:
            with suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGKILL)
            with suppress(subprocess.TimeoutExpired):  # a process that left the session may hold a pipe
                process.communicate(timeout=30)
