"""Archives built byte by byte for the walk tests."""

from __future__ import annotations

import io
import json
import struct
import tarfile
import warnings
import zipfile
import zlib
from pathlib import Path


def findings(result) -> list[tuple[str, str, str]]:
    return [(d["file"], d["code"], d["message"]) for d in map(json.loads, result.stdout.splitlines())]


def zip_of(path: Path, members: list[tuple[str, bytes]]) -> Path:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "Duplicate name": what some tests want
        with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
            for name, data in members:
                archive.writestr(name, data)
    return path


def tar_of(path: Path, members: list[tuple[str, bytes]], mode: str = "w") -> Path:
    with tarfile.open(path, mode) as archive:  # type: ignore[call-overload]
        for name, data in members:
            info = tarfile.TarInfo(name)
            info.size = len(data)
            archive.addfile(info, io.BytesIO(data))
    return path


def overlapping_zip(path: Path, entries: int, kernel: int) -> Path:
    """The overlapping-entry zip bomb: every entry's compressed data runs over the local headers after
    it (each quoted in a stored deflate block) into one shared deflate stream of ``kernel`` zero bytes,
    so each entry decompresses to at least ``kernel`` bytes, and the file stays small."""
    compressor = zlib.compressobj(9, zlib.DEFLATED, -15)
    shared = compressor.compress(b"\0" * kernel) + compressor.flush()
    names = [f"m{index:03d}.ava".encode() for index in range(entries)]
    header_size = [30 + len(name) for name in names]
    # What entry i decompresses to: the local headers after it, then the kernel. Built from the last.
    outputs: list[bytes] = [b""] * entries
    headers: list[bytes] = [b""] * entries
    contents = b"\0" * kernel
    tail = shared  # the compressed bytes from entry i's data on
    for index in reversed(range(entries)):
        crc = zlib.crc32(contents)
        headers[index] = struct.pack("<4sHHHHHIIIHH", b"PK\x03\x04", 20, 0, 8, 0, 0x21, crc, len(tail),
                                     len(contents), len(names[index]), 0) + names[index]
        outputs[index] = contents
        if index:
            quote = headers[index]
            tail = struct.pack("<BHH", 0, len(quote), len(quote) ^ 0xFFFF) + quote + tail
            contents = quote + contents
    body = bytearray()
    offsets = []
    for index in range(entries):
        offsets.append(len(body))
        body += headers[index]
        if index < entries - 1:
            body += struct.pack("<BHH", 0, header_size[index + 1], header_size[index + 1] ^ 0xFFFF)
    body += shared
    directory = bytearray()
    for index in range(entries):
        local = headers[index]
        crc, csize, usize = struct.unpack("<III", local[14:26])
        directory += struct.pack("<4sHHHHHHIIIHHHHHII", b"PK\x01\x02", 20, 20, 0, 8, 0, 0x21, crc, csize, usize,
                                 len(names[index]), 0, 0, 0, 0, 0, offsets[index]) + names[index]
    end = struct.pack("<4sHHHHIIH", b"PK\x05\x06", 0, 0, entries, entries, len(directory), len(body), 0)
    path.write_bytes(bytes(body + directory + end))
    return path
