"""``avalint render``: pixels where the geometry is, textures the right way round, findings marked (R15)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import avalint
from avalint.format import samples
from avalint.format.codec import layout as L
from tests.picture.picture_helpers import ava, pixels_of, strip, unit_quad

SIZE = 100


def render(invoke, project, model_bytes: bytes, *args) -> np.ndarray:
    (project / "model.ava").write_bytes(model_bytes)
    result = invoke("render", "model.ava", "-o", "out.png", "--isolated", *args)
    assert result.exit_code == 0, result.output
    return pixels_of((project / "out.png").read_bytes())


def shape_of(covered: np.ndarray) -> float:
    """Width over height of the covered pixels' bounding box."""
    rows, columns = np.nonzero(covered)
    return (np.ptp(columns) + 1) / (np.ptp(rows) + 1)


def dominant(pixel: np.ndarray) -> str:
    """The channel that stands out in an RGB pixel."""
    return "rgb"[int(np.argmax(pixel[:3]))] if np.ptp(pixel[:3].astype(int)) > 40 else "grey"


def test_unit_quad_from_the_front_covers_the_expected_square(invoke, project):
    # The quad is seen from its back (its walk is clockwise from the front): plain, without stripes or legend.
    pixels = render(invoke, project, ava(unit_quad()), "--view", "front", "--size", str(SIZE), "--no-findings")
    covered = pixels[..., 3] == 255
    # The fit leaves a 6 % margin on each side: the quad spans pixels 6 … 93.
    assert covered[8:92, 8:92].all()
    assert not covered[:5].any() and not covered[95:].any() and not covered[:, :5].any() and not covered[:, 95:].any()
    assert abs(int(covered.sum()) - 88 * 88) <= 2 * 88


def test_texture_row_0_lies_along_p1_p4_and_column_0_along_p1_p13(invoke, project):
    texture = np.zeros((8, 8, 4), np.uint8)
    texture[...] = (0, 0, 255, 255)
    texture[:, 0] = (0, 255, 0, 255)
    texture[0, :] = (255, 0, 0, 255)
    pixels = render(invoke, project, ava(unit_quad(texture)), "--view", "front", "--size", str(SIZE), "--no-findings")
    # p1 is top left and p4 top right from the front, p13 bottom left.
    assert dominant(pixels[9, 50]) == "r"  # along p1–p4
    assert dominant(pixels[50, 9]) == "g"  # along p1–p13
    assert dominant(pixels[50, 50]) == "b"
    assert dominant(pixels[90, 50]) == "b" and dominant(pixels[50, 90]) == "b"  # a mirrored texture fails here
    # --no-textures draws the white base color only.
    plain = render(invoke, project, ava(unit_quad(texture)), "--view", "front", "--size", str(SIZE), "--no-textures")
    assert dominant(plain[9, 50]) == dominant(plain[50, 9]) == "grey"


def test_a_patch_with_an_error_is_tinted_red(invoke, project):
    model = strip(2)
    model.patches.attributes[1, L.ATTRIBUTE_INDEX["roughness"]] = np.nan  # AVA401 on patch 1 (an error)
    pixels = render(invoke, project, ava(model), "--view", "front", "--size", str(SIZE))
    left, right = pixels[50, 25], pixels[50, 75]
    assert dominant(left) == "grey"
    assert dominant(right) == "r"
    untinted = render(invoke, project, ava(model), "--view", "front", "--size", str(SIZE), "--no-findings")
    assert dominant(untinted[50, 75]) == "grey"


def amber(pixels: np.ndarray) -> np.ndarray:
    red, green, blue = (pixels[..., k].astype(int) for k in range(3))
    return (red > 200) & (green > 120) & (green < 210) & (blue < 60)


