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
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, overload

from avalint.analysis import registry
from avalint.analysis.engine import Contents, Settings, diagnostics_of, run_rules
from avalint.analysis.rule import Context, CrowdRow, Problem
from avalint.core.diagnostics import Applicability, Diagnostic, Severity, json_ready
from avalint.core.errors import InternalError, VerificationError
from avalint.format.decode import loads
from avalint.format.encode import sections
from avalint.format.model import Model
from avalint.repair.changes import Change, describe
from avalint.repair.content import Content
from avalint.repair.content import content_difference as content_difference  # re-exported: the safe fixes' measure
from avalint.repair.salvage_report import SalvageReport

if TYPE_CHECKING:
    from avalint.analysis.registry import RuleEntry

MAX_ROUNDS = 64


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
    findings: Sequence[tuple[str, str]] = ()
    """(pointer, message) of each finding repaired, as reported before the fix (a ``Repaired``)."""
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


class Repaired(Sequence[tuple[str, str]]):
    """The (pointer, message) of each finding a fix repaired: a crowd's rows are kept as rows and worded
    when read (a fix of a million of them does not hold a million messages), other problems' words kept
    as they are. Equal to any sequence of the same pairs, a tuple's among them."""

    __slots__ = ("_items",)

    def __init__(self, problems: Iterable[Problem]) -> None:
        self._items: tuple[CrowdRow | tuple[str, str], ...] = tuple(
            problem if isinstance(problem, CrowdRow) else (problem.pointer, problem.message) for problem in problems
        )

    def __len__(self) -> int:
        return len(self._items)

    @overload
    def __getitem__(self, index: int) -> tuple[str, str]: ...

    @overload
    def __getitem__(self, index: slice) -> tuple[tuple[str, str], ...]: ...

    def __getitem__(self, index: int | slice) -> tuple[str, str] | tuple[tuple[str, str], ...]:
        if isinstance(index, slice):
            return tuple(_said(item) for item in self._items[index])
        return _said(self._items[index])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Sequence) or isinstance(other, str):
            return NotImplemented
        return len(self) == len(other) and all(mine == theirs for mine, theirs in zip(self, other, strict=True))

    def __hash__(self) -> int:
        return hash(tuple(self))

    def __repr__(self) -> str:
        return f"Repaired({len(self)} findings)"


def _said(item: CrowdRow | tuple[str, str]) -> tuple[str, str]:
    return (item.pointer, item.message) if isinstance(item, CrowdRow) else item


