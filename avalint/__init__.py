"""avalint: validate and repair AVA v1 3D-model files.

The public API (SPEC §6)::

    model = avalint.load("robot.ava")      # or avalint.loads(data)
    data = avalint.dumps(model)            # bytes; identical to an untouched input
    diagnostics = avalint.check("robot.ava")
    result = avalint.fix("robot.ava")     # FixResult: .data (new bytes), .applied, .remaining
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

from avalint._version import __version__

if TYPE_CHECKING:
    from avalint.diagnostics import Diagnostic as Diagnostic
    from avalint.diagnostics import Severity as Severity
    from avalint.errors import ArgumentError as ArgumentError
    from avalint.errors import ConfigError as ConfigError
    from avalint.errors import EncodeError as EncodeError
    from avalint.errors import Error as Error
    from avalint.errors import InternalError as InternalError
    from avalint.errors import ReadError as ReadError
    from avalint.errors import RegistryError as RegistryError
    from avalint.errors import TextureError as TextureError
    from avalint.errors import VerificationError as VerificationError
    from avalint.errors import WriteError as WriteError
    from avalint.fixer import AppliedFix as AppliedFix
    from avalint.fixer import FixResult as FixResult
    from avalint.model import Anomaly as Anomaly
    from avalint.model import Bone as Bone
    from avalint.model import Model as Model
    from avalint.model import Patch as Patch
    from avalint.model import Patches as Patches
    from avalint.model import Texture as Texture

# The public types, by the module that defines them; imported on first use so
# that ``import avalint`` (and ``avalint --version``) stays light.
_PUBLIC = {
    "avalint.diagnostics": ("Diagnostic", "Severity"),
    "avalint.errors": (
        "Error", "ArgumentError", "ConfigError", "EncodeError", "InternalError", "ReadError",
        "RegistryError", "TextureError", "VerificationError", "WriteError",
    ),
    "avalint.fixer": ("FixResult", "AppliedFix"),
    "avalint.model": ("Model", "Patches", "Patch", "Bone", "Texture", "Anomaly"),
}
_HOME = {name: module for module, names in _PUBLIC.items() for name in names}

__all__ = ["__version__", "load", "loads", "dumps", "check", "fix", *_HOME]


def __getattr__(name: str) -> Any:
    module = _HOME.get(name)
    if module is None:
        raise AttributeError(f"module 'avalint' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_HOME})


def loads(data: bytes, *, max_texture_pixels: int = 16_777_216) -> "Model":
    """Decode AVA v1 bytes. Anomalies are recorded in ``model.anomalies``, never raised."""
    from avalint.codec.decode import loads as _loads

    return _loads(data, max_texture_pixels=max_texture_pixels)


def load(path: str | os.PathLike, *, max_texture_pixels: int = 16_777_216) -> "Model":
    """Read and decode an AVA v1 file."""
    with open(path, "rb") as handle:
        return loads(handle.read(), max_texture_pixels=max_texture_pixels)


def dumps(model: "Model") -> bytes:
    """Encode a model as AVA v1 bytes; for an untouched decoded file, its exact input."""
    from avalint.codec.encode import dumps as _dumps

    return _dumps(model)


def check(path: str | os.PathLike, *, settings=None) -> list:
    """Check one file with the default rules (or ``settings``): a list of ``Diagnostic``."""
    from avalint.engine import check_file

    return check_file(path, settings)


def fix(
    data_or_path: "bytes | bytearray | memoryview | str | os.PathLike",
    *,
    unsafe: bool = False,
    select: "list[str] | tuple[str, ...] | None" = None,
    extend_select: "list[str] | tuple[str, ...]" = (),
    ignore: "list[str] | tuple[str, ...]" = (),
    settings=None,
    salvage: bool = False,
) -> "FixResult":
    """Fix a file's bytes (or the file at a path) and return a ``FixResult``; nothing is written.

    ``result.data`` is the fixed file (the input itself when nothing changed),
    ``result.applied`` the fixes in the order they ran, ``result.remaining`` the
    diagnostics left, ``result.refused`` why a file that does not decode fully
    was left alone. Unsafe fixes run only with ``unsafe=True``. ``select``,
    ``extend_select`` and ``ignore`` take codes or prefixes as on the command
    line and apply on top of ``settings`` (default: the default rules). Raises
    ``avalint.ConfigError`` (a ``ValueError``) for an unknown code and ``avalint.InternalError`` when a
    fix fails its verification. ``salvage=True`` rebuilds a file that does not
    decode fully (SPEC §9) instead of refusing it; ``result.salvage`` is then its
    ``SalvageReport`` (``.to_dict()`` for plain data).
    """
    from dataclasses import replace

    from avalint.config import ConfigError, Selection, check_selector, select_rules
    from avalint.engine import Settings
    from avalint.fixer import fix_bytes
    from avalint.registry import rules

    if isinstance(data_or_path, (bytes, bytearray, memoryview)):
        data, file = bytes(data_or_path), "-"
    else:
        file = os.fspath(data_or_path)
        with open(file, "rb") as handle:
            data = handle.read()
    settings = settings or Settings.default()
    if select is not None or extend_select or ignore:
        catalog = tuple(rules())

        def codes(name, values):
            if isinstance(values, str):
                values = [values]

            def fail(problem):
                return ConfigError(f"{name}: {problem}")

            return tuple(check_selector(value, catalog, fail) for value in values)

        layer = Selection(
            select=None if select is None else codes("select", select),
            extend_select=codes("extend_select", extend_select),
            ignore=codes("ignore", ignore),
        )
        settings = replace(settings, selected=select_rules([layer], settings.selected, catalog))
    if salvage:
        from avalint.salvage import salvage_fix

        return salvage_fix(data, settings, unsafe=unsafe, file=file)
    return fix_bytes(data, settings, unsafe=unsafe, file=file)
