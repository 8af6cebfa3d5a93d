"""Small helpers for the words of messages, shared by rules, the decoder, commands and reporters."""

from __future__ import annotations


def plural(count: int, word: str, many: str | None = None) -> str:
    """``1 byte``, ``2 bytes``.

    ``many`` for a word whose plural is not ``word + "s"`` (``1 vertex``, ``2 vertices``).
    """
    return f"{count} {word}" if count == 1 else f"{count} {many or word + 's'}"


_SHOWN = 60  # name bytes quoted in a message; longer names are cut with "..."


def quoted_name(name: bytes) -> str:
    """A bone name in double quotes: printable ASCII as is, every other byte (and ``\\``, ``"``) escaped."""
    shown = name[:_SHOWN]
    text = "".join(
        "\\\\" if byte == 0x5C else '\\"' if byte == 0x22 else chr(byte) if 0x20 <= byte <= 0x7E else f"\\x{byte:02x}"
        for byte in shown
    )
    return f'"{text}"' + ("..." if len(name) > _SHOWN else "")
