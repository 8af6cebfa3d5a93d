"""avalint: validate and repair AVA v1 3D-model files.

The public API (SPEC §6)::

    model = avalint.load("robot.ava")      # or avalint.loads(data)
    data = avalint.dumps(model)            # bytes; identical to an untouched input
    diagnostics = avalint.check("robot.ava")
    result = avalint.fix("robot.ava")     # FixResult: .data (new bytes), .applied, .remaining
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from avalint._version import __version__

if TYPE_CHECKING:
    from avalint.fixer import FixResult
    from avalint.model import Model

__all__ = ["__version__", "load", "loads", "dumps", "check", "fix"]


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
    ``ValueError`` for an unknown code and ``avalint.engine.InternalError`` when a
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
                return ValueError(f"{name}: {problem}")

            return tuple(check_selector(value, catalog, fail) for value in values)

        try:
            layer = Selection(
                select=None if select is None else codes("select", select),
                extend_select=codes("extend_select", extend_select),
                ignore=codes("ignore", ignore),
            )
        except ConfigError as error:
            raise ValueError(str(error)) from error
        settings = replace(settings, selected=select_rules([layer], settings.selected, catalog))
    if salvage:
        from avalint.salvage import salvage_fix

        return salvage_fix(data, settings, unsafe=unsafe, file=file)
    return fix_bytes(data, settings, unsafe=unsafe, file=file)
