"""Checking on a Dask cluster: a real LocalCluster of 2 worker processes, started once for the module.

Its workers carry the test hook (``AVALINT_TEST_FAULT``): ``crashes.ava`` kills the child that checks
it, ``hangs.ava`` blocks in a read of a FIFO nobody writes.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import distributed as distributed_package  # the test extra installs it (dask[distributed])
import pytest

import avalint
from avalint import api
from avalint.core import reading
from avalint.workspace import distributed, isolation, sources
from tests.cli.cli_helpers import ONLY, clean_bytes, end_id_bytes, write
from tests.scale.scale_helpers import files_of, hanging_environment, hung, run_avalint, session

JSONL = [*ONLY, "--output-format", "json-lines"]
FAULTS = "crash:crashes.ava,hang:hangs.ava"


@pytest.fixture(scope="module")
def cluster():
    with distributed_package.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                          dashboard_address=":0", env={isolation.FAULT_HOOK: FAULTS}) as local:
        yield local


@pytest.fixture
def address(cluster) -> str:
    return cluster.scheduler_address


def many(project, count: int) -> list[str]:
    """``count`` files in a few directories, every third one clean."""
    names = [f"d{index % 4}/m{index:03d}.ava" for index in range(count)]
    for index, name in enumerate(names):
        write(project / name, clean_bytes() if index % 3 == 0 else end_id_bytes())
    return names


def _reading_no_model(real):
    def read(path, *args, **kwargs):
        assert not os.fspath(path).endswith(".ava"), f"the client read {path}"
        return real(path, *args, **kwargs)

    return read


@pytest.mark.slow
def test_the_cluster_writes_byte_for_byte_what_j_2_writes_and_the_client_reads_no_file(
        project, invoke, address, monkeypatch):
    many(project, 300)
    local = invoke("check", *JSONL, "-j", "2", ".")
    assert local.exit_code == 1 and len(local.stdout.splitlines()) == 200
    # From here on this process cannot read a file: the workers (other processes) must.
    for name in ("read_regular", "open_regular"):
        monkeypatch.setattr(reading, name, _reading_no_model(getattr(reading, name)))
    monkeypatch.setattr(sources, "read_member", _reading_no_model(sources.read_member))
    on_cluster = invoke("check", *JSONL, "--scheduler", address, ".")
    assert on_cluster.exit_code == 1, on_cluster.stderr
    assert on_cluster.stdout == local.stdout


def test_every_format_is_the_same_as_a_local_run(project, invoke, address):
    many(project, 20)
    for output_format in ("text", "concise", "json", "github"):  # sarif carries the time it ran
        local = invoke("check", *ONLY, "--output-format", output_format, ".")
        on_cluster = invoke("check", *ONLY, "--output-format", output_format, "--scheduler", address, ".")
        assert on_cluster.stdout == local.stdout, output_format


def test_a_file_that_kills_its_workers_child_is_crashed_and_the_rest_of_its_batch_checked(
        project, invoke, address, cluster):
    names = many(project, 40)
    write(project / "crashes.ava", end_id_bytes())
    workers = set(cluster.scheduler_info["workers"])
    result = invoke("check", *JSONL, "--exit-zero", "--scheduler", address, ".")
    assert result.exit_code == 2
    checked = set(files_of(result.stdout))
    assert checked == {name for index, name in enumerate(names) if index % 3}
    assert "crashes.ava: not checked (crashed): its worker process died" in result.stderr
    assert set(cluster.scheduler_info["workers"]) == workers  # no Dask worker went down with it


@pytest.mark.slow
def test_timeout_on_the_cluster_abandons_a_hanging_file(project, invoke, address):
    names = many(project, 12)
    write(project / "hangs.ava", end_id_bytes())
    result = invoke("check", *JSONL, "--timeout", "2", "--scheduler", address, ".")
    assert result.exit_code == 2
    assert set(files_of(result.stdout)) == {name for index, name in enumerate(names) if index % 3}
    assert "hangs.ava: not checked (timeout): still running after 2 s" in result.stderr


def _kill_the_worker_of(client, wanted: set[str], done: threading.Event, kills: list[str]) -> None:
    """Until ``done``: SIGKILL the Dask worker process (not its child) running a task in ``wanted``, as
    the kernel's out-of-memory killer would; its nanny starts a fresh one."""
    while not done.wait(0.2):
        try:
            busy = {address for address, keys in client.processing().items() if wanted & set(keys)}
            pids = client.run(os.getpid, workers=list(busy)) if busy else {}
        except Exception:  # noqa: BLE001 - a worker that is going down meanwhile: look again
            continue
        for address, pid in pids.items():
            os.kill(pid, signal.SIGKILL)
            kills.append(address)


