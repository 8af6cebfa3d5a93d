"""The export read back independently: the GLB parsed here, compared with the model (SPEC §10, R15)."""

from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

import avalint
from avalint.format import samples
from tests.export.export_helpers import CORPUS, Glb, ball, bezier, curve, patch_grid, rigged, textured


def _samples_of(glb: Glb, primitive: dict, patches: int, n: int) -> np.ndarray:
    return glb.attribute(primitive, "POSITION").reshape(patches, (n + 1) ** 2, 3)


def _patches_by_material(model: avalint.Model) -> list[list[int]]:
    """Patch numbers grouped as the export groups them: by attribute set (and texture), first seen first."""
    groups: dict[bytes, list[int]] = {}
    for patch in range(len(model.patches)):
        texture = model.patches.textures.get(patch)
        key = model.patches.attributes[patch].tobytes() + (b"" if texture is None else texture.pixels.tobytes())
        groups.setdefault(key, []).append(patch)
    return list(groups.values())


@pytest.mark.parametrize("n", [1, 3, 8])
def test_positions_are_the_bezier_surface(n):
    model = curve(samples.grid(3, 2), amount=0.5)
    glb = Glb(avalint.export(model, tessellation=n))
    (primitive,) = glb.primitives()
    points = _samples_of(glb, primitive, len(model.patches), n)
    for patch in range(len(model.patches)):
        grid = patch_grid(model, patch)
        for row in range(n + 1):
            for column in range(n + 1):
                expected = bezier(grid, column / n, row / n)
                got = points[patch, row * (n + 1) + column]
                np.testing.assert_allclose(got, expected, rtol=0, atol=2e-6)


def test_position_min_and_max_are_exact():
    glb = Glb(avalint.export(ball(), tessellation=5))
    for primitive in glb.primitives():
        accessor = glb.json["accessors"][primitive["attributes"]["POSITION"]]
        points = glb.attribute(primitive, "POSITION")
        assert accessor["min"] == points.min(axis=0).astype(float).tolist()
        assert accessor["max"] == points.max(axis=0).astype(float).tolist()


def test_triangles_are_counter_clockwise_and_normals_unit():
    """Each triangle's own normal points the way of NORMAL (∂S/∂u × ∂S/∂v): CCW is the front."""
    model = curve(samples.grid(2, 2), amount=0.4)
    glb = Glb(avalint.export(model, tessellation=6))
    (primitive,) = glb.primitives()
    points = glb.attribute(primitive, "POSITION").astype(np.float64)
    normals = glb.attribute(primitive, "NORMAL").astype(np.float64)
    triangles = glb.accessor(primitive["indices"]).reshape(-1, 3)
    assert len(triangles) == len(model.patches) * 2 * 6 * 6
    np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-6)
    a, b, c = (points[triangles[:, k]] for k in range(3))
    face = np.cross(b - a, c - a)
    assert (np.einsum("ij,ij->i", face, normals[triangles].mean(axis=1)) > 0).all()


def test_a_closed_model_exports_watertight():
    """Along every shared edge both patches' samples are bit-identical (R9): every boundary sample
    position occurs exactly twice, corners three times."""
    n = 7
    glb = Glb(avalint.export(ball(), tessellation=n))
    (primitive,) = glb.primitives()
    points = glb.attribute(primitive, "POSITION").reshape(6, n + 1, n + 1, 3)
    rim = np.concatenate([points[:, 0, :], points[:, -1, :], points[:, 1:-1, 0], points[:, 1:-1, -1]], axis=1)
    keys, counts = np.unique(rim.reshape(-1, 3).view("V12"), return_counts=True)
    corners = {points[p, r, c].tobytes() for p in range(6) for r in (0, n) for c in (0, n)}
    for key, count in zip(keys.tolist(), counts.tolist(), strict=True):
        assert count == (3 if bytes(key) in corners else 2)
    assert len(corners) == 8


