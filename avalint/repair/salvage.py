"""Salvage: rebuild a well-formed file from a damaged one (SPEC §9).

A salvage case is a file that ``fix`` refuses (AVA101–AVA104). The decoder
says where it stopped and why; salvage works on the bytes from there:

- **A corrupted count** (AVA104 on the vertex count, the patch count, a texture
  size or a bone vertex count) is searched for first when the file still ends
  on its header id (``salvage_search``: the candidates the structure allows,
  sieved by ``salvage_structure``, and between several that work, R16's
  choice by their findings).
- **Cut files**, and a count no candidate settles, keep every record that is
  complete (``salvage_cut``).
- **Magic and version** are written as ``B`` and 1.

``salvage_bytes`` returns the new bytes (None when nothing can be kept) and a
``SalvageReport`` of what was decoded, kept and dropped. Its output is
verified before it is returned: it decodes fully and every kept record is the
input's, byte for byte (``VerificationError`` otherwise). ``salvage_fix`` is
``fix --salvage``: the salvaged file then gets the ordinary fixes, so that one
pass reaches their fixed point too.
"""

from __future__ import annotations

import numpy as np

from avalint.analysis.engine import Settings
from avalint.core.errors import VerificationError
from avalint.format.codec import layout as L
from avalint.format.decode import loads
from avalint.format.model import Anomaly, Model
from avalint.repair.fixer import Decoded, FixResult, Verifier, fix_bytes
from avalint.repair.salvage_cut import CutPlan, Writer, cut_file
from avalint.repair.salvage_fields import decoded_fully, layout_of, offset_of, stop_of, stored_value, with_i32
from avalint.repair.salvage_report import Candidate, Correction, Counts, Damage, SalvageReport, Search
from avalint.repair.salvage_search import MAX_DECODED, MAX_WALKED, WALK_BUDGET, search_count

__all__ = [
    "MAX_DECODED", "MAX_WALKED", "WALK_BUDGET", "Candidate", "Correction", "Counts", "CutPlan", "Damage",
    "SalvageReport", "Search", "Writer", "salvage_bytes", "salvage_fix",
]


def salvage_bytes(
    data: bytes, *, max_texture_pixels: int = L.DEFAULT_MAX_TEXTURE_PIXELS, encode: Writer | None = None
) -> tuple[bytes | None, SalvageReport]:
    """Rebuild a damaged file (SPEC §9): the new bytes (None when nothing can be kept) and the report.

    Meant for the files ``fix`` refuses; a file that decodes fully comes back
    as it is (outcome ``restored``, nothing rewritten). ``encode`` writes a cut
    file's bytes from its ``CutPlan`` (None: ``CutPlan.encode``); they are
    verified whoever wrote them, so a caller that must see bytes that fail
    the verification refused passes a writer that gets them wrong.
    """
    data = bytes(data)
    model = loads(data, max_texture_pixels=max_texture_pixels)
    damage = tuple(Damage(a.code, a.pointer, a.offset, a.message) for a in model.decode_failures)
    stop = stop_of(model)
    decoded = _decoded(model, stop)
    if len(data) < L.HEADER_SIZE:
        nothing = Counts(None, None, None, None, len(data))
        note = "the file ends inside its header: there is nothing to keep"
        return None, SalvageReport("nothing", damage, decoded, Counts(), nothing, 0, notes=(note,))
    fixed, rewritten = _header(data, model)
    if stop is None:
        return _restored(data, fixed, decoded, max_texture_pixels, (), damage, rewritten)
    notes: tuple[str, ...] = ()
    search = None
    at_count = stop.code == "AVA104" and stored_value(stop) < 0
    if stop.code == "AVA104" and _is_count(stop.pointer):
        if data[-L.END_ID_SIZE :] == model.header_id:
            value, search, reading = search_count(data, model, stop, max_texture_pixels)
            if value is not None:
                offset = offset_of(stop)
                found = (_correction(stop, value, search), search)
                out = with_i32(fixed, offset, value)
                # The reading the search decoded is the output's model when the header was left as it was.
                known = reading if fixed == data else None
                return _restored(data, out, decoded, max_texture_pixels, (offset,), damage, rewritten, found, known)
            at_count = True
        notes = (_count_note(stop, search, at_count),)
    cut = cut_file(data, model, stop, at_count, max_texture_pixels, encode)
    return cut.data, SalvageReport(
        "cut", damage, decoded, cut.kept, cut.dropped, len(cut.data), search=search,
        rewritten=(*rewritten, *cut.rewritten), notes=(*notes, *cut.notes),
    )


def _correction(stop: Anomaly, value: int, search: Search) -> Correction:
    chosen = (
        "the only candidate that works" if search.working == 1
        else f"of the {search.working} candidates that work, the one with the fewest findings (R16)"
    )
    reason = (
        f"{search.considered} candidates considered, {value} is {chosen}: with it the file decodes "
        "completely, every index in range, closed by its header id"
    )
    return Correction(stop.pointer, offset_of(stop), stored_value(stop), value, reason)


def _is_count(pointer: str) -> bool:
    """The count fields a search can correct: vertices, patches, a texture size, a bone's vertices."""
    return (
        pointer in ("/vertices", "/patches")
        or pointer.endswith("/texture/size")
        or (pointer.startswith("/bones/") and pointer.endswith("/vertices"))
    )