def test_a_cracked_edge_is_drawn(invoke, project):
    model = strip(2)
    controls = model.patches.controls.copy()
    controls[1, L.CONTROL_INDEX["p9"], 2] += 0.3  # patch 1's edge 3 no longer matches patch 0's edge 1 (AVA211)
    model.patches.controls[...] = controls
    pixels = render(invoke, project, ava(model), "--view", "front", "--size", "200x100")
    marked = amber(pixels)
    columns = np.flatnonzero(marked[40:90].any(axis=0))
    # The shared edge is the vertical line x = 1, the middle of the picture.
    assert marked[40:90].sum() > 50 and columns.min() >= 95 and columns.max() <= 105
    clean = render(invoke, project, ava(strip(2)), "--view", "front", "--size", "200x100")
    assert not amber(clean).any()


def test_cube_from_iso_shows_three_faces_in_three_shades(invoke, project):
    pixels = render(invoke, project, ava(samples.cube()), "--size", "200")
    # The vertical axis through the middle splits the two side faces; the top face is above.
    top, left, right = pixels[50, 100], pixels[120, 60], pixels[120, 140]
    for pixel in (top, left, right):
        assert pixel[3] == 255 and dominant(pixel) == "grey"
    shades = sorted(int(p[0]) for p in (top, left, right))
    assert shades[1] - shades[0] >= 10 and shades[2] - shades[1] >= 10


def test_flipped_patches_are_lit_like_their_neighbours(invoke, project):
    model = strip(2)
    model.patches.corners[1] = model.patches.corners[1][[0, 3, 2, 1]]  # walks the other way (AVA213)
    model.patches.controls[1] = samples.patches_for(model.vertices, model.patches.corners[1:]).controls[0]
    pixels = render(invoke, project, ava(model), "--view", "front", "--size", "200x100", "--no-findings")
    assert pixels[50, 50, 3] == pixels[50, 150, 3] == 255
    assert np.abs(pixels[50, 50, :3].astype(int) - pixels[50, 150, :3]).max() <= 2


def test_vertices_named_by_findings_are_dots(invoke, project):
    model = strip(1)
    model.vertices = np.vstack([model.vertices, [[0.5, 0.5, 0.0]]]).astype(np.float32)  # unused: AVA205
    pixels = render(invoke, project, ava(model), "--view", "front", "--size", str(SIZE))
    rows, columns = np.nonzero(pixels[..., 3] == 255)  # the quad, below the legend
    row, column = (rows.min() + rows.max()) // 2, (columns.min() + columns.max()) // 2
    assert amber(pixels)[row - 5:row + 6, column - 5:column + 6].sum() >= 9


def test_non_finite_geometry_is_left_out_and_counted(invoke, project):
    model = strip(2)
    model.vertices[0] = np.nan  # patch 0 cannot be drawn (AVA202)
    (project / "model.ava").write_bytes(ava(model))
    result = invoke("render", "model.ava", "-o", "out.png", "--isolated", "--view", "front", "--size", "200x100")
    assert result.exit_code == 0
    assert "1 of 2 patches left out" in result.stderr
    alpha = pixels_of((project / "out.png").read_bytes())[..., 3]
    assert shape_of(alpha == 255) == pytest.approx(1.0, abs=0.05)  # one square, not two side by side
    assert ((alpha > 0) & (alpha < 255)).any()  # the legend box says so


def test_a_file_that_does_not_decode_renders_what_was_read(invoke, project):
    model = strip(2)
    model.bones = samples.bones_covering(len(model.vertices), 2)
    (project / "cut.ava").write_bytes(ava(model)[:-30])  # inside the last bone (AVA103)
    result = invoke("render", "cut.ava", "-o", "out.png", "--isolated", "--view", "front", "--size", "200x100")
    assert result.exit_code == 0
    assert "not fully decoded (AVA103)" in result.stderr
    alpha = pixels_of((project / "out.png").read_bytes())[..., 3]
    assert shape_of(alpha == 255) == pytest.approx(2.0, abs=0.1)  # both patches were read


def test_stdin_and_stdout_give_the_same_bytes_every_time(invoke, project):
    data = ava(samples.cube())
    (project / "cube.ava").write_bytes(data)
    first = invoke("render", "cube.ava", "-o", "a.png", "--isolated", "--size", "120")
    piped = invoke("render", "-", "-o", "-", "--isolated", "--size", "120", input=data)
    assert first.exit_code == piped.exit_code == 0
    again = invoke("render", "cube.ava", "-o", "b.png", "--isolated", "--size", "120")
    assert again.exit_code == 0
    assert (project / "a.png").read_bytes() == piped.stdout_bytes == (project / "b.png").read_bytes()
    assert pixels_of(piped.stdout_bytes).shape == (120, 120, 4)