def test_reversed_walks_of_a_curved_edge_give_identical_samples():
    """Two patches whose shared curved edge runs along rising v in one and falling u in the other: one
    sampling of the curve for both. (Each patch's own tensor product, at v = i/N in one and u = 1 − i/N
    in the other, differs in the last bit for some of these.)"""
    vertices = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]], np.float32)
    for seed in range(10):
        model = avalint.Model(vertices=vertices, patches=samples.patches_for(vertices, [[0, 1, 2, 3], [2, 1, 4, 5]]))
        rng = np.random.default_rng(seed)
        model.patches.controls[:] += rng.normal(0, 0.3, model.patches.controls.shape).astype(np.float32)
        # Patch 0 walks the shared edge 1 -> 2 (p8, p12); patch 1 walks it 2 -> 1 as its edge 0 (p2 = p12, p3 = p8).
        controls = model.patches.controls
        controls[1, 0], controls[1, 1] = controls[0, 9], controls[0, 5]
        for n in (3, 7, 8, 10):
            glb = Glb(avalint.export(model, tessellation=n))
            (primitive,) = glb.primitives()
            points = glb.attribute(primitive, "POSITION").reshape(2, n + 1, n + 1, 3)
            assert points[0, :, -1].tobytes() == points[1, 0, ::-1].tobytes(), (seed, n)


def test_texture_pixels_and_coordinates():
    model = textured()
    glb = Glb(avalint.export(model, tessellation=4))
    document = glb.json
    assert len(document["images"]) == 2  # identical textures share one image
    sampler = document["samplers"][0]
    assert (sampler["magFilter"], sampler["minFilter"], sampler["wrapS"], sampler["wrapT"]) == (9728, 9728, 33071,
                                                                                               33071)
    decoded = [np.asarray(Image.open(io.BytesIO(glb.view(image["bufferView"])))) for image in document["images"]]
    groups = _patches_by_material(model)
    assert len(glb.primitives()) == len(groups)
    for primitive, group in zip(glb.primitives(), groups, strict=True):
        material = document["materials"][primitive["material"]]
        texture = model.patches.textures.get(group[0])
        if texture is None:
            assert "TEXCOORD_0" not in primitive["attributes"]
            continue
        index = material["pbrMetallicRoughness"]["baseColorTexture"]["index"]
        image = decoded[document["textures"][index]["source"]]
        assert image.shape == texture.pixels.shape and (image == texture.pixels).all()
        uv = glb.attribute(primitive, "TEXCOORD_0").reshape(len(group), 25, 2)
        steps = np.arange(5) / 4
        assert (uv[:, :, 0] == np.tile(steps, 5).astype(np.float32)).all()
        assert (uv[:, :, 1] == np.repeat(steps, 5).astype(np.float32)).all()


def test_materials_keep_every_attribute():
    model = samples.grid(2, 1)
    model.patches.attributes[1] = np.arange(16, dtype=np.float32) / 7 - 0.5
    model.patches.attributes[1, 14] = np.inf
    model.patches.attributes[1, :3] = (0.25, 0.5, 2.0)  # blue, green, red (R7)
    glb = Glb(avalint.export(model))
    materials = glb.json["materials"]
    assert len(materials) == 2
    extras = materials[1]["extras"]["ava"]
    assert list(extras) == list(avalint.Attributes.NAMES)
    row = model.patches.attributes[1]
    assert extras["spec_size"] == "Infinity"
    assert [np.float32(v) for k, v in extras.items() if k != "spec_size"] == [v for i, v in enumerate(row) if i != 14]
    pbr = materials[1]["pbrMetallicRoughness"]
    assert pbr["baseColorFactor"] == [1.0, float(np.float32(0.5)), float(np.float32(0.25)), 1.0]  # red, green, blue
    assert (materials[1]["alphaMode"], pbr["metallicFactor"], pbr["roughnessFactor"]) == ("OPAQUE", 0.0, 1.0)
    assert materials[1]["doubleSided"] is True


def test_bone_tree_and_translations():
    model = rigged()
    glb = Glb(avalint.export(model, name="robot.ava"))
    nodes = glb.json["nodes"]
    assert nodes[0]["name"] == "robot" and nodes[0]["mesh"] == 0 and nodes[0]["skin"] == 0
    joints = glb.json["skins"][0]["joints"]
    assert [nodes[j]["name"] for j in joints] == ["hip", "leg \\xff", "foot"]
    assert nodes[joints[1]]["extras"]["ava"]["name"] == b"leg \xff".hex()
    for bone, joint in zip(model.bones, joints, strict=True):
        assert nodes[joint]["translation"] == np.asarray(bone.translate, np.float32).astype(float).tolist()
        children = [joints[i] for i, other in enumerate(model.bones) if other.parent == model.bones.index(bone)]
        assert nodes[joint].get("children", []) == children
    assert glb.json["scenes"][0]["nodes"] == [0, joints[0]]
    # Inverse bind matrices undo each joint's global translation (column-major: the fourth column).
    matrices = glb.accessor(glb.json["skins"][0]["inverseBindMatrices"]).reshape(-1, 4, 4)
    totals = np.cumsum([np.asarray(b.translate, np.float64) for b in model.bones], axis=0)  # a chain here
    np.testing.assert_allclose(matrices[:, 3, :3], -totals, atol=1e-6)


