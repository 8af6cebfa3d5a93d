"""The rule modules keep the rule contract of SPEC §2 (``avalint.analysis.rule``).

Each is registered, unique, and documented as it behaves."""

from __future__ import annotations

import pkgutil
import re
import tomllib

import pytest

import avalint.rules as package
from avalint.analysis.engine import Settings, check_file, check_model
from avalint.analysis.options import OPTIONS, Options
from avalint.analysis.registry import rules
from avalint.analysis.rule import DOC_SECTIONS, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.format import samples

CATALOG = rules()
ENTRIES = list(CATALOG.values())
IDS = [entry.code for entry in ENTRIES]
OPTION_LINE = re.compile(r"^\s*- `(?P<key>[a-z0-9-]+)` \(default: (?P<default>.+?)\): \S")


def sections(doc: str) -> dict[str, str]:
    """Section title -> body, for the titles of DOC_SECTIONS written on a line of their own."""
    found, current = {}, None
    for line in doc.splitlines():
        if line.strip() in DOC_SECTIONS and not line.startswith((" ", "\t")):
            current = line.strip()
            found[current] = ""
        elif current is not None:
            found[current] += line + "\n"
    return found


def normalized(value):
    return tuple(normalized(v) for v in value) if isinstance(value, (list, tuple)) else value


def test_every_module_is_registered():
    modules = {info.name for info in pkgutil.iter_modules(package.__path__) if not info.name.startswith("_")}
    assert {entry.module.__name__.rsplit(".", 1)[1] for entry in ENTRIES} == modules


def test_codes_are_unique_and_well_formed():
    codes = [entry.rule.code for entry in ENTRIES]
    assert len(codes) == len(set(codes))
    assert all(re.fullmatch(r"AVA\d{3}", code) for code in codes)
    assert list(CATALOG) == sorted(CATALOG)


def test_names_are_kebab_case_and_unique():
    names = [entry.rule.name for entry in ENTRIES]
    assert len(names) == len(set(names))
    bad = [name for name in names if not re.fullmatch(r"[a-z][a-z0-9]*(-[a-z0-9]+)*", name)]
    assert bad == []


@pytest.mark.parametrize("entry", ENTRIES, ids=IDS)
def test_rule_declaration(entry):
    rule = entry.rule
    assert isinstance(rule, Rule)
    assert isinstance(rule.severity, Severity)
    assert rule.fix_applicability is None or isinstance(rule.fix_applicability, Applicability)
    assert rule.summary.strip()
    assert set(rule.options) <= set(OPTIONS)


@pytest.mark.parametrize("entry", ENTRIES, ids=IDS)
def test_fix_present_exactly_when_declared(entry):
    assert entry.has_fix == (entry.rule.fix_applicability is not None)
    if entry.has_fix:
        assert callable(entry.module.fix)


@pytest.mark.parametrize("entry", ENTRIES, ids=IDS)
def test_docstring_has_the_five_sections_in_order(entry):
    doc = entry.doc
    assert doc.splitlines()[0].strip() == f"{entry.rule.code} {entry.rule.name}"
    found = sections(doc)
    assert list(found) == list(DOC_SECTIONS)
    empty = [title for title, body in found.items() if not body.strip()]
    assert empty == []


@pytest.mark.parametrize("entry", ENTRIES, ids=IDS)
def test_documented_options_are_their_declarations(entry):
    # Each option is declared once (avalint.analysis.options); the docstring's line for it is
    # that declaration rendered: its key, its real default and its doc.
    body = sections(entry.doc).get("Options", "")
    documented = [line.strip() for line in body.splitlines() if OPTION_LINE.match(line)]
    if not entry.rule.options:
        assert body.strip() == "None."
        return
    assert documented == [OPTIONS[key].doc_line() for key in entry.rule.options]


@pytest.mark.parametrize(
    "entry", [e for e in ENTRIES if e.rule.options], ids=[e.code for e in ENTRIES if e.rule.options]
)
def test_documented_default_is_the_default_options_value(entry):
    body = sections(entry.doc)["Options"]
    for line in body.splitlines():
        match = OPTION_LINE.match(line)
        if match:
            text = match["default"]
            # Written as the configuration file writes it (TOML), not as Python.
            value = None if text == "none" else tomllib.loads(f"value = {text}")["value"]
            attribute = OPTIONS[match["key"]].attribute
            assert normalized(value) == normalized(getattr(Options(), attribute)), match["key"]


def test_every_option_is_read_by_a_rule_and_parses_its_default():
    read = {key for entry in ENTRIES for key in entry.rule.options}
    assert read == set(OPTIONS)
    for option in OPTIONS.values():
        if option.default is not None:
            given = list(option.default) if isinstance(option.default, tuple) else option.default
            assert option.parse(given) == option.default, option.key


