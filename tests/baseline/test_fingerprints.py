"""Fingerprints (SPEC §8): from code and pointer, unique within a file."""

from __future__ import annotations

from pathlib import Path

import pytest

from avalint.analysis.engine import Settings, check_file
from avalint.analysis.registry import rules
from avalint.reporting.fingerprint import fingerprint, fingerprints

CORPUS = sorted((Path(__file__).parents[2] / "corpus").glob("*/*.ava"))


@pytest.mark.parametrize("path", CORPUS, ids=lambda path: f"{path.parent.name}/{path.name}")
def test_every_corpus_file_has_distinct_fingerprints_with_every_rule(path):
    found = check_file(path, Settings(frozenset(rules())))
    assert len(set(fingerprints(found))) == len(found)


def test_alike_findings_get_their_rank_and_a_plain_one_keeps_the_first_schemes_digest():
    import hashlib

    from avalint.core.diagnostics import Diagnostic, Severity

    same = Diagnostic("a.ava", "AVA999", "x", Severity.INFO, "m", None, None, "/patches/0", None)
    prints = fingerprints([same, same, same])
    assert len(set(prints)) == 3
    assert prints[0] == fingerprint("AVA999", "/patches/0") == hashlib.sha256(b"AVA999\0/patches/0").hexdigest()
    assert fingerprint("AVA214", "/patches/0", "side 1") != fingerprint("AVA214", "/patches/0", "side 2")
