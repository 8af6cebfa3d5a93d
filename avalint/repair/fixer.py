"""Model -> fixes -> encode -> verified bytes (SPEC §1.4, §2, §7).

``fix_bytes`` repairs one file's bytes in rounds. A round decodes, checks, lets
one rule fix its fixable findings, encodes the returned model and decodes the
result again; rounds repeat until nothing fixable is left (a dropped patch can
leave a vertex unused), bounded by ``MAX_ROUNDS``. One rule a round keeps every
fix's problems true of the model it is given: the fixes of AVA201, AVA204,
AVA205, AVA206, AVA502 and AVA504 renumber or drop records, which moves every
other finding's pointer.

Each round's output is verified before it is kept: the rule's findings are
gone (or handed over: a finding left where another rule's fix takes over, as
AVA206 leaves a welded vertex for AVA205), no error appeared that was not
there before, and a safe fix left the content (geometry, pixels, bones) as it
was. A failed verification is an
``InternalError`` naming the rule, and nothing is written.

What a fix does not touch keeps its bytes: the model keeps stored texture
chunks, bone flags and opaque fields, and the encoder writes them back as they
were; what a fix replaces is written in canonical form (R14).
"""

from __future__ import annotations

import hashlib
from collections import Counter
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from avalint.analysis.engine import Contents, Settings, diagnostics_of, run_rules
from avalint.analysis.facts import format_number, format_point, repack_losses
from avalint.analysis.rule import Context, Problem
from avalint.core.diagnostics import Applicability, Diagnostic, Severity, json_ready
from avalint.core.errors import InternalError, VerificationError
from avalint.core.wording import plural
from avalint.format.codec import layout as L
from avalint.format.model import Bone, Model, Texture, same_bits

if TYPE_CHECKING:
    from avalint.analysis.registry import RuleEntry
    from avalint.repair.salvage import SalvageReport

MAX_ROUNDS = 64


@dataclass(frozen=True)
class Change:
    """One field that a fix changed: ``pointer`` (RFC 6901), old and new value as text."""

    pointer: str
    old: str
    new: str

    def __str__(self) -> str:
        return f"{self.pointer}: {self.old} -> {self.new}"


@dataclass(frozen=True)
class AppliedFix:
    """One rule's fix in one round: how many findings it repaired, and (when asked) what changed."""

    code: str
    rule: str
    applicability: Applicability
    count: int
    description: str
    size_before: int
    size_after: int
    findings: tuple[tuple[str, str], ...] = ()
    """(pointer, message) of each finding repaired, as reported before the fix."""
    changes: tuple[Change, ...] = ()
    changes_omitted: int = 0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every field, findings as {pointer, message}, changes as {pointer, old, new}."""
        return {
            "code": self.code,
            "rule": self.rule,
            "applicability": self.applicability.value,
            "count": self.count,
            "description": self.description,
            "size_before": self.size_before,
            "size_after": self.size_after,
            "findings": [{"pointer": pointer, "message": message} for pointer, message in self.findings],
            "changes": [{"pointer": c.pointer, "old": c.old, "new": c.new} for c in self.changes],
            "changes_omitted": self.changes_omitted,
        }

    def __repr__(self) -> str:
        return (
            f"AppliedFix({self.code} {self.rule}, {self.applicability.value}, {self.count} repaired, "
            f"{self.size_before} -> {self.size_after} bytes)"
        )


@dataclass(frozen=True)
class FixResult:
    """The outcome of fixing one file.

    ``data`` is the fixed file (``original`` itself when nothing changed);
    ``applied`` the fixes in the order they ran; ``remaining`` the diagnostics
    of ``data``; ``unsafe_available`` how many findings an unsafe fix would
    repair that were left alone; ``refused`` says why the file was not fixed
    at all (it does not decode fully), or is None; ``salvage`` is the
    ``avalint.repair.salvage.SalvageReport`` of a file rebuilt by salvage (SPEC §9), or None.
    """

    file: str
    original: bytes
    data: bytes
    applied: tuple[AppliedFix, ...] = ()
    remaining: tuple[Diagnostic, ...] = ()
    unsafe_available: int = 0
    refused: str | None = None
    salvage: SalvageReport | None = None
    stored: Stored | None = None
    """Set when ``fix_bytes`` was given a ``store``: the fixed bytes are there, not in ``data``,
    and ``original`` and ``data`` are empty."""
    counts: tuple[tuple[str, str, int], ...] | None = None
    """``(code, rule name, findings fixed)`` of the original file, as ``check`` counts its findings
    (None: counted by the fixes applied)."""

    @property
    def changed(self) -> bool:
        """True when ``data`` differs from ``original``."""
        return self.stored.changed if self.stored is not None else self.data != self.original

    @property
    def size_before(self) -> int:
        """The size of the original file, in bytes."""
        return self.stored.size_before if self.stored is not None else len(self.original)

    @property
    def size_after(self) -> int:
        """The size of the fixed file, in bytes."""
        return self.stored.size_after if self.stored is not None else len(self.data)

    def to_dict(self, *, data: bool = False) -> dict[str, Any]:
        """JSON-ready; the file's bytes are left out unless ``data=True`` (then ``data`` in hex)."""
        out: dict[str, Any] = {
            "file": self.file,
            "changed": self.changed,
            "size_before": self.size_before,
            "size_after": self.size_after,
            "fixed": self.fixed,
            "applied": [applied.to_dict() for applied in self.applied],
            "remaining": [diagnostic.to_dict() for diagnostic in self.remaining],
            "unsafe_available": self.unsafe_available,
            "refused": self.refused,
            "salvage": None if self.salvage is None else json_ready(self.salvage.to_dict()),
        }
        if data:
            out["data"] = self.data.hex()
        return out

    def __repr__(self) -> str:
        # Never the bytes nor every finding: a summary whatever the file's size.
        state = f"refused: {self.refused}" if self.refused else ("changed" if self.changed else "unchanged")
        return (
            f"FixResult({self.file!r}, {state}, {self.size_before} -> {self.size_after} bytes, "
            f"{len(self.applied)} fixes applied, {len(self.remaining)} remaining)"
        )

    @property
    def fixed(self) -> int:
        """The number of findings of the original file repaired (``counts``)."""
        if self.counts is None:
            return sum(applied.count for applied in self.applied)
        return sum(count for _, _, count in self.counts)


