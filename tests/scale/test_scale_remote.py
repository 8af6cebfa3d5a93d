"""fsspec URLs as inputs: memory:// and file:// (no network), walked one directory at a time."""

from __future__ import annotations

import json

import fsspec
import pytest
from fsspec.implementations.memory import MemoryFileSystem

from tests.cli.cli_helpers import ONLY, end_id_bytes, write
from tests.scale.scale_helpers import checked_in_workers, files_of, first_event, last_event

JSONL = [*ONLY, "--output-format", "json-lines"]


@pytest.fixture
def memory():
    fs = fsspec.filesystem("memory")
    fs.rm("/bucket", recursive=True) if fs.exists("/bucket") else None
    for name in ("b/two.ava", "a.ava", "b/c/three.AVA", "notes.txt"):
        fs.pipe(f"/bucket/{name}", end_id_bytes())
    yield fs
    fs.rm("/bucket", recursive=True)


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_a_memory_directory_is_walked_in_name_order(project, invoke, memory, jobs):
    result = invoke("check", *JSONL, "-j", jobs, "memory://bucket/")
    assert result.exit_code == 1
    assert files_of(result.stdout) == [
        "memory:///bucket/a.ava", "memory:///bucket/b/two.ava", "memory:///bucket/b/c/three.AVA",
    ]
    assert {json.loads(line)["code"] for line in result.stdout.splitlines()} == {"AVA105"}


def test_a_memory_file_is_checked_as_named(project, invoke, memory):
    result = invoke("check", *JSONL, "memory://bucket/b/two.ava")
    assert files_of(result.stdout) == ["memory://bucket/b/two.ava"]


def test_a_missing_url_is_ava100(project, invoke, memory):
    result = invoke("check", *JSONL, "memory://bucket/gone.ava")
    assert result.exit_code == 1
    [finding] = map(json.loads, result.stdout.splitlines())
    assert finding["code"] == "AVA100" and finding["file"] == "memory://bucket/gone.ava"


def test_a_file_url(project, invoke):
    write(project / "models" / "m.ava", end_id_bytes())
    result = invoke("check", *JSONL, (project / "models").as_uri())
    assert files_of(result.stdout) == [(project / "models" / "m.ava").as_uri()]


def test_urls_shard_by_their_shown_name(project, invoke, memory):
    from avalint.workspace.selection import in_shard

    everything = files_of(invoke("check", *JSONL, "memory://bucket/").stdout)
    for k in (1, 2):
        shard = files_of(invoke("check", *JSONL, "--shard", f"{k}/2", "memory://bucket/").stdout)
        assert shard == [name for name in everything if in_shard(name, k, 2)]


def test_fix_refuses_urls(project, invoke, memory):
    result = invoke("fix", *ONLY, "memory://bucket/a.ava")
    assert result.exit_code == 2
    assert "memory://bucket/a.ava" in result.stderr
    assert memory.cat("/bucket/a.ava") == end_id_bytes()


class Instrumented(MemoryFileSystem):
    """fsspec's memory file system, noting each directory it lists and each file it opens."""

    protocol = "instrumented"
    events: list[tuple[str, str]] = []

    @classmethod
    def _strip_protocol(cls, path):
        return super()._strip_protocol(path.replace("instrumented://", "memory://", 1))

    def ls(self, path, detail=True, **kwargs):
        self.events.append(("list", self._strip_protocol(path)))
        return super().ls(path, detail=detail, **kwargs)

    def _open(self, path, mode="rb", **kwargs):
        self.events.append(("read", self._strip_protocol(path)))
        return super()._open(path, mode, **kwargs)


@pytest.fixture
def instrumented():
    fsspec.register_implementation("instrumented", Instrumented, clobber=True)
    fs = Instrumented()
    for directory in range(5):
        for index in range(3):
            fs.pipe(f"/tree/d{directory}/m{index}.ava", end_id_bytes())
    Instrumented.events.clear()
    yield Instrumented.events
    fs.rm("/tree", recursive=True)




def test_checking_starts_before_the_listing_ends_and_each_directory_is_listed_once(project, invoke, instrumented):
    result = invoke("check", *JSONL, "instrumented://tree/")
    assert files_of(result.stdout) == [f"instrumented:///tree/d{d}/m{i}.ava" for d in range(5) for i in range(3)]
    listed = [path for kind, path in instrumented if kind == "list" and path.startswith("/tree/")]
    assert listed == [f"/tree/d{d}" for d in range(5)]  # one directory at a time, each once
    assert first_event(instrumented, "read") < last_event(instrumented, "list")
    # d0's files were read before d1 was listed.
    assert instrumented.index(("read", "/tree/d0/m2.ava")) < instrumented.index(("list", "/tree/d1"))


def test_workers_get_batches_before_the_listing_ends(project, instrumented):
    reports = checked_in_workers(["instrumented://tree/"], instrumented)
    assert [report.file for report in reports] == [
        f"instrumented:///tree/d{d}/m{i}.ava" for d in range(5) for i in range(3)]
    assert {d.code for report in reports for d in report.diagnostics} == {"AVA105"}
    assert first_event(instrumented, "give") < last_event(instrumented, "list")
