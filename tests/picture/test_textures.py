"""``avalint textures``: each texture as a PNG, row 0 at the top (R10), and a contact sheet marking findings."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import avalint
from avalint.format import samples
from avalint.reporting.picture.sheet import FRAME, GAP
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


def test_a_small_texture_is_previewed_crisp_at_least_128_pixels_long(invoke, project):
    texture = samples.noise(5, 7, seed=3)
    texture[..., 3] = 255  # opaque: no checkerboard shows through
    (project / "model.ava").write_bytes(ava(samples.with_textures(samples.cube(), {0: texture})))
    assert invoke("textures", "model.ava", "--sheet", "sheet.png", "--isolated").exit_code == 0
    sheet = pixels_of((project / "sheet.png").read_bytes())
    factor = 19  # the least whole factor bringing 7 rows to 128 or more
    corner = GAP + FRAME
    preview = sheet[corner:corner + 7 * factor, corner:corner + 5 * factor]
    # Every texel is a factor × factor block of its own color: nearest neighbour, nothing blended.
    blocks = preview.reshape(7, factor, 5, factor, 4)
    assert (blocks == texture[:, None, :, None, :]).all()


def test_a_large_texture_is_previewed_from_a_decimated_decode(monkeypatch):
    from avalint.format.codec import rle
    from avalint.format.model import Texture
    from avalint.reporting.picture.sheet import Entry

    pixels = samples.mixed(1000, 600, seed=4)
    pixels[..., 3] = 255
    chunk = rle.encode_rows(rle.pixels_to_planes(pixels))

    def no_whole_decode(*args):
        raise AssertionError("the preview decodes the rows it shows, not the whole texture")

    monkeypatch.setattr("avalint.format.codec.texture.decode_pixels", no_whole_decode)
    preview = Entry(0, 1000, 600, Texture(1000, 600, chunk)).preview()
    step = 4  # the least step bringing 1000 columns to 256 or fewer
    assert preview.shape == (150, 250, 4)
    assert np.array_equal(preview[..., :3], pixels[::step, ::step, :3])


def test_a_texture_with_overrunning_rows_is_previewed_as_it_decodes(invoke, project):
    from avalint.reporting.picture.sheet import entries, preview_step

    path = CORPUS / "invalid" / "AVA301_overrun_not_repairable.ava"
    model = avalint.load(path)
    (entry,) = entries(model, [])
    step = preview_step(entry.width, entry.height)
    preview = entry.preview()
    decoded = model.patches[0].texture.pixels
    factor = preview.shape[0] // -(-decoded.shape[0] // step)
    assert preview.shape[0] >= 128 or preview.shape[1] >= 128
    expected = decoded[::step, ::step]
    opaque = expected[..., 3] == 255
    assert np.array_equal(preview[::factor, ::factor][opaque][:, :3], expected[opaque][:, :3])


def test_an_untextured_model_says_so(invoke, project):
    result = invoke("textures", CORPUS / "valid" / "cube.ava", "-o", "out", "--isolated")
    assert result.exit_code == 0
    assert "no texture in" in result.stderr and "cube.ava" in result.stderr
    assert list((project / "out").iterdir()) == []
    textured = invoke("textures", CORPUS / "valid" / "textured_cube.ava", "-o", "out", "--isolated")
    assert "no texture" not in textured.stderr


def big_textures(path: Path, count: int = 16, side: int = 4096) -> None:
    """``count`` patches with a ``side`` × ``side`` texture each, one flat color, a byte of slack
    (AVA304) so that the HTML report shows them all; the pixels are never built here."""
    from avalint import dumps
    from avalint.format.codec import rle
    from avalint.format.model import Model, Texture

    chunk = rle.encode_rows(np.full((1, side), 77, np.uint8)) * (4 * side) + b"\x00"
    model = samples.grid(count, 1)
    for index in range(count):
        model.patches.textures[index] = Texture(side, side, chunk)
    path.write_bytes(dumps(Model(vertices=model.vertices, patches=model.patches)))


PEAK = """
import resource, sys
from avalint.cli import cli
try:
    cli(sys.argv[1:])
except SystemExit as stop:
    code = stop.code
print(code, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024)
"""


def peak_megabytes(*args: str) -> int:
    """The peak resident memory of ``avalint ARGS`` in a fresh process, in MB; it must exit 0 or 1."""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", PEAK, *args], capture_output=True, text=True, timeout=600)
    code, peak = done.stdout.split()[-2:]
    assert code in ("0", "1", "None"), done.stderr
    return int(peak)


@pytest.mark.slow
def test_sixteen_large_textures_are_decoded_one_at_a_time(project):
    # 16 textures of 4096 × 4096 are 1 GB of pixels: held at once, the peak is past 1 GB.
    big_textures(project / "big.ava")
    assert peak_megabytes("textures", "big.ava", "-o", "out", "--sheet", "sheet.png", "--isolated") <= 400
    assert len(list((project / "out").iterdir())) == 16
    assert peak_megabytes("check", ".", "--isolated", "--no-cache", "--output-format", "html", "-o", "r.html") <= 400
    assert (project / "r.html").read_text().count('alt="texture of patch') == 16
