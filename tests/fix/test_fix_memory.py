"""fix holds one texture's pixels at a time (issue 8, item 15).

PackBits expands up to 64 : 1 (R12), so a small file can hold textures whose
pixels are far larger than it. A fix round that re-packs them and a
verification that compares them must let each texture's pixels go once done
with it. Measured with tracemalloc (numpy reports its buffers to it), with a
generous bound: less than all the pixels together, where keeping every array
took more than twice them.
"""

from __future__ import annotations

from click.testing import CliRunner

from avalint.cli import cli
from avalint.format import samples
from avalint.format.encode import dumps
from avalint.format.model import Texture
from avalint.repair.fixer import fix_bytes
from tests.tracing import peak_of

COUNT, SIDE = 16, 256
PIXEL_BYTES = COUNT * SIDE * SIDE * 4


def expanding_textures() -> bytes:
    """16 textures of one colour, each with a no-op (AVA302): runs of 128, 64 : 1."""
    model = samples.grid(4, 4)
    chunk = b"\x80" + b"\x81\x07" * (SIDE // 128) * 4 * SIDE
    for index in range(COUNT):
        model.patches.textures[index] = Texture(SIDE, SIDE, chunk)
    return dumps(model)


def test_fixing_expanding_textures_never_holds_all_their_pixels():
    data = expanding_textures()
    assert len(data) * 64 < 2 * PIXEL_BYTES  # the file is small beside its pixels
    result = None

    def run():
        nonlocal result
        result = fix_bytes(data)

    peak = peak_of(run)
    assert [fix.code for fix in result.applied] == ["AVA302"]
    assert peak < PIXEL_BYTES, f"peak {peak} bytes for {PIXEL_BYTES} bytes of pixels"


def test_the_diff_of_such_a_fix_never_holds_all_their_pixels(tmp_path):
    path = tmp_path / "model.ava"
    path.write_bytes(expanding_textures())
    runner = CliRunner()
    peak = peak_of(lambda: runner.invoke(cli, ["fix", "--isolated", "--diff", str(path)], catch_exceptions=False))
    assert peak < PIXEL_BYTES, f"peak {peak} bytes for {PIXEL_BYTES} bytes of pixels"


def test_a_safe_round_on_large_geometry_holds_one_model_at_a_time():
    # One safe fix (the end id) on 40 000 patches: the round encodes, decodes and checks the
    # new bytes. Holding the model from before the fix, its analyses and copies of its arrays
    # through that took about six times the file; one model at a time, about three.
    model = samples.grid(200, 200)
    model.end_id = b"XXXX"
    data = dumps(model)
    results = []
    peak = peak_of(lambda: results.append(fix_bytes(data)))
    assert [fix.code for fix in results[-1].applied] == ["AVA105"]
    assert peak < 4.5 * len(data), f"peak {peak / len(data):.2f} times the file's {len(data)} bytes"
