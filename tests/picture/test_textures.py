"""``avalint textures``: each texture as a PNG, row 0 at the top (R10), and a contact sheet marking findings."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import avalint
from avalint.format import samples
from tests.picture.picture_helpers import ava, pixels_of

CORPUS = Path(__file__).resolve().parents[2] / "corpus"


def red_frames(pixels: np.ndarray) -> int:
    red, green, blue = (pixels[..., k].astype(int) for k in range(3))
    return int(((red > 200) & (green < 60) & (blue < 60)).sum())


def test_every_texture_is_written_as_its_rgba_pixels(invoke, project):
    images = {0: samples.gradient(16, 8), 3: samples.noise(5, 7, seed=1)}
    images[3][0, 0] = (255, 0, 0, 10)  # row 0, column 0: top left of the PNG
    (project / "model.ava").write_bytes(ava(samples.with_textures(samples.cube(), images)))
    result = invoke("textures", "model.ava", "-o", "out", "--isolated")
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in (project / "out").iterdir()) == ["patch-0.png", "patch-3.png"]
    for index, expected in images.items():
        assert np.array_equal(pixels_of((project / "out" / f"patch-{index}.png").read_bytes()), expected)


def test_textures_with_findings_are_written_as_decoded_and_framed_on_the_sheet(invoke, project):
    path = CORPUS / "invalid" / "AVA301_overrun_not_repairable.ava"
    result = invoke("textures", path, "-o", "out", "--sheet", "sheet.png", "--isolated")
    assert result.exit_code == 0, result.output
    decoded = avalint.load(path).patches[0].texture.pixels
    assert np.array_equal(pixels_of((project / "out" / "patch-0.png").read_bytes()), decoded)
    assert red_frames(pixels_of((project / "sheet.png").read_bytes())) > 100  # an error's frame
    clean = invoke("textures", CORPUS / "valid" / "textured_cube.ava", "--sheet", "clean.png", "--isolated")
    assert clean.exit_code == 0
    assert red_frames(pixels_of((project / "clean.png").read_bytes())) == 0


def test_textures_that_are_never_decoded_are_listed_not_written(invoke, project):
    path = CORPUS / "invalid" / "AVA305_negative_width.ava"
    result = invoke("textures", path, "-o", "out", "--sheet", "sheet.png", "--isolated")
    assert result.exit_code == 0
    assert "patch 0 is not decoded (malformed dimensions, AVA305)" in result.stderr
    assert list((project / "out").iterdir()) == []
    sheet = pixels_of((project / "sheet.png").read_bytes())
    grey = (np.abs(sheet[..., :3].astype(int) - 170) <= 1).all(axis=2)
    assert grey.sum() >= 100 * 100  # the not-decoded cell


def test_stdin_to_a_sheet_on_stdout(invoke, project):
    data = (CORPUS / "valid" / "textured_cube.ava").read_bytes()
    result = invoke("textures", "-", "--sheet", "-", "--isolated", input=data)
    assert result.exit_code == 0
    assert pixels_of(result.stdout_bytes).shape[2] == 4


def test_exit_status_2_when_nothing_can_be_written(invoke, project):
    (project / "model.ava").write_bytes(ava(samples.with_textures(samples.cube(), {0: samples.gradient(4, 4)})))
    (project / "taken").write_text("a file, not a directory")
    assert invoke("textures", "model.ava", "-o", "taken", "--isolated").exit_code == 2
    nothing = invoke("textures", "model.ava", "--isolated")
    assert nothing.exit_code == 2 and "nothing to write" in nothing.stderr
    assert invoke("textures", "missing.ava", "-o", "out", "--isolated").exit_code == 2
