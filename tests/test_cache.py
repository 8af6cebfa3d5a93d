"""The result cache: hits, misses on content/settings/version, unusable entries, --no-cache, same output."""

from __future__ import annotations

import json
import os
import time

import numpy as np
import pytest
from click.testing import CliRunner

import avalint
from avalint.analysis import engine
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Options
from avalint.cli import cli
from avalint.core.diagnostics import Severity
from avalint.format import samples
from avalint.workspace import cache as C
from tests.tracing import peak_of


def defective() -> bytes:
    """A grid with a non-finite vertex (AVA202) and a negative colour component (AVA402, fixable)."""
    model = samples.grid(2, 2)
    model.vertices[3, 0] = np.nan
    model.patches.attributes[0, 1] = -1.0
    return avalint.dumps(model)


@pytest.fixture
def counted(monkeypatch):
    """Counts the real checks (cache misses) made through ``engine.check_bytes``."""
    calls = []
    real = engine.check_bytes

    def check(data, settings=None, file="-"):
        calls.append(file)
        return real(data, settings, file)

    monkeypatch.setattr(engine, "check_bytes", check)
    return calls


def entries(root) -> list:
    folder = root / C.CACHE_DIR / C.ENTRIES
    return sorted(folder.iterdir()) if folder.is_dir() else []


def summary(diagnostics) -> list:
    return [d.to_dict() for d in diagnostics]


def test_a_hit_does_not_check_again_and_names_the_file_of_this_run(tmp_path, counted):
    data, settings = defective(), Settings.default()
    cache = C.Cache(tmp_path)
    first = cache.check(data, settings, "models/a.ava")
    assert [(d.code, d.pointer) for d in first] == [
        ("AVA202", "/vertices/3"),
        ("AVA402", "/patches/0/attributes/color_g"),
    ]
    again = C.Cache(tmp_path).check(data, settings, "renamed/b.ava")
    assert counted == ["models/a.ava"]
    assert [d.file for d in again] == ["renamed/b.ava"] * 2
    assert summary(again) == summary(check_bytes(data, settings, "renamed/b.ava"))
    assert again[1].fix is not None and again[1].fix == first[1].fix
    assert len(entries(tmp_path)) == 1


def test_a_changed_file_is_a_miss(tmp_path, counted):
    cache = C.Cache(tmp_path)
    data = defective()
    cache.check(data, Settings.default(), "a.ava")
    changed = data[:-1] + bytes([data[-1] ^ 1])
    assert summary(cache.check(changed, Settings.default(), "a.ava")) == summary(
        check_bytes(changed, Settings.default(), "a.ava")
    )
    assert counted == ["a.ava", "a.ava"]
    assert len(entries(tmp_path)) == 2


@pytest.mark.parametrize(
    "other",
    [
        Settings(Settings.default().selected - {"AVA402"}),
        Settings(Settings.default().selected, {"AVA202": Severity.WARNING}),
        Settings(Settings.default().selected, {}, Options(color_range=(-2.0, 2.0))),
    ],
    ids=["selection", "severity", "option"],
)
def test_changed_settings_are_a_miss(tmp_path, counted, other):
    data, cache = defective(), C.Cache(tmp_path)
    cache.check(data, Settings.default(), "a.ava")
    found = cache.check(data, other, "a.ava")
    assert counted == ["a.ava", "a.ava"]
    assert summary(found) == summary(check_bytes(data, other, "a.ava"))
    assert summary(found) != summary(check_bytes(data, Settings.default(), "a.ava"))
    # Both results stay in the one entry of that content; each is a hit now.
    cache.check(data, Settings.default(), "a.ava")
    cache.check(data, other, "a.ava")
    assert len(counted) == 2 and len(entries(tmp_path)) == 1


def test_the_source_of_a_budget_is_part_of_the_key(tmp_path, counted):
    # A budget message names the configuration that set the limit (SPEC §2 group 6):
    # the same limit set elsewhere is another message, so another key.
    data, cache = defective(), C.Cache(tmp_path)
    selected = Settings.default().selected | {"AVA601"}

    def limited(where):
        return Settings(selected, {}, Options(max_vertices=0, sources=(("max-vertices", where),)))

    first = cache.check(data, limited("a/avalint.toml"), "a.ava")
    second = cache.check(data, limited("b/avalint.toml, profile mobile"), "a.ava")
    assert counted == ["a.ava", "a.ava"]
    [budget] = [d.message for d in second if d.code == "AVA601"]
    assert "b/avalint.toml, profile mobile" in budget
    assert [d.message for d in first if d.code == "AVA601"] != [budget]