@dataclass(frozen=True)
class Stored:
    """What ``fix_bytes`` given a ``store`` says of the bytes it holds in place of ``FixResult.data``:
    the sizes before and after, whether they changed, and the diagnostics of the original bytes
    (what remains when the fixed bytes cannot be written)."""

    size_before: int
    size_after: int
    changed: bool
    diagnostics_before: tuple[Diagnostic, ...]


class Store(Protocol):
    """Where ``fix_bytes`` puts the bytes of each version of the file it makes, and reads them back
    from to decode and verify them: the last one written is the fixed file."""

    def write(self, pieces: Iterable[bytes | memoryview]) -> None:
        """Hold the bytes of ``pieces``, in order, in place of what was held."""

    def read(self) -> bytes:
        """The bytes held."""


class _Fixing:
    """One file being fixed: what stays the same over the rounds, and the current version of the file.

    ``state`` is the only reference to the current version, so that a round can let the
    model from before its fix go before it checks the new one (two models and their pixel
    arrays are never held while the rules run).
    """

    def __init__(
        self, settings: Settings, catalog: dict[str, RuleEntry], unsafe: bool, file: str, store: Store | None
    ) -> None:
        self.settings, self.catalog, self.unsafe, self.file = settings, catalog, unsafe, file
        self.store = store
        self.state: _State | None = None
        self.diagnostics_before: tuple[Diagnostic, ...] | None = None  # with a store: of the original

    def decode(self, data: bytes) -> Model:
        from avalint.format.codec.decode import loads

        return loads(data, max_texture_pixels=self.settings.options.max_texture_pixels)

    def start(self, data: bytes | Contents, digest: bytes | None) -> _State:
        """The original version; with a store its bytes are let go once decoded (their SHA-256 kept:
        ``digest`` when the caller has it)."""
        held = data.take() if isinstance(data, Contents) else bytes(data)
        if self.store is None:
            version = _Version(held, len(held), None)
        else:
            version = _Version(None, len(held), hashlib.sha256(held).digest() if digest is None else digest)
        model = self.decode(held)
        del held
        return _State(version, model, self.check(model))

    def encode(self, code: str, model: Model) -> _Version:
        """The version the model from the fix of ``code`` makes: held, or written to the store and known by
        its size and digest (the bytes are read back once the model from before the fix is gone)."""
        pieces = _Encoding(f"{self.file}: the model from the fix of {code} ({self.catalog[code].rule.name})", model)
        if self.store is None:
            data = b"".join(pieces)
            return _Version(data, len(data), None)
        self.store.write(pieces)
        return pieces.version()

    def written(self, version: _Version) -> bytes:
        """The bytes of ``version``, the last one encoded: read back from the store, to be decoded and verified."""
        if self.store is None:
            assert version.data is not None  # held without a store
            return version.data
        data = self.store.read()
        if len(data) != version.size:
            raise InternalError(f"{self.file}: {version.size} bytes were written, but {len(data)} read back")
        return data

    def check(self, model: Model) -> dict[str, list[Problem]]:
        return _check(model, self.settings, self.catalog)

    def current(self) -> _State:
        assert self.state is not None  # set by fix_bytes before the first round
        return self.state

    def fix_name(self, code: str) -> str:
        return f"{self.file}: the fix of {code} ({self.catalog[code].rule.name})"


class _Encoding:
    """The bytes of a model, piece by piece, each time they are iterated (a store may start again
    elsewhere), counted and digested as they go; a model the encoder refuses is an ``InternalError``."""

    def __init__(self, name: str, model: Model) -> None:
        self.name, self.model = name, model
        self.size, self.digest = 0, hashlib.sha256()

    def __iter__(self) -> Iterator[bytes | memoryview]:
        from avalint.format.codec.encode import sections

        self.size, self.digest = 0, hashlib.sha256()
        try:
            for piece in sections(self.model):
                self.size += len(piece) if isinstance(piece, bytes) else piece.nbytes
                self.digest.update(piece)
                yield piece
        except Exception as error:  # noqa: BLE001 - the model from a fix cannot be written: an avalint bug
            raise InternalError(f"{self.name} cannot be encoded: {error}") from error

    def version(self) -> _Version:
        """The version of the bytes last iterated, known by size and digest."""
        return _Version(None, self.size, self.digest.digest())


