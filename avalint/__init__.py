"""avalint: validate and repair AVA v1 3D-model files.

The public API (SPEC §6)::

    model = avalint.load("robot.ava")      # or avalint.loads(data)
    data = avalint.dumps(model)            # bytes; identical to an untouched input
    diagnostics = avalint.check("robot.ava")
    result = avalint.fix("robot.ava")     # FixResult: .data (new bytes), .applied, .remaining
    glb = avalint.export("robot.ava")      # glTF 2.0 bytes (SPEC §10)
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, Unpack

from avalint._version import __version__
from avalint.core.limits import DEFAULT_MAX_TEXTURE_PIXELS as _MAX_TEXTURE_PIXELS

if TYPE_CHECKING:
    from avalint.api import BytesLike, RuleOptions, Selectors, Source, Writable
    from avalint.core.diagnostics import Diagnostic as Diagnostic
    from avalint.core.diagnostics import Severity as Severity
    from avalint.core.errors import ArgumentError as ArgumentError
    from avalint.core.errors import ConfigError as ConfigError
    from avalint.core.errors import Error as Error
    from avalint.core.errors import InternalError as InternalError
    from avalint.core.errors import ModelError as ModelError
    from avalint.core.errors import ReadError as ReadError
    from avalint.core.errors import RegistryError as RegistryError
    from avalint.core.errors import TextureError as TextureError
    from avalint.core.errors import UnknownNameError as UnknownNameError
    from avalint.core.errors import VerificationError as VerificationError
    from avalint.core.errors import WriteError as WriteError
    from avalint.format.model import Anomaly as Anomaly
    from avalint.format.model import Attributes as Attributes
    from avalint.format.model import Bone as Bone
    from avalint.format.model import Model as Model
    from avalint.format.model import Patch as Patch
    from avalint.format.model import Patches as Patches
    from avalint.format.model import Texture as Texture
    from avalint.repair.fixer import AppliedFix as AppliedFix
    from avalint.repair.fixer import FixResult as FixResult

# The public types, by the module that defines them; imported on first use so
# that ``import avalint`` (and ``avalint --version``) stays light.
_PUBLIC = {
    "avalint.core.diagnostics": ("Diagnostic", "Severity"),
    "avalint.core.errors": (
        "Error", "ArgumentError", "ConfigError", "ModelError", "InternalError", "ReadError",
        "RegistryError", "TextureError", "UnknownNameError", "VerificationError", "WriteError",
    ),
    "avalint.repair.fixer": ("FixResult", "AppliedFix"),
    "avalint.format.model": ("Model", "Patches", "Patch", "Attributes", "Bone", "Texture", "Anomaly"),
}
_HOME = {name: module for module, names in _PUBLIC.items() for name in names}

__all__ = ["__version__", "load", "loads", "dump", "dumps", "check", "fix", "export", *_HOME]


def __getattr__(name: str) -> Any:
    module = _HOME.get(name)
    if module is None:
        raise AttributeError(f"module 'avalint' has no attribute {name!r}")
    # Imported here for start-up time: only this path needs it.
    import importlib

    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_HOME})


def loads(data: BytesLike, *, max_texture_pixels: int = _MAX_TEXTURE_PIXELS) -> Model:
    """Decode a file's bytes into a ``Model``.

    Nothing in the bytes raises: what the decoder noticed is in
    ``model.anomalies`` (and ``model.complete`` is False when decoding stopped).
    Anything but bytes-like is an ``ArgumentError`` (a ``TypeError``).
    """
    # Imported here for start-up time: only this path needs it.
    from avalint.api import check_int, is_bytes_like
    from avalint.core.errors import ArgumentError
    from avalint.format.decode import loads as _loads

    if not is_bytes_like(data):
        raise ArgumentError(f"data: loads() takes bytes, not {type(data).__name__}; load() takes a path or a file")
    return _loads(data, max_texture_pixels=check_int("max_texture_pixels", max_texture_pixels))


def load(source: Source, *, max_texture_pixels: int = _MAX_TEXTURE_PIXELS) -> Model:
    """Read and decode a file: a path, a binary file object (read, not closed) or its bytes.

    A path that cannot be read raises ``avalint.ReadError`` (an ``OSError``).
    """
    # Imported here for start-up time: only this path needs it.
    from avalint.api import read_source

    data, _ = read_source(source)
    return loads(data, max_texture_pixels=max_texture_pixels)


def dumps(model: Model, *, partial: bool = False) -> bytes:
    """Encode a model as AVA v1 bytes; for an untouched decoded file, its exact input.

    A model that cannot be written faithfully is refused with an
    ``avalint.ModelError`` (a ``ValueError``) naming the field and its
    RFC 6901 pointer: a model whose decoding stopped before the end of its
    file (AVA103, AVA104: what was not decoded would be lost) unless
    ``partial=True``, a NUL byte or a ``str`` in a bone name,
    column arrays of different lengths or the wrong dtype, texture keys that
    are not patch indices, bones out of pre-order.
    """
    # Imported here for start-up time: only this path needs it.
    from avalint.api import check_bool
    from avalint.format.encode import dumps as _dumps
    from avalint.format.encode import validate

    check_bool("partial", partial)
    validate(model, partial=partial)
    return _dumps(model)


def dump(model: Model, target: str | os.PathLike[str] | Writable, *, partial: bool = False) -> None:
    """Write ``dumps(model)`` to a path (atomically, as ``fix`` does) or a binary file object (left open).

    A path is replaced in one rename: a reader sees the old file or the new
    one, never a mix; failure is an ``avalint.WriteError`` and leaves it as it was.
    """
    # Imported here for start-up time: only this path needs it.
    from avalint.api import is_path
    from avalint.core.errors import ArgumentError
    from avalint.core.writing import write_atomic

    data = dumps(model, partial=partial)
    if is_path(target):
        write_atomic(target, data)
        return
    write = getattr(target, "write", None)
    if isinstance(target, (bool, int)) or not callable(write):
        raise ArgumentError(f"target: expected a path or a binary file object, not {type(target).__name__}")
    write(data)


def check(
    source: Source | Model,
    *,
    name: str | None = None,
    select: Selectors = None,
    ignore: Selectors = (),
    extend_select: Selectors = (),
    severity: Mapping[str, str] | None = None,
    config: bool | str | os.PathLike[str] | None = None,
    **options: Unpack[RuleOptions],
) -> list[Diagnostic]:
    """Check a file (path, bytes or binary file object) or a ``Model``: its diagnostics, by offset.

    ``select``, ``ignore`` and ``extend_select`` take codes or prefixes
    (``"AVA3"``) as on the command line; ``severity`` maps codes or prefixes
    to ``"error"``, ``"warning"`` or ``"info"``; the rule options are keywords
    (``edge_tolerance=1e-4``). Configuration files are read only when asked:
    ``config=True`` finds one as the command line does, a path names one; the
    call's options are laid over it. ``name`` sets the file name the
    diagnostics carry. A ``Model`` is checked as the file ``dumps(model)``
    writes, so edits since decoding are seen (one that ``dumps`` refuses
    raises its ``avalint.ModelError``; one whose decoding stopped is checked
    as decoded). A path that cannot be read
    raises ``avalint.ReadError``; a wrong type is an ``avalint.ArgumentError``
    (a ``TypeError``) naming the parameter, an unknown code or bad value an
    ``avalint.ConfigError`` (a ``ValueError``).
    """
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.engine import Contents, check_model
    from avalint.api import read_resolved
    from avalint.format.model import Model
    from avalint.workspace.checking import check_data

    model = source if isinstance(source, Model) else None
    data, file, resolved = read_resolved(
        source, name, model is None, select=select, ignore=ignore, extend_select=extend_select,
        severity=severity, config=config, options=options,
    )
    if model is not None:
        written = _written(model)
        if written is None:
            return check_model(model, resolved.settings, file)
        data, written = written, None
    contents = Contents(data)
    del data  # the check lets the bytes of a file it read go once decoded: nothing here may hold them
    # The command line's check of one file: the same settings resolved, the same per-file pipeline.
    return check_data(contents, file, None, resolved.settings, excerpts=False).diagnostics


def _written(model: Model) -> bytes | None:
    """What a model check reads: the bytes the model writes, or None when its decoding
    stopped and the model itself is checked (what it lost is what the check must report)."""
    if model.stopped:
        return None
    return dumps(model)


def fix(
    source: Source,
    *,
    name: str | None = None,
    unsafe: bool | None = None,
    select: Selectors = None,
    ignore: Selectors = (),
    extend_select: Selectors = (),
    severity: Mapping[str, str] | None = None,
    config: bool | str | os.PathLike[str] | None = None,
    salvage: bool = False,
    **options: Unpack[RuleOptions],
) -> FixResult:
    """Fix a file (path, bytes or binary file object) and return a ``FixResult``; nothing is written.

    ``result.data`` is the fixed file (the input itself when nothing changed),
    ``result.applied`` the fixes in the order they ran, ``result.remaining`` the
    diagnostics left, ``result.refused`` why a file that does not decode fully
    was left alone. Unsafe fixes run only with ``unsafe=True`` (or
    ``unsafe-fixes`` in the configuration when ``unsafe`` is not given). The
    other options are those of ``check``. ``salvage=True`` rebuilds a file
    that does not decode fully (SPEC §9) instead of refusing it;
    ``result.salvage`` is then its ``SalvageReport`` (``.to_dict()`` for plain
    data). Raises ``avalint.ReadError`` for a path that cannot be read and
    ``avalint.InternalError`` when a fix fails its verification.
    """
    # Imported here for start-up time: only this path needs it.
    from avalint.api import check_bool, read_resolved
    from avalint.repair.fixer import fix_bytes

    check_bool("unsafe", unsafe, optional=True)
    check_bool("salvage", salvage)
    data, file, resolved = read_resolved(
        source, name, select=select, ignore=ignore, extend_select=extend_select,
        severity=severity, config=config, options=options,
    )
    run_unsafe = resolved.unsafe_fixes if unsafe is None else unsafe
    if salvage:
        # Imported here for start-up time: only this path needs it.
        from avalint.repair.salvage import salvage_fix

        return salvage_fix(data, resolved.settings, unsafe=run_unsafe, file=file)
    return fix_bytes(data, resolved.settings, unsafe=run_unsafe, file=file)


def export(
    source: Source | Model,
    *,
    name: str | None = None,
    tessellation: int = 8,
    container: str = "glb",
) -> bytes:
    """A file (path, bytes or binary file object) or a ``Model`` as glTF 2.0 (SPEC §10): ``container``
    "glb" (binary) or "gltf" (JSON with its buffer and images embedded), each patch sampled on an
    (N+1) × (N+1) grid, N = ``tessellation`` (1 … 64). ``name`` names the file in the scene's root
    node and ``asset.extras``. Patches that cannot be drawn are left out (``avalint export`` names
    them). A file that does not decode fully raises ``avalint.ModelError`` (rebuild it with
    ``fix(..., salvage=True)``); a bad argument is an ``avalint.ArgumentError``.
    """
    # Imported here for start-up time: only this path needs it.
    from avalint.api import exported

    return exported(source, name=name, tessellation=tessellation, container=container).data
