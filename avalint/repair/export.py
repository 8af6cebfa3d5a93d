"""A model -> glTF 2.0 (SPEC §10, R17): GLB or self-contained .gltf bytes.

Each drawable patch becomes an (N+1) × (N+1) grid of samples of its R15
surface (``avalint.format.surface``), two counter-clockwise triangles per
cell; patches sharing a material (attribute set and texture) share one
primitive. The binary buffer is laid out first, its size known from the counts
alone, and filled a batch of patches at a time, so memory stays near the size
of the output. Bones become nodes; when every vertex a corner uses belongs to
exactly one bone the mesh is skinned, each sample blending its patch's four
corner bones bilinearly.
"""

from __future__ import annotations

import base64
import io
import json
import os
import struct
from dataclasses import dataclass, field

import numpy as np

from avalint._version import __version__
from avalint.core.errors import ArgumentError, ModelError, TextureError
from avalint.format.codec import layout as L
from avalint.format.encode import validate
from avalint.format.model import Model
from avalint.format.surface import MAX_COORDINATE, Grids, control_grids, patch_surface, triangles

CONTAINERS = ("glb", "gltf")
SUFFIXES = {".glb": "glb", ".gltf": "gltf"}
DEFAULT_TESSELLATION = 8
MAX_TESSELLATION = 64
CHUNK_SAMPLES = 1 << 16  # surface samples evaluated at once
MAX_BUFFER = (1 << 32) - (1 << 24)  # a GLB's length is 32-bit: room left for its JSON
MAX_JOINTS = 1 << 16  # JOINTS_0 as unsigned short
WIDEST = -2.2250738585072014e-308  # a float whose JSON is as long as any (24 characters)
SKELETON = "skeleton"  # the node above the bone roots of a skin with several

FLOAT, UBYTE, USHORT, UINT = 5126, 5121, 5123, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
NEAREST, CLAMP_TO_EDGE = 9728, 33071
GLB_MAGIC, GLB_JSON, GLB_BIN = 0x46546C67, 0x4E4F534A, 0x004E4942


@dataclass
class Export:
    """The exported bytes; the patches left out (patch number, why) and what else the export says."""

    data: bytes
    left_out: list[tuple[int, str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def exit_status(self) -> int:
        """§10: 1 when anything was left out, else 0."""
        return 1 if self.left_out else 0


def refusal(model: Model) -> str | None:
    """Why a model is not exported (it does not decode fully, AVA101–AVA104), or None."""
    failures = model.decode_failures
    if not failures:
        return None
    first = failures[0]
    where = "" if first.offset is None else f" at 0x{first.offset:x}"
    return (
        f"not exported: the file does not decode fully ({first.code}{where}: {first.message}); "
        "rebuild it with `avalint fix --salvage` first"
    )


def check_tessellation(tessellation: object) -> int:
    if isinstance(tessellation, bool) or not isinstance(tessellation, int):
        raise ArgumentError(f"tessellation: expected an int, not {type(tessellation).__name__}")
    if not 1 <= tessellation <= MAX_TESSELLATION:
        raise ArgumentError(f"tessellation: must be 1 … {MAX_TESSELLATION}, not {tessellation}")
    return tessellation


def container_for(path: str) -> str | None:
    """The container a file name's suffix picks (``.glb``, ``.gltf``), or None."""
    return SUFFIXES.get(os.path.splitext(path)[1].lower())


def export_model(model: Model, *, name: str = "-", tessellation: int = DEFAULT_TESSELLATION,
                 container: str = "glb") -> Export:
    """``model`` as glTF 2.0 bytes (``container`` "glb" or "gltf"); ``ModelError`` when it does not
    decode fully. ``name`` is the source file's name (the scene's root node and ``asset.extras``)."""
    n = check_tessellation(tessellation)
    if container not in CONTAINERS:
        raise ArgumentError(f"container: expected one of {', '.join(CONTAINERS)}, not {container!r}")
    why = refusal(model)
    if why is not None:
        raise ModelError(why)
    validate(model, partial=True)  # a model built in code is held to what a file can say (a bone tree in pre-order …)
    return _Writer(model, name, n, container).run()


# -- values ----------------------------------------------------------------------------------------


def _number(value: float) -> float | str:
    """A float32 as JSON: its exact value, or "NaN", "Infinity", "-Infinity" (JSON has none)."""
    value = float(value)
    if np.isfinite(value):
        return value
    return "NaN" if np.isnan(value) else ("Infinity" if value > 0 else "-Infinity")


def _vector(values: np.ndarray) -> list[float | str]:
    return [_number(v) for v in np.asarray(values, np.float32).tolist()]


def bone_name(raw: bytes) -> str:
    """A bone name as text: printable ASCII kept, every other byte written ``\\xNN`` (§10)."""
    return "".join(chr(b) if 0x20 <= b < 0x7F else f"\\x{b:02x}" for b in raw)


def _png(pixels: np.ndarray) -> bytes:
    """RGBA pixels as PNG bytes: Pillow's encoder, fixed settings, no metadata (deterministic)."""
    from PIL import Image  # imported when a texture is exported: start-up time

    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels, np.uint8), "RGBA").save(buffer, "PNG", compress_level=6)
    return buffer.getvalue()