@pytest.mark.slow
def test_a_file_that_kills_its_dask_worker_is_crashed_alone_and_the_rest_of_its_batch_checked(project):
    import dask

    names = many(project, 40)
    write(project / "hangs.ava", end_id_bytes())
    # One worker: 41 files in batches of 10; the batch holding hangs.ava blocks in its child, and the
    # worker running it is killed, again and again, from here.
    with dask.config.set(distributed.CLUSTER_CONFIG), distributed_package.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
            env={isolation.FAULT_HOOK: "hang:hangs.ava"}) as local, \
            distributed_package.Client(local, set_as_default=False) as client:
        wanted: set[str] = set()
        submit = client.submit

        def watched(function, batch, *args, **kwargs):
            future = submit(function, batch, *args, **kwargs)
            if any(arguments[0].display == "hangs.ava" for _, arguments in batch):
                wanted.add(future.key)
            return future

        client.submit = watched
        done, kills = threading.Event(), []
        killer = threading.Thread(target=_kill_the_worker_of, args=(client, wanted, done, kills), daemon=True)
        killer.start()
        try:
            results = api.check_on_cluster(["."], client, select=["AVA105"])
        finally:
            done.set()
            killer.join(timeout=60)
    status = {result.file: result.status for result in results}
    assert status.pop("hangs.ava") == "crashed"
    assert status == {os.path.normpath(name): None for name in names}
    expected = {os.path.normpath(name): [] if index % 3 == 0 else ["AVA105"] for index, name in enumerate(names)}
    assert {r.file: [d.code for d in r.diagnostics] for r in results if r.file != "hangs.ava"} == expected
    assert len(wanted) >= 2 and len(kills) >= 2  # its batch of ten, then hangs.ava alone


def test_the_api_checks_on_the_cluster_as_avalint_check_does(project, cluster):
    names = many(project, 30)
    with distributed_package.Client(cluster, set_as_default=False) as client:
        results = api.check_on_cluster([project], client, select=["AVA105"])
    expected = {os.path.join(project, name): avalint.check(project / name, select=["AVA105"])
                for name in sorted(names)}
    assert [result.file for result in results] == list(expected)
    for result in results:
        assert result.status is None
        assert [(d.code, d.offset) for d in result.diagnostics] == [(d.code, d.offset) for d in expected[result.file]]


@pytest.mark.slow
def test_many_small_files_go_to_the_cluster_as_a_few_large_batches_per_worker(project, cluster, monkeypatch):
    names = many(project, 2000)
    with distributed_package.Client(cluster, set_as_default=False) as client:
        submitted: list[list] = []
        submit = client.submit

        def counted(function, batch, *args, **kwargs):
            submitted.append(batch)
            return submit(function, batch, *args, **kwargs)

        monkeypatch.setattr(client, "submit", counted)
        results = api.check_on_cluster([project], client, select=["AVA105"])
        threads = sum(client.nthreads().values())
    assert len(results) == len(names) and all(result.status is None for result in results)
    assert len(submitted) <= distributed.BATCHES_PER_THREAD * threads  # not a task per few dozen files
    assert sorted(number for batch in submitted for number, _ in batch) == list(range(len(names)))


def test_the_api_reports_a_crash_as_a_status(project, cluster):
    write(project / "crashes.ava", end_id_bytes())
    with distributed_package.Client(cluster, set_as_default=False) as client:
        [result] = api.check_on_cluster(["crashes.ava"], client)  # named as the hook names it
    assert (result.status, result.diagnostics) == ("crashed", [])


def _excluding_project(project) -> None:
    """A git repository whose configurations leave files out in every way a run does: the project's
    ``extend-exclude``, a nested configuration's ``extend-exclude`` of a file in its own directory, the
    default excludes, ``.gitignore``; and a nested ``per-file-ignores``."""
    subprocess.run(["git", "init", "-q"], cwd=project, check=True, timeout=60)
    write(project / "avalint.toml", b'select = ["AVA105"]\nextend-exclude = ["skip/"]\n')
    write(project / "game" / "avalint.toml",
          b'select = ["AVA105"]\nextend-exclude = ["own.ava"]\nper-file-ignores = {"quiet.ava" = ["AVA105"]}\n')
    (project / ".gitignore").write_text("ignored.ava\n")
    for name in ("top.ava", "skip/x.ava", "build/x.ava", "ignored.ava", "game/own.ava", "game/kept.ava",
                 "game/quiet.ava", "game/skip/x.ava"):
        write(project / name, end_id_bytes())


