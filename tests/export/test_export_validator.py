"""Every export passes the Khronos glTF-Validator with no error and no warning (SPEC §10).

The exports of every corpus/valid file (both containers), of every corpus/invalid
file that ``fix --unsafe-fixes`` can repair, and of generated models (curved,
closed, textured, rigged, tessellation 1 … 64) are written once and validated by
one node process; each file is then its own test.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import avalint
from avalint.format import samples
from tests.export.export_helpers import CORPUS, ball, curve, random_model, rigged, textured, validate


def _generated() -> dict[str, tuple[avalint.Model, int, str]]:
    models = {"curved": curve(samples.grid(3, 3)), "ball": ball(), "textured": textured(), "rigged": rigged()}
    cases = {}
    for name, model in models.items():
        for tessellation in (1, 2, 8, 64):
            for container in ("glb", "gltf"):
                cases[f"{name}-{tessellation}.{container}"] = (model, tessellation, container)
    for seed in range(40):
        cases[f"random-{seed}.glb"] = (random_model(seed), 3, "glb")
    wide = samples.grid(300, 1)
    cases["wide-32.glb"] = (wide, 32, "glb")  # 300 × 33² = 326 700 samples: 32-bit indices
    return cases


def _corpus() -> dict[str, tuple[bytes, str]]:
    cases = {}
    for path in sorted((CORPUS / "valid").glob("*.ava")):
        for container in ("glb", "gltf"):
            cases[f"valid/{path.stem}.{container}"] = (path.read_bytes(), container)
    for path in sorted((CORPUS / "invalid").glob("*.ava")):
        result = avalint.fix(path, unsafe=True)
        if result.refused is None:
            cases[f"invalid/{path.stem}.glb"] = (result.data, "glb")
    # Unfixed too (NaN attributes and bone transforms, stray bone vertices …): still a valid glTF.
    for path in sorted([*(CORPUS / "invalid").glob("*.ava"), *(CORPUS / "interop").glob("*.ava")]):
        if avalint.load(path).complete:
            cases[f"as-is/{path.parent.name}-{path.stem}.glb"] = (path.read_bytes(), "glb")
    return cases


GENERATED = _generated()
CORPUS_CASES = _corpus()


@pytest.fixture(scope="module")
def reports(tmp_path_factory) -> dict[str, dict]:
    directory = tmp_path_factory.mktemp("exports")
    written: dict[str, Path] = {}
    for name, (data, container) in CORPUS_CASES.items():
        written[name] = directory / name.replace("/", "_")
        written[name].write_bytes(avalint.export(data, name=name, container=container))
    for name, (model, tessellation, container) in GENERATED.items():
        written[name] = directory / name
        written[name].write_bytes(avalint.export(model, name=name, tessellation=tessellation, container=container))
    found = validate(list(written.values()))
    return {name: found[str(path)] for name, path in written.items()}


def _problems(report: dict) -> list[str]:
    return [f"{m['code']} {m.get('pointer', '')}: {m['message']}" for m in report["issues"]["messages"]
            if m["severity"] in (0, 1)]  # 0 error, 1 warning (2 info and 3 hint are fine)


@pytest.mark.parametrize("name", sorted(CORPUS_CASES))
def test_corpus_export_validates(reports, name):
    report = reports[name]
    assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0, _problems(report)


@pytest.mark.parametrize("name", sorted(GENERATED))
def test_generated_export_validates(reports, name):
    report = reports[name]
    assert report["issues"]["numErrors"] == 0 and report["issues"]["numWarnings"] == 0, _problems(report)


def test_every_fixable_invalid_file_is_among_them():
    """The refused ones are exactly those that do not decode fully (AVA101–AVA104 and the cut one)."""
    refused = {p.stem for p in (CORPUS / "invalid").glob("*.ava")} - {
        n.split("/", 1)[1].rsplit(".", 1)[0] for n in CORPUS_CASES if n.startswith("invalid/")}
    assert refused and all(not avalint.load(CORPUS / "invalid" / f"{stem}.ava").complete for stem in refused)


def test_validator_catches_a_broken_file(tmp_path):
    """The judge can fail: a GLB whose POSITION max is wrong is reported as an error."""
    data = avalint.export(samples.cube())
    broken = data.replace(b'"max":[1.0,1.0,1.0]', b'"max":[2.0,1.0,1.0]', 1)
    assert broken != data
    path = tmp_path / "broken.glb"
    path.write_bytes(broken)
    assert validate([path])[str(path)]["issues"]["numErrors"] > 0
