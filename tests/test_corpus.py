"""The committed corpus: what the generator makes, with golden findings (code + pointer + offset).

A change in a rule's findings on any corpus file fails here until the generator
is re-run (`python corpus/generate.py`) and the diff of the `.expected.json`
files is reviewed and committed.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

from avalint.analysis.engine import Settings, check_file
from avalint.analysis.registry import rules

ROOT = Path(__file__).resolve().parent.parent
CORPUS = ROOT / "corpus"

# SPEC §2, in catalog order.
CATALOG = (
    "AVA100", "AVA101", "AVA102", "AVA103", "AVA104", "AVA105", "AVA106",
    "AVA201", "AVA202", "AVA203", "AVA204", "AVA205", "AVA206",
    "AVA211", "AVA212", "AVA213", "AVA214",
    "AVA301", "AVA302", "AVA303", "AVA304", "AVA305", "AVA306", "AVA307",
    "AVA401", "AVA402", "AVA403",
    "AVA501", "AVA502", "AVA503", "AVA504", "AVA505", "AVA506", "AVA507", "AVA508", "AVA509",
    "AVA601", "AVA602", "AVA603", "AVA604", "AVA605", "AVA606",
)


def _generator():
    spec = importlib.util.spec_from_file_location("corpus_generate", CORPUS / "generate.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


generate = _generator()


def corpus_files(folder: str) -> list[Path]:
    return sorted((CORPUS / folder).glob("*.ava"))


ALL_FILES = [path for folder in ("valid", "invalid", "interop") for path in corpus_files(folder)]


def findings(path: Path, settings: Settings | None = None) -> list[dict]:
    found = [{"code": d.code, "pointer": d.pointer, "offset": d.offset} for d in check_file(path, settings)]
    return sorted(found, key=lambda f: (f["offset"] is None, f["offset"] or 0, f["code"], f["pointer"]))


def test_the_committed_corpus_is_what_the_generator_makes(tmp_path):
    problems = generate.generate(tmp_path)
    assert problems == []
    assert generate.differences(tmp_path, CORPUS) == []
    # The comparison covers every generated file, byte for byte.
    fresh = generate.generated_files(tmp_path)
    assert len([name for name in fresh if name.endswith(".ava")]) == len(generate.CASES)
    assert all(fresh[name] == (CORPUS / name).read_bytes() for name in fresh)


def test_the_generator_is_deterministic(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    generate.generate(first)
    generate.generate(second)
    assert generate.differences(first, second) == []


def test_a_changed_missing_or_stale_file_is_reported(tmp_path):
    committed, fresh = tmp_path / "committed", tmp_path / "fresh"
    generate.generate(committed)
    generate.generate(fresh)
    cube = committed / "valid" / "cube.ava"
    cube.write_bytes(cube.read_bytes() + b"\0")
    (committed / "invalid" / "AVA302_noop.expected.json").unlink()
    (committed / "invalid" / "AVA999_retired.ava").write_bytes(b"B")
    assert generate.differences(fresh, committed) == [
        "invalid/AVA302_noop.expected.json: missing from the committed corpus",
        "invalid/AVA999_retired.ava: committed, but the generator does not make it",
        "valid/cube.ava: differs from what the generator makes",
    ]


def test_the_script_checks_the_committed_corpus():
    result = subprocess.run(
        [sys.executable, str(CORPUS / "generate.py"), "--check"], capture_output=True, text=True, cwd=tmp_cwd()
    )
    assert (result.returncode, result.stderr) == (0, "")


def tmp_cwd() -> str:
    """Anywhere but the repository: the script finds the corpus beside itself."""
    return str(ROOT.parent)


def test_the_corpus_stays_small():
    total = sum(path.stat().st_size for path in CORPUS.rglob("*") if path.is_file())
    assert total < 2_000_000


@pytest.mark.parametrize("path", ALL_FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_findings_equal_the_expectations(path):
    expected = json.loads(path.with_suffix(".expected.json").read_text())
    assert findings(path, generate.settings_for(path)) == expected
    if path.parent.name != "invalid":
        assert expected == []


def test_every_corpus_file_has_its_expectations_and_a_description():
    readme = (CORPUS / "README.md").read_text()
    for path in ALL_FILES:
        assert path.with_suffix(".expected.json").is_file(), path
        assert f"`{path.name}`" in readme, path
    assert {p.stem for p in corpus_files("interop")} == {"one_patch", "cube_textured", "skeleton"}


def test_every_code_has_an_invalid_file_named_after_it():
    """Every code of the catalog, and of any rule added beyond it (SPEC §2 allows new codes)."""
    registered = set(rules())
    assert set(CATALOG) <= registered
    names = [path.stem for path in corpus_files("invalid")]
    missing = [
        code for code in sorted(registered) if code != "AVA100" and not any(n.startswith(code + "_") for n in names)
    ]
    assert missing == []
    unknown = [n for n in names if n.split("_")[0] not in registered]
    assert unknown == []


@pytest.mark.parametrize("path", corpus_files("invalid"), ids=lambda p: p.name)
def test_each_invalid_file_shows_the_defect_it_is_named_after(path):
    code = path.stem.split("_")[0]
    assert code in {f["code"] for f in findings(path, generate.settings_for(path, extend_select=(code,)))}


@pytest.mark.parametrize("case", [c for c in generate.CASES if c.config], ids=lambda c: c.name)
def test_a_file_with_its_own_configuration_shows_its_defect_only_under_it(case):
    # The budgets report nothing unless a limit is set (SPEC §2 group 6), AVA604 nothing unless selected.
    path = CORPUS / case.folder / f"{case.name}.ava"
    code = case.name.split("_")[0]
    assert code not in {f["code"] for f in findings(path)}
    assert code in {f["code"] for f in findings(path, generate.settings_for(path))}


def test_the_boundary_edge_file_fires_only_when_selected():
    path = CORPUS / "invalid" / "AVA214_boundary_edge_open_sheet.ava"
    assert "AVA214" not in Settings.default().selected
    assert findings(path) == []
    default = Settings.default()
    selected = Settings(default.selected | {"AVA214"}, default.severity, default.options)
    assert len([f for f in findings(path, selected) if f["code"] == "AVA214"]) == 8


# AVA100 is about a path, not bytes: the unreadable paths are made here (corpus/README.md).
def test_a_missing_path_is_ava100(tmp_path):
    assert findings(tmp_path / "missing.ava") == [{"code": "AVA100", "pointer": "", "offset": None}]


def test_a_directory_is_ava100(tmp_path):
    directory = tmp_path / "directory.ava"
    directory.mkdir()
    assert findings(directory) == [{"code": "AVA100", "pointer": "", "offset": None}]