def _pad(size: int) -> int:
    return (size + 3) & ~3


# -- the writer ------------------------------------------------------------------------------------


@dataclass
class _Primitive:
    material: int
    columns: np.ndarray  # grid columns (drawable patches, in patch order) of this material
    textured: bool
    accessors: dict[str, int] = field(default_factory=dict)


class _Writer:
    def __init__(self, model: Model, name: str, n: int, container: str) -> None:
        self.model, self.name, self.n, self.container = model, name, n, container
        self.left_out: list[tuple[int, str]] = []
        self.notes: list[str] = []
        self.views: list[dict] = []
        self.accessors: list[dict] = []
        self.pieces: list[tuple[int, int]] = []  # (offset, size) of each view in the buffer
        self.size = 0
        self.buffer: bytearray | memoryview = bytearray()
        self.base = 0  # where the buffer starts in ``self.buffer``

    # layout

    def _view(self, size: int, target: int | None) -> int:
        offset = self.size
        view: dict = {"buffer": 0, "byteOffset": offset, "byteLength": size}
        if target is not None:
            view["target"] = target
        self.views.append(view)
        self.pieces.append((offset, size))
        self.size = _pad(offset + size)
        return len(self.views) - 1

    def _accessor(self, count: int, kind: str, component: int, size: int, target: int | None, **extra) -> int:
        view = self._view(size, target)
        self.accessors.append({"bufferView": view, "componentType": component, "count": count, "type": kind, **extra})
        return len(self.accessors) - 1

    def _array(self, accessor: int, dtype, shape: tuple[int, ...]) -> np.ndarray:
        offset, size = self.pieces[self.accessors[accessor]["bufferView"]]
        count = size // np.dtype(dtype).itemsize
        return np.frombuffer(self.buffer, dtype, count=count, offset=self.base + offset).reshape(shape)

    # steps

    def run(self) -> Export:
        model = self.model
        grids = control_grids(model.vertices, model.patches.corners, model.patches.controls)
        self._name_left_out(grids)
        images, image_of = self._images(grids)
        materials, primitives = self._materials(grids, image_of)
        owner = self._skinning(grids)
        self._lay_out(primitives, owner is not None)
        joints_view = self._lay_out_bones(owner is not None)
        pictures = self._lay_out_images(images) if self.container == "glb" else []
        if self.size > MAX_BUFFER:
            raise ModelError(
                f"not exported: at tessellation {self.n} its buffer would be {self.size / 2**30:.1f} GiB, more than "
                f"the 4 GiB a glTF file can hold; a lower --tessellation makes it (N + 1)² times smaller per patch"
            )
        document = self._document(images, materials, primitives, owner is not None)
        if pictures:
            document["images"] = [{"bufferView": view, "mimeType": "image/png"} for view in pictures]
        for primitive in primitives:  # the widest a float can be written: room for the real ones
            self.accessors[primitive.accessors["POSITION"]].update(min=[WIDEST] * 3, max=[WIDEST] * 3)
        stream = self._allocate(document)
        bounds = [self._fill(p, grids, owner) for p in primitives]
        del grids  # its float64 grids are as large as a tenth of the output: gone before the output is made
        for primitive, (low, high) in zip(primitives, bounds, strict=True):
            self.accessors[primitive.accessors["POSITION"]].update(min=low, max=high)
        if joints_view is not None:
            self._fill_bones(joints_view)
        for view, picture in zip(pictures, images, strict=False):  # a .gltf has them as data: URIs instead
            offset, size = self.pieces[view]
            self.buffer[self.base + offset:self.base + offset + size] = picture
        if self.container == "gltf":
            data = self._gltf(document, images)
        else:
            data = self._glb(document, stream)
        return Export(data, self.left_out, self.notes)

    def _name_left_out(self, grids: Grids) -> None:
        if not grids.left_out:
            return
        for patch in np.setdiff1d(np.arange(len(self.model.patches)), grids.index).tolist():
            self.left_out.append((patch, self._undrawable(patch)))

    def _undrawable(self, patch: int) -> str:
        """Why a patch cannot be drawn: the first corner out of range, else the first point not finite."""
        vertices = self.model.vertices
        corners = self.model.patches.corners[patch].tolist()
        for number, corner in enumerate(corners):
            if not 0 <= corner < len(vertices):
                return f"corner {number} is vertex {corner}, but the file has {len(vertices)} vertices"
        points = [(f"corner {number} (vertex {corner})", vertices[corner]) for number, corner in enumerate(corners)]
        points += list(zip(L.CONTROL_NAMES, self.model.patches.controls[patch], strict=True))
        for what, point in points:
            if not (np.abs(point.astype(np.float64)) <= MAX_COORDINATE).all():
                shown = ", ".join(repr(float(c)) for c in point.tolist())
                return f"{what} is ({shown}): not finite, or beyond {MAX_COORDINATE:g}"
        return "its grid cannot be evaluated"

    def _images(self, grids: Grids) -> tuple[list[bytes], dict[int, int]]:
        """The PNG of each distinct decoded texture of a drawn patch, and patch -> image."""
        textures = self.model.patches.textures
        drawn = set(grids.index.tolist())
        images: list[bytes] = []
        seen: dict[tuple[int, int, bytes], int] = {}
        image_of: dict[int, int] = {}
        for patch in sorted(p for p in textures if p in drawn):
            texture = textures[patch]
            try:
                pixels = texture.pixels
            except TextureError as error:
                self.notes.append(f"patch {patch} is exported without its texture: {error}")
                continue
            key = (texture.width, texture.height, pixels.tobytes())
            if key not in seen:
                seen[key] = len(images)
                images.append(_png(pixels))
            image_of[patch] = seen[key]
        return images, image_of

    def _materials(self, grids: Grids, image_of: dict[int, int]) -> tuple[list[dict], list[_Primitive]]:
        """One material per distinct (attribute bits, image), first seen first; a primitive for each."""
        rows = np.ascontiguousarray(self.model.patches.attributes[grids.index])
        keys = np.empty(len(rows), [("attributes", "V64"), ("image", "<i8")])
        keys["attributes"] = rows.view("V64").ravel()
        keys["image"] = [image_of.get(patch, -1) for patch in grids.index.tolist()] if image_of else -1
        _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
        rank = np.empty(len(first), np.int64)
        rank[np.argsort(first, kind="stable")] = np.arange(len(first))
        material_of = rank[inverse.ravel()]
        materials = []
        for column in np.sort(first).tolist():
            materials.append(_material(rows[column], int(keys["image"][column])))
        order = np.argsort(material_of, kind="stable")
        starts = np.flatnonzero(np.diff(material_of[order], prepend=-1))
        primitives = [
            _Primitive(int(material_of[group[0]]), group, int(keys["image"][group[0]]) >= 0)
            for group in np.split(order, starts[1:]) if len(group)
        ]
        return materials, primitives

    def _skinning(self, grids: Grids) -> np.ndarray | None:
        """Vertex -> its one bone when the mesh can be skinned, else None (and a note saying why)."""
        bones = self.model.bones
        if not bones or not len(grids.index):
            return None
        vertices = len(self.model.vertices)
        count = np.zeros(vertices, np.int64)
        owner = np.full(vertices, -1, np.int64)
        for number, bone in enumerate(bones):
            listed = np.unique(bone.vertices)
            listed = listed[(listed >= 0) & (listed < vertices)]
            count[listed] += 1
            owner[listed] = number
        used = np.unique(self.model.patches.corners[grids.index])
        unowned, shared = used[count[used] == 0], used[count[used] > 1]
        why = None
        if len(unowned):
            why = f"vertex {int(unowned[0])} belongs to no bone (AVA505)"
        elif len(shared):
            why = f"vertex {int(shared[0])} belongs to {int(count[shared[0]])} bones (AVA504)"
        elif len(bones) > MAX_JOINTS:
            why = f"{len(bones)} bones are more than the {MAX_JOINTS} joints a skin can name"
        elif not all(np.isfinite(bone.translate).all() for bone in bones):
            why = "a bone's translate is not finite (AVA509)"
        if why is not None:
            self.notes.append(f"the mesh is not skinned: {why}")
            return None
        return owner

    def _lay_out(self, primitives: list[_Primitive], skinned: bool) -> None:
        side = self.n + 1
        joint_type = UBYTE if len(self.model.bones) <= 256 else USHORT
        for primitive in primitives:
            count = len(primitive.columns) * side * side
            a = primitive.accessors
            a["POSITION"] = self._accessor(count, "VEC3", FLOAT, 12 * count, ARRAY_BUFFER)
            a["NORMAL"] = self._accessor(count, "VEC3", FLOAT, 12 * count, ARRAY_BUFFER)
            if primitive.textured:
                a["TEXCOORD_0"] = self._accessor(count, "VEC2", FLOAT, 8 * count, ARRAY_BUFFER)
            if skinned:
                size = 4 if joint_type == UBYTE else 8
                a["JOINTS_0"] = self._accessor(count, "VEC4", joint_type, size * count, ARRAY_BUFFER)
                a["WEIGHTS_0"] = self._accessor(count, "VEC4", FLOAT, 16 * count, ARRAY_BUFFER)
            indices = len(primitive.columns) * 6 * self.n * self.n
            wide = count > 0xFFFF  # 0xFFFF itself is the restart value a 16-bit index may not hold
            a["indices"] = self._accessor(indices, "SCALAR", UINT if wide else USHORT, (4 if wide else 2) * indices,
                                          ELEMENT_ARRAY_BUFFER)

    def _lay_out_bones(self, skinned: bool) -> int | None:
        if not skinned:
            return None
        count = len(self.model.bones)
        return self._accessor(count, "MAT4", FLOAT, 64 * count, None)

    def _fill(self, primitive: _Primitive, grids: Grids, owner: np.ndarray | None) -> tuple[list, list]:
        """Fill the primitive's arrays a batch of patches at a time; the POSITION min and max."""
        side = self.n + 1
        per = side * side
        patches = len(primitive.columns)
        a = primitive.accessors
        positions = self._array(a["POSITION"], np.float32, (patches, per, 3))
        normals = self._array(a["NORMAL"], np.float32, (patches, per, 3))
        index_type = np.uint32 if self.accessors[a["indices"]]["componentType"] == UINT else np.uint16
        indices = self._array(a["indices"], index_type, (patches, 6 * self.n * self.n))
        local = triangles(side).ravel()
        u = np.tile(np.arange(side) / self.n, side)
        v = np.repeat(np.arange(side) / self.n, side)
        if primitive.textured:
            self._array(a["TEXCOORD_0"], np.float32, (patches, per, 2))[:] = np.stack([u, v], 1).astype(np.float32)
        corners_all = self.model.patches.corners[grids.index[primitive.columns]]
        chunk = max(1, CHUNK_SAMPLES // per)
        for start in range(0, patches, chunk):
            stop = min(start + chunk, patches)
            points, unit, _ = patch_surface(grids.points[:, primitive.columns[start:stop]], side,
                                            corners_all[start:stop], fill=True)
            positions[start:stop] = points
            normals[start:stop] = unit
            indices[start:stop] = local + (np.arange(start, stop, dtype=np.int64) * per)[:, None]
        if owner is not None:
            self._fill_skin(primitive, owner[corners_all], u, v)
        flat = positions.reshape(-1)
        low = [float(flat[axis::3].min()) for axis in range(3)]  # one strided pass each: quicker than axis=0
        high = [float(flat[axis::3].max()) for axis in range(3)]
        return low, high

    def _fill_skin(self, primitive: _Primitive, bones: np.ndarray, u: np.ndarray, v: np.ndarray) -> None:
        """JOINTS_0/WEIGHTS_0: the bilinear blend of the corners' bones (p1, p4, p16, p13), one slot per
        distinct bone, an unused or zero-weight slot joint 0 with weight 0."""
        a = primitive.accessors
        per = len(u)
        patches = len(bones)
        joint_type = np.uint8 if self.accessors[a["JOINTS_0"]]["componentType"] == UBYTE else np.uint16
        joints_out = self._array(a["JOINTS_0"], joint_type, (patches, per, 4))
        weights_out = self._array(a["WEIGHTS_0"], np.float32, (patches, per, 4))
        base = np.stack([(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v], 1)  # (per, 4)
        chunk = max(1, CHUNK_SAMPLES // per)
        for start in range(0, patches, chunk):
            joints = bones[start:start + chunk].copy()  # (c, 4)
            weights = np.broadcast_to(base, (len(joints), per, 4)).copy()
            for slot in range(1, 4):
                for earlier in range(slot):
                    same = joints[:, slot] == joints[:, earlier]
                    weights[same, :, earlier] += weights[same, :, slot]
                    weights[same, :, slot] = 0.0
                    joints[same, slot] = -1 - slot  # merged: matches nothing any more
            weights = weights.astype(np.float32)
            per_sample = np.where(weights > 0, np.maximum(joints, 0)[:, None, :], 0)
            joints_out[start:start + chunk] = per_sample
            weights_out[start:start + chunk] = weights

    def _fill_bones(self, accessor: int) -> None:
        matrices = self._array(accessor, np.float32, (len(self.model.bones), 4, 4))
        matrices[:] = np.eye(4, dtype=np.float32)
        matrices[:, 3, :3] = -_global_translations(self.model)  # column-major: the fourth column

    # document

    def _document(self, images: list[bytes], materials: list[dict], primitives: list[_Primitive],
                  skinned: bool) -> dict:
        model = self.model
        base = os.path.basename(self.name)
        root: dict = {"name": os.path.splitext(base)[0] or base}
        nodes = [root]
        document: dict = {
            "asset": {
                "version": "2.0",
                "generator": f"avalint {__version__}",
                "extras": {"ava": {"header_id": model.header_id.hex(), "file": base}},
            },
            "scene": 0,
        }
        if primitives:
            root["mesh"] = 0
            document["meshes"] = [{
                "name": root["name"],
                "primitives": [
                    {"attributes": {k: v for k, v in p.accessors.items() if k != "indices"},
                     "indices": p.accessors["indices"], "material": p.material, "mode": 4}
                    for p in primitives
                ],
            }]
            document["materials"] = materials
        roots = [0]
        if model.bones:
            first = len(nodes)
            nodes += _bone_nodes(model, first)
            bone_roots = [first + i for i, bone in enumerate(model.bones) if bone.parent is None]
            if skinned:
                root["skin"] = 0
                skin = {"joints": list(range(first, first + len(model.bones))),
                        "inverseBindMatrices": len(self.accessors) - 1}
                if len(bone_roots) > 1:
                    # A skin's joints need one common root: a plain node (no transform) above the bone roots.
                    nodes.append({"name": SKELETON, "children": bone_roots})
                    bone_roots = [len(nodes) - 1]
                skin["skeleton"] = bone_roots[0]
                document["skins"] = [skin]
            roots += bone_roots
        document["nodes"] = nodes
        document["scenes"] = [{"name": root["name"], "nodes": roots}]
        if images:
            document["samplers"] = [{"magFilter": NEAREST, "minFilter": NEAREST,
                                     "wrapS": CLAMP_TO_EDGE, "wrapT": CLAMP_TO_EDGE}]
            document["textures"] = [{"sampler": 0, "source": i} for i in range(len(images))]
        if self.accessors:
            document["accessors"] = self.accessors
        return document

    def _lay_out_images(self, images: list[bytes]) -> list[int]:
        """A buffer view for each PNG (a GLB holds them in its buffer)."""
        return [self._view(len(picture), None) for picture in images]

    def _allocate(self, document: dict) -> io.BytesIO | None:
        """The memory the output is written in: for a GLB, the whole file, its JSON chunk given room for
        the widest document ``document`` can become, so that the finished file is that memory itself."""
        if self.size:
            document["buffers"] = [{"byteLength": self.size}]
            document["bufferViews"] = self.views
        if self.container == "gltf":
            self.buffer = bytearray(self.size)
            return None
        self.room = _pad(len(_compact(document)))
        self.base = 12 + 8 + self.room + 8
        stream = io.BytesIO()
        if self.size:
            stream.seek(self.base + self.size - 1)
            stream.write(b"\0")
            self.buffer = stream.getbuffer()
        return stream

    def _glb(self, document: dict, stream: io.BytesIO | None) -> bytes:
        text = _compact(document)
        assert len(text) <= self.room  # the room was made for the widest floats
        text += b" " * (self.room - len(text))
        head = struct.pack("<IIIII", GLB_MAGIC, 2, 12 + 8 + self.room + (8 + self.size if self.size else 0),
                           self.room, GLB_JSON) + text
        if not self.size or stream is None:
            return head
        self.buffer[:len(head) + 8] = head + struct.pack("<II", self.size, GLB_BIN)
        assert isinstance(self.buffer, memoryview)
        self.buffer.release()  # no view left: the stream hands over its bytes without a copy
        del self.buffer
        return stream.getvalue()

    def _gltf(self, document: dict, images: list[bytes]) -> bytes:
        if images:
            document["images"] = [
                {"uri": "data:image/png;base64," + base64.b64encode(picture).decode("ascii")} for picture in images
            ]
        if self.size:
            encoded = base64.b64encode(self.buffer).decode("ascii")
            del self.buffer
            document["buffers"][0]["uri"] = "data:application/octet-stream;base64," + encoded
        return json.dumps(document, indent=1, allow_nan=False, ensure_ascii=True).encode() + b"\n"


def _compact(document: dict) -> bytes:
    return json.dumps(document, separators=(",", ":"), allow_nan=False, ensure_ascii=True).encode()


def _material(row: np.ndarray, image: int) -> dict:
    color = np.asarray(row[[2, 1, 0]], np.float64)  # red, green, blue: stored blue first (R7, R15)
    color = np.clip(np.nan_to_num(color, nan=1.0, posinf=1.0, neginf=0.0), 0.0, 1.0)
    pbr: dict = {"baseColorFactor": [*color.tolist(), 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0}
    if image >= 0:
        pbr["baseColorTexture"] = {"index": image, "texCoord": 0}
    return {
        "pbrMetallicRoughness": pbr,
        "alphaMode": "OPAQUE",
        "doubleSided": True,
        "extras": {"ava": dict(zip(L.ATTRIBUTE_NAMES, _vector(row), strict=True))},
    }


def _bone_nodes(model: Model, first: int) -> list[dict]:
    bones = model.bones
    children: list[list[int]] = [[] for _ in bones]
    for number, bone in enumerate(bones):
        if bone.parent is not None:
            children[bone.parent].append(first + number)
    nodes = []
    for number, bone in enumerate(bones):
        node: dict = {"name": bone_name(bone.name)}
        if np.isfinite(bone.translate).all():
            node["translation"] = np.asarray(bone.translate, np.float32).astype(np.float64).tolist()
        if children[number]:
            node["children"] = children[number]
        node["extras"] = {"ava": {"name": bone.name.hex(), "translate": _vector(bone.translate),
                                  "rotate": _vector(bone.rotate), "roll": _vector(bone.roll)}}
        nodes.append(node)
    return nodes


def _global_translations(model: Model) -> np.ndarray:
    """(B, 3) each bone's translate plus its ancestors' (pre-order: a parent comes before its children)."""
    translations = np.zeros((len(model.bones), 3), np.float64)
    for number, bone in enumerate(model.bones):
        own = np.asarray(bone.translate, np.float64)
        translations[number] = own if bone.parent is None else translations[bone.parent] + own
    return translations.astype(np.float32)
