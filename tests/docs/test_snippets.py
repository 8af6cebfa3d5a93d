"""Every shell and Python example of README.md and the documentation's pages runs as written.

Each page's examples run in order in a sandbox of their own (a git repository
holding the files they name, see ``snippets.SANDBOX_FILES``), with the
configuration files the page shows written where it says. A command passes when
avalint did its job (exit status 0, or 1 for findings that remain), never with a
usage error or an internal error (2) or a traceback. Installing is not run here:
an install line must name extras that exist. ``python -m benchmarks`` lines must
be valid command lines of the benchmarks (running them takes minutes). The
avalint commands of a CI configuration (``run:``, ``script:``) run too.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import yaml

from tests.docs.snippets import GIT, ROOT, Block, blocks, commands, hand_written_pages, sandbox

PAGES = hand_written_pages()
RUN = ("sh", "python")


def _environment() -> dict[str, str]:
    environment = dict(os.environ, **GIT, NO_COLOR="1")
    environment["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{environment.get('PATH', '')}"
    environment.pop("AVALINT_OUTPUT_FORMAT", None)
    return environment


def _extras() -> set[str]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    return set(project["optional-dependencies"])


def check_install(command: str) -> None:
    named = re.findall(r"(?:avalint|\.)\[([\w,-]+)\]", command)
    assert re.search(r"pip install\b.*(\bavalint\b|\s'?\.)", command), f"installs something else: {command}"
    for extras in named:
        missing = set(extras.split(",")) - _extras()
        assert not missing, f"{command}: no extra {sorted(missing)} in pyproject.toml"


def check_benchmarks(command: str) -> None:
    from benchmarks.__main__ import arguments

    words = shlex.split(command, comments=True)
    while "=" in words[0]:
        words.pop(0)
    assert words[:3] == ["python", "-m", "benchmarks"], command
    arguments().parse_args(words[3:])  # exits (a failure here) on an option or figure that does not exist


def run_shell(command: str, where: Path, block: Block) -> None:
    if re.match(r"(python -m )?pip install", command):
        return check_install(command)
    if re.match(r"(\w+=\S+ )*python -m benchmarks\b", command):
        return check_benchmarks(command)
    done = subprocess.run(["bash", "-o", "pipefail", "-c", command], cwd=where, env=_environment(),
                          capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    context = f"{block.page}:{block.line}: {command}\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
    assert done.returncode in (0, 1), context
    assert "Traceback" not in done.stderr, context


def run_python(code: str, where: Path, block: Block) -> None:
    script = where / f"example_{block.line}.py"
    script.write_text(code, encoding="utf-8")
    done = subprocess.run([sys.executable, script.name], cwd=where, env=_environment(),
                          capture_output=True, text=True, timeout=300, stdin=subprocess.DEVNULL)
    assert done.returncode == 0, f"{block.page}:{block.line}\n{done.stdout[-2000:]}\n{done.stderr[-3000:]}"


def ci_commands(code: str) -> list[str]:
    """The avalint commands of a CI configuration (GitHub's ``run:``, GitLab's ``script:``), matrix values filled in."""
    found: list[str] = []

    def walk(node: object) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                if key in ("run", "script"):
                    found.extend(value if isinstance(value, list) else [value])
                else:
                    walk(value)
        elif isinstance(node, list):
            for item in node:
                walk(item)

    walk(yaml.safe_load(code))
    return [re.sub(r"\$\{\{ *matrix\.\w+ *\}\}", "1", line) for line in found if "avalint" in line]


def run_page(page: Path, where: Path) -> int:
    """Run a page's examples in ``where``; how many ran."""
    ran = 0
    for block in blocks(page):
        if block.kind == "file":
            target = where / str(block.arg)
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(block.code, encoding="utf-8")
        elif block.kind == "run by":
            runner = (ROOT / str(block.arg)).read_text(encoding="utf-8")
            assert block.page in runner, f"{block.arg} does not read {page.name}"
        elif block.kind is None and block.lang == "sh":
            for command in commands(block.code):
                run_shell(command, where, block)
                ran += 1
        elif block.kind is None and block.lang == "yaml":
            for command in ci_commands(block.code):
                run_shell(command, where, block)
                ran += 1
        elif block.kind is None and block.lang == "python":
            run_python(block.code, where, block)
            ran += 1
    return ran


def test_the_pages_are_found():
    names = {page.relative_to(ROOT).as_posix() for page in PAGES}
    assert {"README.md", "docs/getting-started.md", "docs/api.md", "docs/integrations.md"} <= names
    assert "docs/cli.md" not in names and "docs/rules/AVA301.md" not in names  # generated: regenerated instead


@pytest.mark.slow
@pytest.mark.parametrize("page", PAGES, ids=[page.name for page in PAGES])
def test_the_examples_of_a_page_run(page, tmp_path):
    run_page(page, sandbox(tmp_path))


def test_a_failing_example_fails(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("```sh\navalint check --no-such-option robot.ava\n```\n", encoding="utf-8")
    with pytest.raises(AssertionError, match="no-such-option"):
        run_page(page, sandbox(tmp_path))


def test_the_commands_of_a_ci_configuration_are_found():
    steps = "      - run: pip install avalint\n      - run: avalint check --shard ${{ matrix.shard }}/4 .\n"
    code = f"jobs:\n  a:\n    steps:\n{steps}"
    assert ci_commands(code) == ["pip install avalint", "avalint check --shard 1/4 ."]
    assert ci_commands("job:\n  script:\n    - avalint check .\n    - exit 0\n") == ["avalint check ."]


def test_an_install_of_an_extra_that_does_not_exist_fails():
    check_install("python -m pip install 'avalint[watch]'")
    with pytest.raises(AssertionError, match="no extra"):
        check_install("python -m pip install 'avalint[nothing]'")