def _findings(results) -> list[tuple[str, list[str]]]:
    return [(Path(result.file).as_posix(), [d.code for d in result.diagnostics]) for result in results]


def _listed(result) -> list[str]:
    assert result.exit_code == 0, result.stderr
    return [Path(name).as_posix() for name in result.stdout.split()]


def test_the_api_on_the_cluster_checks_the_files_avalint_check_does_with_their_settings(project, invoke, cluster):
    _excluding_project(project)
    with distributed_package.Client(cluster, set_as_default=False) as client:
        results = api.check_on_cluster(["."], client, config=True)
    listed = _listed(invoke("check", "--show-files", "."))
    assert sorted(listed) == ["game/kept.ava", "game/quiet.ava", "game/skip/x.ava", "top.ava"]
    assert [name for name, _ in _findings(results)] == listed
    local = invoke("check", "--output-format", "json-lines", ".")
    assert local.exit_code == 1, local.stderr
    by_file: dict[str, list[str]] = {name: [] for name in listed}
    for line in local.stdout.splitlines():
        finding = json.loads(line)
        by_file[Path(finding["file"]).as_posix()].append(finding["code"])
    assert _findings(results) == list(by_file.items())
    assert by_file["game/quiet.ava"] == [] and by_file["top.ava"] == ["AVA105"]  # game's per-file-ignores


def test_the_api_on_the_cluster_honours_force_exclude_and_a_named_configuration(project, invoke, cluster):
    _excluding_project(project)
    write(project / "named.toml", b'select = ["AVA105"]\nextend-exclude = ["skip/"]\nforce-exclude = true\n')
    named = ("top.ava", "skip/x.ava", "game/own.ava")
    with distributed_package.Client(cluster, set_as_default=False) as client:
        results = api.check_on_cluster(named, client, config=project / "named.toml")
        isolated = api.check_on_cluster(["."], client, select=["AVA105"])
    # Only the named configuration counts: game/'s own exclude does not.
    listed = _listed(invoke("check", "--config", "named.toml", "--show-files", *named))
    assert [name for name, _ in _findings(results)] == listed == ["top.ava", "game/own.ava"]
    # config=None is --isolated: no configuration file, the default excludes and .gitignore still.
    listed = _listed(invoke("check", "--isolated", "--show-files", "."))
    assert [name for name, _ in _findings(isolated)] == listed
    assert "build/x.ava" not in listed and "ignored.ava" not in listed and "skip/x.ava" in listed


@pytest.mark.slow
def test_an_unreachable_scheduler_is_exit_2_with_a_message(project, invoke, monkeypatch):
    many(project, 1)
    monkeypatch.setattr(distributed, "CONNECT_TIMEOUT", "1s")
    result = invoke("check", *ONLY, "--scheduler", "tcp://127.0.0.1:9", ".")
    assert result.exit_code == 2
    assert "--scheduler tcp://127.0.0.1:9: cannot reach the Dask scheduler" in result.stderr
    assert "Traceback" not in result.stderr


