"""The rule options of SPEC §2, each declared once.

An option is one field of ``Options`` made with ``option(default, kind, doc)``:
its configuration key is the field name in kebab case (``max_vertices`` ->
``max-vertices``), its type the field's annotation, and ``kind`` says which
values a configuration file may give (and normalizes them). Everything else is
derived from these fields: ``OPTIONS`` (key -> ``Option``), the configuration
keys ``config.py`` accepts and how it checks them, each rule's documented
defaults (a rule names its options by key; tests/test_registry.py checks that
the docstring's ``Options`` lines are ``Option.doc_line()``), and ``rules --json``.

``Options`` also carries ``sources``: where each option given by a
configuration was set (the file and profile), so that a message can say which
configuration set the limit it applies (SPEC §2 group 6). Being a field, it is
part of what the cache key covers.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

from avalint.core.errors import ConfigError
from avalint.core.limits import DEFAULT_MAX_TEXTURE_PIXELS


class InvalidOption(ConfigError):
    """A configuration value an option does not accept; the message says what it must be."""


def describe(value: Any) -> str:
    """A configuration value as a message quotes it (TOML spelling where it differs from Python's),
    escaped and capped: a hostile file's value cannot flood or steer a terminal."""
    if isinstance(value, str):
        return repr(value) if len(value) <= 60 else repr(value[:60]) + f"… ({len(value)} characters)"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, list):
        return f"the list {value!r}" if len(repr(value)) < 60 else "a list"
    if isinstance(value, dict):
        return "a table"
    return f"a {type(value).__name__}"


def _is_number(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float)) and math.isfinite(value)


def tolerance(value: Any) -> float:
    if not _is_number(value) or value < 0:
        raise InvalidOption(
            f"must be a finite number >= 0 (relative to the bounding-box diagonal), not {describe(value)}"
        )
    return float(value)


def number_range(value: Any) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2 or not all(_is_number(v) for v in value):
        raise InvalidOption(f"must be two finite numbers [low, high], not {describe(value)}")
    low, high = float(value[0]), float(value[1])
    if low > high:
        raise InvalidOption(f"the low end {value[0]!r} is above the high end {value[1]!r}")
    return (low, high)


def whole(unit: str, minimum: int) -> Callable[[Any], int]:
    """A whole number of ``unit`` >= ``minimum``."""

    def check(value: Any) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise InvalidOption(f"must be a whole number of {unit} >= {minimum}, not {describe(value)}")
        return value

    return check


def option(default: Any, kind: Callable[[Any], Any], doc: str) -> Any:
    """One option's declaration: its default, the values it accepts (``kind``) and its one-line doc."""
    return field(default=default, metadata={"kind": kind, "doc": doc})


@dataclass(frozen=True)
class Options:
    """The rule options of SPEC §2, frozen; rules read them, never config files."""

    edge_tolerance: float = option(
        1e-6, tolerance,
        "largest distance between corresponding interior control points, as a fraction of the bounding-box diagonal.",
    )
    coincident_tolerance: float = option(
        1e-6, tolerance,
        "largest distance, as a fraction of the bounding-box diagonal, at which two vertices are at the same position.",
    )
    color_range: tuple[float, float] = option(
        (0.0, 1.0), number_range,
        "the lowest and highest allowed color, transparency and specular color component, both inclusive.",
    )
    max_texture_pixels: int = option(
        DEFAULT_MAX_TEXTURE_PIXELS, whole("pixels", 1),
        "the most pixels (width × height) a texture may have before it is reported and left undecoded.",
    )
    max_archive_member: int = option(
        256 * 1024 * 1024, whole("bytes", 1),
        "the most bytes an archive member may hold, counted as it is read, before it is reported and not checked.",
    )
    # Group 6, the budgets: None (the default) means "not set", and the rule reports nothing.
    max_vertices: int | None = option(None, whole("vertices", 0), "the most vertices a file may have.")
    max_patches: int | None = option(None, whole("patches", 0), "the most patches a file may have.")
    max_texture_side: int | None = option(
        None, whole("pixels", 1), "the most pixels a texture may be wide, or tall."
    )
    max_total_texture_pixels: int | None = option(
        None, whole("pixels", 0), "the most pixels (width × height) a file's textures may hold together."
    )
    max_bones: int | None = option(None, whole("bones", 0), "the most bones a file may have.")
    max_bone_depth: int | None = option(
        None, whole("levels", 1), "the most levels the bone tree may have (a root bone is at depth 1)."
    )
    max_file_size: int | None = option(None, whole("bytes", 0), "the most bytes a file may have.")
    # (key, where it was set) for the options a configuration gave, e.g.
    # ("max-vertices", "pyproject.toml, profile mobile"); not an option itself.
    sources: tuple[tuple[str, str], ...] = ()

    def source(self, key: str) -> str | None:
        """Where the configuration set option ``key``; None when it is not from a configuration."""
        return dict(self.sources).get(key)

    def limit_text(self, key: str) -> str:
        """``max-vertices, set in pyproject.toml (profile mobile)``: an option as a message names it."""
        where = self.source(key)
        return f"{key}, set in {where}" if where else key


@dataclass(frozen=True)
class Option:
    """One option as derived from its ``Options`` field."""

    key: str
    attribute: str
    default: Any
    kind: Callable[[Any], Any]
    doc: str

    def parse(self, value: Any) -> Any:
        """The configuration value, checked and normalized; ``InvalidOption`` when it is not accepted."""
        return self.kind(value)

    def doc_line(self) -> str:
        """The line a rule's docstring documents this option with, under ``Options``: the default as TOML."""
        default = "none" if self.default is None else toml_value(self.default)
        return f"- `{self.key}` (default: {default}): {self.doc}"


def toml_value(value: Any) -> str:
    """A default as the configuration file writes it: ``[0.0, 1.0]``, not Python's ``(0.0, 1.0)``."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(toml_value(item) for item in value) + "]"
    if isinstance(value, str):
        return json.dumps(value)
    return repr(value)


OPTIONS: dict[str, Option] = {
    f.name.replace("_", "-"): Option(f.name.replace("_", "-"), f.name, f.default, f.metadata["kind"], f.metadata["doc"])
    for f in fields(Options)
    if "kind" in f.metadata
}