def _decoded(model: Model, stop: Anomaly | None) -> Counts:
    """What the decoder read completely, and where it stopped."""
    partial_bone = stop is not None and stop.code == "AVA104" and stop.pointer.startswith("/bones/")
    where = layout_of(model).size if stop is None or stop.offset is None else stop.offset
    return Counts(
        len(model.vertices), len(model.patches), len(model.patches.textures), len(model.bones) - partial_bone, where
    )


def _header(data: bytes, model: Model) -> tuple[bytes, list[str]]:
    """The bytes with magic ``B`` and version 1 (AVA101, AVA102), and what was rewritten."""
    rewritten: list[str] = []
    if model.magic != L.MAGIC:
        data = L.MAGIC + data[1:]
        rewritten.append(f"/header/magic: {model.magic.hex()} -> 42 ('B')")
    if model.version != L.VERSION:
        data = with_i32(data, 5, L.VERSION)
        rewritten.append(f"/header/version: {model.version} -> 1")
    return data, rewritten


def _restored(
    data: bytes,
    out: bytes,
    decoded: Counts,
    max_pixels: int,
    changed: tuple[int, ...],
    damage: tuple[Damage, ...],
    rewritten: list[str],
    search: tuple[Correction, Search] | None = None,
    known: Model | None = None,
) -> tuple[bytes, SalvageReport]:
    """A file made whole (the header rewritten, a count corrected), verified (``known``: the model of ``out``
    when it was decoded already)."""
    model = _verify_restored(out, data, max_pixels, changed, known)
    kept = Counts(len(model.vertices), len(model.patches), len(model.patches.textures), len(model.bones), len(data))
    correction, found = search if search is not None else (None, None)
    return out, SalvageReport(
        "restored", damage, decoded, kept, Counts(), len(out), correction, found, rewritten=tuple(rewritten)
    )


def _count_note(stop: Anomaly, search: Search | None, at_count: bool) -> str:
    """Why a count the decoder stopped at was not corrected, and how the file is cut."""
    stored = stored_value(stop)
    if search is not None:
        return (
            f"{stop.pointer} is {stored} and the file still ends on its header id, so the count is "
            f"wrong; {search.verdict}: the file is treated as cut at the count"
        )
    if at_count:
        return f"{stop.pointer} is {stored}, which no cut can make: the file is treated as cut at the count"
    return (
        f"{stop.pointer} is {stored} and the file does not end on its header id: it was cut, "
        "and the records that fit are kept"
    )


def _verify_restored(
    out: bytes, data: bytes, max_pixels: int, count_offsets: tuple[int, ...], known: Model | None
) -> Model:
    """A restored file decodes fully and differs from its input only in the magic, the version and the
    corrected count."""
    model = decoded_fully(out, max_pixels, known)
    allowed = {0, 5, 6, 7, 8}.union(*(range(offset, offset + 4) for offset in count_offsets))
    changed = (
        set()
        if len(out) != len(data)
        else set(np.flatnonzero(np.frombuffer(out, np.uint8) != np.frombuffer(data, np.uint8)).tolist())
    )
    if len(out) != len(data) or changed - allowed:
        raise VerificationError("salvage", "salvage changed bytes of the file it did not mean to change")
    return model


# -- as a fix -----------------------------------------------------------------------------


def salvage_fix(
    data: bytes, settings: Settings | None = None, *, unsafe: bool = False, file: str = "-", explain: bool = False,
    verify: Verifier | None = None, decoded: Decoded | None = None,
) -> FixResult:
    """``fix --salvage`` of one file's bytes: a ``FixResult``; nothing is written.

    A file that ``fix`` does not refuse gets the ordinary fixes (``salvage`` is
    None). A refused one is salvaged, and what salvage rebuilt then gets the
    ordinary fixes too (one pass reaches their fixed point, as ``fix`` does):
    ``data`` is the result, ``salvage`` the salvage report, ``applied`` the
    fixes after it, ``remaining`` the findings of ``data``. When nothing can be
    kept, ``refused`` says so and ``data`` is the input. ``verify`` and
    ``decoded`` are those of ``fix_bytes`` (salvage's own reading of the
    damaged bytes is not a model ``decoded`` sees).
    """
    settings = settings or Settings.default()
    data = bytes(data)
    result = fix_bytes(data, settings, unsafe=unsafe, file=file, explain=explain, verify=verify, decoded=decoded)
    if result.refused is None:
        return result
    out, report = salvage_bytes(data, max_texture_pixels=settings.options.max_texture_pixels)
    if out is None:
        return FixResult(
            file=file,
            original=data,
            data=data,
            remaining=result.remaining,
            refused="nothing salvaged: the file ends inside its header",
            salvage=report,
        )
    fixed = fix_bytes(out, settings, unsafe=unsafe, file=file, explain=explain, verify=verify, decoded=decoded)
    return FixResult(
        file=file, original=data, data=fixed.data, applied=fixed.applied, remaining=fixed.remaining,
        unsafe_available=fixed.unsafe_available, refused=fixed.refused, salvage=report,
    )