@dataclass(frozen=True)
class _Version:
    """A version of the file's bytes: held (``data``), or only known by size and SHA-256 (a store holds them)."""

    data: bytes | None
    size: int
    digest: bytes | None

    def same(self, other: _Version) -> bool:
        """The same bytes (compared whole when held, else by size and digest)."""
        if self.data is not None and other.data is not None:
            return self.data == other.data
        return (self.size, self.digest) == (other.size, other.digest)


@dataclass(frozen=True)
class _State:
    """One version of the file: its bytes, decoded, and what the rules found in them."""

    version: _Version
    model: Model
    found: dict[str, list[Problem]]


def fix_bytes(
    data: bytes | Contents,
    settings: Settings | None = None,
    *,
    unsafe: bool = False,
    file: str = "-",
    explain: bool = False,
    max_rounds: int = MAX_ROUNDS,
    store: Store | None = None,
    digest: bytes | None = None,
) -> FixResult:
    """Fix one file's bytes; never writes anything.

    Only the rules in ``settings.selected`` are fixed; every rule's errors are
    watched for the verification. ``explain`` records the changed fields of
    each round (for ``--diff``). Raises ``InternalError`` for a fix that
    fails, breaks its contract, or does not settle within ``max_rounds``.

    With a ``store``, the bytes of each round go there and are read back from
    it, the result's ``stored`` describes them, and no version's bytes are kept
    once decoded (``engine.Contents`` hands the original over): a large file is
    fixed holding one model, and its bytes only while they are decoded.
    ``digest`` is the SHA-256 of ``data``, when the caller has it already.
    """
    from avalint.analysis.registry import rules

    job = _Fixing(settings or Settings.default(), rules(), unsafe, file, store)
    job.state = job.start(data, digest)
    del data
    original = job.current().version
    if not job.current().model.complete:
        return _result(job, original, refused=_refusal(job.current().model))
    before = _fixable_counts(job.current().found, job, unsafe)
    applied: list[AppliedFix] = []
    ran: set[str] = set()
    for round_number in range(max_rounds + 1):
        fixable = _fixable(job.current().found, job.settings, job.catalog, unsafe, ran)
        if not fixable:
            break
        if round_number == max_rounds:
            still = ", ".join(f"{code} ({job.catalog[code].rule.name})" for code in fixable)
            raise InternalError(f"{file}: fixing did not settle after {max_rounds} rounds; still fixing: {still}")
        code = _next_rule(fixable, job.catalog)
        ran.add(code)
        done = _round(job, code, fixable[code], explain)
        if done is None:
            continue
        applied.append(done)
        # A new file: every rule may have new findings, its own included (SPEC §7: one call reaches
        # the fixed point, so a second `fix` changes nothing).
        ran.clear()
    return _result(job, original, applied=tuple(applied), unsafe_available=_unsafe_held_back(job),
                   counts=_fixed_counts(before, job))


def _fixable_counts(found, job: _Fixing, unsafe: bool) -> dict[str, tuple[int, int]]:
    """Per code, in the original: (the findings ``check`` offers a fix for in this run, all its findings).
    ``check`` offers a fix where ``engine`` attaches one: a fixable finding of a selected rule with a fix
    that ``unfixable`` leaves alone, safe when a selected safe fix repairs it too (``repaired_by``)."""
    counts = {}
    for code, problems in found.items():
        rule = job.catalog[code].rule
        if code not in job.settings.selected or code in job.settings.unfixable or rule.fix_applicability is None:
            continue
        offered = sum(1 for problem in problems if problem.fixable and (unsafe or _safe(problem, rule, job)))
        if offered:
            counts[code] = (offered, len(problems))
    return counts


def _safe(problem: Problem, rule, job: _Fixing) -> bool:
    """Whether ``check`` offers the finding's fix as safe (its own, or a selected safe fix that repairs it)."""
    if rule.fix_applicability is Applicability.SAFE:
        return True
    by = problem.data.get("repaired_by")
    return by in job.settings.selected and job.catalog[by].rule.fix_applicability is Applicability.SAFE


def _fixed_counts(before: dict[str, tuple[int, int]], job: _Fixing) -> tuple[tuple[str, str, int], ...]:
    """``(code, rule name, findings fixed)``, counted as ``check`` counts them: the original's fixable
    findings that are gone from the fixed file. A finding that a fix created and another fixed was
    never in the original, and is not counted."""
    after = job.current().found
    counted = []
    for code, (fixable, total) in sorted(before.items()):
        gone = min(fixable, max(0, total - len(after.get(code, ()))))
        if gone:
            counted.append((code, job.catalog[code].rule.name, gone))
    return tuple(counted)


