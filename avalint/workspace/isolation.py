"""One bad file never stops a batch: each file checked in isolation, in supervised workers.

``guarded`` checks one file and turns what escapes (an avalint bug, a
``MemoryError``) into a ``FileReport`` with a status instead of findings.
``Supervisor`` runs batches of files in worker processes it watches (``-j N``, and
any run with a limit): a file that runs past ``--timeout`` has its worker killed
and is reported with status ``timeout``; a worker that dies under a file
(``--max-memory`` caps each worker's address space) reports it ``crashed``. The worker is replaced and the
rest of its batch checked by the next one, never lost; workers are also
recycled after ``RECYCLE_FILES`` files so that a leak cannot grow without bound.
Without a timeout a worker sends its reports a batch at a time (``Supervisor.bulk``).

A status means "not checked": standard error names the file, every format says
so, and the run exits 2 (SPEC §4), ``--exit-zero`` or not.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import tempfile
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from itertools import islice
from multiprocessing.connection import wait

RECYCLE_FILES = 5000  # files a worker checks before a fresh one takes over (a fork costs about 50 small files)
STOP_WAIT = 1.0  # seconds a worker gets to end after SIGTERM before SIGKILL
# The test hook: "hang:NAME" blocks in a read of a FIFO nobody writes when NAME is checked,
# "crash:NAME" kills its worker, "error:NAME" raises, "memory:NAME" allocates without bound; several
# faults are separated by commas.
FAULT_HOOK = "AVALINT_TEST_FAULT"
STATUSES = ("error", "timeout", "memory", "crashed")


@dataclass(frozen=True)
class Limits:
    """Per file and per worker: seconds (``--timeout``) and MB (``--max-memory``); None is no limit."""

    timeout: float | None = None
    max_memory: int | None = None

    @property
    def supervised(self) -> bool:
        return self.timeout is not None or self.max_memory is not None


def not_checked(source, status: str, detail: str):
    """The report of a file that could not be checked: no findings, a status and why."""
    # Imported here for start-up time: only this path needs it.
    from avalint.reporting.reporters import FileReport

    return FileReport(source.display, source.path, None, [], status=status, status_detail=detail)


def last_line(error: BaseException) -> str:
    """The last line of the error's traceback: ``ValueError: what went wrong``."""
    return traceback.format_exception_only(error)[-1].strip()


def guarded(check: Callable, source, *arguments):
    """``check(source, *arguments)``, or a ``not_checked`` report if it raises."""
    try:
        _fault(source)
        return check(source, *arguments)
    except MemoryError:
        return not_checked(source, "memory", "ran out of memory")
    except Exception as error:  # noqa: BLE001 - one file's avalint bug is that file's status, not the run's end
        report = not_checked(source, "error", f"internal error: {last_line(error)}")
        report.status_traceback = "".join(traceback.format_exception(error))
        return report


def _fault(source) -> None:
    hook = os.environ.get(FAULT_HOOK)
    if not hook:
        return
    faults = {name: kind for kind, _, name in (fault.partition(":") for fault in hook.split(","))}
    kind = faults.get(source.display)
    if kind is None:
        return
    name = source.display
    if kind == "hang":
        fifo = os.path.join(tempfile.mkdtemp(), "never-written")
        os.mkfifo(fifo)
        with open(fifo, "rb") as blocked:  # open() itself blocks: no writer ever comes
            blocked.read()
    elif kind == "crash":
        os.kill(os.getpid(), signal.SIGKILL)
    elif kind == "error":
        raise RuntimeError(f"test fault in {name}")
    elif kind == "memory":
        hoard = []
        while True:
            hoard.append(bytearray(64 * 1024 * 1024))


def cap_memory(megabytes: int) -> None:
    """Let this process's address space grow by at most ``megabytes`` beyond what it maps now."""
    # Imported here for start-up time: only this path needs it.
    import resource

    mapped = _mapped_bytes()
    limit = mapped + megabytes * 1024 * 1024
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))


