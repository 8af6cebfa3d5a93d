"""One source for the catalog: SPEC §2's table agrees with the registry (the rule pages are tests/docs')."""

from __future__ import annotations

import re
from pathlib import Path

from avalint.analysis.registry import rules

ROOT = Path(__file__).resolve().parent.parent
_ROW = re.compile(r"^\| (AVA\d{3}) \| ([a-z0-9-]+) \| (\w+) \| (\w+) \|")


def _spec_text() -> str:
    return (ROOT / "docs" / "SPEC.md").read_text(encoding="utf-8")


def _spec_table() -> dict[str, tuple[str, str, str]]:
    catalog = _spec_text().split("\n## 2.", 1)[1].split("\n## 3.", 1)[0]
    return {m[1]: (m[2], m[3], m[4]) for m in map(_ROW.match, catalog.splitlines()) if m}


def test_spec_table_lists_exactly_the_registered_codes():
    assert sorted(_spec_table()) == sorted(rules())


def test_the_rules_where_decoding_stops_are_those_the_spec_table_says():
    summaries = dict(re.findall(r"^\| (AVA\d{3}) \| [^|]+\| [^|]+\| [^|]+\| (.*) \|$", _spec_text(), re.M))
    assert summaries.keys() == rules().keys()
    for code, entry in rules().items():
        assert entry.rule.stops_decoding == summaries[code].endswith("decoding stops there"), code


def test_the_rules_of_a_file_not_fully_decoded_are_those_the_spec_names():
    first, last = re.findall(r"does not decode fully \((AVA\d{3})–(AVA\d{3})\)", _spec_text())[0]
    partial = {code for code, entry in rules().items() if entry.rule.partial_decoding}
    assert partial == {code for code in rules() if first <= code <= last}


def test_spec_table_agrees_with_each_declaration():
    table = _spec_table()
    for code, entry in rules().items():
        rule = entry.rule
        fix = "none" if rule.fix_applicability is None else rule.fix_applicability.value
        assert table[code] == (rule.name, rule.severity.value, fix), code
