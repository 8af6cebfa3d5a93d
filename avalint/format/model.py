"""The decoded file: numpy arrays, plus the raw bytes needed to write it back (SPEC §6).

A model decoded from bytes remembers what the arrays alone cannot say: the RLE
packing of each texture chunk as stored, the bone flags as stored (R13 allows any
non-zero value), the end id and anything after it. Writing an untouched model
therefore reproduces its input byte for byte, and a texture whose pixels are
replaced is written in canonical form (R14).
"""

from __future__ import annotations

from collections.abc import Iterator, MutableMapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from avalint.core.errors import ArgumentError, ModelError, TextureError, UnknownNameError
from avalint.format.codec import layout as L
from avalint.format.codec import rle
from avalint.format.codec.anomaly import Anomaly as Anomaly
from avalint.format.codec.rle import TextureScan
from avalint.format.codec.texture import decode_pixels, texture_anomalies
from avalint.format.codes import DECODE_FAILURES, DECODE_STOPS


def _frozen(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


class Texture:
    """A patch's RLE texture: ``width`` × ``height`` RGBA pixels (R10).

    ``chunk`` is the RLE data exactly as stored; ``pixels`` is decoded from it on
    first use. A texture built from pixels (``Texture.from_pixels``) has no stored
    chunk and is packed canonically (R14) when written. A texture whose
    dimensions are malformed (AVA305) or too large (AVA306) keeps its chunk
    verbatim and has no pixels.
    """

    def __init__(
        self,
        width: int,
        height: int,
        chunk: bytes | None = None,
        pixels: np.ndarray | None = None,
        *,
        max_pixels: int = L.DEFAULT_MAX_TEXTURE_PIXELS,
    ) -> None:
        if chunk is None and pixels is None:
            raise ModelError("a texture needs its RLE chunk or its pixels")
        self.width = int(width)
        self.height = int(height)
        self._chunk = None if chunk is None else bytes(chunk)
        self._pixels = pixels
        self._scan: TextureScan | None = None
        self.max_pixels = max_pixels

    @classmethod
    def from_pixels(cls, pixels: np.ndarray) -> Texture:
        """A texture holding these (height, width, 4) uint8 RGBA pixels."""
        array = np.asarray(pixels)
        if array.ndim != 3 or array.shape[2] != 4 or array.dtype != np.uint8:
            raise ModelError(f"pixels must be a (height, width, 4) uint8 array, not {array.dtype} {array.shape}")
        if array.shape[0] < 1 or array.shape[1] < 1:
            raise ModelError(f"a texture has at least one pixel, not {array.shape[1]} x {array.shape[0]}")
        height, width = array.shape[:2]
        return cls(
            width,
            height,
            pixels=_frozen(np.array(array, copy=True)),
            max_pixels=max(width * height, L.DEFAULT_MAX_TEXTURE_PIXELS),
        )

    @property
    def dimensions_valid(self) -> bool:
        """R8: both dimensions positive (AVA305 otherwise)."""
        return self.width > 0 and self.height > 0

    @property
    def decodable(self) -> bool:
        """Valid dimensions within ``max_pixels`` (AVA306 otherwise)."""
        return self.dimensions_valid and self.width * self.height <= self.max_pixels

    @property
    def fillable(self) -> bool:
        """R12: the stored chunk can yield width × height × 4 bytes at all.

        PackBits expands at most 64 : 1, so a chunk of ``size`` bytes never
        decodes to more than 64 × size bytes: a texture claiming more is
        truncated whatever its data (AVA303), and its pixels are never
        allocated from the claim.
        """
        if self._chunk is None:
            return True
        return 4 * self.width * self.height <= L.RLE_MAX_EXPANSION * len(self._chunk)

    @property
    def has_pixels(self) -> bool:
        """``pixels`` can be read: decodable, and fillable by its chunk (R12)."""
        return self._pixels is not None or (self.decodable and self.fillable)

    @property
    def stored(self) -> bool:
        """True while the texture still has its chunk as it was decoded."""
        return self._chunk is not None

    @property
    def chunk(self) -> bytes:
        """The RLE data to write: as stored, or the canonical packing of the pixels."""
        if self._chunk is None:
            self._chunk = rle.encode_rows(rle.pixels_to_planes(self.pixels))
        return self._chunk

    @property
    def scan(self) -> TextureScan | None:
        """The validation scan of the stored chunk (``rle.TextureScan``), or None."""
        if self._scan is None and self._chunk is not None and self.decodable:
            self._scan = rle.scan(self._chunk, self.width, self.height)
        return self._scan

    @property
    def pixels(self) -> np.ndarray:
        """(height, width, 4) uint8 RGBA, read-only; decoded lazily.

        A chunk whose packets overrun their rows but which, read as one
        continuous stream, yields exactly width × height × 4 bytes is decoded as
        that stream (AVA301's safe repair); otherwise rows are read one by one,
        an overrunning packet clipped at its row's end and missing bytes zero.
        """
        if self._pixels is None:
            chunk = self._chunk
            assert chunk is not None  # a texture without pixels has its chunk (__init__)
            if not self.decodable:
                raise TextureError(
                    f"a {self.width} x {self.height} texture cannot be decoded"
                    + ("" if self.dimensions_valid else " (malformed dimensions)")
                )
            if not self.fillable:
                raise TextureError(
                    f"a {self.width} x {self.height} texture needs {4 * self.width * self.height} bytes of pixels, "
                    f"but its {len(chunk)} bytes of RLE data can yield at most "
                    f"{L.RLE_MAX_EXPANSION * len(chunk)} (R12); it is not decoded"
                )
            scan = self.scan
            assert scan is not None  # a stored chunk of decodable dimensions is scanned
            self._pixels = _frozen(decode_pixels(chunk, self.width, self.height, scan))
        return self._pixels

    def release_pixels(self) -> None:
        """Let go of decoded pixels that the chunk gives back on demand (a fix round done with them).

        Nothing changes but memory: ``pixels`` decodes the same array again
        when next asked. A texture that has no chunk yet keeps its pixels.
        """
        if self._chunk is not None:
            self._pixels = None

    def repacked(self) -> Texture:
        """The same pixels, to be written in canonical form (R14)."""
        return Texture(self.width, self.height, pixels=self.pixels, max_pixels=self.max_pixels)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Texture):
            return NotImplemented
        if (self.width, self.height) != (other.width, other.height):
            return False
        if self.has_pixels and other.has_pixels:
            return np.array_equal(self.pixels, other.pixels)
        return self.chunk == other.chunk

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        state = "stored" if self.stored else "pixels"
        return f"Texture({self.width} x {self.height}, {state})"