@dataclass(frozen=True)
class FixResult:
    """The outcome of fixing one file.

    ``data`` is the fixed file (``original`` itself when nothing changed);
    ``applied`` the fixes in the order they ran; ``remaining`` the diagnostics
    of ``data``; ``unsafe_available`` how many findings an unsafe fix would
    repair that were left alone; ``refused`` says why the file was not fixed
    at all (it does not decode fully), or is None; ``salvage`` is the
    ``avalint.repair.salvage_report.SalvageReport`` of a file rebuilt by salvage (SPEC §9), or None.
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


@dataclass(frozen=True)
class FixRound:
    """One round of ``fix_bytes`` as its verification sees it: the fix of ``code`` ran, and the bytes it
    wrote were read back and decoded into ``model``."""

    code: str
    name: str  # "FILE: the fix of CODE (rule)", as the verification's messages name the fix
    before: dict[str, list[Problem]]  # what the rules found before the fix, by code
    model: Model  # decoded from the bytes the fix wrote
    after: dict[str, list[Problem]]  # what the rules found in ``model``, by code
    # ``content_difference`` of the models before and after the fix: None when the content is the
    # same, or the fix is not a safe one.
    difference: str | None
    settings: Settings
    catalog: dict[str, RuleEntry]


Verifier = Callable[[FixRound], None]
Decoded = Callable[[Model], None]  # sees each model ``fix_bytes`` decodes, as soon as it is decoded


class _Fixing:
    """One file being fixed: what stays the same over the rounds, and the current version of the file.

    ``state`` is the only reference to the current version, so that a round can let the
    model from before its fix go before it checks the new one (two models and their pixel
    arrays are never held while the rules run).
    """

    def __init__(
        self, settings: Settings, catalog: dict[str, RuleEntry], unsafe: bool, file: str, store: Store | None,
        verify: Verifier, decoded: Decoded | None = None,
    ) -> None:
        self.settings, self.catalog, self.unsafe, self.file = settings, catalog, unsafe, file
        self.store, self.verify, self.decoded = store, verify, decoded
        self.state: _State | None = None
        self.diagnostics_before: tuple[Diagnostic, ...] | None = None  # with a store: of the original

    def decode(self, data: bytes) -> Model:
        model = loads(data, max_texture_pixels=self.settings.options.max_texture_pixels)
        if self.decoded is not None:
            self.decoded(model)
        return model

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
    verify: Verifier | None = None,
    decoded: Decoded | None = None,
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

    ``verify`` judges each round whose fix changed the bytes, raising
    ``VerificationError`` to stop there (nothing is then written); None is
    ``verify_round``, SPEC §7. A caller that must see what a failed
    verification leaves behind passes one that fails.

    ``decoded`` is called with each model decoded (the original's, then each
    round's) as soon as it is, while the bytes it was read from are still held:
    one that watches a fix's memory sees what else is alive at its peak. It
    must not keep the model.
    """
    job = _Fixing(settings or Settings.default(), registry.rules(), unsafe, file, store, verify or verify_round,
                  decoded)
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
        _verify_repaired(job.fix_name(code), code, before.found, job.catalog)
        return None
    # What the verification needs of the model from before the fix: its content, the large arrays
    # as digests when a store holds the bytes (all of it, to describe the changes, with ``explain``).
    safe = job.catalog[code].rule.fix_applicability is Applicability.SAFE
    content = Content(before.model, digests=job.store is not None) if safe else None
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
    job.verify(FixRound(code, job.fix_name(code), found, new_model, after.found, difference, job.settings,
                        job.catalog))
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
        findings=Repaired(problems),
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


def _verify_repaired(name: str, code: str, found: dict[str, list[Problem]], catalog) -> None:
    """After the fix of ``code`` (``name``), each of its fixable findings is gone or handed over to another rule."""
    left = [problem for problem in found.get(code, []) if problem.fixable]
    handed = _handed_over(code, found, catalog)
    still = [problem for problem in left if problem.pointer not in handed]
    if still:
        raise VerificationError(code, f"{name} did not repair {still[0].pointer}: {still[0].message}")


def verify_round(done: FixRound) -> None:
    """SPEC §7: the output is what the fix meant to write, or ``VerificationError`` (nothing is written).

    The fix's findings are gone or handed over, the bytes decode, no error
    appeared that was not there before (counted per code), and a safe fix left
    the content as it was."""
    code, name, found = done.code, done.name, done.before
    if not done.model.complete:
        failure = done.model.decode_failures[0]
        raise VerificationError(code, f"{name} wrote bytes that do not decode: {failure.code} {failure.message}")
    _verify_repaired(name, code, done.after, done.catalog)
    # Errors are compared by count per code: a fix that drops a record or a
    # repeated index moves the pointers of the findings after it.
    settings, catalog = done.settings, done.catalog
    errors_before = Counter(error[0] for error in _errors(found, settings, catalog))
    errors_after = _errors(done.after, settings, catalog)
    grown = Counter(error[0] for error in errors_after) - errors_before
    if grown:
        new_code = next(iter(grown))
        example = next(error for error in errors_after if error[0] == new_code)
        raise VerificationError(code, f"{name} introduced {new_code} at {example[1]}: {example[2]}")
    if catalog[code].rule.fix_applicability is Applicability.SAFE:
        difference = done.difference or _unsafe_vanished(code, found, done.after, catalog)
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
