"""``avalint check --watch``: a real process that checks again when a file changes, and stops on Ctrl-C."""

from __future__ import annotations

import os
import queue
import signal
import subprocess
import sys
import threading
import time

import pytest
from cli_helpers import ENVIRONMENT, clean_bytes, end_id_bytes, write

pytest.importorskip("watchfiles")  # the optional extra avalint[watch]; the test extra installs it

TIMEOUT = 60  # seconds: a hang guard, far above what a change takes to be seen


def _lines(stream, into: queue.Queue) -> None:
    for line in iter(stream.readline, ""):
        into.put(line)
    into.put(None)


def _wait_for(lines: queue.Queue, text: str, seen: list[str]) -> None:
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline:
        try:
            line = lines.get(timeout=1)
        except queue.Empty:
            continue
        if line is None:
            break
        seen.append(line)
        if text in line:
            return
    raise AssertionError(f"{text!r} never came; got {''.join(seen)!r}")


def test_watch_checks_again_on_a_change_and_stops_on_ctrl_c(tmp_path):
    write(tmp_path / "models" / "a.ava", clean_bytes())
    environment = {k: v for k, v in os.environ.items() if k not in ENVIRONMENT}
    process = subprocess.Popen(
        [sys.executable, "-m", "avalint", "check", "--watch", "--isolated", "--no-cache", "--select",
         "AVA100,AVA105", "--output-format", "concise", "models"],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=environment,
    )
    out: queue.Queue = queue.Queue()
    err: queue.Queue = queue.Queue()
    for stream, into in ((process.stdout, out), (process.stderr, err)):
        threading.Thread(target=_lines, args=(stream, into), daemon=True).start()
    seen_out: list[str] = []
    seen_err: list[str] = []
    try:
        _wait_for(out, "All checks passed", seen_out)
        _wait_for(err, "watching for changes", seen_err)
        time.sleep(0.5)  # let the watcher settle before the change it must see
        write(tmp_path / "models" / "a.ava", end_id_bytes())
        _wait_for(out, "models/a.ava:0x421: AVA105", seen_out)
        _wait_for(err, "watching for changes", seen_err)
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=TIMEOUT) == 1  # the status of the last run
    finally:
        if process.poll() is None:
            process.kill()
            process.wait()
    _wait_for(err, "stopped watching", seen_err)
    assert "Traceback" not in "".join(seen_err)
