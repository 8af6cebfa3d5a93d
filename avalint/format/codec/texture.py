"""Texture chunks -> pixels, and what their scans found (SPEC R10–R12, AVA301–AVA304).

The model holds a texture's chunk and its lazily decoded pixels; reading the
chunk is the codec's: ``decode_pixels`` for the pixels, ``texture_anomalies``
for the findings of the scans.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Protocol

import numpy as np

from avalint.format import codes
from avalint.format.codec import layout as L
from avalint.format.codec import rle
from avalint.format.codec.anomaly import Anomaly
from avalint.format.codec.rle import CHANNELS, TextureScan


class Texture(Protocol):
    """What the scans read of a texture (``avalint.format.model.Texture``)."""

    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def chunk(self) -> bytes: ...
    @property
    def scan(self) -> TextureScan | None: ...


def decode_pixels(chunk: bytes, width: int, height: int, scan: TextureScan) -> np.ndarray:
    """(height, width, 4) uint8 RGBA of a stored chunk that can fill its texture (R12).

    A chunk whose packets overrun their rows but which, read as one continuous
    stream, yields exactly width × height × 4 bytes is decoded as that stream
    (AVA301's safe repair); otherwise rows are read one by one, an overrunning
    packet clipped at its row's end and missing bytes zero.
    """
    planes = None
    if len(scan.overruns) and scan.stream_exact:
        planes = rle.decode_stream(chunk, width, height)
    if planes is None:
        planes = rle.decode_rows(chunk, width, height)
    return rle.planes_to_pixels(planes, width, height)


def texture_anomalies(textures: Mapping[int, Texture], size_offsets: Mapping[int, int] | None) -> list[Anomaly]:
    """AVA301–AVA304 of every stored, decodable texture, from its scan.

    ``size_offsets`` are the file offsets of the textures' size fields (the
    model's layout), or None for a model not decoded from bytes: then the
    anomalies have no offsets.
    """
    found: list[Anomaly] = []
    for index in sorted(textures):
        texture = textures[index]
        scan = texture.scan
        if scan is None or scan.ok:
            continue
        base = None
        if size_offsets is not None and index in size_offsets:
            base = size_offsets[index] + L.TEXTURE_SIZE_FIELD
        found.extend(_scan_anomalies(index, texture, scan, base))
    return found


def _scan_anomalies(index: int, texture: Texture, scan: TextureScan, base: int | None) -> Iterator[Anomaly]:
    """What one texture's scan found; ``base`` is the file offset of its chunk (None when unknown)."""

    def at(rel: int) -> int | None:
        return None if base is None else base + int(rel)

    pointer = f"/patches/{index}/texture"
    chunk = texture.chunk
    for row, packet, excess in scan.overruns.tolist():
        y, channel = divmod(row, 4)
        # The whole packet: a run is 2 bytes, a literal n + 2 (R11).
        control = chunk[packet]
        length = 2 if control > 0x80 else min(control + 2, len(chunk) - packet)
        details = {
            "row": row, "y": y, "channel": CHANNELS[channel], "excess": excess, "patch": index,
            "stream_exact": scan.stream_exact,
        }
        yield Anomaly(
            codes.RLE_OVERRUN.code, f"{pointer}/rows/{y}/{CHANNELS[channel]}", at(packet), length, details,
            {"packet": packet, "width": texture.width},
        )
    if len(scan.noops):
        first = int(scan.noops[0])
        noops = {"count": len(scan.noops), "first": first, "patch": index}
        yield Anomaly(codes.RLE_NOOP.code, pointer, at(first), 1, noops)
    if scan.truncated_offset is not None:
        y, channel = divmod(scan.rows_complete, 4)
        yield Anomaly(
            codes.RLE_TRUNCATED.code, f"{pointer}/rows/{y}/{CHANNELS[channel]}", at(scan.truncated_offset),
            scan.size - scan.truncated_offset or None,
            {"rows_complete": scan.rows_complete, "missing": scan.missing, "patch": index},
            {"rows": 4 * texture.height},
        )
    if scan.slack:
        slack = {"slack": scan.slack, "patch": index}
        yield Anomaly(codes.RLE_SLACK.code, pointer, at(scan.consumed), scan.slack, slack)
