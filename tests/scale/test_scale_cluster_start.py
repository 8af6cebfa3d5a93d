"""A run on a local cluster finds its files while the cluster starts (no Dask needed: the cluster and
its workers are stood in for, the files checked in this process)."""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys
import threading
from contextlib import contextmanager

import pytest

from avalint.workspace import discovery, distributed
from tests.cli.cli_helpers import ONLY, end_id_bytes, write
from tests.scale.scale_helpers import files_of

JSONL = [*ONLY, "--output-format", "json-lines"]
GUARD = 20  # seconds: a bound on a wait that only the old order of events would exhaust


class _Client:
    def nthreads(self):
        return {"tcp://worker": 2}


def _check_here(client, batches, limits, on_report):
    from avalint.workspace.checking import check_source
    from avalint.workspace.isolation import guarded

    for batch in batches:
        for number, task in batch:
            on_report(number, guarded(check_source, *task))


@pytest.fixture
def cluster_events(monkeypatch):
    """The run's events: the cluster starting and up, each file the walk finds. The walk finds its
    first file only once the cluster is starting, and the cluster is up only once the walk has ended,
    each waiting at most ``GUARD`` seconds (a run that walks first, then starts the cluster, waits
    that long once, and its events say so)."""
    events: list = []
    starting, walked = threading.Event(), threading.Event()
    real_walk = discovery.walk_tree

    def walk(top, rules, *others):
        for index, source in enumerate(real_walk(top, rules, *others)):
            if index == 0 and not starting.wait(GUARD):
                events.append("no cluster starting")
            events.append(("found", source.display))
            yield source
        walked.set()

    @contextmanager
    def connect(address, workers):
        events.append("cluster starting")
        starting.set()
        walked.wait(GUARD)
        events.append("cluster up")
        yield _Client()

    monkeypatch.setattr(discovery, "walk_tree", walk)
    monkeypatch.setattr(distributed, "connect", connect)
    monkeypatch.setattr(distributed, "check_batches", _check_here)
    return events


def test_the_files_are_found_while_the_local_cluster_starts(project, invoke, cluster_events):
    names = [f"d{index}/m{index}.ava" for index in range(6)]
    for name in names:
        write(project / name, end_id_bytes())
    result = invoke("check", *JSONL, "-j", "2", "--scheduler", "local", ".")
    assert cluster_events == ["cluster starting", *(("found", name) for name in names), "cluster up"]
    assert result.exit_code == 1
    assert files_of(result.stdout) == names


def test_no_file_on_a_cluster_that_cannot_start_is_no_error(project, invoke, monkeypatch):
    """As when the cluster was started only once a file was found: nothing to check needs no Dask."""
    (project / "empty").mkdir()

    monkeypatch.setitem(sys.modules, "distributed", None)  # as if Dask were not installed: import fails
    result = invoke("check", *ONLY, "--scheduler", "local", "empty")
    assert result.exit_code == 0
    assert "no .ava files found" in result.stderr
    write(project / "empty" / "m.ava", end_id_bytes())
    result = invoke("check", *ONLY, "--scheduler", "local", "empty")
    assert result.exit_code == 2
    assert "--scheduler needs Dask" in result.stderr


def test_an_error_while_finding_the_files_ends_the_run_as_it_did(project, invoke, monkeypatch):
    write(project / "sub" / "m.ava", end_id_bytes())
    (project / "sub" / "avalint.toml").write_text("select = [\n")  # read for the settings of sub's files

    @contextmanager
    def connect(address, workers):
        yield _Client()
    monkeypatch.setattr(distributed, "connect", connect)
    monkeypatch.setattr(distributed, "check_batches", _check_here)
    plain = invoke("check", "sub")
    result = invoke("check", "--scheduler", "local", "sub")
    assert (result.exit_code, result.stderr) == (plain.exit_code, plain.stderr)
    assert result.exit_code == 2 and "not valid TOML" in result.stderr


def test_a_clusters_batches_start_small_shrink_to_the_end_and_leave_no_few_files_last():
    for files, threads in [(20010, 2), (2000, 2), (30, 2), (5, 4), (7, 1), (1, 2), (10**6, 8)]:
        sizes = distributed.batch_sizes(files, threads)
        assert sum(sizes) == files and all(sizes) and max(sizes) <= distributed.MAX_BATCH
        first = sizes[0]
        assert sizes[:threads] == [first] * min(threads, len(sizes))  # one small batch for every thread
        # None of a few files, at the end either (unless every batch is as large as one can be).
        assert min(sizes) >= min(first, files) or first == distributed.MAX_BATCH
        assert len(sizes) <= distributed.BATCHES_PER_THREAD * threads or files > distributed.MAX_BATCH * threads
    sizes = distributed.batch_sizes(20010, 2)
    middle = sizes[2:-1]
    assert sizes[0] * 4 < max(sizes)  # the workers start on small batches
    assert middle == sorted(middle, reverse=True) and sizes[-1] * 4 < max(sizes)  # and end on small ones


class _DaskImport(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """The import system's word on when this process imports Dask: ``distributed`` is found (installed
    or not), and importing it is an event, then an ``ImportError`` (no cluster starts)."""

    def __init__(self, events: list) -> None:
        self.events = events

    def find_spec(self, name, path=None, target=None):
        return importlib.machinery.ModuleSpec(name, self) if name == "distributed" else None

    def create_module(self, spec):
        return None

    def exec_module(self, module):
        self.events.append("dask imported")
        raise ImportError("the test stops here, before a cluster starts")


def test_the_workers_fork_server_starts_ignoring_ctrl_c_before_dask_is_imported(monkeypatch):
    """It imports Dask while this process does; started with Ctrl-C ignored, its workers ignore it."""
    import multiprocessing
    import signal
    from multiprocessing import forkserver

    events: list = []
    monkeypatch.setattr(multiprocessing, "set_forkserver_preload", lambda names: events.append(("preload", names)))
    monkeypatch.setattr(forkserver, "ensure_running",
                        lambda: events.append(("fork server", signal.getsignal(signal.SIGINT) is signal.SIG_IGN)))
    # Dask imported again, as in a fresh process: through the finder, which sees the moment it is.
    monkeypatch.delitem(sys.modules, "distributed", raising=False)
    monkeypatch.setattr(sys, "meta_path", [_DaskImport(events), *sys.meta_path])
    with pytest.raises(distributed.SchedulerError, match="needs Dask"), distributed.connect(distributed.LOCAL, 2):
        pass
    preload, started, imported = events
    assert "distributed" in preload[1] and "avalint.workspace.distributed" in preload[1]
    assert started == ("fork server", True) and imported == "dask imported"
