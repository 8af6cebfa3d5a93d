"""JSON text indented as ``json.dumps(value, indent=2)`` writes it, character for character, at about
twice its speed: its indenting encoder is pure Python and yields a piece per token, which a report of
millions of findings feels. Strings are escaped by the standard library's C function."""

from __future__ import annotations

from json.encoder import encode_basestring_ascii as _escape
from typing import Any

_INFINITY = float("inf")


def json_text(value: Any, indent: int = 2) -> str:
    """``json.dumps(value, indent=indent)``: the same text (ASCII, NaN and Infinity allowed)."""
    out: list[str] = []
    _emit(value, out, "\n", " " * indent)
    return "".join(out)


def _number(value: float) -> str:
    if value != value:
        return "NaN"
    if value == _INFINITY:
        return "Infinity"
    if value == -_INFINITY:
        return "-Infinity"
    return float.__repr__(value)


def _scalar(value: Any) -> str | None:
    """The text of a JSON scalar (as ``json`` spells it), or None for anything else."""
    if isinstance(value, str):
        return _escape(value)
    if value is None:
        return "null"
    if value is True:
        return "true"
    if value is False:
        return "false"
    if isinstance(value, int):
        return int.__repr__(value)
    if isinstance(value, float):
        return _number(value)
    return None


def _key(key: Any) -> str:
    """A mapping key as ``json`` turns it into a string."""
    if isinstance(key, str):
        return key
    if isinstance(key, (bool, int, float)) or key is None:
        text = _scalar(key)
        assert text is not None  # every one of these types is a scalar
        return text
    raise TypeError(f"keys must be str, int, float, bool or None, not {type(key).__name__}")


def _emit(value: Any, out: list[str], newline: str, step: str) -> None:
    text = _scalar(value)
    if text is not None:
        out.append(text)
    elif isinstance(value, dict):
        _emit_items(value, out, newline, step)
    elif isinstance(value, (list, tuple)):
        if not value:
            out.append("[]")
            return
        inner = newline + step
        lead = "[" + inner
        for item in value:
            out.append(lead)
            _emit(item, out, inner, step)
            lead = "," + inner
        out.append(newline + "]")
    else:
        raise TypeError(f"Object of type {type(value).__name__} is not JSON serializable")


def _emit_items(value: dict, out: list[str], newline: str, step: str) -> None:
    if not value:
        out.append("{}")
        return
    inner = newline + step
    lead = "{" + inner
    for key, item in value.items():
        out.append(lead + _escape(_key(key)) + ": ")
        _emit(item, out, inner, step)
        lead = "," + inner
    out.append(newline + "}")