def test_weights_sum_to_one_and_corners_are_wholly_their_bone():
    model = rigged()
    n = 5
    glb = Glb(avalint.export(model, tessellation=n))
    owner = np.full(len(model.vertices), -1)
    for number, bone in enumerate(model.bones):
        owner[bone.vertices] = number
    (primitive,) = glb.primitives()
    joints = glb.attribute(primitive, "JOINTS_0").reshape(len(model.patches), (n + 1) ** 2, 4)
    weights = glb.attribute(primitive, "WEIGHTS_0").reshape(len(model.patches), (n + 1) ** 2, 4)
    np.testing.assert_allclose(weights.astype(np.float64).sum(axis=2), 1.0, atol=1e-6)
    assert (joints[weights == 0] == 0).all()
    corner_samples = (0, n, (n + 1) ** 2 - 1, n * (n + 1))  # p1, p4, p16, p13
    for patch in range(len(model.patches)):
        for corner, sample in enumerate(corner_samples):
            bone = owner[model.patches.corners[patch, corner]]
            live = weights[patch, sample] > 0
            assert joints[patch, sample][live].tolist() == [bone]
            assert weights[patch, sample][live].tolist() == [1.0]
        # Per sample, each bone appears in one slot at most.
        for sample in range(len(joints[patch])):
            live = joints[patch, sample][weights[patch, sample] > 0]
            assert len(set(live.tolist())) == len(live)


def test_no_skin_when_a_vertex_has_no_bone_and_the_tree_is_kept():
    model = rigged()
    model.bones[2].vertices = model.bones[2].vertices[1:]
    glb = Glb(avalint.export(model))
    assert "skins" not in glb.json and "skin" not in glb.json["nodes"][0]
    assert [node["name"] for node in glb.json["nodes"][1:]] == ["hip", "leg \\xff", "foot"]
    assert "JOINTS_0" not in glb.primitives()[0]["attributes"]


def test_gltf_container_holds_the_same_model():
    import base64
    import json

    model = textured()
    binary = Glb(avalint.export(model, tessellation=3))
    text = json.loads(avalint.export(model, tessellation=3, container="gltf"))
    uri = text["buffers"][0]["uri"]
    assert uri.startswith("data:application/octet-stream;base64,")
    buffer = base64.b64decode(uri.split(",", 1)[1])
    assert buffer == binary.bin[:len(buffer)]
    assert all(image["uri"].startswith("data:image/png;base64,") for image in text["images"])
    assert text["accessors"] == binary.json["accessors"]


def test_asset_and_source_name():
    data = (CORPUS / "valid" / "cube.ava").read_bytes()
    glb = Glb(avalint.export(data, name="models/cube.ava"))
    asset = glb.json["asset"]
    assert asset["version"] == "2.0" and asset["generator"] == f"avalint {avalint.__version__}"
    assert asset["extras"]["ava"] == {"header_id": avalint.loads(data).header_id.hex(), "file": "cube.ava"}
    assert glb.json["nodes"][0]["name"] == "cube"


def test_a_collapsed_edge_gets_the_nearest_normal():
    """A patch whose p1 → p4 edge is one point: ∂S/∂u vanishes there; those samples take the normal of
    the nearest sample where it does not, and every NORMAL is a unit vector."""
    vertices = np.array([[0, 0, 0], [0, 0, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    model = avalint.Model(vertices=vertices, patches=samples.patches_for(vertices, [[0, 1, 2, 3]]))
    n = 4
    glb = Glb(avalint.export(model, tessellation=n))
    (primitive,) = glb.primitives()
    normals = glb.attribute(primitive, "NORMAL").reshape(n + 1, n + 1, 3)
    np.testing.assert_allclose(np.linalg.norm(normals, axis=2), 1.0, atol=1e-6)
    assert (normals[0] == normals[1]).all()  # row v = 0 takes row v = 1/n's, the nearest
