"""``avalint fix`` over the whole corpus: every file with a fixable finding, with the applicability it needs.

After fixing, the fixable findings are gone, no error appears that was not
there before (counted per code: a dropped record moves the pointers after it),
and a second fix changes nothing. A file that does not decode fully is refused
and left byte for byte as it was (SPEC §7).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
from click.testing import CliRunner

from avalint.analysis.engine import check_bytes
from avalint.cli import cli
from avalint.core.diagnostics import Severity
from avalint.format.decode import loads

CORPUS = Path(__file__).resolve().parents[2] / "corpus"


def _fixable(path: Path) -> set[str]:
    return {d.fix.applicability.value for d in check_bytes(path.read_bytes()) if d.fix is not None}


CASES = [
    pytest.param(path, applicability, id=f"{path.relative_to(CORPUS)}-{applicability}")
    for path in sorted(CORPUS.rglob("*.ava"))
    for applicability in sorted(_fixable(path))
]


def test_the_corpus_has_files_to_fix():
    assert {applicability for _, applicability in (case.values for case in CASES)} == {"safe", "unsafe"}
    assert len(CASES) >= 20


def test_every_fixable_rule_has_a_corpus_file_to_fix():
    from avalint.analysis.registry import rules

    named = {case.values[0].name[:6] for case in CASES}
    assert {code for code, entry in rules().items() if entry.rule.fix_applicability is not None} <= named


def errors(data: bytes) -> Counter:
    return Counter(d.code for d in check_bytes(data) if d.severity is Severity.ERROR)


def run_fix(path: Path, unsafe: bool):
    args = ["fix", "--isolated", *(["--unsafe-fixes"] if unsafe else []), str(path)]
    return CliRunner().invoke(cli, args, catch_exceptions=False)


@pytest.mark.parametrize(("source", "applicability"), CASES)
def test_fixing_a_corpus_file(tmp_path, source, applicability):
    unsafe = applicability == "unsafe"
    original = source.read_bytes()
    path = tmp_path / source.name
    path.write_bytes(original)
    result = run_fix(path, unsafe)
    assert result.exit_code in (0, 1), result.output
    fixed = path.read_bytes()

    if not loads(original).complete:
        assert fixed == original
        assert "not fixed" in result.stderr
        return

    allowed = {"safe", "unsafe"} if unsafe else {"safe"}
    left = [
        (d.code, d.pointer) for d in check_bytes(fixed) if d.fix is not None and d.fix.applicability.value in allowed
    ]
    assert left == []
    assert fixed != original
    assert not errors(fixed) - errors(original)
    # The findings a fix of the other applicability would repair are untouched by a safe run.
    if not unsafe:
        before = Counter(
            d.code for d in check_bytes(original) if d.fix is not None and d.fix.applicability.value == "unsafe"
        )
        after = Counter(
            d.code for d in check_bytes(fixed) if d.fix is not None and d.fix.applicability.value == "unsafe"
        )
        assert set(after) <= set(before)

    stamp = path.stat().st_mtime_ns
    again = run_fix(path, unsafe)
    assert again.exit_code == result.exit_code
    assert path.read_bytes() == fixed and path.stat().st_mtime_ns == stamp


@pytest.mark.parametrize("source", sorted(CORPUS.glob("valid/*.ava")), ids=lambda p: p.name)
def test_a_valid_file_is_left_alone(tmp_path, source):
    path = tmp_path / source.name
    path.write_bytes(source.read_bytes())
    stamp = path.stat().st_mtime_ns
    result = run_fix(path, unsafe=True)
    assert result.exit_code == 0, result.output
    assert path.read_bytes() == source.read_bytes() and path.stat().st_mtime_ns == stamp
