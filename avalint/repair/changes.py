"""What a fix changed, field by field, for ``fix --diff`` (``describe``): at most ``CHANGES_PER_SECTION``
changes a section, the rest counted."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from avalint.analysis.facts import format_number, format_point
from avalint.core.wording import plural
from avalint.format.codec import layout as L
from avalint.format.model import Model, same_bits


@dataclass(frozen=True)
class Change:
    """One field that a fix changed: ``pointer`` (RFC 6901), old and new value as text."""

    pointer: str
    old: str
    new: str

    def __str__(self) -> str:
        return f"{self.pointer}: {self.old} -> {self.new}"


CHANGES_PER_SECTION = 12


def _ints(values, limit: int = 16) -> str:
    values = [int(v) for v in values]
    shown = ", ".join(str(v) for v in values[:limit])
    return f"[{shown}{', …' if len(values) > limit else ''}] ({len(values)})" if len(values) > limit else f"[{shown}]"


class _Collector:
    """Changes in sections, at most ``CHANGES_PER_SECTION`` each; the rest are counted."""

    def __init__(self) -> None:
        self.changes: list[Change] = []
        self.omitted = 0
        self._in_section = 0

    def section(self) -> None:
        self._in_section = 0

    def add(self, pointer: str, old: str, new: str) -> None:
        if self._in_section < CHANGES_PER_SECTION:
            self.changes.append(Change(pointer, old, new))
        else:
            self.omitted += 1
        self._in_section += 1


def _differing_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Indices of the first axis where a and b differ bit for bit (same shapes)."""
    if len(a) == 0:
        return np.zeros(0, np.int64)
    flat_a = np.ascontiguousarray(a).reshape(len(a), -1).view(np.uint32)
    flat_b = np.ascontiguousarray(b).reshape(len(b), -1).view(np.uint32)
    return np.flatnonzero((flat_a != flat_b).any(axis=1))


def _texture_text(texture) -> str:
    if texture is None:
        return "no texture"
    return f"{texture.width} x {texture.height}, {plural(len(texture.chunk), 'byte')} of RLE data"


def _describe_texture(out: _Collector, index: int, a, b) -> None:
    pointer = f"/patches/{index}/texture"
    if a is None or b is None or (a.width, a.height) != (b.width, b.height):
        out.add(pointer, _texture_text(a), _texture_text(b))
        return
    if a.chunk == b.chunk:
        return
    if a.has_pixels and b.has_pixels:
        changed = int(np.count_nonzero((a.pixels != b.pixels).any(axis=2)))
        # AVA303: decoded as zeros before the fix too (but a stream-exact texture is read as one stream).
        padded = a.scan is not None and a.scan.missing and not a.scan.stream_exact
        unchanged = "the other pixels unchanged" if padded else "pixels unchanged"
        pixels = unchanged if changed == 0 else f"{plural(changed, 'pixel')} changed"
    else:
        pixels = "pixels not decoded"
    out.add(
        pointer,
        _texture_text(a),
        ", ".join([plural(len(b.chunk), "byte"), "canonical packing (R14)", *_repairs(a), pixels]),
    )


def _repairs(texture) -> list[str]:
    """What re-packing did to the stored data besides the pixels it decodes to (AVA301, AVA303, AVA304)."""
    scan = texture.scan
    if scan is None:
        return []
    done = []
    if scan.missing and not scan.stream_exact:  # a stream-exact texture is re-packed from its stream: no gap
        done.append(f"{plural(scan.missing, 'missing pixel byte')} padded with zeros")
    if len(scan.overruns) and not scan.stream_exact:
        done.append(f"{plural(len(scan.overruns), 'overrunning packet')} clipped at the row end")
    if scan.slack:
        done.append(f"{plural(scan.slack, 'byte')} of slack dropped")
    return done


def describe(a: Model, b: Model) -> tuple[list[Change], int]:
    """The fields that differ from ``a`` to ``b`` (both decoded), and how many more were left out."""
    out = _Collector()
    for section in (_describe_header, _describe_vertices, _describe_patches, _describe_bones, _describe_end):
        out.section()
        section(out, a, b)
    return out.changes, out.omitted


