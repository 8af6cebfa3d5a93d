"""Small helpers for the words of messages, shared by rules, the decoder, commands and reporters."""

from __future__ import annotations


def plural(count: int, word: str, many: str | None = None) -> str:
    """``1 byte``, ``2 bytes``.

    ``many`` for a word whose plural is not ``word + "s"`` (``1 vertex``, ``2 vertices``).
    """
    return f"{count} {word}" if count == 1 else f"{count} {many or word + 's'}"