def _mapped_bytes() -> int:
    try:
        with open("/proc/self/statm") as statm:
            return int(statm.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


def _serve(connection, max_memory: int | None, check: Callable, bulk: bool = False) -> None:
    """A worker: batches of ``(number, arguments)`` in, one ``(number, report)`` out per file; with
    ``bulk``, one list of them per batch (one message where there were as many as files)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the supervisor's to handle
    _die_with_parent()
    if max_memory is not None:
        # Imported here for start-up time: only this path needs it.
        from avalint.core import heap

        heap.give_back()  # what one file leaves in the heap must not count against the next one's cap
        cap_memory(max_memory)
    while True:
        try:
            batch = connection.recv()
        except (EOFError, OSError):
            return
        if batch is None:
            return
        if bulk:
            connection.send([(number, guarded(check, *arguments)) for number, arguments in batch])
            continue
        for number, arguments in batch:
            connection.send((number, guarded(check, *arguments)))


@contextmanager
def deferred_interrupts() -> Iterator[None]:
    """Hold Ctrl-C back while a worker starts, then raise it: a worker forked meanwhile inherits a
    handler that only takes note, never a ``KeyboardInterrupt`` before it ignores the signal."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda number, frame: caught.append(number))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    if caught:
        raise KeyboardInterrupt


def _die_with_parent() -> None:
    """End this process as soon as the process that started it ends, however it ends: a worker hung in
    a system call never outlives its supervisor (which may be a Dask worker that was killed)."""
    parent = multiprocessing.parent_process()
    if parent is None or parent.sentinel is None:
        return

    def watch() -> None:
        wait([parent.sentinel])
        os._exit(1)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


class _Worker:
    def __init__(self, context, max_memory: int | None, check: Callable, bulk: bool = False,
                 pickled: bool = False) -> None:
        self.pickled = bulk and pickled  # a bulk batch's reports handed on as the worker pickled them
        self.connection, child = context.Pipe()
        self.process = context.Process(target=_serve, args=(child, max_memory, check, bulk), daemon=True)
        with deferred_interrupts():
            self.process.start()
        child.close()
        self.batch: deque = deque()  # (number, arguments) sent and not yet reported
        self.since = time.monotonic()  # when the file now running started
        self.files = 0

    def give(self, batch: list) -> None:
        self.batch = deque(batch)
        self.since = time.monotonic()
        self.connection.send(batch)

    def receive(self) -> list:
        """The reports ready, as ``(number, report)``, up to where the worker went away if it did."""
        received = []
        while self.batch and self.connection.poll():
            try:
                message = self.connection.recv_bytes() if self.pickled else self.connection.recv()
            except (EOFError, OSError):
                break
            if self.pickled:  # a bulk message holds the whole batch: one (None, bytes) for all of it
                count = len(self.batch)
                self.batch.clear()
                received.append((None, message))
                self.files += count
                self.since = time.monotonic()
                continue
            reports = message if isinstance(message, list) else [message]  # a bulk batch, or one file
            for _ in reports:
                self.batch.popleft()
            received.extend(reports)
            self.files += len(reports)
            self.since = time.monotonic()
        return received

    def stop(self, kill: bool = False) -> None:
        if not kill:
            try:
                self.connection.send(None)
            except OSError:
                kill = True
        if kill:
            self.process.terminate()
        self.process.join(STOP_WAIT)
        if self.process.is_alive():
            self.process.kill()
            self.process.join()
        self.connection.close()


class _Pending:
    """The batches still to hand out: those given back (the rest of a lost worker's batch) first, then
    the ones not yet taken from ``batches``; true while there is one."""

    def __init__(self, batches: Iterable[list]) -> None:
        self.back: deque[list] = deque()
        self.ahead = iter(batches)

    def __bool__(self) -> bool:
        if not self.back:
            self.back.extend(islice(self.ahead, 1))
        return bool(self.back)

    def popleft(self) -> list:
        return self.back.popleft()

    def appendleft(self, batch: list) -> None:
        self.back.appendleft(batch)

    def extendleft(self, batches: Iterable[list]) -> None:
        self.back.extendleft(batches)


def unpickled(reports: bytes) -> list:
    """The ``(number, report)`` of a batch whose reports came as bytes (``Supervisor(pickled=True)``)."""
    # Imported here for start-up time: only this path needs it.
    from multiprocessing.reduction import ForkingPickler

    return ForkingPickler.loads(reports)


class Supervisor:
    """Run ``check(*arguments)`` for numbered tasks in ``jobs`` watched workers."""

    def __init__(self, check: Callable, jobs: int, limits: Limits, start_method: str | None = None,
                 pickled: bool = False, on_batch: Callable[[list], None] | None = None) -> None:
        """With ``pickled``, a bulk batch's reports are reported as ``(None, the bytes of their list of
        (number, report))``, as the worker pickled them (``unpickled`` reads them): one that hands them
        on (a Dask worker) does not unpickle and pickle them again.

        ``on_batch(batch)`` is called with each batch (its ``(number, arguments)``) as a worker is given
        it, the rest of a lost worker's batch given again included: one that watches a run sees when
        its checking starts and what each worker was given."""
        self.pickled = pickled
        self.on_batch = on_batch
        self.check = check
        self.jobs = jobs
        self.limits = limits
        self.context = multiprocessing.get_context(start_method)
        self.workers: list[_Worker] = []
        self.started = 0  # worker processes started so far: every replaced or recycled one counts anew

    def run(self, batches: Iterable[list], on_report: Callable[[int, object], None], keep: bool = False) -> None:
        """Every task of ``batches`` reported once through ``on_report(number, report)``; with ``keep``
        the workers stay for the next ``run`` (``close`` ends them). ``batches`` may be a generator: each
        is taken when a worker is free for it, so checking starts before the last batch is made."""
        pending = _Pending(batches)
        try:
            while pending or any(worker.batch for worker in self.workers):
                self._hand_out(pending)
                self._collect(pending, on_report)
        except BaseException:
            self.close(kill=True)
            raise
        if not keep:
            self.close()

    def close(self, kill: bool = False) -> None:
        """End the workers (at once with ``kill``)."""
        for worker in self.workers:
            worker.stop(kill=kill)
        self.workers = []

    @property
    def bulk(self) -> bool:
        """Reports come back a batch at a time: without a timeout, nothing needs to know when each
        file started, and one message a file costs about as much as checking a small one."""
        return self.limits.timeout is None

    def _new(self) -> _Worker:
        worker = _Worker(self.context, self.limits.max_memory, self.check, self.bulk, self.pickled)
        self.started += 1
        return worker

    def _replace(self, worker: _Worker, kill: bool) -> _Worker:
        worker.stop(kill=kill)
        fresh = self.workers[self.workers.index(worker)] = self._new()
        return fresh

    def _hand_out(self, pending: _Pending) -> None:
        for worker in list(self.workers):
            if worker.batch or not pending:
                continue
            if worker.files >= RECYCLE_FILES:
                worker = self._replace(worker, kill=False)
            self._give(worker, pending.popleft())
        while pending and len(self.workers) < self.jobs:
            worker = self._new()
            self.workers.append(worker)
            self._give(worker, pending.popleft())

    def _give(self, worker: _Worker, batch: list) -> None:
        if self.on_batch is not None:
            self.on_batch(batch)
        worker.give(batch)

    def _collect(self, pending: _Pending, on_report) -> None:
        busy = [worker for worker in self.workers if worker.batch]
        waiting = [worker.connection for worker in busy] + [worker.process.sentinel for worker in busy]
        ready = set(wait(waiting, self._wait_time(busy)))
        now = time.monotonic()
        for worker in busy:
            if ready & {worker.connection, worker.process.sentinel}:
                for number, report in worker.receive():
                    on_report(number, report)
                if worker.batch and not worker.process.is_alive():
                    self._lost(worker, pending, on_report, "crashed", "its worker process died")
            elif self.limits.timeout is not None and now - worker.since >= self.limits.timeout:
                self._lost(worker, pending, on_report, "timeout", f"still running after {self.limits.timeout:g} s")

    def _wait_time(self, busy: list[_Worker]) -> float | None:
        if self.limits.timeout is None:
            return None
        return max(0.0, min(worker.since for worker in busy) + self.limits.timeout - time.monotonic())

    def _lost(self, worker: _Worker, pending: _Pending, on_report, status: str, detail: str) -> None:
        """The file running in ``worker`` is reported with ``status``; the rest of its batch goes back.

        A bulk worker's batch dies whole, without saying under which file: its files go back one a
        batch, so that the one that kills its worker does so alone and the others are checked."""
        if self.bulk and len(worker.batch) > 1:
            alone = [[task] for task in worker.batch]
            worker.batch.clear()
            self._replace(worker, kill=True)
            pending.extendleft(reversed(alone))
            return
        number, arguments = worker.batch.popleft()
        on_report(number, not_checked(arguments[0], status, detail))
        rest = list(worker.batch)
        worker.batch.clear()
        self._replace(worker, kill=True)
        if rest:
            pending.appendleft(rest)
