"""The file's sections are declared once (``layout.SECTIONS``): decoder, encoder and pointers follow that table."""

from avalint.format import decode, encode, pointer
from avalint.format.codec import layout as L
from avalint.format.samples import cube


def test_decoder_encoder_and_pointers_each_handle_every_section_in_file_order():
    assert tuple(encode._SECTIONS) == L.SECTIONS
    assert tuple(pointer._SECTIONS) == L.SECTIONS
    assert all(callable(getattr(decode._Decoder, section, None)) for section in L.SECTIONS)


def test_every_section_of_a_decoded_file_is_located_where_the_encoder_wrote_it():
    data = encode.dumps(cube()) + b"xy"
    model = decode.loads(data)
    pieces = {section: b"".join(bytes(p) for p in encode._SECTIONS[section](model)) for section in L.SECTIONS}
    assert b"".join(pieces.values()) == data
    for section in ("header", "reserved", "end_id", "trailing"):
        offset, length = pointer.locate(model, f"/{section}")
        assert data[offset:offset + length] == pieces[section]
