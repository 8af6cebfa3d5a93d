"""What the commands say: counts that agree between commands, plurals, units, where warnings go."""

from __future__ import annotations

import json
import re
import shutil
import tomllib
from pathlib import Path

from avalint.analysis.registry import rules
from tests.cli.cli_helpers import write

CORPUS = Path(__file__).resolve().parents[2] / "corpus" / "invalid"


def corpus_copy(project: Path) -> list[str]:
    names = sorted(path.name for path in CORPUS.glob("*.ava"))
    for name in names:
        shutil.copy(CORPUS / name, project / name)
    return names


def test_check_and_fix_count_the_unsafe_fixes_alike(project, invoke):
    corpus_copy(project)
    check = invoke("check", "--isolated", "--no-cache", ".")
    found = re.search(r"(\d+) fixable with `avalint fix` \(safe fixes\); (\d+) more with `avalint fix --unsafe-fixes`",
                      check.stdout)
    assert found, check.stdout
    fix = invoke("fix", "--isolated", "--check", ".")
    held = re.search(r"(\d+) more findings? fixable with `avalint fix --unsafe-fixes`", fix.stderr)
    assert held, fix.stderr
    assert held[1] == found[2]
    fixed = re.search(r"(\d+) findings? would be fixed", fix.stderr)
    assert fixed and fixed[1] == found[1]


def test_statistics_count_safe_and_unsafe_fixes_apart(project, invoke):
    corpus_copy(project)
    rows = json.loads(
        invoke("check", "--isolated", "--no-cache", "--statistics", "--output-format", "json", ".").stdout
    )
    by_code = {row["code"]: row for row in rows}
    assert by_code["AVA304"]["fixable"] == 0 and by_code["AVA304"]["unsafe_fixes"] == 1  # AVA304's fix is unsafe
    assert by_code["AVA105"]["fixable"] == by_code["AVA105"]["safe_fixes"] == 1
    text = invoke("check", "--isolated", "--no-cache", "--statistics", ".").stdout
    line = next(line for line in text.splitlines() if "AVA304" in line)
    assert line.endswith("(1 fixable with --unsafe-fixes)"), line
    unsafe = invoke("check", "--isolated", "--no-cache", "--statistics", "--unsafe-fixes", ".").stdout
    assert next(line for line in unsafe.splitlines() if "AVA304" in line).endswith("(1 fixable)")


def test_rule_shows_option_defaults_as_toml(invoke):
    for code, entry in rules().items():
        if not entry.rule.options:
            continue
        text = invoke("rule", code).stdout
        for key in entry.rule.options:
            default = re.search(rf"- `{key}` \(default: (.+?)\): ", text)
            assert default, (code, key)
            if default[1] != "none":  # a budget without a default
                tomllib.loads(f"{key} = {default[1]}")  # a valid value for the configuration file


def test_messages_agree_in_number(project, invoke):
    corpus_copy(project)
    write(project / "one_byte_more.ava", (CORPUS / "AVA106_trailing_data.ava").read_bytes()[:-7])
    concise = invoke("check", "--isolated", "--no-cache", "--select", "ALL", "--output-format", "concise", ".").stdout
    assert "1 byte follows the end id" in concise
    assert "no-op control byte 1 time," in concise
    assert ": 1 byte is not printable ASCII" in concise
    assert "is at the same position as vertex 1 " in concise
    for wrong in ("(s)", " 1 bytes", " 1 times", " 1 vertices", " 1 bones", " is 0 from "):
        assert wrong not in concise, wrong
    info = invoke("info", str(CORPUS.parent / "valid" / "deep_bone_chain.ava")).stdout
    assert "(1 root)" in info and "1 roots" not in info


def test_statistics_combine_only_with_the_formats_that_show_them(project, invoke):
    write(project / "bad.ava", (CORPUS / "AVA105_end_id_mismatch.ava").read_bytes())
    for output_format in ("sarif", "github"):
        result = invoke(
            "check", "--isolated", "--no-cache", "--statistics", "--output-format", output_format, "bad.ava"
        )
        assert result.exit_code == 2 and result.stdout == "", output_format
        assert "--statistics" in result.stderr and output_format in result.stderr
    env = {"AVALINT_OUTPUT_FORMAT": "github"}
    assert invoke("check", "--isolated", "--no-cache", "--statistics", "bad.ava", env=env).exit_code == 2
    for output_format in ("text", "concise", "json", "json-lines"):
        result = invoke(
            "check", "--isolated", "--no-cache", "--statistics", "--output-format", output_format, "bad.ava"
        )
        assert result.exit_code == 1 and "AVA105" in result.stdout and "end id is" not in result.stdout, output_format


def readme_configuration() -> str:
    readme = (Path(__file__).resolve().parents[2] / "docs" / "configuration.md").read_text(encoding="utf-8")
    section = readme.split("# Configuration", 1)[1]
    return section.split("```toml\n", 1)[1].split("```", 1)[0]


def checked(invoke, *args) -> set[str]:
    rows = json.loads(invoke("check", "--no-cache", "--output-format", "json", "--select", "AVA105", *args, ".").stdout)
    return {row["file"] for row in rows}


