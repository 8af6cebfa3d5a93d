"""The numeric bounds of decoding, in a module of their own: `import avalint` reads them for its signatures
without loading numpy or the codec."""

from __future__ import annotations

DEFAULT_MAX_TEXTURE_PIXELS = 16_777_216  # 4096 x 4096: the max-texture-pixels default (AVA306)
RLE_MAX_EXPANSION = 64  # R12: a 2-byte packet yields at most 128 bytes
