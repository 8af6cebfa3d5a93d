"""What a report says of a file is of the bytes that were checked: a file rewritten with other bytes of
the same size between its check and the report gets the SHA-256 of the bytes checked (report, sarif),
no ``info`` summary of the new bytes (report) and no picture of them (html)."""

from __future__ import annotations

import hashlib
import json

import pytest

import avalint.analysis.engine
import avalint.reporting.reporters
import avalint.workspace.cache
from tests.security.safety_helpers import broken, clean, run

CHECKED = hashlib.sha256(broken()).hexdigest()


def rewrite_after(monkeypatch, module, name: str, replacement: bytes) -> None:
    """``module.name`` (a step of checking a.ava) rewrites a.ava with ``replacement`` once it has done
    its work."""
    original = getattr(module, name)

    def then_rewrite(*args, **kwargs):
        found = original(*args, **kwargs)
        with open("a.ava", "wb") as handle:  # in the project, the working directory
            handle.write(replacement)
        return found

    monkeypatch.setattr(module, name, then_rewrite)


def checked_then_replaced(project, monkeypatch, cached: bool) -> tuple[str, ...]:
    """a.ava (AVA202) is rewritten with a clean file of its size right after its check (or its cache hit)."""
    assert len(clean()) == len(broken()) and clean() != broken()
    (project / "a.ava").write_bytes(broken())
    if cached:
        assert run("check", "--isolated", "--select", "AVA202", "a.ava").exit_code == 1  # fills the cache
        rewrite_after(monkeypatch, avalint.workspace.cache.Cache, "check", clean())  # a hit: never checked again
        return ("--isolated", "--select", "AVA202")
    rewrite_after(monkeypatch, avalint.analysis.engine, "check_bytes", clean())
    return ("--isolated", "--no-cache", "--select", "AVA202")


@pytest.mark.parametrize("cached", [False, True])
@pytest.mark.parametrize("jobs", ["1", "2"])
def test_the_report_gives_the_hash_of_the_bytes_checked_and_no_summary_of_others(project, monkeypatch, cached, jobs):
    options = checked_then_replaced(project, monkeypatch, cached)
    result = run("check", *options, "-j", jobs, "--output-format", "report", "a.ava")
    assert result.exit_code == 1, result.stderr
    [file] = json.loads(result.stdout)["files"]
    assert (project / "a.ava").read_bytes() == clean()
    assert [d["code"] for d in file["diagnostics"]] == ["AVA202"]
    assert file["sha256"] == CHECKED
    assert file["info"] is None and file["changed"] is True


def test_an_unchanged_file_has_its_summary(project):
    (project / "a.ava").write_bytes(broken())
    result = run("check", "--isolated", "--no-cache", "--output-format", "report", "a.ava")
    [file] = json.loads(result.stdout)["files"]
    assert file["sha256"] == CHECKED and file["changed"] is False
    assert file["info"]["vertices"] == 9


@pytest.mark.parametrize("cached", [False, True])
def test_sarif_gives_the_hash_of_the_bytes_checked(project, monkeypatch, cached):
    options = checked_then_replaced(project, monkeypatch, cached)
    result = run("check", *options, "--output-format", "sarif", "a.ava")
    assert result.exit_code == 1, result.stderr
    [artifact] = json.loads(result.stdout)["runs"][0]["artifacts"]
    assert artifact["hashes"] == {"sha-256": CHECKED}


def html_of(*args) -> str:
    result = run("check", "--isolated", "--select", "AVA202", "--output-format", "html", *args, "a.ava")
    assert result.exit_code == 1, result.stderr
    return result.stdout


@pytest.mark.parametrize("cached", [False, True])
def test_html_draws_no_picture_of_bytes_never_checked(project, monkeypatch, cached):
    (project / "a.ava").write_bytes(broken())
    assert "a.ava with its findings marked" in html_of("--no-cache")  # drawn while unchanged
    if cached:
        html_of()  # fills the cache: the next run's check is a hit, its bytes kept for the excerpts
    # After the excerpts (of the bytes checked, still held or read again and compared), before the pictures.
    rewrite_after(monkeypatch, avalint.reporting.reporters, "excerpts_for", clean())
    page = html_of() if cached else html_of("--no-cache")
    assert (project / "a.ava").read_bytes() == clean()
    assert "a.ava with its findings marked" not in page
    assert "no picture: the file changed after it was checked" in page
