"""The decoder records numbers; one table of codes words them (avalint/format/codes.py).

The corpus goldens hold code, pointer and offset only, so the words of each
decoder-reported finding are pinned here, one corpus file a shape of message.
"""

import ast
from pathlib import Path

import pytest

import avalint
from avalint.analysis.registry import rules
from avalint.analysis.rule import Rule
from avalint.core.diagnostics import Severity
from avalint.format import codes, decode
from avalint.format.codec import texture

CORPUS = Path(__file__).resolve().parents[2] / "corpus" / "invalid"

WORDS = {
    ("AVA101_bad_magic", "/header/magic"):
        "the first byte is 0x62, not 0x42 ('B'): this is not an AVA file, or a damaged one",
    ("AVA102_version_2", "/header/version"): "the version is 2; only version 1 is defined (read on as version 1)",
    ("AVA103_cut_in_bone_name", "/bones/2/name"):
        "the file ends inside the name of bone 2 (no NUL terminator) at 0x666: it needs 3 bytes, 2 remain (1 missing)",
    ("AVA104_bone_vertex_count_too_large", "/bones/3/vertices"):
        "bone 3 lists 1000 vertices, but that needs 4000 bytes and only 12 remain",
    ("AVA104_cut_in_vertices", "/vertices"):
        "the vertex count is 8, which needs at least 96 bytes, but only 67 remain (room for 5 vertices; "
        "29 missing): the file is cut short or the count is wrong",
    ("AVA104_negative_texture_size", "/patches/0/texture/size"):
        "the texture of patch 0 declares -1 bytes of RLE data, but a size cannot be negative",
    ("AVA104_negative_vertex_count", "/vertices"): "the vertex count is -1; a count cannot be negative",
    ("AVA104_texture_size_too_large", "/patches/0/texture/size"):
        "the texture of patch 0 declares 2196 bytes of RLE data, but only 1196 bytes remain",
    ("AVA105_end_id_mismatch", "/end_id"):
        "the end id is 00000000, but the header id is 41564131; they must match",
    ("AVA106_boneless_with_tail", "/trailing"): "8 bytes follow the end id; nothing may follow it",
    ("AVA301_overrun_not_repairable", "/patches/0/texture/rows/1/red"):
        "a packet at chunk offset 13 of the texture of patch 0 runs 2 bytes past the end of its red channel row "
        "(pixel row 1, 6 bytes)",
    ("AVA301_overrun_stream_packed", "/patches/0/texture/rows/1/green"):
        "the texture data of patch 0 ends in channel row 5 (green, pixel row 1) after 5 of 8 rows: "
        "18 pixel bytes are missing",
    ("AVA302_noop", "/patches/0/texture"):
        "the texture of patch 0 uses the -128 no-op control byte 1 time, first at chunk offset 7; "
        "conforming writers never emit it",
    ("AVA304_slack", "/patches/0/texture"):
        "2 bytes are left in the texture chunk of patch 0 after its last channel row",
    ("AVA305_negative_width", "/patches/0/texture/width"):
        "the texture of patch 0 is -6 x 2: dimensions must both be positive (or both 0 for no texture); "
        "its 28 bytes of data are skipped",
    ("AVA306_texture_too_large", "/patches/0/texture/width"):
        "the texture of patch 0 is 4097 x 4097 = 16785409 pixels, over the limit of 16777216 (max-texture-pixels); "
        "its 16 bytes are skipped undecoded",
    ("AVA501_progeny_flag_2", "/bones/0/progeny"): "the progeny flag of bone 0 is 2; flags are 0 or 1 (read as 1)",
}


@pytest.mark.parametrize(("name", "pointer"), sorted(WORDS))
def test_each_decoder_finding_is_worded_from_what_was_recorded(name, pointer):
    model = avalint.load(CORPUS / f"{name}.ava")
    anomaly = next(a for a in model.anomalies if a.pointer == pointer)
    assert anomaly.message == WORDS[name, pointer]
    # Through its rule too: the diagnostic carries the same words (plus the rule's advice).
    found = {d.pointer: d.message for d in avalint.check(CORPUS / f"{name}.ava", select=[anomaly.code])}
    assert found[pointer].startswith(WORDS[name, pointer])


def test_the_table_words_every_code_the_decoder_reports_and_the_decoder_words_none():
    reported = {code for code, entry in rules().items() if "anomalies(" in Path(entry.module.__file__).read_text()}
    pinned = {a.code for name, _ in WORDS for a in avalint.load(CORPUS / f"{name}.ava").anomalies}
    assert set(codes.CODES) == reported == pinned
    for module in (decode, texture):
        tree = ast.parse(Path(module.__file__).read_text(encoding="utf-8"))
        imported = {alias.name for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) for alias in node.names}
        assert "plural" not in imported, f"{module.__name__} words a message"


def test_a_decoder_code_is_declared_once_and_its_rule_takes_it_from_the_table():
    # Name, severity and how decoding goes on come from avalint.format.codes for the rule too.
    for code, entry in codes.CODES.items():
        rule = rules()[code].rule
        assert (rule.name, rule.severity, rule.partial_decoding, rule.stops_decoding) == (
            entry.name, entry.severity, entry.partial_decoding, entry.stops_decoding
        )
    assert codes.DECODE_STOPS < codes.DECODE_FAILURES
    # A rule module that restates a decoder code differently is refused when it loads.
    with pytest.raises(ValueError, match="decoder code"):
        Rule(code="AVA103", name="cut", severity=Severity.WARNING, fix_applicability=None, summary="")
