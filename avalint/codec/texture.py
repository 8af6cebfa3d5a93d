"""Texture chunks -> pixels, and what their scans found (SPEC R10–R12, AVA301–AVA304).

The model holds a texture's chunk and its lazily decoded pixels; reading the
chunk is the codec's: ``decode_pixels`` for the pixels, ``texture_anomalies``
for the findings of the scans.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from avalint.codec import layout as L
from avalint.codec import rle
from avalint.codec.anomaly import Anomaly
from avalint.codec.rle import CHANNELS, TextureScan
from avalint.wording import plural

if TYPE_CHECKING:
    from avalint.model import Texture


def _are(count: int) -> str:
    return "is" if count == 1 else "are"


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

        def at(rel: int, base: int | None = base) -> int | None:
            return None if base is None else base + int(rel)

        pointer = f"/patches/{index}/texture"
        chunk = texture.chunk
        for row, packet, excess in scan.overruns.tolist():
            y, channel = divmod(row, 4)
            # The whole packet: a run is 2 bytes, a literal n + 2 (R11).
            control = chunk[packet]
            length = 2 if control > 0x80 else min(control + 2, len(chunk) - packet)
            found.append(
                Anomaly(
                    "AVA301",
                    f"{pointer}/rows/{y}/{CHANNELS[channel]}",
                    at(packet),
                    length,
                    f"a packet at chunk offset {packet} of the texture of patch {index} runs "
                    f"{plural(excess, 'byte')} past the end "
                    f"of its {CHANNELS[channel]} channel row (pixel row {y}, {plural(texture.width, 'byte')})",
                    {
                        "row": row,
                        "y": y,
                        "channel": CHANNELS[channel],
                        "excess": excess,
                        "patch": index,
                        "stream_exact": scan.stream_exact,
                    },
                )
            )
        if len(scan.noops):
            first = int(scan.noops[0])
            found.append(
                Anomaly(
                    "AVA302",
                    pointer,
                    at(first),
                    1,
                    f"the texture of patch {index} uses the -128 no-op control byte {plural(len(scan.noops), 'time')}, "
                    f"first at chunk offset {first}; conforming writers never emit it",
                    {"count": len(scan.noops), "first": first, "patch": index},
                )
            )
        if scan.truncated_offset is not None:
            row = scan.rows_complete
            y, channel = divmod(row, 4)
            found.append(
                Anomaly(
                    "AVA303",
                    f"{pointer}/rows/{y}/{CHANNELS[channel]}",
                    at(scan.truncated_offset),
                    scan.size - scan.truncated_offset or None,
                    f"the texture data of patch {index} ends in channel row {row} ({CHANNELS[channel]}, pixel row {y}) "
                    f"after {scan.rows_complete} of {4 * texture.height} rows: "
                    f"{plural(scan.missing, 'pixel byte')} {_are(scan.missing)} missing",
                    {"rows_complete": scan.rows_complete, "missing": scan.missing, "patch": index},
                )
            )
        if scan.slack:
            found.append(
                Anomaly(
                    "AVA304",
                    pointer,
                    at(scan.consumed),
                    scan.slack,
                    f"{plural(scan.slack, 'byte')} {_are(scan.slack)} left in the texture chunk of patch {index} "
                    "after its last channel row",
                    {"slack": scan.slack, "patch": index},
                )
            )
    return found