def test_an_undeclared_option_is_refused_by_the_rule_declaration():
    with pytest.raises(ValueError, match="max-vertexes"):
        Rule("AVA999", "x", Severity.ERROR, None, "x", options=("max-vertexes",))


def test_a_rule_that_stops_decoding_leaves_the_file_not_fully_decoded():
    with pytest.raises(ValueError, match="partial_decoding"):
        Rule("AVA999", "x", Severity.ERROR, None, "x", stops_decoding=True)


def test_only_a_rule_with_a_fix_renumbers():
    with pytest.raises(ValueError, match="no fix"):
        Rule("AVA999", "x", Severity.ERROR, None, "x", renumbering=1)


def test_the_renumbering_fixes_have_one_order():
    numbers = [entry.rule.renumbering for entry in ENTRIES if entry.rule.renumbering is not None]
    assert numbers and len(set(numbers)) == len(numbers)


def test_one_rule_reports_unreadable_paths_and_the_engine_runs_no_check_of_it(tmp_path, monkeypatch):
    (entry,) = [entry for entry in ENTRIES if entry.rule.reports_unreadable]
    assert entry.rule.name == "unreadable-file"
    missing = tmp_path / "missing.ava"
    found = check_file(missing, Settings(frozenset(CATALOG)))
    message = f"{missing} could not be read: No such file or directory"
    assert [(d.code, d.message) for d in found] == [(entry.code, message)]

    def never(ctx):
        raise AssertionError("the check of the unreadable-path rule ran on a model")

    monkeypatch.setattr(entry.module, "check", never)
    assert check_model(samples.cube(), Settings(frozenset({entry.code}))) == []


def test_default_selection_leaves_out_boundary_edges_and_power_of_two():
    # SPEC §2: AVA214 and AVA604 are off by default; every other rule of the catalog is on.
    assert [entry.code for entry in ENTRIES if not entry.rule.default_enabled] == ["AVA214", "AVA604"]


@pytest.mark.parametrize("entry", ENTRIES, ids=IDS)
def test_a_rule_module_imports_no_other_rule(entry):
    """Code two rules share lives in avalint (facts, edit, wording) or a private rules/_x.py, never in a rule."""
    import ast
    from pathlib import Path

    tree = ast.parse(Path(entry.module.__file__).read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        module = node.module if isinstance(node, ast.ImportFrom) else None
        if module and module.startswith("avalint.rules."):
            assert module.split(".")[2].startswith("_"), f"{entry.code} imports {module}"


def _checked_directly(model, codes):
    """Each rule's problems, its check called whatever the decoder recorded (no engine shortcut)."""
    from avalint.analysis.rule import Context, each_problem

    ctx = Context(model, Options())
    with ctx.rules_running():
        return {code: [(p.pointer, p.message) for p in each_problem(CATALOG[code].module.check(ctx))]
                for code in codes}


def test_a_rule_from_anomalies_reports_exactly_the_decoders_anomalies_of_its_code():
    """``from_anomalies`` lets the engine skip the rule when none of its code is recorded: over every corpus
    file, each such rule's findings are the anomalies of its code, one each, at their pointers."""
    from pathlib import Path

    from avalint.format.decode import loads

    flagged = sorted(code for code, entry in CATALOG.items() if entry.rule.from_anomalies)
    assert "AVA105" in flagged and "AVA307" not in flagged and "AVA306" not in flagged
    seen = set()
    files = sorted((Path(__file__).resolve().parents[1] / "corpus").rglob("*.ava"))
    assert len(files) > 30
    for path in files:
        model = loads(path.read_bytes())
        direct = _checked_directly(model, flagged)
        for code in flagged:
            recorded = [a.pointer for a in model.anomalies if a.code == code]
            assert [pointer for pointer, _ in direct[code]] == recorded, (path.name, code)
            seen.update([code] if recorded else [])
    assert seen == set(flagged)  # the corpus shows every one of them reporting


def test_the_engine_skips_a_rule_from_anomalies_only_when_its_code_is_not_recorded(monkeypatch):
    model = samples.cube()
    model.end_id = b"XXXX"
    from avalint.format.decode import loads
    from avalint.format.encode import dumps

    decoded = loads(dumps(model))
    called = []
    for code in ("AVA105", "AVA106"):
        module = CATALOG[code].module
        monkeypatch.setattr(module, "check", lambda ctx, code=code, inner=module.check: called.append(code)
                            or inner(ctx))
    found = check_model(decoded, Settings(frozenset(CATALOG)))
    assert called == ["AVA105"]  # AVA106 (trailing data) has nothing recorded: not run
    assert [d.code for d in found if d.code in ("AVA105", "AVA106")] == ["AVA105"]