class Attributes(MutableMapping[str, float]):
    """A patch's sixteen material attributes by name (R7), a live view of the model.

    The names are those of the diagnostics' pointers (``/patches/7/attributes/color_r``):
    ``color_b``, ``color_g``, ``color_r``, ``ambiance``, ``roughness``, … (see
    ``Attributes.NAMES``). Setting one writes into the model;
    ``numpy.asarray(attributes)`` is the (16,) float32 row in file order.
    """

    NAMES: tuple[str, ...] = L.ATTRIBUTE_NAMES
    __slots__ = ("_row",)

    def __init__(self, row: np.ndarray) -> None:
        self._row = row

    def _index(self, name: str) -> int:
        index = L.ATTRIBUTE_INDEX.get(name) if isinstance(name, str) else None
        if index is None:
            raise UnknownNameError(f"no attribute {name!r}; the attributes are {', '.join(L.ATTRIBUTE_NAMES)}")
        return index

    def __getitem__(self, name: str) -> float:
        return float(self._row[self._index(name)])

    def __setitem__(self, name: str, value: float) -> None:
        self._row[self._index(name)] = value

    def __delitem__(self, name: str) -> None:
        raise TypeError("a patch always has its sixteen attributes; set one instead of deleting it")

    def __iter__(self) -> Iterator[str]:
        return iter(L.ATTRIBUTE_NAMES)

    def __len__(self) -> int:
        return len(L.ATTRIBUTE_NAMES)

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        return self._row if dtype is None else self._row.astype(dtype)

    def __repr__(self) -> str:
        return (
            "Attributes({"
            + ", ".join(f"{n!r}: {v:g}" for n, v in zip(L.ATTRIBUTE_NAMES, self._row.tolist(), strict=False))
            + "})"
        )


