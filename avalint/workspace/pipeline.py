"""The run pipeline: plan (the files and each one's settings) -> run (each file checked, here, in
watched worker processes with ``-j``/``--timeout``/``--max-memory``, or on a Dask cluster) -> the
``FileReport`` list that the reporters write. ``avalint check``, ``check --fix``, ``info`` and the
API's cluster check run files through it; the command line only chooses the options and writes the
report.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Callable, Iterable, Iterator
from dataclasses import replace
from itertools import islice
from typing import Any

from avalint.analysis.registry import rules
from avalint.workspace import distributed
from avalint.workspace.checking import check_data, check_source
from avalint.workspace.isolation import Limits, Supervisor, guarded

# A run is long enough for a progress bar (on a terminal's stderr) from this many
# files or bytes on.
PROGRESS_FILES = 50
PROGRESS_BYTES = 64 * 1024 * 1024
MAX_BATCH = 256  # files per batch at most: a batch is one message each way, its reports come back together
STREAM_BATCH = 8  # files per batch when how many there are is not known yet (a URL being listed)
SchedulerError = distributed.SchedulerError


def _batch_size(files: int, jobs: int) -> int:
    """Files sent to a worker at a time: one round trip per small file costs more than checking it,
    while a few batches per worker keep the workers evenly loaded."""
    return max(1, min(MAX_BATCH, files // (4 * jobs)))


def check_sources(run, sources: Iterable, *, jobs: int = 1, excerpts: bool = False, progress: bool = False,
                  cache=None, limits=None, scheduler: str | None = None, hashed: bool = False,
                  keep=None, on_batch: Callable[[list], None] | None = None) -> list:
    """One ``FileReport`` per source, in the sources' order whatever ``jobs`` is; ``keep`` (an
    ``engine.Keep``) the findings each holds in full, the rest counted (None: all held).

    With ``jobs`` > 1, or ``limits`` (an ``avalint.workspace.isolation.Limits`` with a
    timeout or a memory cap), the files are checked in watched worker processes:
    a file that kills its worker is reported ``crashed`` and the rest of its
    batch checked by a fresh one; ``on_batch`` is then called with the sources of
    each batch as a worker is given it (``Supervisor``'s ``on_batch``). With
    ``scheduler``, on that Dask cluster (``avalint.workspace.distributed``).
    Otherwise in this process, one after another. ``sources`` that is not a list
    is checked as it comes (a URL's listing).
    """
    limits = limits or Limits()
    listed = sources if isinstance(sources, list) else None
    results: dict[int, Any] = {}
    tasks = _tasks(run, sources, results, (excerpts, cache, hashed), keep)
    total = None if listed is None else sum(not source.is_stdin for source in listed)
    if scheduler is not None:
        _on_cluster(tasks, results, scheduler, jobs, limits, progress)
        return [results[index] for index in range(len(results))]
    # A stream (a URL's listing, an archive's members) shows its bar once it has been long enough.
    progress = progress and (listed is None or _long(listed))
    if limits.supervised or (jobs > 1 and (total is None or total > 1)):
        _supervised(tasks, total, results, jobs, limits, progress, on_batch)
    else:
        with _Progress(progress, total) as bar:
            for index, task in tasks:
                results[index] = guarded(check_source, *task)
                bar.advance()
    return [results[index] for index in range(len(results))]


def each_in_workers(function: Callable, arguments: list[tuple], jobs: int,
                    on_result: Callable[[int, Any], None]) -> None:
    """``function(*arguments[i])`` for every ``i`` in ``jobs`` watched worker processes, forked (they hold
    what this process holds, its settings included), and ``on_result(i, result)`` in the order of
    ``arguments``, each as soon as those before it are in. One that raises, or kills its worker, is the
    ``isolation.not_checked`` report of ``arguments[i][0]`` (its source)."""
    done: dict[int, Any] = {}
    following = 0

    def report(index: int, result: Any) -> None:
        nonlocal following
        done[index] = result
        while following in done:
            on_result(following, done.pop(following))
            following += 1

    rules()  # loaded once here: every worker forked starts with them
    batches = _batched(enumerate(arguments), _batch_size(len(arguments), jobs))
    Supervisor(function, jobs, Limits(), start_method="fork").run(batches, report)


def planned(run, sources: Iterable) -> Iterator[tuple[Any, Any]]:
    """The plan: ``(source, its engine Settings)`` for each input, as ``sources`` come (``run`` is the
    resolved run: the configuration closest to each file, its profiles, the command line over them)."""
    for source in sources:
        yield source, run.settings_for(source)


def _tasks(run, sources: Iterable, results: dict, wanted: tuple, keep=None) -> Iterator[tuple[int, tuple]]:
    """``(index, (source, settings, excerpts, cache, hashed))`` per file to read, as ``sources`` come
    (``wanted`` is ``(excerpts, cache, hashed)``); standard input is read and checked here, its report
    put in ``results``."""
    for index, (source, settings) in enumerate(planned(run, sources)):
        if keep is not None:
            settings = replace(settings, keep=keep)  # the findings to hold in full (engine.Keep)
        if source.is_stdin:
            results[index] = check_data(sys.stdin.buffer.read(), source.display, None, settings, *wanted)
        else:
            yield index, (source, settings, *wanted)


def kept(sources: Iterable, into: list) -> Iterator:
    """``sources`` as they come, each also appended to ``into``."""
    for source in sources:
        into.append(source)
        yield source


def _batched(tasks: Iterable, size: int, grow: bool = False) -> Iterator[list]:
    """``tasks`` in lists of ``size``; with ``grow`` (a stream of unknown length) the first are small,
    so checking starts at once, and each is twice the one before, up to ``MAX_BATCH``."""
    iterator = iter(tasks)
    while batch := list(islice(iterator, size)):
        yield batch
        if grow:
            size = min(2 * size, MAX_BATCH)


def _on_cluster(tasks: Iterator, results: dict, scheduler: str, jobs: int, limits, progress: bool) -> None:
    """Check on a Dask cluster: the workers read the files (the cache stays on this machine, unused).
    A local cluster starts (seconds) while the files are found, in a thread of their own; no file
    needs no cluster, and a cluster that cannot start is then no error (as when none was started)."""
    if scheduler != distributed.LOCAL:
        on_disk = list(tasks)
        if on_disk:
            with distributed.connect(scheduler, jobs) as client:
                _check_on(client, on_disk, results, limits, progress)
        return
    # Named as the workers read them in that thread too (``batches_of`` then finds them so).
    found = _Ahead((index, task, (distributed.absolute(task[0]), *task[1:])) for index, task in tasks)
    try:
        with distributed.connect(scheduler, jobs) as client:
            on_disk = found.all()
            if on_disk:
                _check_on(client, on_disk, results, limits, progress)
    except distributed.SchedulerError:
        if found.all():
            raise
    finally:
        found.stop()


def _check_on(client, on_disk: list, results: dict, limits, progress: bool) -> None:
    """``on_disk``: ``(index, task[, the task sent])`` of every file to read."""
    # Every file is known by now: those read here (standard input) are in ``results``.
    progress = progress and _long([source for _, (source, *_), *_ in on_disk], len(on_disk) + len(results))
    with _Progress(progress, len(on_disk)) as bar:
        def report(number: int, file_report) -> None:
            index, (source, *_), *_ = on_disk[number]
            if file_report.path is not None:  # the worker read it by its absolute path
                file_report.path = source.path
            results[index] = file_report
            bar.advance()

        sent = [entry[-1] for entry in on_disk]
        distributed.check_batches(client, distributed.batches_of(sent, client), limits, report)


class _Ahead:
    """The items of an iterator taken in a thread of their own (a daemon: it never holds the run up at
    its end), while this thread does something else; ``all`` waits for them, and raises what taking
    them raised. Ctrl-C interrupts the wait."""

    def __init__(self, items: Iterable) -> None:
        self._items = iter(items)
        self._taken: list = []
        self._error: BaseException | None = None
        self._stopped = False
        self._thread = threading.Thread(target=self._take, name="avalint-find", daemon=True)
        self._thread.start()

    def _take(self) -> None:
        try:
            for item in self._items:
                if self._stopped:
                    return
                self._taken.append(item)
        except BaseException as error:  # noqa: BLE001 - raised again in the thread that waits for them
            self._error = error

    def all(self) -> list:
        self._thread.join()
        if self._error is not None:
            raise self._error
        return self._taken

    def stop(self) -> None:
        """Take no more (the run ends early: Ctrl-C, an error)."""
        self._stopped = True


def _supervised(tasks: Iterable, total: int | None, results: dict, jobs: int, limits, progress: bool,
                on_batch: Callable[[list], None] | None = None) -> None:
    """Check in watched workers (even with ``-j 1``): a file past the timeout or the memory cap, or one
    that kills its worker, is abandoned with a status, its worker replaced, and the rest of its batch
    checked by another. Batches are made as workers take them, so a stream of tasks is checked as it
    comes; ``on_batch`` gets the sources of each as a worker is given it."""
    rules()  # loaded here once: every worker forked (a fresh one each RECYCLE_FILES files) starts with them
    size = STREAM_BATCH if total is None else _batch_size(total, jobs)
    with _Progress(progress, total) as bar:
        def report(index: int, file_report) -> None:
            results[index] = file_report
            bar.advance()

        given = None if on_batch is None else lambda batch: on_batch([task[0] for _, task in batch])
        Supervisor(check_source, jobs, limits, on_batch=given).run(_batched(tasks, size, grow=total is None), report)


def _long(sources, count: int | None = None) -> bool:
    """Whether a run of ``sources`` (``count`` of them, if some are not in the list) is long enough."""
    if (len(sources) if count is None else count) >= PROGRESS_FILES:
        return True
    total = 0
    for source in sources:
        if source.path is not None and source.error is None:
            try:
                total += os.path.getsize(source.path)
            except OSError:
                continue
    return total >= PROGRESS_BYTES


class _Progress:
    """A transient rich progress bar on standard error, or nothing. ``total`` None: a stream of files of
    unknown length, counted, its bar shown once ``PROGRESS_FILES`` of them have been checked."""

    def __init__(self, enabled: bool, total: int | None) -> None:
        self.enabled = enabled and (total is None or total > 0)
        self.total = total
        self._progress: Any = None
        self._task: Any = None
        self._done = 0

    def __enter__(self) -> _Progress:
        if self.enabled and self.total is not None:
            self._start()
        return self

    def _start(self) -> None:
        # rich only for a run long enough to show a bar: a short run does not import it.
        # Imported here for start-up time: only this path needs it.
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        count = MofNCompleteColumn() if self.total is not None else TextColumn("{task.completed} files")
        self._progress = Progress(
            TextColumn("checking"), BarColumn(), count, TimeElapsedColumn(),
            console=Console(stderr=True), transient=True,
        )
        self._progress.__enter__()
        self._task = self._progress.add_task("check", total=self.total, completed=self._done)

    def advance(self, files: int = 1) -> None:
        self._done += files
        if self._progress is not None:
            self._progress.advance(self._task, files)
        elif self.enabled and self._done >= PROGRESS_FILES:
            self._start()

    def __exit__(self, *exc) -> None:
        if self._progress is not None:
            self._progress.__exit__(*exc)