def test_size_background_and_views(invoke, project):
    data = ava(samples.cube())
    pixels = render(invoke, project, data, "--size", "64x32", "--background", "#102030", "--view", "top")
    assert pixels.shape == (32, 64, 4)
    assert tuple(pixels[0, 0]) == (16, 32, 48, 255)
    by_angles = render(invoke, project, data, "--size", "64x32", "--background", "#102030", "--azimuth", "0",
                       "--elevation", "90")
    assert np.array_equal(pixels, by_angles)


@pytest.mark.parametrize("args, message", [
    (("missing.ava", "-o", "out.png"), "cannot read missing.ava"),
    (("model.ava", "-o", "no/such/dir/out.png"), "not written"),
    (("model.ava", "-o", "out.png", "--size", "10x"), "--size"),
    (("model.ava", "-o", "out.png", "--background", "pink"), "--background"),
])
def test_exit_status_2_when_no_picture_is_written(invoke, project, args, message):
    (project / "model.ava").write_bytes(ava(strip(1)))
    result = invoke("render", *args, "--isolated")
    assert result.exit_code == 2
    assert message in result.stderr
    assert not (project / "out.png").exists()


@settings(max_examples=25)
@given(st.binary(max_size=400))
def test_any_bytes_render_or_fail_cleanly(data):
    from click.testing import CliRunner

    from avalint.cli import cli

    result = CliRunner().invoke(cli, ["render", "-", "-o", "-", "--isolated", "--size", "32"], input=data)
    assert result.exit_code == 0, result.output
    assert pixels_of(result.stdout_bytes).shape == (32, 32, 4)


def test_textured_patches_out_of_sight_are_no_trouble(invoke, project):
    model = samples.with_textures(samples.cube(), {0: samples.gradient(4, 4)})  # patch 0 faces away from iso
    pixels = render(invoke, project, ava(model), "--size", "64")
    assert (pixels[..., 3] == 255).sum() > 1000


def test_a_degenerate_corner_is_lit_like_the_rest_of_its_flat_patch(invoke, project):
    vertices = np.array([[0, 1, 0], [1, 1, 0], [0, 0, 0]], np.float32)
    patches = samples.patches_for(vertices, [[0, 1, 1, 2]])  # p16 = p4: the normal vanishes there (AVA203)
    patches.attributes[:, :3] = 1.0
    model = avalint.format.model.Model(vertices=vertices, patches=patches)
    pixels = render(invoke, project, ava(model), "--azimuth", "30", "--elevation", "20", "--size", str(SIZE),
                    "--no-findings")
    lit = pixels[pixels[..., 3] == 255][:, 0].astype(int)
    assert lit.size > 1000 and np.ptp(lit) <= 2


def test_a_profile_decides_the_findings_marked(invoke, project):
    model = strip(2)
    model.patches.attributes[1, L.ATTRIBUTE_INDEX["roughness"]] = np.nan  # AVA401 on patch 1 (an error)
    (project / "avalint.toml").write_bytes(b'[profiles.shading]\nignore = ["AVA401"]\n')
    (project / "model.ava").write_bytes(ava(model))
    args = ("render", "model.ava", "--view", "front", "--size", str(SIZE))
    assert invoke(*args, "-o", "marked.png").exit_code == 0
    assert dominant(pixels_of((project / "marked.png").read_bytes())[50, 75]) == "r"
    assert invoke(*args, "-o", "profiled.png", "--profile", "shading").exit_code == 0
    assert dominant(pixels_of((project / "profiled.png").read_bytes())[50, 75]) == "grey"
    unknown = invoke(*args, "-o", "x.png", "--profile", "nope")
    assert unknown.exit_code == 2 and "unknown profile 'nope'" in unknown.stderr
