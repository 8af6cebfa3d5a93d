"""``avalint check --watch``: a real process that checks again when a file changes, and stops on Ctrl-C."""

from __future__ import annotations

import os
import pty
import queue
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable

import pytest
import watchfiles  # noqa: F401 - the optional extra avalint[watch], in the test extra: missing, these tests fail

from tests.cli.cli_helpers import ENVIRONMENT, clean_bytes, end_id_bytes, write

TIMEOUT = 60  # seconds: a hang guard, far above what a change takes to be seen
POKE = 1  # seconds: a change not seen in this long is made again (the watcher may not have started yet)
CLEAR = "\x1b[2J"


def _lines(stream, into: queue.Queue) -> None:
    try:
        for line in iter(stream.readline, ""):
            into.put(line)
    except OSError:  # a terminal's reading end once the process has closed the other
        pass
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


def _changed_until(lines: queue.Queue, text: str, seen: list[str], change: Callable[[], None]) -> None:
    """Make ``change`` until ``text`` comes: the watcher starts watching just after it says it does, so
    a change made at once may come before it; each is made again after ``POKE`` seconds unseen."""
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline:
        change()
        poke = time.monotonic() + POKE
        while time.monotonic() < poke:
            try:
                line = lines.get(timeout=POKE)
            except queue.Empty:
                break
            if line is None:
                raise AssertionError(f"the watch ended before {text!r}; got {''.join(seen)!r}")
            seen.append(line)
            if text in line:
                return
    raise AssertionError(f"{text!r} never came; got {''.join(seen)!r}")


class Watching:
    """``avalint check --watch ARGS`` running in ``cwd``, its two streams read line by line (standard
    output a terminal with ``terminal``)."""

    def __init__(self, cwd, *args: str, terminal: bool = False) -> None:
        environment = {k: v for k, v in os.environ.items() if k not in ENVIRONMENT}
        main, side = pty.openpty() if terminal else (None, None)
        self.process = subprocess.Popen(
            [sys.executable, "-m", "avalint", "check", "--watch", *args],
            cwd=cwd, stdout=side if terminal else subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env=environment,
        )
        if side is not None:
            os.close(side)
        stdout = self.process.stdout if main is None else open(main, encoding="utf-8", errors="replace")  # noqa: SIM115
        self.out: queue.Queue = queue.Queue()
        self.err: queue.Queue = queue.Queue()
        for stream, into in ((stdout, self.out), (self.process.stderr, self.err)):
            threading.Thread(target=_lines, args=(stream, into), daemon=True).start()
        self.seen_out: list[str] = []
        self.seen_err: list[str] = []

    def stdout(self, text: str) -> None:
        _wait_for(self.out, text, self.seen_out)

    def changed_until(self, text: str, change: Callable[[], None]) -> None:
        """Make ``change`` (again, if need be) until standard output says ``text``."""
        _changed_until(self.out, text, self.seen_out, change)

    def stderr(self, text: str) -> None:
        _wait_for(self.err, text, self.seen_err)

    def interrupt(self) -> int:
        self.process.send_signal(signal.SIGINT)
        return self.process.wait(timeout=TIMEOUT)

    def __enter__(self) -> Watching:
        return self

    def __exit__(self, *exc: object) -> None:
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()


@pytest.mark.slow
def test_watch_checks_again_on_a_change_and_stops_on_ctrl_c(tmp_path):
    write(tmp_path / "models" / "a.ava", clean_bytes())
    args = ("--isolated", "--no-cache", "--select", "AVA100,AVA105", "--output-format", "concise", "models")
    with Watching(tmp_path, *args) as watching:
        watching.stdout("All checks passed")
        watching.stderr("watching for changes")
        change = lambda: write(tmp_path / "models" / "a.ava", end_id_bytes())  # noqa: E731
        watching.changed_until("models/a.ava:0x421: AVA105", change)
        watching.stderr("watching for changes")
        assert watching.interrupt() == 1  # the status of the last run
    watching.stderr("stopped watching")
    assert "Traceback" not in "".join(watching.seen_err)


