"""Checking on a Dask cluster: ``avalint check --scheduler ADDRESS|local`` and ``avalint.api.check_on_cluster``.

The client sends batches of files to the cluster as names (paths on a file
system the workers share, or fsspec URLs) with each file's settings; it never
reads or ships a file's bytes: the workers read the files themselves. A Dask
task cannot be cancelled, so a worker checks each batch in a child process of
its own (``avalint.workspace.isolation.Supervisor``, kept from batch to batch), which
enforces ``--timeout`` and ``--max-memory``: a file past a limit, or one that
kills the child, is reported with its status and the rest of its batch is
checked by a fresh child, while the Dask worker lives on. A batch whose Dask
worker dies all the same is retried at most once (``allowed-failures`` of a
local cluster; a cluster of your own has its own setting), then its files go
back one a task, as the ``-j`` supervisor does with a batch whose worker died:
only a file whose own task kills its worker too is reported ``crashed``.
Reports come back as batches finish and are put in the files' order, so the
reporters write exactly what a local run writes.

Needs the optional extra ``avalint[dask]`` (``dask[distributed]``).
"""

from __future__ import annotations

import importlib.util
import logging
import multiprocessing
import os
import signal
import subprocess
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

from avalint.workspace import isolation
from avalint.workspace.checking import check_source
from avalint.workspace.discovery import Source
from avalint.workspace.isolation import Limits, Supervisor, not_checked

if TYPE_CHECKING:
    from distributed import Client

    from avalint.core.diagnostics import Diagnostic
    from avalint.reporting.reporters import FileReport

LOCAL = "local"  # --scheduler local: a LocalCluster of -j worker processes, closed when the run ends
CONNECT_TIMEOUT = "10s"
# Files per task at most. A task costs the scheduler, the worker and the client a few milliseconds, and
# its reports cross two pickles (child to worker, worker to client): a few large batches per worker
# thread cost least, with small ones at either end (``batch_sizes``). The cap keeps a run of millions
# of files streaming, and bounds what a Dask worker that dies takes with it (its batch, checked again
# one file a task).
MAX_BATCH = 4096
# Batches per thread, at most (below MAX_BATCH files a batch): a small one first (the workers start at
# once, not once a large batch has crossed to them), then each a share of the files left, so that they
# shrink to small ones at the end (the threads end together, and the last reports come back soon after
# the last file is checked).
BATCHES_PER_THREAD = 16
EDGE_SHARE = 16  # a small batch holds this share of a thread's files
INSTALL = "pip install 'avalint[dask]'"
CLUSTER_CONFIG = {
    "distributed.scheduler.allowed-failures": 1,  # a batch whose worker died is retried once, then split
    # A worker holds only the tasks it runs: one waiting behind a task that kills its worker is not blamed.
    "distributed.scheduler.worker-saturation": 1.0,
    "distributed.worker.profile.enabled": False,  # its sampling thread costs the checking a few per cent
    # The workers forked from one process that imported Dask once (a fork server), where each started a
    # fresh interpreter and imported Dask itself: a second of CPU a worker, and the cluster's start and
    # close take about half as long. It starts while Ctrl-C is ignored here, so its workers ignore it.
    "distributed.worker.multiprocessing-method": "forkserver",
    # Each worker runs ``dask_setup`` as it starts: its child's fork server starts with it.
    "distributed.worker.preload": [__name__],
}
# What a worker's child imports once, in the fork server, so that each child starts at once (the rule
# modules too: ``_preload``).
PRELOAD = [
    "avalint.workspace.checking", "avalint.analysis.engine", "avalint.analysis.registry", "avalint.reporting.reporters",
]

_worker = threading.local()  # each Dask worker thread's Supervisor, kept between batches

OnReport = Callable[[int, "FileReport"], None]


class SchedulerError(Exception):
    """No cluster to check on (Dask missing, a scheduler out of reach) or one that cannot check."""


@dataclass(frozen=True)
class FileResult:
    """One file checked on the cluster: its name as reports show it and its diagnostics, or, when it
    could not be checked, ``status`` (``timeout``, ``memory``, ``crashed``, ``error``) and why."""

    file: str
    diagnostics: list[Diagnostic]
    status: str | None = None
    detail: str | None = None


