"""One source for the catalog: docs/rules.md is generated from the registry, and SPEC §2's table agrees with it."""

from __future__ import annotations

import re
from pathlib import Path

from avalint.analysis import ruledocs
from avalint.analysis.registry import rules

ROOT = Path(__file__).resolve().parent.parent
_ROW = re.compile(r"^\| (AVA\d{3}) \| ([a-z0-9-]+) \| (\w+) \| (\w+) \|")


def _spec_text() -> str:
    return (ROOT / "docs" / "SPEC.md").read_text(encoding="utf-8")


def _spec_table() -> dict[str, tuple[str, str, str]]:
    catalog = _spec_text().split("\n## 2.", 1)[1].split("\n## 3.", 1)[0]
    return {m[1]: (m[2], m[3], m[4]) for m in map(_ROW.match, catalog.splitlines()) if m}


def test_committed_rules_page_is_the_generated_one():
    committed = (ROOT / "docs" / "rules.md").read_text(encoding="utf-8")
    assert committed == ruledocs.render(), "docs/rules.md is stale: run python -m avalint.analysis.ruledocs"


def test_the_page_holds_every_rule_with_its_whole_documentation():
    page = ruledocs.render()
    for code, entry in rules().items():
        assert f"\n## {code}\n" in page
        for line in entry.doc.splitlines()[1:]:
            assert line in page


def test_check_mode_reports_a_stale_page(tmp_path, monkeypatch, capsys):
    stale = tmp_path / "rules.md"
    stale.write_text("# Rules\n", encoding="utf-8")
    monkeypatch.setattr(ruledocs, "DOCS", stale)
    assert ruledocs.main(["--check"]) == 1
    assert "stale" in capsys.readouterr().err
    assert ruledocs.main([]) == 0
    assert ruledocs.main(["--check"]) == 0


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
