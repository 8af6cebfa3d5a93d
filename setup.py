"""Build hooks: the optional native PackBits speedup, and an editable install static tools can see.

The extension is optional (the MarkupSafe pattern): without a compiler the
install still succeeds and avalint runs on its numpy/Python fallback.

An editable install (``pip install -e .``) maps ``avalint`` and ``avalint.rules``
(the top-level ``rules/`` folder) with an import hook, which mypy and other
static tools cannot follow. Beside the hook, the editable wheel gets a plain
path entry (a ``.pth`` line) for ``build/__editable_path__``, a directory
holding only a link ``avalint`` to the package's folder: a type checker finds
the package there, new modules included; at run time ``avalint.rules`` is not
there and the hook supplies it. Without links (some Windows set-ups) the path
entry is left out and the hook alone serves, as before.
"""

import os
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.editable_wheel import editable_wheel

PATH_ENTRY = Path("build", "__editable_path__")


class _WithPathEntry:
    """An editable strategy (setuptools' own) plus the static path entry of ``PATH_ENTRY``."""

    def __init__(self, strategy, project: Path, name: str) -> None:
        self.strategy, self.project, self.name = strategy, project, name

    def __call__(self, wheel, files, mapping) -> None:
        self.strategy(wheel, files, mapping)
        folder = self.project / PATH_ENTRY
        folder.mkdir(parents=True, exist_ok=True)
        link = folder / "avalint"
        try:
            if not link.is_symlink():
                os.symlink(os.path.relpath(self.project / "avalint", folder), link, target_is_directory=True)
        except OSError:
            return
        wheel.writestr(f"__editable__.{self.name}.path.pth", f"{folder.resolve()}\n".encode())

    def __enter__(self):
        self.strategy.__enter__()
        return self

    def __exit__(self, *exc):
        return self.strategy.__exit__(*exc)


class EditableWheel(editable_wheel):
    """``editable_wheel`` whose strategy also writes the static path entry (see the module's docstring)."""

    def _select_strategy(self, name, tag, build_lib):
        strategy = super()._select_strategy(name, tag, build_lib)
        return _WithPathEntry(strategy, Path(self.project_dir), name)


setup(
    ext_modules=[
        Extension(
            "avalint.format.codec._packbits",
            sources=["avalint/format/codec/_packbits.c"],
            optional=True,
        )
    ],
    cmdclass={"editable_wheel": EditableWheel},
)
