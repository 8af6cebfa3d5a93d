"""R13a: a file without bones followed by bytes reads as trailing data (AVA106), not as a broken bone tree."""

from __future__ import annotations

import pytest

import avalint
from avalint import dumps
from avalint.analysis.engine import Settings, check_bytes
from avalint.format import samples
from avalint.format.model import Bone

DECODING = frozenset({"AVA101", "AVA102", "AVA103", "AVA104", "AVA105", "AVA106", "AVA501"})
CUBE = dumps(samples.cube())  # header id "AVA1", no bones


def found(data: bytes) -> list[tuple[str, str, int | None]]:
    return [(d.code, d.pointer, d.offset) for d in check_bytes(data, Settings(DECODING))]


def rigged(header_id: bytes = b"AVA1") -> bytes:
    model = samples.cube(header_id=header_id)
    model.bones = [
        Bone(b"root", None, vertices=[0, 1, 2, 3]),
        Bone(b"leg", 0, vertices=[4, 5, 6, 7]),
    ]
    return dumps(model)


@pytest.mark.parametrize("tail", [b"\0", b"xyz", b"\0\0\0\0", b"\1\0\0\0\1\0\0\0", CUBE])
def test_a_boneless_file_with_bytes_after_its_end_id_is_ava106(tail):
    data = CUBE + tail
    assert found(data) == [("AVA106", "/trailing", len(CUBE))]
    model = avalint.loads(data)
    assert model.complete and model.bones == [] and model.trailing == tail
    assert dumps(model) == data  # lossless: the tail is kept until a fix drops it


def test_what_the_tree_reading_noted_is_taken_back():
    # The end id read as a progeny flag is not 0 or 1 (AVA501) and the "bone" is cut
    # (AVA103): neither is reported once the file reads as boneless.
    codes = {code for code, _, _ in found(CUBE + b"\0\0\0\0garbage")}
    assert codes == {"AVA106"}


@pytest.mark.parametrize("header_id", [b"\0\0\0\0", b"\1\0\0\0"])
def test_an_id_that_a_flag_can_be_keeps_the_tree_reading(header_id):
    data = dumps(samples.cube(header_id=header_id)) + b"xyz"
    codes = [code for code, _, _ in found(data)]
    assert "AVA106" not in codes and codes[-1] in ("AVA103", "AVA104")


def test_a_real_tree_that_is_cut_stays_ava103():
    data = rigged()[:-10]
    codes = [code for code, _, _ in found(data)]
    assert codes == ["AVA104"]  # the last bone's vertex count needs more bytes than remain
    assert len(avalint.loads(data).bones) == 2


def test_a_tree_that_decodes_is_read_as_a_tree_even_when_it_starts_with_the_id():
    # The root's progeny flag stored as the header id's bytes: an AVA501 flag, not R13a,
    # because the tree does not stop.
    data = bytearray(rigged())
    start = avalint.loads(bytes(data)).layout.bones[0].offset
    data[start:start + 4] = b"AVA1"
    model = avalint.loads(bytes(data))
    assert len(model.bones) == 2
    assert [code for code, _, _ in found(bytes(data))] == ["AVA501"]


def test_fix_with_unsafe_fixes_drops_the_tail(tmp_path, monkeypatch):
    from click.testing import CliRunner

    from avalint.cli import cli

    monkeypatch.chdir(tmp_path)
    path = tmp_path / "two.ava"
    path.write_bytes(CUBE + CUBE)  # a second file appended
    runner = CliRunner()
    assert runner.invoke(cli, ["fix", "--isolated", "two.ava"]).exit_code == 0  # AVA106 is a warning
    assert path.read_bytes() == CUBE + CUBE  # dropping bytes is unsafe
    result = runner.invoke(cli, ["fix", "--isolated", "--unsafe-fixes", "two.ava"])
    assert result.exit_code == 0, result.output
    assert path.read_bytes() == CUBE