def _describe_header(out: _Collector, a: Model, b: Model) -> None:
    for name, pointer in (("magic", "/header/magic"), ("header_id", "/header/id"), ("reserved", "/reserved")):
        if getattr(a, name) != getattr(b, name):
            out.add(pointer, getattr(a, name).hex(), getattr(b, name).hex())
    if a.version != b.version:
        out.add("/header/version", str(a.version), str(b.version))


def _describe_vertices(out: _Collector, a: Model, b: Model) -> None:
    if len(a.vertices) != len(b.vertices):
        out.add(
            "/vertices", plural(len(a.vertices), "vertex", "vertices"), plural(len(b.vertices), "vertex", "vertices")
        )
        return
    for i in _differing_rows(a.vertices, b.vertices).tolist():
        out.add(f"/vertices/{i}", format_point(a.vertices[i]), format_point(b.vertices[i]))


def _describe_patches(out: _Collector, a: Model, b: Model) -> None:
    """The corners, controls, attributes and textures, a section each (the patch count alone when it changed)."""
    pa, pb = a.patches, b.patches
    if len(pa) != len(pb):
        out.add("/patches", plural(len(pa), "patch", "patches"), plural(len(pb), "patch", "patches"))
        return
    for i in _differing_rows(pa.corners, pb.corners).tolist():
        out.add(f"/patches/{i}/corners", _ints(pa.corners[i]), _ints(pb.corners[i]))
    out.section()
    for i in _differing_rows(pa.controls, pb.controls).tolist():
        for k in _differing_rows(pa.controls[i], pb.controls[i]).tolist():
            out.add(
                f"/patches/{i}/controls/{L.CONTROL_NAMES[k]}",
                format_point(pa.controls[i, k]),
                format_point(pb.controls[i, k]),
            )
    out.section()
    for i in _differing_rows(pa.attributes, pb.attributes).tolist():
        for k in _differing_rows(pa.attributes[i][:, None], pb.attributes[i][:, None]).tolist():
            out.add(
                f"/patches/{i}/attributes/{L.ATTRIBUTE_NAMES[k]}",
                format_number(pa.attributes[i, k]),
                format_number(pb.attributes[i, k]),
            )
    out.section()
    for i in sorted(pa.textures.keys() | pb.textures.keys()):
        _describe_texture(out, i, pa.textures.get(i), pb.textures.get(i))
        for texture in (pa.textures.get(i), pb.textures.get(i)):
            if texture is not None:
                texture.release_pixels()


def _describe_bones(out: _Collector, a: Model, b: Model) -> None:
    if len(a.bones) != len(b.bones):
        out.add("/bones", plural(len(a.bones), "bone"), plural(len(b.bones), "bone"))
        return
    for j, (x, y) in enumerate(zip(a.bones, b.bones, strict=False)):
        for flag, (old, new) in zip(
            ("progeny", "sibling"), zip(x.stored_flags or (), y.stored_flags or (), strict=False), strict=False
        ):
            if old != new:
                out.add(f"/bones/{j}/{flag}", str(old), str(new))
        if x.name != y.name:
            out.add(f"/bones/{j}/name", repr(x.name), repr(y.name))
        if x.parent != y.parent:
            out.add(f"/bones/{j}/parent", str(x.parent), str(y.parent))
        for part in ("translate", "rotate", "roll"):
            if not same_bits(getattr(x, part), getattr(y, part)):
                out.add(f"/bones/{j}/{part}", format_point(getattr(x, part)), format_point(getattr(y, part)))
        if not same_bits(x.vertices, y.vertices):
            out.add(f"/bones/{j}/vertices", _ints(x.vertices), _ints(y.vertices))


def _describe_end(out: _Collector, a: Model, b: Model) -> None:
    if a.effective_end_id != b.effective_end_id:
        out.add("/end_id", a.effective_end_id.hex(), b.effective_end_id.hex())
    if a.trailing != b.trailing:
        out.add("/trailing", plural(len(a.trailing), "byte"), plural(len(b.trailing), "byte"))