def _round(job: _Fixing, code: str, problems: list[Problem], explain: bool) -> AppliedFix | None:
    """The fix of ``code`` applied and verified, ``job.state`` the file it wrote; None when the fix left
    the bytes as they were (then each finding it was given must be one another rule's fix repairs)."""
    before = job.current()
    version = job.encode(code, _fixed_model(job, code, before.model, problems))
    if version.same(before.version):
        _verify_repaired(job, code, before.found)
        return None
    # What the verification needs of the model from before the fix: its content, the large arrays
    # as digests when a store holds the bytes (all of it, to describe the changes, with ``explain``).
    safe = job.catalog[code].rule.fix_applicability is Applicability.SAFE
    content = _Content(before.model, digests=job.store is not None) if safe else None
    if job.store is not None and job.diagnostics_before is None:
        job.diagnostics_before = tuple(diagnostics_of(before.found, before.model, job.file, job.settings))
    old = before.model if explain else None
    found, size_before = before.found, before.version.size
    del before
    job.state = None  # the model from before the fix goes here, before the new one is read and decoded
    data = job.written(version)
    new_model = job.decode(data)
    del data
    # The two models (and their pixel arrays) are not both held while the new one is checked.
    difference = content.difference(new_model) if content is not None and new_model.complete else None
    changes, omitted = describe(old, new_model) if old is not None else ([], 0)
    del old, content
    after = _State(version, new_model, job.check(new_model))
    _verify(job, code, found, after, difference)
    job.state = after
    return _applied(job, code, [*problems, *_carried(code, found, after.found, job.settings)], size_before,
                    version.size, (tuple(changes), omitted))


def _fixed_model(job: _Fixing, code: str, model: Model, problems: list[Problem]) -> Model:
    """The model the fix of ``code`` returns; a fix that raises or returns anything else is an avalint bug."""
    repair = job.catalog[code].fix_function
    assert repair is not None  # _fixable keeps only the rules that have a fix
    try:
        # A fresh context: the analyses of the check are not kept through the round.
        fixed = repair(model, problems, Context(model, job.settings.options))
    except Exception as error:  # noqa: BLE001 - a fix that raises is an avalint bug: exit status 2
        raise InternalError(f"{job.fix_name(code)} failed: {type(error).__name__}: {error}") from error
    if not isinstance(fixed, Model) or fixed is model:
        raise InternalError(f"{job.fix_name(code)} did not return a new Model")
    return fixed


def _applied(
    job: _Fixing, code: str, problems: list[Problem], size_before: int, size_after: int,
    changes: tuple[tuple[Change, ...], int],
) -> AppliedFix:
    """What the round of ``code`` repaired: its findings and those it repaired for other rules."""
    rule = job.catalog[code].rule
    assert rule.fix_applicability is not None  # only a rule with a fix has fix() (tests/test_registry.py)
    return AppliedFix(
        code=code,
        rule=rule.name,
        applicability=rule.fix_applicability,
        count=len(problems),
        description=rule.fix_summary or rule.summary,
        size_before=size_before,
        size_after=size_after,
        findings=tuple((problem.pointer, problem.message) for problem in problems),
        changes=changes[0],
        changes_omitted=changes[1],
    )


def _unsafe_held_back(job: _Fixing) -> int:
    """How many findings left an unsafe fix would repair (0 when unsafe fixes ran)."""
    if job.unsafe:
        return 0
    return sum(
        len(problems)
        for code, problems in _fixable(job.current().found, job.settings, job.catalog, True).items()
        if job.catalog[code].rule.fix_applicability is Applicability.UNSAFE
    )


def _result(job: _Fixing, original: _Version, **fields: Any) -> FixResult:
    """The outcome: the current bytes (or what the store holds) and the diagnostics of the selected rules
    in them."""
    state = job.current()
    remaining = tuple(diagnostics_of(state.found, state.model, job.file, job.settings))
    if state.version.data is not None and original.data is not None:
        return FixResult(file=job.file, original=original.data, data=state.version.data, remaining=remaining,
                         **fields)
    changed = not state.version.same(original)
    stored = Stored(original.size, state.version.size, changed,
                    job.diagnostics_before if changed and job.diagnostics_before is not None else remaining)
    return FixResult(file=job.file, original=b"", data=b"", remaining=remaining, stored=stored, **fields)


def _carried(code: str, found, new_found, settings: Settings) -> list[Problem]:
    """The selected findings of other rules that the fix of ``code`` repaired with its own
    (``data["repaired_by"]``): counted as fixed by it, as ``check`` counts them."""
    left = {(other, problem.pointer) for other, problems in new_found.items() for problem in problems}
    return [
        problem
        for other, problems in found.items()
        if other in settings.selected and other != code
        for problem in problems
        if problem.data.get("repaired_by") == code and (other, problem.pointer) not in left
    ]


def _check(model: Model, settings: Settings, catalog) -> dict[str, list[Problem]]:
    """The problems of the selected rules (fixed and reported), and those watched: every error
    rule (no fix may add an error) and every rule with a fix (a finding may be handed over to it)."""
    watched = settings.selected | {
        code for code, entry in catalog.items() if _is_error(code, settings, catalog) or entry.has_fix
    }
    # The context, and with it the analyses of this check (edge tables and the like, about the
    # size of the model), goes once the rules have run: it does not live through the round.
    return run_rules(Context(model, settings.options), watched)


