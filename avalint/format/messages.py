"""The words of what the decoder saw (AVA101–AVA106, AVA301–AVA306, AVA501).

The decoder and the texture scans record numbers, not sentences: each
``Anomaly`` carries its pointer, its offsets and its ``details`` (the data its
rule reports), plus ``context``, the few numbers only the wording uses (a
packet's place in its chunk, a texture's size). Each function here says one
code's finding in words; the table of codes (``avalint.format.codes``) names
the function of each code, as glTF-Validator's ``errors.dart`` keeps every
issue's message in one place. The field a message names is read from the pointer.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

from avalint.core.wording import plural


class Anomaly(Protocol):
    """What a message reads of a decoder anomaly (``avalint.format.codec.anomaly.Anomaly``)."""

    @property
    def code(self) -> str: ...
    @property
    def pointer(self) -> str: ...
    @property
    def offset(self) -> int | None: ...
    @property
    def details(self) -> Mapping[str, Any]: ...
    @property
    def context(self) -> Mapping[str, Any]: ...


def _are(count: int) -> str:
    return "is" if count == 1 else "are"


def _remain(count: int) -> str:
    return "remains" if count == 1 else "remain"


# The fields named by a pointer of their own.
_FIELDS = {
    "/header/magic": "the magic byte",
    "/header/id": "the header id",
    "/header/version": "the version",
    "/vertices": "the vertex count",
    "/patches": "the patch count",
    "/reserved": "the reserved field",
    "/end_id": "the end id",
}
# The records a count counts: (one, many).
_RECORDS = {"/vertices": ("vertex", "vertices"), "/patches": ("patch record", "patch records")}


def _field(pointer: str) -> str:
    """What the bytes at ``pointer`` are, in words ("the vertex count", "patch 3", "the name of bone 2 …")."""
    named = _FIELDS.get(pointer)
    if named is not None:
        return named
    _, section, index, *rest = pointer.split("/")
    if section == "patches":
        return f"the texture size of patch {index}" if rest == ["texture", "size"] else f"patch {index}"
    if rest[0] in ("progeny", "sibling"):
        return f"the {rest[0]} flag of bone {index}"
    if rest[0] == "name":
        return f"the name of bone {index} (no NUL terminator)"
    return f"bone {index}"


def _index(pointer: str) -> str:
    """The record number of a ``/patches/N/…`` or ``/bones/N/…`` pointer."""
    return pointer.split("/")[2]


def bad_magic(a: Anomaly) -> str:
    return f"the first byte is 0x{a.details['value']:02x}, not 0x42 ('B'): this is not an AVA file, or a damaged one"


def version(a: Anomaly) -> str:
    return f"the version is {a.details['value']}; only version 1 is defined (read on as version 1)"


def eof(a: Anomaly) -> str:
    d = a.details
    have = d["available"]
    return (
        f"the file ends inside {_field(a.pointer)} at 0x{a.offset:x}: it needs {plural(d['needed'], 'byte')}, "
        f"{have} {_remain(have)} ({d['missing']} missing)"
    )


def count(a: Anomaly) -> str:
    if a.pointer.startswith("/patches/"):
        return _texture_size(a)
    if a.pointer.startswith("/bones/"):
        return _bone_count(a)
    what, value = _field(a.pointer), a.details["value"]
    if value < 0:
        return f"{what} is {value}; a count cannot be negative"
    d = a.details
    record, records = _RECORDS[a.pointer]
    left = d["available"]
    return (
        f"{what} is {value}, which needs at least {plural(d['needed'], 'byte')}, but only {left} {_remain(left)} "
        f"(room for {plural(d['fit'], record, records)}; {d['missing']} missing): the file is cut short "
        "or the count is wrong"
    )


def _texture_size(a: Anomaly) -> str:
    """AVA104 of a texture's size (R8)."""
    size, left = a.details["value"], a.details["available"]
    short = "a size cannot be negative" if size < 0 else f"only {plural(left, 'byte')} {_remain(left)}"
    return f"the texture of patch {_index(a.pointer)} declares {plural(size, 'byte')} of RLE data, but {short}"


def _bone_count(a: Anomaly) -> str:
    """AVA104 of a bone's vertex count (R13)."""
    count, left = a.details["value"], a.details["available"]
    needs = f"that needs {4 * count} bytes and only {left} {_remain(left)}"
    short = "a count cannot be negative" if count < 0 else needs
    return f"bone {_index(a.pointer)} lists {plural(count, 'vertex', 'vertices')}, but {short}"


def end_id(a: Anomaly) -> str:
    return f"the end id is {a.details['end_id']}, but the header id is {a.details['header_id']}; they must match"


def trailing(a: Anomaly) -> str:
    count = a.details["count"]
    return f"{plural(count, 'byte')} {'follows' if count == 1 else 'follow'} the end id; nothing may follow it"


def overrun(a: Anomaly) -> str:
    d = a.details
    return (
        f"a packet at chunk offset {a.context['packet']} of the texture of patch {d['patch']} runs "
        f"{plural(d['excess'], 'byte')} past the end of its {d['channel']} channel row "
        f"(pixel row {d['y']}, {plural(a.context['width'], 'byte')})"
    )


def noop(a: Anomaly) -> str:
    d = a.details
    return (
        f"the texture of patch {d['patch']} uses the -128 no-op control byte {plural(d['count'], 'time')}, "
        f"first at chunk offset {d['first']}; conforming writers never emit it"
    )


def truncated(a: Anomaly) -> str:
    d = a.details
    row, missing = d["rows_complete"], d["missing"]
    y, channel = a.pointer.split("/")[-2:]
    return (
        f"the texture data of patch {d['patch']} ends in channel row {row} ({channel}, pixel row {y}) "
        f"after {row} of {a.context['rows']} rows: {plural(missing, 'pixel byte')} {_are(missing)} missing"
    )


def slack(a: Anomaly) -> str:
    slack = a.details["slack"]
    return (
        f"{plural(slack, 'byte')} {_are(slack)} left in the texture chunk of patch {a.details['patch']} "
        "after its last channel row"
    )


def dimensions(a: Anomaly) -> str:
    d = a.details
    return (
        f"the texture of patch {d['patch']} is {d['width']} x {d['height']}: dimensions must both be positive "
        f"(or both 0 for no texture); its {plural(d['size'], 'byte')} of data {_are(d['size'])} skipped"
    )


def too_large(a: Anomaly) -> str:
    d = a.details
    return (
        f"the texture of patch {d['patch']} is {d['width']} x {d['height']} = {d['width'] * d['height']} pixels, "
        f"over the limit of {d['limit']} (max-texture-pixels); "
        f"its {plural(d['size'], 'byte')} {_are(d['size'])} skipped undecoded"
    )


def flag(a: Anomaly) -> str:
    d = a.details
    return f"the {d['flag']} flag of bone {d['bone']} is {d['value']}; flags are 0 or 1 (read as 1)"