def test_another_version_or_changed_sources_are_a_miss(tmp_path, counted):
    data, settings = defective(), Settings.default()
    C.Cache(tmp_path, version="1.0", fingerprint="f").check(data, settings, "a.ava")
    C.Cache(tmp_path, version="1.1", fingerprint="f").check(data, settings, "a.ava")
    C.Cache(tmp_path, version="1.1", fingerprint="g").check(data, settings, "a.ava")
    assert len(counted) == 3
    C.Cache(tmp_path, version="1.1", fingerprint="g").check(data, settings, "a.ava")
    assert len(counted) == 3


def test_an_entry_keeps_a_bounded_number_of_results(tmp_path):
    data = defective()
    for version in range(C.RESULTS_PER_ENTRY + 3):
        C.Cache(tmp_path, version=str(version), fingerprint="").check(data, Settings.default(), "a.ava")
    (entry,) = entries(tmp_path)
    assert len(json.loads(entry.read_text())["results"]) == C.RESULTS_PER_ENTRY


def _stored(tmp_path, data) -> tuple:
    cache = C.Cache(tmp_path)
    cache.check(data, Settings.default(), "a.ava")
    (entry,) = entries(tmp_path)
    return cache, entry, json.loads(entry.read_text())


def _diagnostic_corrupted(field, value):
    def corrupt(document):
        document["results"][0]["diagnostics"][1][field] = value
        return json.dumps(document)

    return corrupt


CORRUPTIONS = {
    "empty": lambda document: "",
    "not json": lambda document: "{\x00\xff",
    "cut": lambda document: json.dumps(document)[:40],
    "a list": lambda document: "[1, 2]",
    "deep": lambda document: "[" * 100_000,
    "wrong content": lambda document: json.dumps({**document, "content": "0" * 40}),
    "wrong format": lambda document: json.dumps({**document, "format": -1}),
    "results not a list": lambda document: json.dumps({**document, "results": {"a": 1}}),
    "diagnostics not a list": lambda document: json.dumps(
        {**document, "results": [{**document["results"][0], "diagnostics": "x"}]}
    ),
    "offset a string": _diagnostic_corrupted("offset", "289"),
    "offset negative": _diagnostic_corrupted("offset", -1),
    "offset a bool": _diagnostic_corrupted("offset", True),
    "unknown severity": _diagnostic_corrupted("severity", "fatal"),
    "message missing": _diagnostic_corrupted("message", None),
    "fix not an object": _diagnostic_corrupted("fix", "safe"),
    "unknown applicability": _diagnostic_corrupted("fix", {"applicability": "maybe", "description": "x"}),
    "diagnostic a number": _diagnostic_corrupted("code", 402),
}


@pytest.mark.parametrize("corrupt", list(CORRUPTIONS.values()), ids=list(CORRUPTIONS))
def test_an_unusable_entry_is_a_miss_and_is_rewritten(tmp_path, counted, corrupt):
    data = defective()
    cache, entry, document = _stored(tmp_path, data)
    entry.write_text(corrupt(document), encoding="utf-8", errors="surrogateescape")
    found = cache.check(data, Settings.default(), "a.ava")
    assert summary(found) == summary(check_bytes(data, Settings.default(), "a.ava"))
    assert len(counted) == 2
    cache.check(data, Settings.default(), "a.ava")
    assert len(counted) == 2, "the entry was written again"


def test_an_unreadable_entry_is_a_miss(tmp_path, counted):
    data = defective()
    cache, entry, _ = _stored(tmp_path, data)
    entry.unlink()
    entry.mkdir()  # opening a directory fails like an unreadable file does
    assert summary(cache.check(data, Settings.default(), "a.ava")) == summary(
        check_bytes(data, Settings.default(), "a.ava")
    )
    assert len(counted) == 2


def test_a_cache_that_cannot_be_written_is_skipped(tmp_path, counted):
    blocker = tmp_path / "file"
    blocker.write_bytes(b"")
    cache = C.Cache(blocker)  # .avalint_cache cannot be made inside a file
    data = defective()
    for _ in range(2):
        assert summary(cache.check(data, Settings.default(), "a.ava")) == summary(
            check_bytes(data, Settings.default(), "a.ava")
        )
    assert len(counted) == 2


def test_findings_too_many_for_an_entry_are_not_copied_to_be_dropped(tmp_path, monkeypatch):
    """A result whose findings cannot fit in an entry (at ``RECORD_FLOOR`` bytes each) is not cached, and
    no record of it is made: with the cache, checking 20 000 findings peaks as checking them does (it
    was twelve times as much, every finding copied into a record and encoded, then dropped)."""
    monkeypatch.setattr(C, "MAX_ENTRY_BYTES", 100_000)
    data = avalint.dumps(avalint.Model(vertices=np.zeros((10_000, 3), np.float32)))
    cache = C.Cache(tmp_path)
    settings = Settings.default()
    found = cache.check(data, settings, "a.ava")
    assert len(found) == 19_999 and entries(tmp_path) == []
    assert peak_of(lambda: cache.check(data, settings, "a.ava")) < 1.3 * peak_of(
        lambda: check_bytes(data, settings, "a.ava"))
    for d in check_bytes(defective(), settings, "a.ava"):  # the floor is below what any record takes
        assert len(json.dumps(C._record(d), separators=(",", ":"))) >= C.RECORD_FLOOR