def _fixable(found, settings: Settings, catalog, unsafe: bool, ran=frozenset()) -> dict[str, list[Problem]]:
    """The fixable problems of the selected rules whose fix applicability is allowed.

    A rule that already ran on these bytes without changing them is not given
    again the findings it handed over to another rule (``_handed_over``): its
    fix has done its part.
    """
    out: dict[str, list[Problem]] = {}
    for code, problems in found.items():
        entry = catalog[code]
        if code not in settings.selected or code in settings.unfixable:
            continue
        if entry.rule.fix_applicability is None or not entry.has_fix:
            continue
        if entry.rule.fix_applicability is Applicability.UNSAFE and not unsafe:
            continue
        fixable = [problem for problem in problems if problem.fixable]
        if code in ran:
            handed = _handed_over(code, found, catalog)
            fixable = [problem for problem in fixable if problem.pointer not in handed]
        if fixable:
            out[code] = fixable
    return out


def _handed_over(code: str, found, catalog) -> set[str]:
    """Pointers where another rule has a fixable finding: a fix may leave its finding there for it.

    AVA206 welds a vertex and leaves it in the list, unused, for AVA205 to remove
    (each rule's fix does one thing); the vertex is then a finding of both.
    """
    return {
        problem.pointer
        for other, problems in found.items()
        if other != code and catalog[other].rule.fix_applicability is not None and catalog[other].has_fix
        for problem in problems
        if problem.fixable
    }


def _next_rule(fixable: dict[str, list[Problem]], catalog: dict[str, RuleEntry]) -> str:
    """Fixes that keep every index first (their findings still point where the file does), in code
    order; then the fixes that renumber or drop patches, vertices or bone indices, which move the
    pointers of other findings, in the order of their ``Rule.renumbering``: a weld (AVA206) can make
    patches duplicates and leaves vertices unused, dropping patches (AVA201, AVA204) leaves vertices
    unused, and AVA205 removes the unused ones last, in one round."""

    def order(code: str) -> tuple[int, str]:
        renumbering = catalog[code].rule.renumbering
        return (0 if renumbering is None else renumbering, code)

    return min(fixable, key=order)


def _is_error(code: str, settings: Settings, catalog) -> bool:
    """An error by the catalog or by the configuration: demoting a code does not hide what a fix broke."""
    return Severity.ERROR in (catalog[code].rule.severity, settings.severity.get(code))


def _errors(found, settings: Settings, catalog) -> list[tuple[str, str, str]]:
    return [
        (code, problem.pointer, problem.message)
        for code, problems in found.items()
        if _is_error(code, settings, catalog)
        for problem in problems
    ]


def _verify_repaired(job: _Fixing, code: str, found: dict[str, list[Problem]]) -> None:
    """After the fix of ``code``, each of its fixable findings is gone or handed over to another rule."""
    left = [problem for problem in found.get(code, []) if problem.fixable]
    handed = _handed_over(code, found, job.catalog)
    still = [problem for problem in left if problem.pointer not in handed]
    if still:
        raise VerificationError(code, f"{job.fix_name(code)} did not repair {still[0].pointer}: {still[0].message}")


def _verify(
    job: _Fixing, code: str, found: dict[str, list[Problem]], after: _State, difference: str | None
) -> None:
    """SPEC §7: the output is what the fix meant to write, or nothing is written.

    ``found`` is what the rules found before the fix; ``difference`` is ``content_difference`` of
    the model before the fix and after it (None when the content is the same, or the fix is not
    a safe one)."""
    name = job.fix_name(code)
    if not after.model.complete:
        failure = after.model.decode_failures[0]
        raise VerificationError(code, f"{name} wrote bytes that do not decode: {failure.code} {failure.message}")
    _verify_repaired(job, code, after.found)
    # Errors are compared by count per code: a fix that drops a record or a
    # repeated index moves the pointers of the findings after it.
    settings, catalog = job.settings, job.catalog
    errors_before = Counter(error[0] for error in _errors(found, settings, catalog))
    errors_after = _errors(after.found, settings, catalog)
    grown = Counter(error[0] for error in errors_after) - errors_before
    if grown:
        new_code = next(iter(grown))
        example = next(error for error in errors_after if error[0] == new_code)
        raise VerificationError(code, f"{name} introduced {new_code} at {example[1]}: {example[2]}")
    if catalog[code].rule.fix_applicability is Applicability.SAFE:
        difference = difference or _unsafe_vanished(code, found, after.found, catalog)
        if difference is not None:
            raise VerificationError(code, f"{name} is safe but changed the content: {difference}")


def _unsafe_vanished(code: str, found, new_found, catalog) -> str | None:
    """A finding that only an unsafe fix repairs, or none, gone after a safe round (SPEC §2).

    Counted per code (a safe fix may drop a repeated bone index and so move
    pointers); a finding whose rule says the safe fix of ``code`` repairs it
    (``data["repaired_by"]``, AVA303 on a texture AVA301 re-packs whole) may go.
    """
    before = Counter(
        other
        for other, problems in found.items()
        for problem in problems
        if (catalog[other].rule.fix_applicability is not Applicability.SAFE or not problem.fixable)
        and problem.data.get("repaired_by") != code
    )
    after = Counter({other: len(problems) for other, problems in new_found.items()})
    vanished = before - after
    if not vanished:
        return None
    other = next(iter(vanished))
    example = next(p for p in found[other] if p.data.get("repaired_by") != code)
    return f"{other} at {example.pointer} is gone, but no safe fix repairs it: {example.message}"


