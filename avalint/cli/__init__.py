"""The ``avalint`` command line (SPEC §4).

Each subcommand lives in its own module under ``avalint.cli`` and is imported
only when it runs, so ``avalint --version`` starts fast.
"""

from __future__ import annotations

import importlib
import sys

import click

from avalint._version import __version__

# command name -> (module, attribute, one-line help)
COMMANDS = {
    "check": ("avalint.cli.check", "check", "Check AVA files and report findings."),
    "fix": ("avalint.cli.fix", "fix", "Repair AVA files and write their canonical form."),
    "clean": ("avalint.cli.clean", "clean", "Remove the result caches avalint wrote."),
    "rules": ("avalint.cli.rules", "rules", "List every rule."),
    "rule": ("avalint.cli.rules", "rule", "Show the documentation of one rule."),
    "info": ("avalint.cli.info", "info", "Summarize an AVA file."),
    "render": ("avalint.cli.render", "render", "Draw an AVA file as a PNG with its findings marked."),
    "textures": ("avalint.cli.textures", "textures", "Write the textures of an AVA file as PNG files."),
    "export": ("avalint.cli.export", "export", "Export AVA files as glTF 2.0 (.glb or .gltf)."),
}


class LazyGroup(click.Group):
    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(COMMANDS)

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name not in COMMANDS:
            return None
        module, attribute, _ = COMMANDS[name]
        try:
            return getattr(importlib.import_module(module), attribute)
        except (ImportError, AttributeError):
            return None

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        with formatter.section("Commands"):
            formatter.write_dl([(name, help_) for name, (_, _, help_) in COMMANDS.items()])


@click.group(cls=LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, "--version", prog_name="avalint")
def cli() -> None:
    """avalint: validate and repair AVA v1 3D-model files."""


def main() -> None:
    if sys.argv[1:2] == ["check"] and "--watch" not in sys.argv:
        # Imported here for start-up time: only this path needs it.
        from avalint.core import heap

        heap.keep()  # one short process: the pages a large file's bytes held serve its analyses
    cli()
