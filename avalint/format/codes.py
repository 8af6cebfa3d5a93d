"""The codes the decoder reports, declared once (SPEC §2): code, name, severity, how decoding goes on, wording.

The decoder, the texture scans, the model, the rules that report these codes,
the pictures and salvage all read this table; a rule module of one of these
codes builds its ``Rule`` from its entry (``Rule.decoded``), so a name or a
severity cannot differ between the decoder and the catalog.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

from avalint.core.diagnostics import Severity
from avalint.format import messages


@dataclass(frozen=True)
class Code:
    code: str
    name: str
    severity: Severity
    words: Callable[[messages.Anomaly], str]
    # A finding of it means the file does not decode fully (AVA101–AVA104): the model is not complete.
    partial_decoding: bool = False
    # Decoding stops at its finding (AVA103, AVA104): what follows in the file is not read.
    stops_decoding: bool = False


BAD_MAGIC = Code("AVA101", "bad-magic", Severity.ERROR, messages.bad_magic, partial_decoding=True)
UNSUPPORTED_VERSION = Code("AVA102", "unsupported-version", Severity.ERROR, messages.version, partial_decoding=True)
UNEXPECTED_EOF = Code(
    "AVA103", "unexpected-eof", Severity.ERROR, messages.eof, partial_decoding=True, stops_decoding=True
)
COUNT_OUT_OF_RANGE = Code(
    "AVA104", "count-out-of-range", Severity.ERROR, messages.count, partial_decoding=True, stops_decoding=True
)
END_ID_MISMATCH = Code("AVA105", "end-id-mismatch", Severity.ERROR, messages.end_id)
TRAILING_DATA = Code("AVA106", "trailing-data", Severity.WARNING, messages.trailing)
RLE_OVERRUN = Code("AVA301", "rle-overrun", Severity.ERROR, messages.overrun)
RLE_NOOP = Code("AVA302", "rle-noop", Severity.WARNING, messages.noop)
RLE_TRUNCATED = Code("AVA303", "rle-truncated", Severity.ERROR, messages.truncated)
RLE_SLACK = Code("AVA304", "rle-slack", Severity.WARNING, messages.slack)
TEXTURE_DIMENSIONS = Code("AVA305", "texture-dimensions", Severity.ERROR, messages.dimensions)
TEXTURE_TOO_LARGE = Code("AVA306", "texture-too-large", Severity.ERROR, messages.too_large)
BONE_FLAG_VALUE = Code("AVA501", "bone-flag-value", Severity.ERROR, messages.flag)

CODES: Mapping[str, Code] = MappingProxyType({
    entry.code: entry
    for entry in (
        BAD_MAGIC, UNSUPPORTED_VERSION, UNEXPECTED_EOF, COUNT_OUT_OF_RANGE, END_ID_MISMATCH, TRAILING_DATA,
        RLE_OVERRUN, RLE_NOOP, RLE_TRUNCATED, RLE_SLACK, TEXTURE_DIMENSIONS, TEXTURE_TOO_LARGE, BONE_FLAG_VALUE,
    )
})
# The codes whose finding means a file does not decode fully, and those at which decoding stops.
DECODE_FAILURES = frozenset(code for code, entry in CODES.items() if entry.partial_decoding)
DECODE_STOPS = frozenset(code for code, entry in CODES.items() if entry.stops_decoding)
# A wrong magic or version alone loses nothing: the file was read to its end.
HEADER_FAULTS = DECODE_FAILURES - DECODE_STOPS


def message(anomaly: messages.Anomaly) -> str:
    """What ``anomaly`` says, in words."""
    return CODES[anomaly.code].words(anomaly)