def _refusal(model: Model) -> str:
    failures = model.decode_failures
    first = failures[0]
    where = "" if first.offset is None else f" at 0x{first.offset:x}"
    return (
        f"not fixed: the file does not decode fully ({first.code}{where}: {first.message}); "
        "avalint repairs only files it can read to the end, so it left this one untouched; "
        "`avalint fix --salvage` rebuilds it from what survives"
    )


# -- content -------------------------------------------------------------------


def _texture_difference(index: int, a, b) -> str | None:
    pointer = f"/patches/{index}/texture"
    if (a.width, a.height) != (b.width, b.height):
        return f"{pointer} is {a.width} x {a.height}, then {b.width} x {b.height}"
    if a.stored and b.stored and a.chunk == b.chunk:
        return None
    for texture, when in ((a, "before"), (b, "after")):
        losses = repack_losses(texture)
        if losses:
            # Its pixels are not all the chunk says (made up, dropped or clipped): the bytes are the content.
            held = ", ".join(sorted(losses))
            return f"{pointer}: the chunk changed, and {when} the fix its pixels were not all it held ({held})"
    if a.has_pixels and b.has_pixels:
        if not np.array_equal(a.pixels, b.pixels):
            changed = int(np.count_nonzero((a.pixels != b.pixels).any(axis=2)))
            return f"{pointer}: {changed} pixels differ"
        return None
    return None if a.chunk == b.chunk else f"{pointer}: the undecodable chunk changed"


def content_difference(a: Model, b: Model) -> str | None:
    """What differs in the content a safe fix keeps (SPEC §2), or None.

    Content is the header fields, the vertices, each patch's corners, controls
    and attributes, every texture's pixels (a stored chunk's bytes when its
    pixels are not all it holds: it cannot be decoded, or is truncated, has
    slack or an overrun no reading repairs), the bones' names, parents, transforms and vertex sets, and
    any trailing data. Packing, bone flags, the end id and the order and
    repetition of a bone's vertices are not content.
    """
    return _Content(a).difference(b)


_HEADER_FIELDS = ("magic", "header_id", "version", "reserved", "trailing")
_PATCH_PARTS = ("corners", "controls", "attributes")


@dataclass(frozen=True)
class _Digest:
    """An array known by its shape, dtype and the SHA-256 of its bytes (in C order)."""

    shape: tuple[int, ...]
    dtype: np.dtype
    value: bytes

    @classmethod
    def of(cls, array: np.ndarray) -> _Digest:
        raw = np.ascontiguousarray(array).reshape(-1).view(np.uint8)
        return cls(array.shape, array.dtype, hashlib.sha256(raw.data).digest())

    def matches(self, array: np.ndarray) -> bool:
        """Bit for bit the array digested, as ``same_bits`` compares two arrays."""
        return (self.shape, self.dtype) == (array.shape, array.dtype) and self == _Digest.of(array)


def _same(kept: np.ndarray | _Digest, array: np.ndarray) -> bool:
    return kept.matches(array) if isinstance(kept, _Digest) else same_bits(kept, array)


class _Content:
    """The content of a model (``content_difference``), to compare with a model after a fix.

    With ``digests``, the vertices and the patches' corners, controls and attributes are kept as
    digests, not arrays: the model itself need not be held while the model after the fix is decoded
    and checked. The textures (their chunks; pixels are decoded only while compared) and the bones
    are kept as they are.
    """

    def __init__(self, model: Model, *, digests: bool = False) -> None:
        keep = _Digest.of if digests else np.asarray
        self.fields = {name: getattr(model, name) for name in _HEADER_FIELDS}
        self.vertex_count, self.vertices = len(model.vertices), keep(model.vertices)
        patches = model.patches
        self.patch_count = len(patches)
        self.parts = {part: keep(getattr(patches, part)) for part in _PATCH_PARTS}
        self.textures = dict(patches.textures)
        self.bones = list(model.bones)

    def difference(self, b: Model) -> str | None:
        """What differs from the content of ``b``, or None (``content_difference``)."""
        for name in _HEADER_FIELDS:
            if self.fields[name] != getattr(b, name):
                return f"the {name.replace('_', ' ')} changed"
        if not _same(self.vertices, b.vertices):
            return f"the vertices changed ({self.vertex_count} -> {len(b.vertices)} vertices)"
        pb = b.patches
        if self.patch_count != len(pb):
            return f"the patch count changed ({self.patch_count} -> {len(pb)})"
        for part in _PATCH_PARTS:
            if not _same(self.parts[part], getattr(pb, part)):
                return f"the patches' {part} changed"
        return self._textures_difference(pb.textures) or self._bones_difference(b.bones)

    def _textures_difference(self, textures: dict[int, Texture]) -> str | None:
        if self.textures.keys() != textures.keys():
            return "the set of textured patches changed"
        for index in sorted(self.textures):
            before, after = self.textures[index], textures[index]
            difference = _texture_difference(index, before, after)
            # One texture's pixels at a time: compared, they are decoded again only if asked for.
            before.release_pixels()
            after.release_pixels()
            if difference is not None:
                return difference
        return None

    def _bones_difference(self, bones: list[Bone]) -> str | None:
        if len(self.bones) != len(bones):
            return f"the bone count changed ({len(self.bones)} -> {len(bones)})"
        first = _first_differing_bone(self.bones, bones)
        if first is None:
            return None
        for index in range(first, len(bones)):
            difference = _bone_difference(index, self.bones[index], bones[index])
            if difference is not None:
                return difference
        return None