def test_the_directory_is_tagged_and_ignored_and_writes_leave_no_temporary_files(tmp_path):
    C.Cache(tmp_path).check(defective(), Settings.default(), "a.ava")
    folder = tmp_path / C.CACHE_DIR
    assert (folder / "CACHEDIR.TAG").read_text().startswith("Signature: 8a477f597d28d172789f06886806bc55")
    assert "*" in (folder / ".gitignore").read_text().splitlines()
    assert [path.suffix for path in entries(tmp_path)] == [".json"]


def test_prune_deletes_entries_unused_for_long_at_most_once_a_day(tmp_path):
    cache = C.Cache(tmp_path)
    cache.check(defective(), Settings.default(), "a.ava")
    cache.check(avalint.dumps(samples.cube()), Settings.default(), "b.ava")
    old, recent = entries(tmp_path)
    now = time.time()
    long_ago = now - (C.MAX_UNUSED_DAYS + 1) * 86400
    os.utime(old, (long_ago, long_ago))
    assert cache.prune(now) == 1
    assert entries(tmp_path) == [recent]
    os.utime(recent, (long_ago, long_ago))
    assert cache.prune(now + 60) == 0, "pruned again within a day"
    assert cache.prune(now + C.PRUNE_EVERY + 1) == 1
    assert entries(tmp_path) == []


def test_a_hit_keeps_an_old_entry_from_being_pruned(tmp_path):
    data = defective()
    cache, entry, _ = _stored(tmp_path, data)
    long_ago = time.time() - (C.MAX_UNUSED_DAYS + 1) * 86400
    os.utime(entry, (long_ago, long_ago))
    cache.check(data, Settings.default(), "a.ava")
    assert cache.prune(time.time()) == 0
    assert entries(tmp_path) == [entry]


# -- avalint check ----------------------------------------------------------------


@pytest.fixture
def project(tmp_path, monkeypatch):
    """A project directory with a config file, checked from a subdirectory."""
    (tmp_path / "avalint.toml").write_text('select = ["ALL"]\n', encoding="utf-8")
    models = tmp_path / "models"
    models.mkdir()
    (models / "bad.ava").write_bytes(defective())
    (models / "copy.ava").write_bytes(defective())
    (models / "cube.ava").write_bytes(avalint.dumps(samples.cube()))
    (models / "cut.ava").write_bytes(avalint.dumps(samples.cube())[:-7])
    monkeypatch.chdir(models)
    monkeypatch.delenv("AVALINT_NO_CACHE", raising=False)
    return tmp_path


def run(*args):
    result = CliRunner().invoke(cli, ["check", *args], catch_exceptions=False)
    assert result.exit_code in (0, 1), result.output
    return result


@pytest.mark.parametrize("output_format", ["text", "json"])
@pytest.mark.parametrize("jobs", ["1", "2"])
def test_output_is_the_same_with_and_without_the_cache(project, output_format, jobs):
    fresh = run("--no-cache", "--output-format", output_format, "-j", jobs, ".")
    assert not (project / C.CACHE_DIR).exists()
    filled = run("--output-format", output_format, "-j", jobs, ".")
    assert len(entries(project)) == 3, "one entry per content, made in the project root (the config's directory)"
    hit = run("--output-format", output_format, "-j", jobs, ".")
    assert fresh.output == filled.output == hit.output
    assert fresh.exit_code == filled.exit_code == hit.exit_code == 1
    if output_format == "json":
        files = {d["file"] for d in json.loads(hit.output)}
        assert files == {"bad.ava", "copy.ava", "cut.ava"}


def test_check_reuses_the_cache_and_no_cache_does_not(project, counted):
    run(".")
    assert counted == ["bad.ava", "cube.ava", "cut.ava"], "copy.ava has the content of bad.ava: a hit"
    run(".")
    assert len(counted) == 3
    run("--no-cache", ".")
    assert counted[3:] == ["bad.ava", "copy.ava", "cube.ava", "cut.ava"]
    run("--ignore", "AVA402", ".")
    assert len(counted) == 10


def test_no_cache_from_the_environment(project, monkeypatch):
    monkeypatch.setenv("AVALINT_NO_CACHE", "1")
    run(".")
    assert not (project / C.CACHE_DIR).exists()
