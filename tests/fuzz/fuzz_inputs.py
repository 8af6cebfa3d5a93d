"""Inputs of the fuzz target: mutations of the corpus files, and generated models with defects.

Both come as plain functions of a seed-like source so that the Hypothesis test
(``test_fuzz.py``) and the atheris script (``fuzz_avalint.py``) build the same
kinds of input: byte flips, splices and truncations of every ``corpus/**/*.ava``
file, and small models with coincident, unused and out-of-range vertices,
duplicate and degenerate patches, cracks, colours out of range, damaged texture
packings and bones with duplicate, shared or out-of-range indices.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from avalint.format import samples
from avalint.format.encode import dumps
from avalint.format.model import Model, Patches, Texture

CORPUS = sorted((Path(__file__).resolve().parents[2] / "corpus").rglob("*.ava"))


def corpus_files() -> list[bytes]:
    return [path.read_bytes() for path in CORPUS]


def mutate(data: bytes, edits: list[tuple[int, int, int]], donor: bytes) -> bytes:
    """``data`` with each edit applied: (kind, position, value) -> a flip, a splice from ``donor``, a cut."""
    out = bytearray(data)
    for kind, position, value in edits:
        at = position % (len(out) + 1)
        if kind == 0 and out:  # flip some bits of one byte
            out[at % len(out)] ^= (value % 255) + 1
        elif kind == 1:  # splice: a piece of the donor replaces a piece of the data
            start = value % (len(donor) + 1)
            piece = donor[start:start + 1 + value % 64]
            out[at:at + value % 17] = piece
        elif kind == 2:  # truncate
            del out[at:]
        elif kind == 3 and out:  # overwrite an i32 with an edge value (a count, a size, an index)
            edge = (0, 1, -1, 2, 255, 2**31 - 1, -(2**31), 64, 17)[value % 9]
            out[at:at + 4] = int(edge).to_bytes(4, "little", signed=True)
    return bytes(out)


# -- generated models ------------------------------------------------------------

CHUNKS = {
    # 2 x 1 textures (4 channel rows of 2 bytes) packed in ways the rules report
    "canonical": bytes.fromhex("01 0a 0b 01 0c 0d 01 0e 0f 01 10 11"),
    "noop": bytes.fromhex("80 01 0a 0b 01 0c 0d 01 0e 0f 80 01 10 11"),
    "literal_runs": bytes.fromhex("01 07 07 01 07 07 01 07 07 01 07 07"),
    "stream": bytes.fromhex("f9 07"),  # one run of 8 over all four rows: overruns, stream-exact
    "truncated": bytes.fromhex("80 01 0a 0b 01 0c 0d 01 0e 0f"),
    "slack": bytes.fromhex("01 0a 0b 01 0c 0d 01 0e 0f 01 10 11 ff 00"),
    "overrun": bytes.fromhex("02 0a 0b 0c 00 0d 01 0e 0f 01 10 11"),
    "unfillable": bytes.fromhex("80"),
}


def generated(choices: list[int]) -> bytes:
    """A small model damaged as ``choices`` (integers, any length) say."""
    picks = iter(choices)

    def pick(bound: int) -> int:
        return next(picks, 0) % bound

    model = samples.grid(1 + pick(3), 1 + pick(2))
    vertices = model.vertices.copy()
    patches = model.patches.copy()
    count = len(vertices)
    extra = []
    for _ in range(pick(4)):  # copies of vertices (AVA206), used by a patch or not
        source = pick(count)
        extra.append(vertices[source] + np.float32(pick(3) * 1e-7))
        if pick(2):
            patch, corner = pick(len(patches)), pick(4)
            if patches.corners[patch, corner] == source:
                patches.corners[patch, corner] = count + len(extra) - 1
    for _ in range(pick(3)):  # unused vertices (AVA205), some far away
        extra.append(np.array([pick(5), pick(5), (-3e38, 0.0, 3e38)[pick(3)]], np.float32))
    if extra:
        vertices = np.vstack([vertices, np.array(extra, np.float32)])
    corners, controls, attributes = patches.corners, patches.controls, patches.attributes.copy()
    if pick(3) == 0:  # a duplicate patch, rotated (AVA204)
        corners = np.vstack([corners, np.roll(corners[:1], pick(4), axis=1)])
        controls = np.vstack([controls, controls[:1]])
        attributes = np.vstack([attributes, attributes[:1]])
    if pick(4) == 0:  # a corner out of range (AVA201) or repeated (AVA203)
        corners[pick(len(corners)), pick(4)] = (len(vertices) + pick(3), -1, corners[0, 0])[pick(3)]
    if pick(3) == 0:  # a crack (AVA211), sometimes huge
        controls[pick(len(controls)), pick(12), pick(3)] += (0.5, 3e38, -3e38)[pick(3)]
    if pick(3) == 0:  # colour or negative attributes (AVA402, AVA403)
        attributes[pick(len(attributes)), pick(16)] = (-0.5, 2.0, -1.0)[pick(3)]
    textures = {}
    names = sorted(CHUNKS)
    for patch in range(len(corners)):
        if pick(3) == 0:
            name = names[pick(len(names))]
            width = 17 if name == "unfillable" else 2
            textures[patch] = Texture(width, 1, CHUNKS[name])
    model = Model(vertices=vertices, patches=Patches(corners, controls, attributes, textures), header_id=b"AVA1")
    bone_count = pick(4)
    if bone_count:
        bones = samples.bones_covering(len(vertices), bone_count, chain=bool(pick(2)))
        for _ in range(pick(4)):  # duplicate (AVA503), shared (AVA504) or out-of-range (AVA502) indices
            bone = pick(bone_count)
            listed = [int(v) for v in bones[bone].vertices]
            added = (len(vertices) + pick(2), pick(len(vertices)), listed[0] if listed else 0)[pick(3)]
            bones[bone] = replace(bones[bone], vertices=np.array([*listed, added], np.int32))
        model = replace(model, bones=bones)
    if pick(4) == 0:
        model = replace(model, end_id=b"XXXX")  # AVA105
    if pick(4) == 0:
        model = replace(model, trailing=b"junk")  # AVA106
    data = dumps(model)
    if pick(5) == 0 and model.bones:  # a bone flag other than 0 or 1 (AVA501): the first bone's progeny flag
        flags_at = len(data) - 4 - len(model.trailing) - _bones_size(model)
        if model.bones[1:] and model.bones[1].parent == 0:
            data = data[:flags_at] + (7).to_bytes(4, "little") + data[flags_at + 4:]
    return data


def _bones_size(model: Model) -> int:
    return sum(8 + len(bone.name) + 1 + 36 + 4 + 4 * len(bone.vertices) for bone in model.bones)


def textured(packings: dict[int, str]) -> bytes:
    """grid(2, 1) with the named packings of ``CHUNKS`` on these patches."""
    model = samples.grid(2, 1)
    textures = {patch: Texture(17 if name == "unfillable" else 2, 1, CHUNKS[name]) for patch, name in packings.items()}
    patches = Patches(model.patches.corners, model.patches.controls, model.patches.attributes, textures)
    return dumps(replace(model, patches=patches))
