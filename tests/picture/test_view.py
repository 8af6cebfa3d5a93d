"""The default picture shows what it is about: the direction chosen for the model, a sheet when one
direction cannot show it all, no face drawn black, back faces striped, a damaged file drawn as salvage
would keep it."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from avalint.format import samples
from avalint.format.codec import layout as L
from tests.picture.picture_helpers import ava, pixels_of, strip

CORPUS = Path(__file__).resolve().parents[2] / "corpus"


def render(invoke, path, *args):
    result = invoke("render", path, "-o", "out.png", "--isolated", *args)
    assert result.exit_code == 0, result.output
    return pixels_of(Path("out.png").read_bytes()), result


def opaque(pixels: np.ndarray) -> np.ndarray:
    return pixels[pixels[..., 3] == 255][:, :3].astype(int)


def tinted(pixels: np.ndarray, color: str) -> np.ndarray:
    """Pixels of the surface tinted as an error (red) or a warning (amber)."""
    red, green, blue = (pixels[..., k].astype(int) for k in range(3))
    covered = pixels[..., 3] == 255
    if color == "red":
        return covered & (red > 90) & (red > 2 * green) & (red > 2 * blue)
    return covered & (red > 90) & (green > 0.35 * red) & (green < 0.8 * red) & (blue < 0.3 * red)


def test_the_textured_cube_is_seen_from_where_its_textures_are(invoke, project):
    # Patches 0, 2 and 5 (the faces at z = 0, y = 0, x = 0) carry the textures: none is seen from the
    # isometric corner, all three from the opposite one.
    pixels, result = render(invoke, CORPUS / "valid" / "textured_cube.ava", "--size", "200", "-v")
    assert "shows 3 of the 3 patches with a texture" in result.stderr
    colors = np.unique(opaque(pixels), axis=0)
    assert len(colors) >= 150  # the texels of three textures, where flat faces give one color each
    iso, _ = render(invoke, CORPUS / "valid" / "textured_cube.ava", "--size", "200", "--view", "iso")
    assert len(np.unique(opaque(iso), axis=0)) <= 4


def test_no_face_is_drawn_black(invoke, project):
    for path in (CORPUS / "valid" / "textured_cube.ava", CORPUS / "valid" / "cube.ava"):
        for view in ("auto", "iso", "top", "bottom", "back"):
            pixels, _ = render(invoke, path, "--size", "120", "--view", view)
            assert opaque(pixels).max(axis=1).min() >= 5, (path.name, view)
    black = samples.cube()
    black.patches.attributes[:, :3] = 0.0  # a black material: its shape still shows
    (project / "black.ava").write_bytes(ava(black))
    pixels, _ = render(invoke, "black.ava", "--size", "120", "--view", "iso")
    shades = opaque(pixels)
    assert shades.max(axis=1).min() >= 5 and len(np.unique(shades[:, 0])) >= 3  # three faces, three shades


def test_the_patch_a_finding_is_about_faces_the_viewer(invoke, project):
    # AVA402 is about patch 0, the face at z = 0: the isometric view shows its back.
    path = CORPUS / "invalid" / "AVA402_color_out_of_range.ava"
    pixels, result = render(invoke, path, "--size", "200", "-v")
    assert "shows 1 of the 1 patch the findings are about" in result.stderr
    assert tinted(pixels, "amber").sum() > 3000
    iso, _ = render(invoke, path, "--size", "200", "--view", "iso")
    assert tinted(iso, "amber").sum() == 0


def test_a_sheet_of_views_when_no_one_view_shows_every_patch_concerned(invoke, project):
    model = samples.cube()
    model.patches.attributes[[0, 1], L.ATTRIBUTE_INDEX["roughness"]] = np.nan  # AVA401 on opposite faces
    (project / "model.ava").write_bytes(ava(model))
    pixels, result = render(invoke, "model.ava", "--size", "400x240", "-v")
    assert "sheet of 2 views" in result.stderr and "shows 2 of the 2 patches" in result.stderr
    red = tinted(pixels, "red")
    assert red[:, :200].sum() > 1000 and red[:, 200:].sum() > 1000  # one red face in each view
    one, result = render(invoke, "model.ava", "--size", "400x240", "--view", "iso", "-v")
    assert "as asked" in result.stderr
    columns = np.flatnonzero(tinted(one, "red").any(axis=0))
    assert columns.size and (columns.max() < 200 or columns.min() >= 200)  # one face only


def test_back_faces_are_lit_and_striped_when_findings_are_marked(invoke, project):
    model = strip(2)
    model.patches.corners[1] = model.patches.corners[1][[0, 3, 2, 1]]  # walks the other way (AVA213)
    model.patches.controls[1] = samples.patches_for(model.vertices, model.patches.corners[1:]).controls[0]
    (project / "model.ava").write_bytes(ava(model))
    pixels, _ = render(invoke, "model.ava", "--view", "front", "--size", "200")
    rows, columns = np.nonzero(pixels[60:, :, 3] == 255)  # the strip, below the legend
    middle_row, left, right = 60 + (rows.min() + rows.max()) // 2, columns.min(), columns.max()
    quarter = (right - left) // 4
    band = slice(middle_row - 10, middle_row + 10)
    front = pixels[band, left + quarter - 15:left + quarter + 15, 0].astype(int)
    back = pixels[band, right - quarter - 15:right - quarter + 15, 0].astype(int)
    assert np.ptp(front) <= 2
    assert np.ptp(back) >= 20 and abs(back.max() - front.max()) <= 2  # stripes, as bright as the front between
    assert (pixels[:30, :, 3] > 0).any()  # the legend says what the stripes are


def test_a_cut_file_is_drawn_as_salvage_would_keep_it_and_marked_damaged(invoke, project):
    # The patch count is corrupted (AVA104): what was read has no patch, salvage restores all six.
    source = CORPUS / "invalid" / "AVA104_patch_count_too_large.ava"
    shutil.copy(source, project / "cut.ava")
    pixels, result = render(invoke, "cut.ava", "--size", "200")
    assert "what salvage would keep" in result.stderr
    assert (pixels[..., 3] == 255).sum() > 10_000  # the cube
    border = pixels[:4, :, :3].astype(int)
    red = (border[..., 0] > 180) & (border[..., 1] < 60)
    assert 0.3 < red.mean() < 0.7  # dashed in the error color
    assert (project / "cut.ava").read_bytes() == source.read_bytes()  # salvage only looked
    assert sorted(p.name for p in project.iterdir()) == ["cut.ava", "out.png"]
    clean, _ = render(invoke, CORPUS / "valid" / "cube.ava", "--size", "200")
    assert not ((clean[:4, :, 0] > 180) & (clean[:4, :, 1] < 60)).any()


def test_a_vertex_a_bone_finding_names_is_a_dot(invoke, project):
    for name in ("AVA503_bone_vertex_duplicate.ava", "AVA504_vertex_multiple_bones.ava"):
        pixels, result = render(invoke, CORPUS / "invalid" / name, "--size", "200")
        assert tinted(pixels, "amber").sum() >= 9, name  # the dot, in the warning's color
        plain, _ = render(invoke, CORPUS / "invalid" / name, "--size", "200", "--no-findings")
        assert tinted(plain, "amber").sum() == 0