def _bone_difference(index: int, x: Bone, y: Bone) -> str | None:
    if x.name != y.name or x.parent != y.parent:
        return f"/bones/{index}: name or parent changed"
    for part in ("translate", "rotate", "roll"):
        if not same_bits(getattr(x, part), getattr(y, part)):
            return f"/bones/{index}/{part} changed"
    if not np.array_equal(np.unique(x.vertices), np.unique(y.vertices)):
        return f"/bones/{index}/vertices: the set of vertices changed"
    return None


def _first_differing_bone(a: list[Bone], b: list[Bone]) -> int | None:
    """The first bone (of as many in ``a`` as in ``b``) that may have changed, or None when none did:
    worked out over all bones at once (100 000 bones compared one by one take seconds), so that
    ``_bone_difference`` need only be asked from there. 0 for transforms that are not float32 (3,)."""
    if not a:
        return None
    ta, tb = _bone_bits(a), _bone_bits(b)
    if ta is None or tb is None:
        return 0
    found = [index for index, (x, y) in enumerate(zip(a, b, strict=True)) if x.name != y.name or x.parent != y.parent]
    rows = np.flatnonzero((ta != tb).any(axis=1))
    lists = _first_changed_list(a, b)  # a bone whose list is the same has the same set
    found += [int(rows[0])] if len(rows) else []
    found += [] if lists is None else [lists]
    return min(found) if found else None


def _bone_bits(bones: list[Bone]) -> np.ndarray | None:
    """The bits of each bone's translate, rotate and roll, one row of 9 a bone; None unless all are float32 (3,)."""
    parts = [part for bone in bones for part in (bone.translate, bone.rotate, bone.roll)]
    if any(not isinstance(part, np.ndarray) or part.dtype != np.float32 or part.shape != (3,) for part in parts):
        return None
    return np.array(parts).reshape(len(bones), 9).view(np.uint32)


def _first_changed_list(a: list[Bone], b: list[Bone]) -> int | None:
    """The first bone whose list of vertices is not the same in ``a`` and ``b``, or None."""
    counts_a = np.array([len(bone.vertices) for bone in a], np.int64)
    counts_b = np.array([len(bone.vertices) for bone in b], np.int64)
    unequal = np.flatnonzero(counts_a != counts_b)
    before = int(unequal[0]) if len(unequal) else len(a)  # the bones before it have as many vertices in both
    ends = np.cumsum(counts_a[:before])
    size = int(ends[-1]) if before else 0
    flat_a = np.concatenate([bone.vertices for bone in a])[:size]
    flat_b = np.concatenate([bone.vertices for bone in b])[:size]
    differ = np.flatnonzero(flat_a != flat_b)
    if len(differ):
        return int(np.searchsorted(ends, differ[0], side="right"))
    return before if before < len(a) else None


# -- describing what changed (--diff) -----------------------------------------

CHANGES_PER_SECTION = 12


def _ints(values, limit: int = 16) -> str:
    values = [int(v) for v in values]
    shown = ", ".join(str(v) for v in values[:limit])
    return f"[{shown}{', …' if len(values) > limit else ''}] ({len(values)})" if len(values) > limit else f"[{shown}]"


class _Collector:
    """Changes in sections, at most ``CHANGES_PER_SECTION`` each; the rest are counted."""

    def __init__(self) -> None:
        self.changes: list[Change] = []
        self.omitted = 0
        self._in_section = 0

    def section(self) -> None:
        self._in_section = 0

    def add(self, pointer: str, old: str, new: str) -> None:
        if self._in_section < CHANGES_PER_SECTION:
            self.changes.append(Change(pointer, old, new))
        else:
            self.omitted += 1
        self._in_section += 1