def batches_of(tasks: list, client: Client) -> list[list]:
    """``tasks`` (``(source, settings, excerpts, cache[, hashed])``) numbered and cut into batches
    (``batch_sizes``: a few per thread of the cluster); each file named by its absolute path (a
    worker's working directory is its own), and no cache (it lives on this machine)."""
    threads = max(1, sum(client.nthreads().values()))
    numbered = [(number, (absolute(source), settings, excerpts, None, *more))
                for number, (source, settings, excerpts, _, *more) in enumerate(tasks)]
    batches, start = [], 0
    for size in batch_sizes(len(numbered), threads):
        batches.append(numbered[start:start + size])
        start += size
    return batches


def batch_sizes(files: int, threads: int) -> list[int]:
    """The sizes of the batches of ``files`` files, in the order they are sent: one small batch per
    thread (``EDGE_SHARE``), then each half of the files left over the threads (guided scheduling), none
    smaller than the first nor over ``MAX_BATCH``."""
    edge = max(1, min(MAX_BATCH, -(-files // (threads * EDGE_SHARE))))
    sizes, left = [], files
    for _ in range(threads):
        sizes.append(min(edge, left))
        left -= sizes[-1]
    while left > 0:
        size = min(left, MAX_BATCH, max(edge, -(-left // (2 * threads))))
        if left - size < edge:  # no batch of a few files left for the end
            size = min(left, MAX_BATCH)
        sizes.append(size)
        left -= size
    return [size for size in sizes if size]


def absolute(source: Source) -> Source:
    """``source`` named by its absolute path, as a worker reads it (its working directory is its own)."""
    if source.path is None or source.member is not None or os.path.isabs(source.path):
        return source
    return replace(source, path=os.path.abspath(source.path))


def check_batches(client: Client, batches: list[list], limits: Limits, on_report: OnReport) -> None:
    """Every task of ``batches`` (``(number, (source, settings, excerpts, cache))``) checked on the
    cluster and reported once through ``on_report(number, report)``, as its batch comes back."""
    distributed = _dask()
    futures = {client.submit(_check_batch, batch, limits, pure=False, retries=0): batch for batch in batches}
    running = distributed.as_completed(list(futures), loop=client.loop)

    def alone(batch: list) -> None:
        """A batch whose worker died, whichever of its files killed it: one task a file from here on."""
        for task in batch:
            single = client.submit(_check_batch, [task], limits, pure=False, retries=0)
            futures[single] = [task]
            running.add(single)

    try:
        for future in running:
            for number, report in _results(future, futures.pop(future), distributed, alone):
                if number is None:  # reports as the worker's child pickled them
                    for each, unpickled in isolation.unpickled(report):
                        on_report(each, unpickled)
                else:
                    on_report(number, report)
    finally:
        client.cancel(list(futures))


def _results(future: Any, batch: list, distributed: Any, alone: Callable[[list], None]) -> list:
    try:
        return future.result()
    except distributed.KilledWorker as error:  # the worker, not its child, died under this batch
        if len(batch) > 1:
            alone(batch)
            return []
        return [(number, not_checked(arguments[0], "crashed", f"its Dask worker died ({error})"))
                for number, arguments in batch]
    except Exception as error:  # noqa: BLE001 - a cluster that cannot run avalint is the run's end, said plainly
        raise SchedulerError(f"the cluster could not check a batch: {type(error).__name__}: {error}") from None


def _check_batch(batch: list, limits: Limits) -> list:
    """On a Dask worker: ``(number, report)`` for every task of ``batch``, checked in this thread's child."""
    supervisor = getattr(_worker, "supervisor", None)
    if supervisor is None or supervisor.limits != limits:
        if supervisor is not None:
            supervisor.close()
        multiprocessing.set_forkserver_preload(_preload())
        # A fork server, not a fork of this many-threaded process.
        # The reports handed on to the client as the child pickled them, not unpickled and pickled here.
        supervisor = _worker.supervisor = Supervisor(check_source, 1, limits, start_method="forkserver",
                                                     pickled=True)
    done: list = []
    with _children_allowed():
        supervisor.run([batch], lambda number, report: done.append((number, report)), keep=True)
    return done


def dask_setup(worker: Any) -> None:
    """A worker of a local cluster starting (``distributed.worker.preload``): the fork server of its
    children starts now, beside it, and imports avalint and the rules while the run still finds its files
    and sends the first batches, where the first batch waited for it. A thread of its own: the worker's
    start does not wait (``_check_batch`` waits for the server, if need be, as it starts a child)."""
    threading.Thread(target=_start_fork_server, name="avalint-fork-server", daemon=True).start()


def _start_fork_server() -> None:
    # Imported here for start-up time: only this path needs it.
    from multiprocessing import forkserver

    try:
        multiprocessing.set_forkserver_preload(_preload())
        forkserver.ensure_running()
    except Exception:  # noqa: BLE001, S110 - only a head start: the first batch starts it if this could not
        pass


def _preload() -> list[str]:
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    return [*PRELOAD, *(entry.module.__name__ for entry in rules().values())]


@contextmanager
def _children_allowed() -> Iterator[None]:
    """Let a daemonic Dask worker start its child: the child ends with it (it is a daemon, and it dies
    with its parent), so no process is left behind."""
    config = multiprocessing.current_process()._config  # type: ignore[attr-defined]
    daemon = config.get("daemon")
    config["daemon"] = False
    try:
        yield
    finally:
        config["daemon"] = daemon


def _dask() -> Any:
    try:
        # Imported here for start-up time: only this path needs it.
        import distributed
    except ImportError:
        raise SchedulerError(f"--scheduler needs Dask: {INSTALL}") from None
    return distributed


@contextmanager
def connect(address: str, workers: int) -> Iterator[Client]:
    """A client of the scheduler at ``address``, or of a ``LocalCluster`` of ``workers`` processes for
    ``local`` (closed, its processes ended, when the block ends, Ctrl-C included)."""
    if address != LOCAL:
        distributed = _dask()
        try:
            client = distributed.Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as error:
            raise SchedulerError(f"--scheduler {address}: cannot reach the Dask scheduler: {error}") from None
        with client:
            yield client
        return
    cluster = None
    try:
        with _workers_ignore_interrupts():
            _start_workers_fork_server()  # it imports Dask while this process does
            distributed = _dask()
            # Imported here for start-up time: only this path needs it.
            import dask

            with dask.config.set(CLUSTER_CONFIG):
                cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                                   dashboard_address=None, silence_logs=logging.CRITICAL)
        with distributed.Client(cluster, set_as_default=False) as client:
            yield client
    finally:
        if cluster is not None:
            cluster.close()


def _start_workers_fork_server() -> None:
    """Start the fork server that a local cluster's workers are forked from (``CLUSTER_CONFIG``), with
    Dask and what a worker runs of avalint imported in it, before this process imports Dask: the two
    imports take their half second each side by side. Started while Ctrl-C is ignored, it ignores it,
    and so do the workers. Nothing without Dask, or if it cannot start (Dask starts it then)."""
    # Imported here for start-up time: only this path needs it.
    from multiprocessing import forkserver

    try:
        if importlib.util.find_spec("distributed") is None:
            return
        multiprocessing.set_forkserver_preload(["distributed", __name__, *PRELOAD])
        forkserver.ensure_running()
    except (ImportError, ValueError, OSError):
        return


@contextmanager
def _workers_ignore_interrupts() -> Iterator[None]:
    """The worker processes of a local cluster start with Ctrl-C ignored, and keep it so (an ignored signal
    is inherited): Ctrl-C reaches the whole process group, and it is this process's to handle, by closing
    the cluster. One pressed in the seconds the cluster takes to start ends a watcher meanwhile (this
    process ignores it then), and is raised as ``KeyboardInterrupt`` once the cluster is up."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    watcher = _interrupt_watcher()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        pressed = _pressed(watcher)
    if pressed:
        raise KeyboardInterrupt


def _interrupt_watcher() -> subprocess.Popen | None:
    """A process of this process group that waits for its standard input to close, unless Ctrl-C ends
    it first (started before Ctrl-C is ignored here, it does not ignore it); None if it cannot start.

    A shell's ``read``: it never handles Ctrl-C, so one pressed at any moment of its life, its start
    included, ends it by the signal. (A Python watcher turns one pressed while it starts into an
    exit status of its own, and that Ctrl-C was lost.)
    """
    for command in (["/bin/sh", "-c", "read _"], [sys.executable, "-I", "-S", "-c", "import sys; sys.stdin.read(1)"]):
        try:
            return subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                    stderr=subprocess.DEVNULL)
        except (OSError, ValueError):
            continue
    return None


def _pressed(watcher: subprocess.Popen | None) -> bool:
    """Whether Ctrl-C ended the watcher (which ends now, if it has not)."""
    if watcher is None:
        return False
    try:
        if watcher.stdin is not None:
            watcher.stdin.close()
    except OSError:  # the watcher ended: its end of the pipe is closed
        pass
    return watcher.wait() == -signal.SIGINT