def test_watch_sees_the_configuration_of_a_named_path_outside_it(tmp_path):
    """`check --watch proj/models` from outside proj uses, and so watches, proj/pyproject.toml."""
    write(tmp_path / "proj" / "models" / "a.ava", end_id_bytes())
    write(tmp_path / "proj" / "pyproject.toml", b'[tool.avalint]\nselect = ["AVA100"]\n')
    with Watching(tmp_path, "--no-cache", "--output-format", "concise", "proj/models") as watching:
        watching.stdout("All checks passed")
        watching.stderr("watching for changes")
        watching.changed_until(
            "proj/models/a.ava:0x421: AVA105",
            lambda: write(tmp_path / "proj" / "pyproject.toml", b'[tool.avalint]\nselect = ["AVA105"]\n'),
        )
        watching.stderr("watching for changes")  # that run is over: its status is the one returned
        assert watching.interrupt() == 1


def test_a_broken_nested_configuration_met_in_a_watched_run_is_reported_and_the_watch_goes_on(tmp_path):
    """A nested configuration is read once a file below it is met: its error ends that run alone."""
    write(tmp_path / "models" / "game" / "a.ava", end_id_bytes())
    write(tmp_path / "avalint.toml", b'select = ["AVA105"]\n')
    write(tmp_path / "models" / "game" / "avalint.toml", b'select = ["AVA9999"]\n')
    with Watching(tmp_path, "--no-cache", "--output-format", "concise", "models") as watching:
        watching.stderr("avalint: error: ")
        watching.stderr("watching for changes")
        watching.changed_until(
            "models/game/a.ava:0x421: AVA105",
            lambda: write(tmp_path / "models" / "game" / "avalint.toml", b'select = ["AVA105"]\n'),
        )
        watching.stderr("watching for changes")
        assert watching.interrupt() == 1
    assert "game/avalint.toml" in "".join(watching.seen_err)
    assert "Traceback" not in "".join(watching.seen_err)


@pytest.mark.slow
def test_watch_sees_an_extended_configuration_of_any_name(tmp_path):
    """A configuration that extends ``shared/team.toml`` is checked again when that file changes."""
    write(tmp_path / "proj" / "models" / "a.ava", end_id_bytes())
    write(tmp_path / "shared" / "team.toml", b'select = ["AVA100"]\n')
    write(tmp_path / "proj" / "avalint.toml", b'extend = "../shared/team.toml"\n')
    with Watching(tmp_path / "proj", "--no-cache", "--output-format", "concise", "models") as watching:
        watching.stdout("All checks passed")
        watching.stderr("watching for changes")
        watching.changed_until(
            "models/a.ava:0x421: AVA105", lambda: write(tmp_path / "shared" / "team.toml", b'select = ["AVA105"]\n')
        )
        watching.stderr("watching for changes")
        assert watching.interrupt() == 1


@pytest.mark.parametrize("keep", [False, True], ids=["clears", "no-clear"])
def test_watch_clears_a_terminal_between_runs_unless_no_clear(tmp_path, keep):
    write(tmp_path / "models" / "a.ava", clean_bytes())
    args = ("--isolated", "--no-cache", "--select", "AVA100,AVA105", "--output-format", "concise", "models")
    with Watching(tmp_path, *args, *(["--no-clear"] if keep else []), terminal=True) as watching:
        watching.stdout("All checks passed")
        watching.stderr("watching for changes")
        watching.changed_until("AVA105", lambda: write(tmp_path / "models" / "a.ava", end_id_bytes()))
        watching.stderr("watching for changes")
        assert watching.interrupt() == 1
    cleared = "".join(watching.seen_out).count(CLEAR)
    # Before the first run and before each run again (a change made twice may be seen twice).
    assert (cleared == 0) if keep else (cleared >= 2), watching.seen_out