def test_without_dask_the_scheduler_is_exit_2_saying_what_to_install(project):
    many(project, 1)
    program = "import sys; sys.modules['distributed'] = None; from avalint.cli import main; main()"
    result = subprocess.run([sys.executable, "-c", program, "check", *ONLY, "--scheduler", "local", "."],
                            cwd=project, capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    assert "--scheduler needs Dask: pip install 'avalint[dask]'" in result.stderr


def _descendants(pid: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stat:
                    parent = int(stat.read().rsplit(")", 1)[1].split()[1])
            except (OSError, ValueError, IndexError):
                continue
            children.setdefault(parent, []).append(int(entry))
    found, stack = set(), [pid]
    while stack:
        for child in children.get(stack.pop(), []):
            found.add(child)
            stack.append(child)
    return found


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _ignores_interrupts(pid: int) -> bool:
    """Whether the process has Ctrl-C (SIGINT) ignored now, as its status in /proc says."""
    try:
        with open(f"/proc/{pid}/status") as status:
            fields = dict(line.split(":", 1) for line in status if ":" in line)
    except OSError:
        return False
    return bool(int(fields.get("SigIgn", "0"), 16) & 1 << (signal.SIGINT - 1))


def _interrupted_leaving_nothing(process: subprocess.Popen, started: set[int]) -> None:
    """The run stopped by Ctrl-C: exit 130, said plainly, and none of the processes it ``started`` left."""
    _, stderr = process.communicate(timeout=90)
    assert process.returncode == 130, stderr
    assert b"Traceback" not in stderr
    assert "interrupted" in stderr.decode()
    deadline = time.monotonic() + 30
    while any(_alive(pid) for pid in started) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not [pid for pid in started if _alive(pid)]


@pytest.mark.slow
def test_scheduler_local_matches_j_2_and_ctrl_c_closes_the_cluster(project):
    names = many(project, 30)
    local = run_avalint("check", *JSONL, "-j", "2", ".", cwd=project)
    on_cluster = run_avalint("check", *JSONL, "-j", "2", "--scheduler", "local", ".", cwd=project, timeout=120)
    assert on_cluster.returncode == 1, on_cluster.stderr
    assert on_cluster.stdout == local.stdout and len(files_of(local.stdout.decode())) == len(names) * 2 // 3
    write(project / "hangs.ava", end_id_bytes())
    scratch = Path(tempfile.mkdtemp(prefix="hang-"))
    environment = {**hanging_environment(scratch), isolation.FAULT_HOOK: "hang:hangs.ava"}
    command = [sys.executable, "-m", "avalint", "check", *ONLY, "-j", "2", "--scheduler", "local", "."]
    with session(command, cwd=project, env=environment) as process:
        # The cluster up, its two Dask workers, their fork server and the child that hangs in hangs.ava.
        assert hung(scratch, 90)
        assert not _ignores_interrupts(process.pid)
        started = _descendants(process.pid)
        assert len(started) >= 4
        os.killpg(process.pid, signal.SIGINT)
        _interrupted_leaving_nothing(process, started)


@pytest.mark.slow
def test_ctrl_c_while_the_local_cluster_starts_is_not_lost(project):
    many(project, 6)
    command = [sys.executable, "-m", "avalint", "check", *ONLY, "-j", "2", "--scheduler", "local", "."]
    with session(command, cwd=project) as process:
        deadline = time.monotonic() + 90
        # The run ignores Ctrl-C only while its cluster's workers start: that is when it is pressed.
        while not _ignores_interrupts(process.pid) and process.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        assert _ignores_interrupts(process.pid)
        os.killpg(process.pid, signal.SIGINT)
        _interrupted_leaving_nothing(process, _descendants(process.pid))


def test_the_documented_example_runs(project, address, capsys):
    from pathlib import Path

    page = (Path(__file__).resolve().parents[2] / "docs/large.md").read_text(encoding="utf-8")
    section = page[page.index("More than one machine, through Dask"):]
    start = section.index("```python\n") + len("```python\n")
    example = section[start:section.index("```", start)]
    names = many(project, 3)
    exec(example.replace("tcp://scheduler:8786", address).replace("/shared/assets", str(project)), {})
    printed = capsys.readouterr().out.splitlines()
    assert printed == [f"{project / name} {['AVA105'] if index % 3 else []}" for index, name in enumerate(names)]


CLUSTER_WORKERS = """
import os, sys, time
from avalint.workspace import distributed

def fork_server():
    from multiprocessing import forkserver
    return forkserver._forkserver._forkserver_pid

if __name__ == "__main__":
    with distributed.connect("local", 2) as client:
        parents = set(client.run(os.getppid).values())
        deadline = time.monotonic() + 60
        while None in client.run(fork_server).values() and time.monotonic() < deadline:
            time.sleep(0.1)
        servers = client.run(fork_server)
    print(len(parents), os.getpid() in parents, None in servers.values())
"""


@pytest.mark.slow
def test_local_workers_are_forked_from_a_fork_server_and_start_their_childrens_before_any_batch(project):
    """The workers of --scheduler local are forked from one process that imported Dask (not each a fresh
    interpreter started by this one), and each starts the fork server of its children with itself."""
    script = project / "cluster_workers.py"
    script.write_text(CLUSTER_WORKERS)
    done = subprocess.run([sys.executable, str(script)], cwd=project, capture_output=True, text=True, timeout=180)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["1", "False", "False"]
