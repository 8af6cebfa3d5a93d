"""ruff's interface where its users reach for it: fix marks, caches, file lists, settings, hooks."""

from __future__ import annotations

import re
from pathlib import Path

from tests.cli.cli_helpers import ONLY, cut_bytes, end_id_bytes, write

ROOT = Path(__file__).resolve().parents[2]


def test_concise_marks_fixable_findings(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "cut.ava", cut_bytes())
    lines = invoke("check", "--isolated", "--output-format", "concise", "bad.ava", "cut.ava").stdout.splitlines()
    assert " AVA105 [error] [*] the end id" in lines[0]
    assert "[*]" not in lines[1] and " AVA104 [error] the vertex count" in lines[1]


def test_pre_commit_hooks_match_ava_in_any_case():
    import yaml

    hooks = yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text(encoding="utf-8"))
    for hook in hooks:
        pattern = re.compile(hook["files"])
        assert pattern.search("models/ROBOT.AVA") and pattern.search("a.Ava") and pattern.search("b.ava")
        assert not pattern.search("b.ava.orig")


# -- the cache: where it lives, and avalint clean -------------------------------------------


def entries(directory: Path) -> list[str]:
    return sorted(p.name for p in (directory / "entries").glob("*.json"))


def test_cache_dir_option_and_environment(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    assert invoke("check", *ONLY, "--cache-dir", "elsewhere", "bad.ava").exit_code == 1
    assert entries(project / "elsewhere") and not (project / ".avalint_cache").exists()
    assert invoke("check", *ONLY, "bad.ava", env={"AVALINT_CACHE_DIR": str(project / "env")}).exit_code == 1
    assert entries(project / "env") == entries(project / "elsewhere")


def test_the_cache_directory_is_never_checked(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "mine" / "x.ava", end_id_bytes())
    result = invoke("check", *ONLY, "--cache-dir", "mine", "--output-format", "concise", ".")
    assert [line.split(":")[0] for line in result.stdout.splitlines()[:-1]] == ["bad.ava"]


def test_clean_removes_what_avalint_wrote_and_nothing_else(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    invoke("check", *ONLY, "bad.ava")
    invoke("check", *ONLY, "--cache-dir", "other", "bad.ava")
    write(project / "other" / "notes.txt", b"mine")
    outside = write(project / "outside" / "keep.json", b"{}")
    (project / "sub").mkdir()
    (project / "sub" / ".avalint_cache").symlink_to(project / "outside")  # a link named like a cache
    write(project / "deep" / ".avalint_cache" / "entries" / "x.json", b"{}")  # no CACHEDIR.TAG: not ours
    (project / ".avalint_cache" / "entries" / ("0" * 40 + ".json")).symlink_to(outside)  # named like an entry
    result = invoke("clean", "--cache-dir", "other")
    assert result.exit_code == 0, result.output
    assert [p.name for p in (project / ".avalint_cache").rglob("*")] == ["entries", "0" * 40 + ".json"]
    assert sorted(p.name for p in (project / "other").iterdir()) == ["notes.txt"]
    assert outside.read_bytes() == b"{}" and (project / "sub" / ".avalint_cache").is_symlink()
    assert (project / "deep" / ".avalint_cache" / "entries" / "x.json").exists()
    assert invoke("clean").stderr == "avalint: no cache to remove\n"


def test_clean_finds_caches_below_the_working_directory(project, invoke):
    write(project / "a" / "bad.ava", end_id_bytes())
    write(project / "a" / "avalint.toml", b"select = ['AVA105']\n")
    assert invoke("check", "a/bad.ava", "--config", "a/avalint.toml").exit_code == 1
    assert (project / "a" / ".avalint_cache").is_dir()
    assert "a/.avalint_cache" in invoke("clean").stderr
    assert not (project / "a" / ".avalint_cache").exists()


# -- which files: default excludes, extend-exclude, .gitignore --------------------------------


def files_checked(invoke, *args) -> list[str]:
    result = invoke("check", "--select", "AVA100,AVA105", "--no-cache", "--output-format", "concise", *args)
    return sorted(line.split(":")[0] for line in result.stdout.splitlines() if ": AVA" in line)


def test_default_excludes_and_extend_exclude(project, invoke):
    for name in ("m/a.ava", "build/b.ava", "dist/c.ava", "node_modules/d.ava", ".venv/e.ava", "venv/f.ava",
                 "x/__pycache__/g.ava", "legacy/h.ava"):
        write(project / name, end_id_bytes())
    assert files_checked(invoke, ".") == ["legacy/h.ava", "m/a.ava"]
    assert files_checked(invoke, "build/b.ava") == ["build/b.ava"]  # a named file is checked
    write(project / "avalint.toml", b'extend-exclude = ["legacy"]\n')
    assert files_checked(invoke, "--config", "avalint.toml", ".") == ["m/a.ava"]
    write(project / "avalint.toml", b'exclude = ["legacy"]\nforce-exclude = true\n')
    assert files_checked(invoke, "--config", "avalint.toml", ".", "legacy/h.ava") == [
        ".venv/e.ava", "build/b.ava", "dist/c.ava", "m/a.ava", "node_modules/d.ava", "venv/f.ava",
        "x/__pycache__/g.ava",
    ]


def git(*args, cwd):
    import subprocess

    subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True)


def test_files_git_ignores_are_not_checked(project, invoke):
    for name in ("kept.ava", "generated/out.ava", "scratch.ava"):
        write(project / name, end_id_bytes())
    write(project / ".gitignore", b"generated/\nscratch.ava\n")
    assert files_checked(invoke, ".") == ["generated/out.ava", "kept.ava", "scratch.ava"]  # not a repository
    git("init", "-q", ".", cwd=project)
    assert files_checked(invoke, ".") == ["kept.ava"]
    assert files_checked(invoke, "scratch.ava") == ["scratch.ava"]  # named: checked unless --force-exclude
    assert files_checked(invoke, "--force-exclude", "scratch.ava") == []
    write(project / "avalint.toml", b"respect-gitignore = false\n")
    assert len(files_checked(invoke, "--config", "avalint.toml", ".")) == 3


def test_fix_leaves_git_ignored_files_alone(project, invoke):
    write(project / "scratch.ava", end_id_bytes())
    write(project / ".gitignore", b"scratch.ava\n")
    git("init", "-q", ".", cwd=project)
    invoke("fix", "--isolated", ".")
    assert (project / "scratch.ava").read_bytes() == end_id_bytes()


# -- more configuration keys ------------------------------------------------------------------


def test_output_format_extend_ignore_and_extend_per_file_ignores(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "old" / "bad.ava", end_id_bytes())
    write(project / "avalint.toml", b'output-format = "concise"\nselect = ["AVA105", "AVA214"]\n'
                                    b'extend-ignore = ["AVA214"]\n'
                                    b'per-file-ignores = {"nothing/*" = ["AVA1"]}\n'
                                    b'extend-per-file-ignores = {"old/*" = ["AVA105"]}\n')
    result = invoke("check", "--no-cache", ".")
    assert result.stdout.startswith("bad.ava:0x421: AVA105 [error] [*]") and "old/" not in result.stdout
    assert "AVA214" not in result.stdout
    assert invoke("check", "--no-cache", "--output-format", "json", ".").stdout.startswith("[")
    write(project / "avalint.toml", b'output-format = "yaml"\n')
    result = invoke("check", ".")
    assert result.exit_code == 2 and "avalint.toml: output-format: must be one of text, concise" in result.stderr


def test_unfixable_codes_are_neither_marked_nor_fixed(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "avalint.toml", b'select = ["AVA105"]\nunfixable = ["AVA1"]\n')
    assert "[*]" not in invoke("check", "--no-cache", "--output-format", "concise", "bad.ava").stdout
    assert invoke("fix", "bad.ava").exit_code == 1
    assert (project / "bad.ava").read_bytes() == end_id_bytes()
    write(project / "avalint.toml", b'select = ["AVA105"]\nfixable = ["AVA105"]\nunfixable = ["AVA1"]\n')
    assert "[*]" in invoke("check", "--no-cache", "--output-format", "concise", "bad.ava").stdout
    assert invoke("fix", "bad.ava").exit_code == 0


# -- check --fix, --show-fixes, --show-files, --show-settings ---------------------------------


def test_check_fix_repairs_and_reports_what_remains(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "cut.ava", cut_bytes())
    result = invoke("check", "--isolated", "--fix", "bad.ava", "cut.ava")
    assert result.exit_code == 1 and "Fixed bad.ava: 1 finding (AVA105" in result.stderr
    assert "cut.ava" in result.stdout and "bad.ava" not in result.stdout
    assert invoke("check", "--isolated", "bad.ava").exit_code == 0
    write(project / "bad.ava", end_id_bytes())
    result = invoke("check", "--isolated", "--fix-only", "bad.ava", "cut.ava")
    assert result.exit_code == 0 and result.stdout == "" and "Fixed bad.ava" in result.stderr
    assert invoke("check", "--isolated", "bad.ava").exit_code == 0


def test_show_fixes_lists_what_fix_would_repair(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    result = invoke("check", *ONLY, "--show-fixes", "bad.ava")
    assert "Would fix bad.ava: AVA105 end-id-mismatch" in result.stderr
    assert (project / "bad.ava").read_bytes() == end_id_bytes()


def test_show_files_lists_and_checks_nothing(project, invoke):
    write(project / "b.ava", end_id_bytes())
    write(project / "a" / "x.AVA", end_id_bytes())
    write(project / "build" / "y.ava", end_id_bytes())
    result = invoke("check", "--isolated", "--show-files", ".")
    assert result.exit_code == 0 and result.stdout == "b.ava\na/x.AVA\n"
    assert not (project / ".avalint_cache").exists()


def test_show_settings_says_where_each_value_came_from(project, invoke):
    write(project / "old" / "x.ava", end_id_bytes())
    write(project / "pyproject.toml", b'[tool.avalint]\nselect = ["AVA1"]\nmax-vertices = 100\n'
                                      b'per-file-ignores = {"old/*" = ["AVA105"]}\n')
    result = invoke("check", "--show-settings", "--fail-on", "warning", "old/x.ava")
    rows = {line.split()[0]: line for line in result.stdout.splitlines()}
    assert result.exit_code == 0
    assert rows["fail-on"].endswith("warning  (command line)")
    assert rows["max-vertices"].endswith("100  (pyproject.toml)")
    assert rows["edge-tolerance"].endswith("1e-06  (default)")
    assert rows["per-file-ignores"].endswith("[AVA105]  (pyproject.toml)")
    assert "AVA105" not in rows["select"] and "AVA104" in rows["select"]
    document = __import__("json").loads(invoke("check", "--show-settings", "--output-format", "json").stdout)
    assert document["select"]["source"] == "pyproject.toml" and document["profile"]["value"] is None


def test_fix_json_says_what_was_fixed_and_what_remains_per_file(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "cut.ava", cut_bytes())
    result = invoke("fix", "--output-format", "json", "--isolated", "bad.ava", "cut.ava")
    document = __import__("json").loads(result.stdout)
    assert result.exit_code == 1 and document["fixed"] == 1 and document["remaining"] == 1
    bad, cut = document["files"]
    assert bad["file"] == "bad.ava" and bad["written"] and bad["remaining"] == []
    assert [(f["code"], f["count"], f["applicability"]) for f in bad["fixed"]] == [("AVA105", 1, "safe")]
    assert cut["fixed"] == [] and [d["code"] for d in cut["remaining"]] == ["AVA104"]
    # check --fix reports what remains as check does: its array (tests/cli/test_check_fix.py).
    write(project / "bad.ava", end_id_bytes())
    result = invoke("check", "--fix", "--output-format", "json", "--isolated", "bad.ava", "cut.ava")
    assert result.exit_code == 1 and [d["code"] for d in __import__("json").loads(result.stdout)] == ["AVA104"]
    write(project / "bad.ava", end_id_bytes())
    dry = invoke("fix", "--check", "--output-format", "json", "--isolated", "bad.ava")
    document = __import__("json").loads(dry.stdout)
    assert not document["files"][0]["written"] and document["fixed"] == 1
    assert (project / "bad.ava").read_bytes() == end_id_bytes()
    assert invoke("fix", "--diff", "--output-format", "json", "--isolated", "bad.ava").exit_code == 2


def test_gitignore_with_names_that_are_not_utf8(project, invoke):
    import os

    name = os.fsdecode(b"odd\xff\nname.ava")
    write(project / name, end_id_bytes())
    write(project / "kept.ava", end_id_bytes())
    write(project / ".gitignore", b"odd*\n")
    git("init", "-q", ".", cwd=project)
    assert files_checked(invoke, ".") == ["kept.ava"]
    (project / ".gitignore").write_bytes(b"")
    assert len(files_checked(invoke, ".")) == 2
