"""The damaged corpus (corpus/damaged/): each file's salvage report is the one committed beside it."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

import avalint

CORPUS = Path(__file__).resolve().parents[2] / "corpus"
DAMAGED = sorted((CORPUS / "damaged").glob("*.ava"))


def _generator():
    if "corpus_generate" not in sys.modules:
        spec = importlib.util.spec_from_file_location("corpus_generate", CORPUS / "generate.py")
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
    return sys.modules["corpus_generate"]


def test_the_damaged_corpus_has_every_kind_of_case():
    outcomes = {json.loads(path.with_suffix(".salvage.json").read_text())["outcome"] for path in DAMAGED}
    assert outcomes == {"restored", "cut", "nothing"}


@pytest.mark.parametrize("path", DAMAGED, ids=[path.stem for path in DAMAGED])
def test_salvage_reports_what_the_golden_says(path):
    assert _generator().salvage_text(path) == path.with_suffix(".salvage.json").read_text()


@pytest.mark.parametrize("path", DAMAGED, ids=[path.stem for path in DAMAGED])
def test_fix_refuses_every_damaged_file_and_salvage_takes_it(path):
    data = path.read_bytes()
    assert avalint.fix(data).refused
    result = avalint.fix(data, salvage=True)
    assert result.salvage is not None
    if result.salvage.outcome != "nothing":
        assert avalint.loads(result.data).complete
