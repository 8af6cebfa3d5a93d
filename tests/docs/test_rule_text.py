"""One text for a rule everywhere: ``avalint rule``, its page, the html report and SARIF ``help`` (and ``helpUri``)."""

from __future__ import annotations

import json
import tomllib

import pytest
from click.testing import CliRunner

from avalint.analysis import ruledocs
from avalint.analysis.registry import rules
from avalint.cli import cli
from tests.docs.snippets import ROOT

CRACK = ROOT / "corpus" / "invalid" / "AVA211_edge_crack.ava"


def invoke(*args: str, cwd=None) -> str:
    result = CliRunner().invoke(cli, list(args), env={"NO_COLOR": "1", "AVALINT_NO_CACHE": "1"})
    assert result.exit_code in (0, 1), result.output
    return result.output


@pytest.mark.parametrize("code", list(rules()))
def test_avalint_rule_prints_the_text_the_page_shows(code):
    doc = ruledocs.of(code)
    assert invoke("rule", code) == doc.text()
    page = (ROOT / "docs" / "rules" / f"{code}.md").read_text(encoding="utf-8")
    assert doc.markdown() in page
    assert "``" not in doc.text() + doc.markdown() + doc.html()


def test_every_line_of_a_docstring_is_in_its_text():
    for code, entry in rules().items():
        text = ruledocs.of(code).text()
        for line in entry.doc.splitlines()[1:]:
            assert line.replace("``", "`").strip() in text, (code, line)


def test_the_renderings_keep_code_and_lists():
    doc = ruledocs.of("AVA211")
    assert "`edge-tolerance`" in doc.markdown() and "<code>edge-tolerance</code>" in doc.html()
    assert "\n- `edge-tolerance` (default: 1e-06)" in doc.markdown()
    assert "<ul><li><code>edge-tolerance</code> (default: 1e-06)" in doc.html()
    assert [s.title for s in doc.sections] == ["What it checks", "Why it matters", "Example", "Fix", "Options"]


def test_markdown_escapes_what_it_would_read_as_markup():
    section = ruledocs.Section("Example", "a *b* c_d [e] <f> ``g*h``")
    doc = ruledocs.RuleDoc("AVA999", "x", "facts", (section,))
    assert r"a \*b\* c\_d \[e\] &lt;f> `g*h`" in doc.markdown()
    assert "a *b* c_d [e] &lt;f&gt; <code>g*h</code>" in doc.html()


def _sarif(tmp_path) -> dict:
    out = tmp_path / "report.sarif"
    invoke("check", "--isolated", "--output-format", "sarif", "-o", str(out), str(CRACK))
    return json.loads(out.read_text(encoding="utf-8"))


def test_sarif_help_is_the_rule_text_and_markdown(tmp_path, monkeypatch):
    monkeypatch.setattr(ruledocs, "documentation_root", lambda: None)
    driver = _sarif(tmp_path)["runs"][0]["tool"]["driver"]
    rule = next(r for r in driver["rules"] if r["id"] == "AVA211")
    doc = ruledocs.of("AVA211")
    assert rule["help"] == {"text": doc.text(), "markdown": doc.markdown(level=3)}
    assert all("helpUri" not in r for r in driver["rules"])


def test_sarif_help_uri_is_the_rule_page_of_the_configured_site(tmp_path, monkeypatch):
    monkeypatch.setattr(ruledocs, "documentation_root", lambda: "https://docs.example.invalid/avalint/")
    rule = next(r for r in _sarif(tmp_path)["runs"][0]["tool"]["driver"]["rules"] if r["id"] == "AVA211")
    assert rule["helpUri"] == "https://docs.example.invalid/avalint/rules/AVA211/"


def test_the_documentation_url_is_the_projects_and_none_when_it_names_none():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    configured = project.get("urls", {}).get("Documentation")
    if configured is None:
        assert ruledocs.documentation_root() is None and ruledocs.url("AVA301") is None
    else:
        assert ruledocs.documentation_root() == configured.rstrip("/") + "/"
        assert ruledocs.url("AVA301") == ruledocs.documentation_root() + "rules/AVA301/"


def test_the_html_report_shows_the_rule_text_formatted(tmp_path):
    out = tmp_path / "report.html"
    invoke("check", "--isolated", "--output-format", "html", "-o", str(out), str(CRACK))
    page = out.read_text(encoding="utf-8")
    rules_section = page[page.index('<section id="rules">'):]
    assert ruledocs.of("AVA211").html() in rules_section
    assert "``" not in rules_section and "<h4>Why it matters</h4>" in rules_section