def _differing_rows(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Indices of the first axis where a and b differ bit for bit (same shapes)."""
    if len(a) == 0:
        return np.zeros(0, np.int64)
    flat_a = np.ascontiguousarray(a).reshape(len(a), -1).view(np.uint32)
    flat_b = np.ascontiguousarray(b).reshape(len(b), -1).view(np.uint32)
    return np.flatnonzero((flat_a != flat_b).any(axis=1))


def _texture_text(texture) -> str:
    if texture is None:
        return "no texture"
    return f"{texture.width} x {texture.height}, {plural(len(texture.chunk), 'byte')} of RLE data"


def _describe_texture(out: _Collector, index: int, a, b) -> None:
    pointer = f"/patches/{index}/texture"
    if a is None or b is None or (a.width, a.height) != (b.width, b.height):
        out.add(pointer, _texture_text(a), _texture_text(b))
        return
    if a.chunk == b.chunk:
        return
    if a.has_pixels and b.has_pixels:
        changed = int(np.count_nonzero((a.pixels != b.pixels).any(axis=2)))
        # AVA303: decoded as zeros before the fix too (but a stream-exact texture is read as one stream).
        padded = a.scan is not None and a.scan.missing and not a.scan.stream_exact
        unchanged = "the other pixels unchanged" if padded else "pixels unchanged"
        pixels = unchanged if changed == 0 else f"{plural(changed, 'pixel')} changed"
    else:
        pixels = "pixels not decoded"
    out.add(
        pointer,
        _texture_text(a),
        ", ".join([plural(len(b.chunk), "byte"), "canonical packing (R14)", *_repairs(a), pixels]),
    )


def _repairs(texture) -> list[str]:
    """What re-packing did to the stored data besides the pixels it decodes to (AVA301, AVA303, AVA304)."""
    scan = texture.scan
    if scan is None:
        return []
    done = []
    if scan.missing and not scan.stream_exact:  # a stream-exact texture is re-packed from its stream: no gap
        done.append(f"{plural(scan.missing, 'missing pixel byte')} padded with zeros")
    if len(scan.overruns) and not scan.stream_exact:
        done.append(f"{plural(len(scan.overruns), 'overrunning packet')} clipped at the row end")
    if scan.slack:
        done.append(f"{plural(scan.slack, 'byte')} of slack dropped")
    return done


def describe(a: Model, b: Model) -> tuple[list[Change], int]:
    """The fields that differ from ``a`` to ``b`` (both decoded), and how many more were left out."""
    out = _Collector()
    for section in (_describe_header, _describe_vertices, _describe_patches, _describe_bones, _describe_end):
        out.section()
        section(out, a, b)
    return out.changes, out.omitted


def _describe_header(out: _Collector, a: Model, b: Model) -> None:
    for name, pointer in (("magic", "/header/magic"), ("header_id", "/header/id"), ("reserved", "/reserved")):
        if getattr(a, name) != getattr(b, name):
            out.add(pointer, getattr(a, name).hex(), getattr(b, name).hex())
    if a.version != b.version:
        out.add("/header/version", str(a.version), str(b.version))


def _describe_vertices(out: _Collector, a: Model, b: Model) -> None:
    if len(a.vertices) != len(b.vertices):
        out.add(
            "/vertices", plural(len(a.vertices), "vertex", "vertices"), plural(len(b.vertices), "vertex", "vertices")
        )
        return
    for i in _differing_rows(a.vertices, b.vertices).tolist():
        out.add(f"/vertices/{i}", format_point(a.vertices[i]), format_point(b.vertices[i]))


def _describe_patches(out: _Collector, a: Model, b: Model) -> None:
    """The corners, controls, attributes and textures, a section each (the patch count alone when it changed)."""
    pa, pb = a.patches, b.patches
    if len(pa) != len(pb):
        out.add("/patches", plural(len(pa), "patch", "patches"), plural(len(pb), "patch", "patches"))
        return
    for i in _differing_rows(pa.corners, pb.corners).tolist():
        out.add(f"/patches/{i}/corners", _ints(pa.corners[i]), _ints(pb.corners[i]))
    out.section()
    for i in _differing_rows(pa.controls, pb.controls).tolist():
        for k in _differing_rows(pa.controls[i], pb.controls[i]).tolist():
            out.add(
                f"/patches/{i}/controls/{L.CONTROL_NAMES[k]}",
                format_point(pa.controls[i, k]),
                format_point(pb.controls[i, k]),
            )
    out.section()
    for i in _differing_rows(pa.attributes, pb.attributes).tolist():
        for k in _differing_rows(pa.attributes[i][:, None], pb.attributes[i][:, None]).tolist():
            out.add(
                f"/patches/{i}/attributes/{L.ATTRIBUTE_NAMES[k]}",
                format_number(pa.attributes[i, k]),
                format_number(pb.attributes[i, k]),
            )
    out.section()
    for i in sorted(pa.textures.keys() | pb.textures.keys()):
        _describe_texture(out, i, pa.textures.get(i), pb.textures.get(i))
        for texture in (pa.textures.get(i), pb.textures.get(i)):
            if texture is not None:
                texture.release_pixels()


def _describe_bones(out: _Collector, a: Model, b: Model) -> None:
    if len(a.bones) != len(b.bones):
        out.add("/bones", plural(len(a.bones), "bone"), plural(len(b.bones), "bone"))
        return
    for j, (x, y) in enumerate(zip(a.bones, b.bones, strict=False)):
        for flag, (old, new) in zip(
            ("progeny", "sibling"), zip(x.stored_flags or (), y.stored_flags or (), strict=False), strict=False
        ):
            if old != new:
                out.add(f"/bones/{j}/{flag}", str(old), str(new))
        if x.name != y.name:
            out.add(f"/bones/{j}/name", repr(x.name), repr(y.name))
        if x.parent != y.parent:
            out.add(f"/bones/{j}/parent", str(x.parent), str(y.parent))
        for part in ("translate", "rotate", "roll"):
            if not same_bits(getattr(x, part), getattr(y, part)):
                out.add(f"/bones/{j}/{part}", format_point(getattr(x, part)), format_point(getattr(y, part)))
        if not same_bits(x.vertices, y.vertices):
            out.add(f"/bones/{j}/vertices", _ints(x.vertices), _ints(y.vertices))


def _describe_end(out: _Collector, a: Model, b: Model) -> None:
    if a.effective_end_id != b.effective_end_id:
        out.add("/end_id", a.effective_end_id.hex(), b.effective_end_id.hex())
    if a.trailing != b.trailing:
        out.add("/trailing", plural(len(a.trailing), "byte"), plural(len(b.trailing), "byte"))
