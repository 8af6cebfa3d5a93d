"""The generated pages, output blocks and pictures are what docs/generate.py writes now."""

from __future__ import annotations

import re

from avalint.analysis.registry import rules
from tests.docs.snippets import ROOT, load_generate

generate = load_generate()


def test_nothing_generated_is_stale(capsys):
    status = generate.main(["--check"])
    assert status == 0, capsys.readouterr().err


def test_check_mode_names_a_stale_page(tmp_path, monkeypatch, capsys):
    page = tmp_path / "rules" / "index.md"
    page.parent.mkdir()
    page.write_text("# Rules\n", encoding="utf-8")
    monkeypatch.setattr(generate, "texts", lambda: {page: generate.rules_index()})
    monkeypatch.setattr(generate, "images", dict)
    monkeypatch.setattr(generate, "ROOT", tmp_path)
    assert generate.main(["--check"]) == 1
    assert "rules/index.md is stale" in capsys.readouterr().err


def test_a_page_per_rule_with_its_whole_documentation_and_corpus_files():
    pages = sorted(path.stem for path in (ROOT / "docs" / "rules").glob("AVA*.md"))
    assert pages == sorted(rules())
    for code in rules():
        page = (ROOT / "docs" / "rules" / f"{code}.md").read_text(encoding="utf-8")
        for title in ("What it checks", "Why it matters", "Example", "Fix", "Options", "In the corpus"):
            assert f"\n## {title}\n" in page, (code, title)
        assert "``" not in page.split("## In the corpus")[0], code  # RST literals became Markdown code
        for path in generate.example_files(code):
            assert f"{path.relative_to(ROOT).as_posix()}\n" in page, path
            assert f" {code} " in page.split(path.name)[-1], code  # the finding as check prints it
        assert f"[{code}]({code}.md)" in (ROOT / "docs" / "rules" / "index.md").read_text(encoding="utf-8")


def test_the_command_line_page_names_every_option_of_every_command():
    import click

    from avalint.cli import COMMANDS, cli

    page = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    with click.Context(cli) as ctx:
        for name in COMMANDS:
            command = cli.get_command(ctx, name)
            assert command is not None and f"\n## avalint {name}\n" in page
            for param in command.params:
                for flag in param.opts:
                    assert flag.startswith("-") is False or f"`{flag}`" in page, (name, flag)
    assert "AVALINT_OUTPUT_FORMAT" in page


def test_the_settings_page_names_every_configuration_key():
    from avalint.workspace.config import KEYS

    page = (ROOT / "docs" / "settings.md").read_text(encoding="utf-8")
    for key in KEYS:
        assert re.search(rf"^\| `{re.escape(key)}` \|", page, re.M), key


def test_every_picture_is_drawn_by_the_command_beside_it():
    drawn = generate.images()
    assert ROOT / "docs" / "pictures" / "edge-crack.png" in drawn
    for path, data in drawn.items():
        assert path.read_bytes() == data, f"{path} is not what the command beside it draws"
    for page in generate.hand_written():
        for match in re.finditer(r"!\[[^\]]*\]\(([^)]+)\)", page.read_text(encoding="utf-8")):
            assert (page.parent / match[1]).resolve() in drawn, f"{page.name}: {match[1]} has no command beside it"


def test_the_readme_picture_command_works_as_written(tmp_path):
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    command = re.search(r"`(avalint render [^`]+)`", readme)
    assert command is not None
    status, output = generate.run(command[1].replace("-o docs/pictures/edge-crack.png", f"-o {tmp_path}/x.png"))
    assert status == 0, output
    assert (tmp_path / "x.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_every_link_of_the_readme_leads_to_a_file():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    links = re.findall(r"\]\(([^)#\s]+)\)", readme)
    assert "docs/cli.md" in links and "docs/rules/index.md" in links
    for link in links:
        if "://" not in link:
            assert (ROOT / link).is_file(), link
