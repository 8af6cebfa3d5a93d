"""The rule modules keep the contract (SPEC §2, avalint.rule): registered, unique, documented as they behave."""

from __future__ import annotations

import dataclasses
import pkgutil
import re
import tomllib

import pytest

import avalint.rules as package
from avalint.diagnostics import Applicability, Severity
from avalint.registry import rules
from avalint.rule import DOC_SECTIONS, OPTION_KEYS, Options, Rule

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
    assert rule.fix is None or isinstance(rule.fix, Applicability)
    assert rule.summary.strip()
    assert set(rule.options) <= set(OPTION_KEYS)


@pytest.mark.parametrize("entry", ENTRIES, ids=IDS)
def test_fix_present_exactly_when_declared(entry):
    assert entry.has_fix == (entry.rule.fix is not None)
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
def test_documented_option_defaults_are_the_real_ones(entry):
    body = sections(entry.doc).get("Options", "")
    documented = {}
    for line in body.splitlines():
        match = OPTION_LINE.match(line)
        if match:
            # Written as in the configuration file (TOML), not as Python.
            documented[match["key"]] = tomllib.loads(f"value = {match['default']}")["value"]
    if not entry.rule.options:
        assert body.strip() == "None."
        return
    assert set(documented) == set(entry.rule.options)
    defaults = {field.name: field.default for field in dataclasses.fields(Options)}
    for key, value in documented.items():
        assert normalized(value) == normalized(entry.rule.options[key]), key
        assert normalized(value) == normalized(defaults[OPTION_KEYS[key]]), key


def test_default_selection_leaves_out_only_boundary_edges():
    # SPEC §2: AVA214 is off by default; every other rule of the catalog is on.
    assert [entry.code for entry in ENTRIES if not entry.rule.default_enabled] == ["AVA214"]