class Patch:
    """A view of one patch record in its model's arrays: edits go into the model.

    Two patches are equal when their values are (corners, control points and
    attributes bit for bit, and their textures), wherever they stand.
    """

    __slots__ = ("_patches", "index")

    def __init__(self, patches: Patches, index: int) -> None:
        self._patches = patches
        self.index = index

    @property
    def corners(self) -> np.ndarray:
        """(4,) int32 vertex indices of p1, p4, p16, p13 (R5), writable."""
        return self._patches.corners[self.index]

    @property
    def controls(self) -> np.ndarray:
        """(12, 3) float32 points p2, p3, p5 … p15 (R6), writable."""
        return self._patches.controls[self.index]

    @property
    def attributes(self) -> Attributes:
        """The sixteen material attributes by name (R7): ``patch.attributes["roughness"]``."""
        return Attributes(self._patches.attributes[self.index])

    @property
    def texture(self) -> Texture | None:
        """The patch's ``Texture``, or None; assign a new one (or None) to change it."""
        return self._patches.textures.get(self.index)

    @texture.setter
    def texture(self, texture: Texture | None) -> None:
        if texture is None:
            self._patches.textures.pop(self.index, None)
        elif isinstance(texture, Texture):
            self._patches.textures[self.index] = texture
        else:

            raise ArgumentError(f"texture: expected a Texture or None, not {type(texture).__name__}")

    def attribute(self, name: str) -> float:
        """One attribute by name (``patch.attributes[name]``)."""
        return self.attributes[name]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Patch):
            return NotImplemented
        return (
            same_bits(self.corners, other.corners)
            and same_bits(self.controls, other.controls)
            and same_bits(self._patches.attributes[self.index], other._patches.attributes[other.index])
            and self.texture == other.texture
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"Patch({self.index}, corners={self.corners.tolist()}, texture={self.texture!r})"


class Patches(Sequence[Patch]):
    """All patches as column arrays: ``corners`` (P, 4) int32, ``controls``
    (P, 12, 3) float32, ``attributes`` (P, 16) float32, and ``textures``, a dict
    from patch index to ``Texture`` for the patches that have one.
    """

    def __init__(
        self,
        corners: ArrayLike | None = None,
        controls: ArrayLike | None = None,
        attributes: ArrayLike | None = None,
        textures: dict[int, Texture] | None = None,
    ) -> None:
        self.corners = np.zeros((0, 4), np.int32) if corners is None else np.ascontiguousarray(corners, np.int32)
        count = len(self.corners)
        self.controls = (
            np.zeros((count, 12, 3), np.float32) if controls is None else np.ascontiguousarray(controls, np.float32)
        )
        self.attributes = (
            np.zeros((count, 16), np.float32) if attributes is None else np.ascontiguousarray(attributes, np.float32)
        )
        if (
            self.corners.shape != (count, 4)
            or self.controls.shape != (count, 12, 3)
            or self.attributes.shape != (count, 16)
        ):
            raise ModelError(
                f"patch arrays disagree: corners {self.corners.shape}, controls {self.controls.shape}, "
                f"attributes {self.attributes.shape}"
            )
        self.textures: dict[int, Texture] = dict(textures or {})
        for index in self.textures:
            if not 0 <= index < count:
                raise ModelError(f"texture for patch {index}, but there are {count} patches")

    def __len__(self) -> int:
        return len(self.corners)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [Patch(self, i) for i in range(*index.indices(len(self)))]
        count = len(self)
        if index < 0:
            index += count
        if not 0 <= index < count:
            raise IndexError(f"patch {index} out of range ({count} patches)")
        return Patch(self, index)

    def __iter__(self) -> Iterator[Patch]:
        return (Patch(self, i) for i in range(len(self)))

    def take(self, indices: np.ndarray) -> Patches:
        """The patches at these indices, in this order (textures follow them)."""
        indices = np.asarray(indices, np.int64)
        textures = {}
        if self.textures:
            # Only the textured positions are visited, not every patch.
            textured = np.flatnonzero(np.isin(indices, np.fromiter(self.textures, np.int64)))
            textures = {new: self.textures[int(indices[new])] for new in textured.tolist()}
        return Patches(self.corners[indices], self.controls[indices], self.attributes[indices], textures)

    def copy(self) -> Patches:
        """A table with its own arrays (the textures, immutable, are shared)."""
        return Patches(self.corners.copy(), self.controls.copy(), self.attributes.copy(), dict(self.textures))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Patches):
            return NotImplemented
        return (
            same_bits(self.corners, other.corners)
            and same_bits(self.controls, other.controls)
            and same_bits(self.attributes, other.attributes)
            and self.textures.keys() == other.textures.keys()
            and all(self.textures[i] == other.textures[i] for i in self.textures)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"Patches({len(self)}, {len(self.textures)} textured)"


_BITS_AT_ONCE = 1 << 20  # bytes compared at a time by same_bits


def same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Bit-exact equality (NaN payloads and signed zeros included), as a round trip needs.

    Compared a slice at a time: two copies of a large array's bytes would double a fix
    round's memory.
    """
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    x, y = _raw(a), _raw(b)
    return all(
        np.array_equal(x[start:start + _BITS_AT_ONCE], y[start:start + _BITS_AT_ONCE])
        for start in range(0, len(x), _BITS_AT_ONCE)
    )


def _raw(array: np.ndarray) -> np.ndarray:
    """The array's bytes in C order, as a flat uint8 view (a copy only if it is not contiguous)."""
    return np.ascontiguousarray(array).reshape(-1).view(np.uint8)


def _bone_name(name: object) -> bytes:
    """A name as the file stores it: bytes, or a ``str`` encoded as ASCII."""
    if isinstance(name, str):
        try:
            return name.encode("ascii")
        except UnicodeEncodeError:
            raise ModelError(
                f"a bone name given as str must be ASCII, not {name!r}: pass the bytes the file should hold",
                field="name",
            ) from None
    if not isinstance(name, (bytes, bytearray, memoryview)):
        raise ArgumentError(f"name: expected bytes or an ASCII str, not {type(name).__name__}")
    return bytes(name)


def _vec3(value) -> np.ndarray:
    array = np.ascontiguousarray(value, np.float32).reshape(3)
    return array


def _written_flags(stored: tuple[int, int] | None) -> tuple[int | None, int | None]:
    """The part of stored flags that can reach the bytes: a 0 or 1 is always written
    from the tree (as is None), only another value is kept (R13), so those compare equal."""
    if stored is None:
        return (None, None)
    first, second = (None if value in (0, 1) else value for value in stored)
    return first, second


@dataclass(eq=False)
class Bone:
    """One bone record; ``parent`` is the index of its parent in file order (R13).

    ``stored_flags`` is the (progeny, sibling) pair as stored, kept so a file
    with flags other than 0/1 writes back unchanged; the encoder uses it only
    while it agrees with the tree (non-zero exactly where a child or a next
    sibling exists), and writes 0/1 otherwise.
    """

    name: bytes = b""
    parent: int | None = None
    translate: np.ndarray = field(default_factory=lambda: np.zeros(3, np.float32))
    rotate: np.ndarray = field(default_factory=lambda: np.zeros(3, np.float32))
    roll: np.ndarray = field(default_factory=lambda: np.zeros(3, np.float32))
    vertices: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    stored_flags: tuple[int, int] | None = None

    def __init__(
        self,
        name: bytes | str = b"",
        parent: int | None = None,
        translate: ArrayLike = (0, 0, 0),
        rotate: ArrayLike = (0, 0, 0),
        roll: ArrayLike = (0, 0, 0),
        vertices: ArrayLike = (),
        stored_flags: tuple[int, int] | None = None,
    ) -> None:
        self.name = _bone_name(name)
        if b"\0" in self.name:
            raise ModelError(f"a bone name is NUL-terminated and cannot hold a NUL byte: {self.name!r}", field="name")
        self.parent = parent
        self.translate = _vec3(translate)
        self.rotate = _vec3(rotate)
        self.roll = _vec3(roll)
        self.vertices = np.ascontiguousarray(vertices, np.int32).reshape(-1)
        self.stored_flags = stored_flags

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Bone):
            return NotImplemented
        return (
            self.name == other.name
            and self.parent == other.parent
            and same_bits(self.translate, other.translate)
            and same_bits(self.rotate, other.rotate)
            and same_bits(self.roll, other.roll)
            and same_bits(self.vertices, other.vertices)
            and _written_flags(self.stored_flags) == _written_flags(other.stored_flags)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"Bone({self.name!r}, parent={self.parent}, {len(self.vertices)} vertices)"


@dataclass
class BoneLayout:
    """Byte positions of one decoded bone record."""

    offset: int
    name_length: int  # including the NUL
    vertex_count: int

    @property
    def name_offset(self) -> int:
        return self.offset + L.BONE_FLAGS_SIZE

    @property
    def transform_offset(self) -> int:
        return self.name_offset + self.name_length

    @property
    def count_offset(self) -> int:
        return self.transform_offset + L.BONE_TRANSFORM_OFFSETS["count"]

    @property
    def vertices_offset(self) -> int:
        return self.count_offset + 4

    @property
    def end(self) -> int:
        return self.vertices_offset + 4 * self.vertex_count


@dataclass
class Layout:
    """Where every decoded field stands in the file (absolute byte offsets)."""

    size: int
    vertex_count_offset: int | None = None
    vertices_offset: int | None = None
    patch_count_offset: int | None = None
    patch_count: int | None = None  # as declared, once checked against the bytes (a cut file holds fewer)
    patch_offsets: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    texture_size_offsets: dict[int, int] = field(default_factory=dict)
    reserved_offset: int | None = None
    bones: list[BoneLayout] = field(default_factory=list)
    end_id_offset: int | None = None
    trailing_offset: int | None = None

    def __repr__(self) -> str:
        return f"Layout({self.size} bytes, {len(self.patch_offsets)} patches, {len(self.bones)} bones)"


@dataclass(eq=False)
class Model:
    """An AVA v1 model (SPEC §6).

    ``vertices`` is (N, 3) float32; ``patches`` a ``Patches`` table; ``bones``
    the bones in file order. ``end_id`` None means "equal to ``header_id``".
    A decoded model also has ``layout`` (byte offsets of its fields),
    ``decoder_anomalies`` and ``complete`` (False after AVA101–AVA104).
    """

    vertices: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.float32))
    patches: Patches = field(default_factory=Patches)
    bones: list[Bone] = field(default_factory=list)
    header_id: bytes = b"AVA1"
    version: int = L.VERSION
    magic: bytes = L.MAGIC
    reserved: bytes = b"\0\0\0\0"
    end_id: bytes | None = None
    trailing: bytes = b""
    decoder_anomalies: list[Anomaly] = field(default_factory=list)
    layout: Layout | None = None

    def __init__(
        self,
        vertices: ArrayLike = (),
        patches: Patches | None = None,
        bones: list[Bone] | None = None,
        header_id: bytes = b"AVA1",
        version: int = L.VERSION,
        magic: bytes = L.MAGIC,
        reserved: bytes = b"\0\0\0\0",
        end_id: bytes | None = None,
        trailing: bytes = b"",
        decoder_anomalies: list[Anomaly] | None = None,
        layout: Layout | None = None,
    ) -> None:
        self.vertices = np.ascontiguousarray(vertices, np.float32).reshape(-1, 3)
        self.patches = Patches() if patches is None else patches
        self.bones = [] if bones is None else bones
        for name, value, size in (("header_id", header_id, 4), ("reserved", reserved, 4), ("magic", magic, 1)):
            if len(value) != size:
                raise ModelError(f"{name} must be {size} bytes, not {len(value)}", field=name)
        if end_id is not None and len(end_id) != 4:
            raise ModelError(f"end_id must be 4 bytes, not {len(end_id)}", field="end_id")
        self.header_id, self.version, self.magic, self.reserved = header_id, version, magic, reserved
        self.end_id, self.trailing = end_id, trailing
        self.decoder_anomalies = [] if decoder_anomalies is None else decoder_anomalies
        self.layout = layout

    @property
    def effective_end_id(self) -> bytes:
        """The end id written: ``end_id``, or ``header_id`` when it is None (R3)."""
        return self.header_id if self.end_id is None else self.end_id

    @property
    def complete(self) -> bool:
        """False when decoding stopped or the header was wrong (AVA101–AVA104)."""
        return not any(a.code in DECODE_FAILURES for a in self.decoder_anomalies)

    @property
    def stopped(self) -> bool:
        """Decoding stopped before the end of the file (AVA103, AVA104)."""
        return any(a.code in DECODE_STOPS for a in self.decoder_anomalies)

    @property
    def decode_failures(self) -> list[Anomaly]:
        """The decoder's anomalies that say the file does not decode fully (AVA101–AVA104), in file order."""
        return [a for a in self.decoder_anomalies if a.code in DECODE_FAILURES]

    @property
    def texture_anomalies(self) -> list[Anomaly]:
        """AVA301–AVA304 findings of the textures the model has now, from their lazy scans.

        Recomputed when a texture is replaced or removed (a repacked texture
        has no stored chunk, hence none of its old findings).
        """
        textures = tuple(self.patches.textures.items())
        cached = self.__dict__.get("_texture_anomalies")
        if cached is None or not _same_textures(cached[0], textures):
            offsets = None if self.layout is None else self.layout.texture_size_offsets
            cached = (textures, texture_anomalies(self.patches.textures, offsets))
            self.__dict__["_texture_anomalies"] = cached
        return cached[1]

    @property
    def anomalies(self) -> list[Anomaly]:
        """What the decoder noticed: structure first, then the textures.

        The structural findings describe the bytes that were decoded; the
        texture findings follow the textures the model has now. After other
        edits, ``avalint.check(model)`` re-derives everything from the bytes
        the model writes.
        """
        return [*self.decoder_anomalies, *self.texture_anomalies]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Model):
            return NotImplemented
        return (
            same_bits(self.vertices, other.vertices)
            and self.patches == other.patches
            and self.bones == other.bones
            and self.header_id == other.header_id
            and self.version == other.version
            and self.magic == other.magic
            and self.reserved == other.reserved
            and self.effective_end_id == other.effective_end_id
            and self.trailing == other.trailing
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (
            f"Model({len(self.vertices)} vertices, {len(self.patches)} patches, "
            f"{len(self.patches.textures)} textures, {len(self.bones)} bones)"
        )


def _same_textures(a: tuple[tuple[int, Texture], ...], b: tuple[tuple[int, Texture], ...]) -> bool:
    return len(a) == len(b) and all(i == j and s is t for (i, s), (j, t) in zip(a, b, strict=False))