def test_every_exclude_pattern_of_the_readme_example_excludes_something(project, invoke):
    """The configuration page's example is a working configuration, and its `exclude` patterns name real files."""
    # The example's baseline file belongs to a project that has recorded one; this tree has none.
    config = "".join(line for line in readme_configuration().splitlines(True) if not line.startswith("baseline"))
    write(project / "pyproject.toml", config.encode())
    damaged = (CORPUS / "AVA105_end_id_mismatch.ava").read_bytes()
    for name in ("model.ava", "vendor/lib/a.ava", "build/b.ava", "legacy/c.ava"):
        write(project / name, damaged)
    assert invoke("fix", "--backup", "model.ava").exit_code in (0, 1)
    assert (project / "model.ava.orig").exists()
    patterns = tomllib.loads(config)["tool"]["avalint"]["exclude"]
    everything = checked(invoke, "--isolated")
    assert checked(invoke) < everything
    for pattern in patterns:
        others = json.dumps([p for p in patterns if p != pattern])
        write(project / "other.toml", f"exclude = {others}\n".encode())
        assert checked(invoke, "--config", "other.toml") > checked(invoke), f"{pattern} excludes nothing"


def test_a_prefix_lists_its_rules(invoke):
    result = invoke("rule", "AVA3")
    assert result.exit_code == 0, result.stderr
    codes = [line.split()[0] for line in result.stdout.splitlines()[1:]]
    assert codes == [code for code in rules() if code.startswith("AVA3")]
    assert "did you mean" not in result.stdout + result.stderr
    assert invoke("rule", "ava30").stdout == result.stdout
    assert invoke("rule", "AVA9").exit_code == 2


def test_the_bytes_of_one_patch_are_dumped_once_per_file(project, invoke):
    write(project / "open.ava", (CORPUS / "AVA214_boundary_edge_open_sheet.ava").read_bytes())
    out = invoke("check", "--isolated", "--no-cache", "--select", "AVA214", "open.ava").stdout
    findings = [line for line in out.splitlines() if "AVA214 boundary-edge  at " in line]
    offsets = [line.split(" at ")[1].split()[0] for line in findings]
    assert len(offsets) > len(set(offsets))  # several edges of one patch
    rows = [line.split()[0] for line in out.splitlines() if re.fullmatch(r"    [0-9a-f]{8}  .*", line)]
    assert len(rows) == len(set(rows))  # no hex row printed twice
    assert out.count("as dumped above") == len(offsets) - len(set(offsets))


def test_a_dump_shows_the_bytes_that_were_checked(project, invoke, monkeypatch):
    """A same-size replacement between the check and the dump: no dump of other bytes, with or without -j."""
    import avalint.analysis.engine

    original = (CORPUS / "AVA105_end_id_mismatch.ava").read_bytes()
    replacement = original[:-4] + b"ZZZZ"  # same size, other end id
    names = ["a.ava", "b.ava"]
    checked = avalint.analysis.engine.check_bytes

    def check_then_replace(data, settings=None, file="-"):
        found = checked(data, settings, file)
        (project / file).write_bytes(replacement)
        return found

    monkeypatch.setattr(avalint.analysis.engine, "check_bytes", check_then_replace)
    for jobs in ("1", "2"):
        for name in names:
            write(project / name, original)
        out = invoke("check", "--isolated", "--no-cache", "--select", "AVA105", "-j", jobs, *names).stdout
        assert "ZZ" not in out and "5a 5a" not in out, out
        assert out.count("the file changed after it was checked") == 2, out
    for name in names:  # unchanged since: the dump shows the checked bytes
        write(project / name, replacement)
    monkeypatch.setattr(avalint.analysis.engine, "check_bytes", checked)
    out = invoke("check", "--isolated", "--no-cache", "--select", "AVA105", "-j", "2", *names).stdout
    assert out.count("5a 5a 5a 5a") == 2 and "changed after" not in out


def test_a_dump_through_the_cache_shows_the_bytes_that_were_checked(project, invoke, monkeypatch):
    import avalint.analysis.engine

    original = (CORPUS / "AVA105_end_id_mismatch.ava").read_bytes()
    write(project / "a.ava", original)
    checked = avalint.analysis.engine.check_bytes

    def check_then_replace(data, settings=None, file="-"):
        found = checked(data, settings, file)
        (project / file).write_bytes(original[:-4] + b"ZZZZ")
        return found

    monkeypatch.setattr(avalint.analysis.engine, "check_bytes", check_then_replace)
    miss = invoke("check", "--isolated", "--select", "AVA105", "a.ava").stdout
    assert "5a 5a" not in miss and "the file changed after it was checked" in miss
    write(project / "a.ava", original)
    hit = invoke("check", "--isolated", "--select", "AVA105", "a.ava").stdout  # from the cache: not checked again
    assert "5a 5a" not in hit and "changed after" not in hit and original[-4:].hex(" ") in hit


def test_budget_messages_agree_in_number(project, invoke):
    write(project / "avalint.toml", b"max-patches = 0\n")
    write(project / "one.ava", (CORPUS.parent / "valid" / "one_patch.ava").read_bytes())
    out = invoke("check", "--no-cache", "--output-format", "concise", "--select", "AVA602", "one.ava").stdout
    assert "the file has 1 patch, " in out, out
