"""AVA103 unexpected-eof: the file ends inside a field; decoding stops there."""

import pytest

from avalint import dumps, loads
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.rule import Context
from avalint.format import samples
from avalint.rules import unexpected_eof

PLAIN = samples.grid(1, 1)
PATCH0 = 9 + 4 + 12 * len(PLAIN.vertices) + 4  # R1: header, vertex count, vertices, patch count
BONED = samples.grid(1, 1)
BONED.bones = samples.bones_covering(len(BONED.vertices), 2)
BONED_BYTES = dumps(BONED)
BONE0 = PATCH0 + 232 + 4  # after the one untextured patch and the reserved field
TEXTURED = samples.with_textures(samples.grid(2, 1), {0: samples.noise(8, 8)})
TEXTURED_BYTES = dumps(TEXTURED)
CHUNK0 = len(TEXTURED.patches.textures[0].chunk)
T_PATCH0 = 9 + 4 + 12 * len(TEXTURED.vertices) + 4


def found(data, codes=("AVA103",)):
    return [(d.code, d.pointer, d.offset, d.length) for d in check_bytes(data, Settings(frozenset(codes)))]


@pytest.mark.parametrize(
    "data, cut, pointer, start, needed",
    [
        (BONED_BYTES, 3, "/header/id", 1, 4),
        (BONED_BYTES, 7, "/header/version", 5, 4),
        (BONED_BYTES, 11, "/vertices", 9, 4),
        (BONED_BYTES, PATCH0 - 2, "/patches", PATCH0 - 4, 4),  # the patch count
        (BONED_BYTES, BONE0 - 1, "/reserved", BONE0 - 4, 4),
        (BONED_BYTES, BONE0 + 6, "/bones/0/sibling", BONE0 + 4, 4),
        (BONED_BYTES, BONE0 + 8 + 3, "/bones/0/name", BONE0 + 8, 4),  # no NUL: one byte more at least
        (BONED_BYTES, BONE0 + 8 + 7 + 4 + 2, "/bones/0/translate/y", BONE0 + 8 + 7 + 4, 4),
        (BONED_BYTES, len(BONED_BYTES) - 1, "/end_id", len(BONED_BYTES) - 4, 4),
        # the patch count promises 2 × 232 bytes, which remain; the first texture eats into them
        (TEXTURED_BYTES, T_PATCH0 + 236 + CHUNK0 + 16 + 36 + 5, "/patches/1/controls/p6",
         T_PATCH0 + 236 + CHUNK0 + 16 + 36, 12),
    ],
)
def test_a_cut_inside_a_field_names_the_field(data, cut, pointer, start, needed):
    prefix = data[:cut]
    assert found(prefix) == [("AVA103", pointer, start, (cut - start) or None)]
    (problem,) = unexpected_eof.check(Context(loads(prefix)))
    assert problem.data["missing"] == needed - (cut - start)


def test_a_cut_in_a_texture_size_field():
    model = samples.with_textures(samples.grid(1, 1), {0: samples.gradient(3, 3)})
    data = dumps(model)
    assert found(data[: PATCH0 + 232 + 2]) == [("AVA103", "/patches/0/texture/size", PATCH0 + 232, 2)]


def test_a_complete_file_does_not_fire():
    assert found(BONED_BYTES) == []
    assert found(TEXTURED_BYTES) == []


def test_every_prefix_stops_decoding_with_exactly_one_cut_or_count_finding():
    """A cut anywhere is AVA103 (inside a field) or AVA104 (a count the rest cannot hold), once."""
    for data in (BONED_BYTES, TEXTURED_BYTES):
        for cut in range(len(data)):
            if data is BONED_BYTES and cut == BONE0 + 4:
                continue  # R13: 4 bytes after the reserved field are the end id (see the next test)
            diagnostics = check_bytes(data[:cut], Settings(frozenset({"AVA103", "AVA104"})))
            assert len(diagnostics) == 1, cut
            (d,) = diagnostics
            assert not loads(data[:cut]).complete
            if d.code == "AVA103":
                assert d.offset + (d.length or 0) == cut  # the field runs to the end of the data


def test_a_cut_leaving_exactly_four_bytes_after_the_reserved_field_reads_them_as_the_end_id():
    """R13: the bone list is empty when exactly 4 bytes remain, so this cut is a complete file."""
    prefix = BONED_BYTES[: BONE0 + 4]
    assert found(prefix, ("AVA103", "AVA104", "AVA105")) == [("AVA105", "/end_id", BONE0, 4)]


def test_no_fix_is_offered():
    assert unexpected_eof.RULE.fix_applicability is None
    (diagnostic,) = check_bytes(BONED_BYTES[:-2], Settings(frozenset({"AVA103"})))
    assert diagnostic.fix is None
