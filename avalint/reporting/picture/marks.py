"""What a picture marks, read from the findings' structured fields (never from their messages).

Patches a finding names (its ``data["patch"]``, else the patch its pointer is
in) are tinted by severity; the edges of AVA211–AVA214 (patch and side, from
the rule's data) are drawn as lines; the vertices of AVA205, AVA206, AVA503,
AVA504 and AVA505 as dots (AVA502's vertex does not exist, so it has none).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cache

from avalint.analysis.registry import rules
from avalint.core.diagnostics import Diagnostic, Severity

# RGB of each severity's marks: error red, warning amber, info blue.
COLORS = {
    Severity.ERROR: (0.86, 0.1, 0.1),
    Severity.WARNING: (1.0, 0.66, 0.0),
    Severity.INFO: (0.15, 0.45, 0.95),
}
_PATCH_POINTER = re.compile(r"^/patches/(\d+)(?:/|$)")


@dataclass(frozen=True)
class Mark:
    """One thing to mark: a patch, an edge (patch and side) or a vertex, and the finding's code and severity."""

    code: str
    severity: Severity
    finding: int  # position of the finding among those marked
    patch: int | None = None
    side: int | None = None
    vertex: int | None = None


@dataclass
class Marks:
    patches: list[Mark] = field(default_factory=list)
    edges: list[Mark] = field(default_factory=list)
    vertices: list[Mark] = field(default_factory=list)
    names: dict[str, str] = field(default_factory=dict)  # code -> rule name


def _int(value) -> int | None:
    return value if type(value) is int and value >= 0 else None


def edges_of(d: Diagnostic) -> list[tuple[int, int]]:
    """The (patch, side) pairs an edge finding names, from its data."""
    data = d.data
    if "patches" in data and "sides" in data:
        pairs = list(zip(data["patches"], data["sides"], strict=False))
    elif "first_side" in data:
        pairs = [(data.get("first"), data["first_side"]), (data.get("second"), data.get("second_side"))]
    else:
        pairs = [(data.get("patch"), data.get("side"))]
    return [(p, s) for p, s in pairs if _int(p) is not None and _int(s) is not None and s < 4]


def patch_of(d: Diagnostic) -> int | None:
    """The patch a finding is about: its data's ``patch``, else the one its pointer names."""
    patch = _int(d.data.get("patch"))
    if patch is not None:
        return patch
    match = _PATCH_POINTER.match(d.pointer)
    return int(match.group(1)) if match else None


@cache
def _marking() -> dict[str, str | None]:
    """What each rule's findings name (``Rule.marks``): "edge", "vertex", or None for a patch."""
    return {code: entry.rule.marks for code, entry in rules().items()}


def marks_from(diagnostics: list[Diagnostic]) -> Marks:
    marks = Marks()
    marking = _marking()
    for k, d in enumerate(diagnostics):
        kind = marking.get(d.code)
        if kind == "edge":
            marks.edges.extend(Mark(d.code, d.severity, k, patch=p, side=s) for p, s in edges_of(d))
        elif kind == "vertex":
            vertex = _int(d.data.get("vertex"))
            if vertex is not None:
                marks.vertices.append(Mark(d.code, d.severity, k, vertex=vertex))
        else:
            patch = patch_of(d)
            if patch is not None:
                marks.patches.append(Mark(d.code, d.severity, k, patch=patch))
        marks.names.setdefault(d.code, d.rule)
    return marks


def legend_entries(drawn: list[Mark], names: dict[str, str]) -> list[tuple[tuple[float, float, float], str]]:
    """One (color, text) line per code among the marks drawn: its worst severity's color, name and
    how many of its findings were drawn."""
    worst: dict[str, Severity] = {}
    findings: dict[str, set[int]] = {}
    for mark in drawn:
        findings.setdefault(mark.code, set()).add(mark.finding)
        if mark.code not in worst or worst[mark.code].rank < mark.severity.rank:
            worst[mark.code] = mark.severity
    return [(COLORS[worst[code]], f"{code} {names.get(code, '')} ({len(findings[code])})") for code in sorted(findings)]
