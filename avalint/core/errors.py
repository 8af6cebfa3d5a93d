"""Every exception avalint raises, under one base: ``avalint.Error``.

``except avalint.Error`` catches anything avalint itself raised. Each class
also derives from the built-in exception a caller would expect (a refused
value is a ``ValueError``, a file not read or written an ``OSError``), so
code written against those keeps working.
"""

from __future__ import annotations


class Error(Exception):
    """The base of every exception avalint raises."""


class ArgumentError(Error, TypeError):
    """An API call got an argument of the wrong type; the message names the parameter."""


class ModelError(Error, ValueError):
    """A model that cannot be built, or that ``dumps`` cannot write faithfully.

    ``field`` names what is wrong and ``pointer`` is its RFC 6901 path in the
    model (``/bones/3/name``) as in diagnostics; either is None where it does
    not apply (a ``Bone`` being built does not know its index yet).
    """

    def __init__(self, message: str, *, pointer: str | None = None, field: str | None = None) -> None:
        super().__init__(f"{pointer or '/'}: {message}" if pointer is not None else message)
        self.pointer = pointer
        self.field = field


class ReadError(Error, OSError):
    """A file could not be read (missing, a directory, no permission).

    ``errno``, ``strerror`` and ``filename`` are those of the underlying
    ``OSError``.
    """


class WriteError(Error, OSError):
    """The file was not written; the message says why and what to do."""

    reason: str  # the bare cause, for short reports (set by avalint.core.writing)


class ConfigError(Error, ValueError):
    """A configuration, selection or option value that avalint cannot use (exit status 2)."""


class TextureError(Error, ValueError):
    """The texture's pixels cannot be decoded (malformed or oversized dimensions)."""


class InternalError(Error, RuntimeError):
    """A bug in avalint (a rule raised, a fix broke its contract): exit status 2, never a finding."""


class VerificationError(InternalError):
    """A fix produced bytes that are not what it meant to write (exit status 2)."""

    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code


class RegistryError(InternalError):
    """The installed rule modules break the contract (an avalint bug)."""


class UnknownNameError(Error, KeyError):
    """A name that is not one of the format's (an attribute name); the message lists them."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""
