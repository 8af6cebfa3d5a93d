"""Configuration + model -> diagnostics (the engine stamps, rules report)."""

from __future__ import annotations

import heapq
import os
from collections import Counter
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from itertools import chain, islice
from typing import TYPE_CHECKING

from avalint.analysis.rule import Context, Crowd, CrowdRow, Options, Problem, each_problem
from avalint.core.diagnostics import NO_DATA, Applicability, Diagnostic, Fix, Keep, Severity, Tally, merge_tallies
from avalint.core.errors import InternalError
from avalint.format.model import Model

if TYPE_CHECKING:
    from avalint.analysis.registry import RuleEntry

__all__ = ["Contents", "Findings", "Keep", "Settings", "capped", "check_bytes", "check_file", "check_model",
           "diagnostics_of", "merge_tallies", "plain_data", "run_rules", "unreadable"]


@dataclass(frozen=True)
class Settings:
    """What applies to one file: the rules selected, severity overrides, options."""

    selected: frozenset[str]
    severity: dict[str, Severity] = field(default_factory=dict)
    options: Options = field(default_factory=Options)
    unfixable: frozenset[str] = frozenset()  # codes whose fixes `fixable`/`unfixable` turn off
    keep: Keep | None = None  # findings held in full (the rest counted), None: all

    @classmethod
    def default(cls) -> Settings:
        # Imported here for start-up time: only this path needs it.
        from avalint.analysis.registry import rules

        return cls(frozenset(code for code, entry in rules().items() if entry.rule.default_enabled))


class Findings(list):
    """A file's diagnostics as a list, sorted, and ``omitted``: the findings counted but not held."""

    omitted: tuple[Tally, ...] = ()


class _Stamp:
    """What the engine stamps on every finding of one rule in one file, worked out once."""

    __slots__ = ("code", "complete", "default_fix", "file", "fixing", "model", "name", "settings", "severity")

    def __init__(self, entry, model: Model | None, file: str, settings: Settings) -> None:
        rule = entry.rule
        self.code, self.name, self.file, self.model, self.settings = rule.code, rule.name, file, model, settings
        self.severity = settings.severity.get(rule.code, rule.severity)
        self.complete = model is None or model.complete
        # `fix` refuses a file that does not decode fully (SPEC §7): offer nothing there.
        self.fixing = rule.fix_applicability is not None and rule.code not in settings.unfixable and self.complete
        self.default_fix = (
            Fix(rule.fix_applicability, rule.fix_summary or rule.summary)
            if self.fixing and rule.fix_applicability is not None else None
        )

    def where(self, problem: Problem) -> tuple[int | None, int | None]:
        # Imported here for start-up time: only this path needs it.
        from avalint.format.pointer import locate

        if problem.offset is None and self.model is not None:
            return locate(self.model, problem.pointer)
        return problem.offset, problem.length

    def sort_key(self, problem: Problem) -> tuple:
        """``Diagnostic.sort_key`` within one file and code, from the problem."""
        offset = self.where(problem)[0]
        return (offset is None, offset or 0, problem.pointer)

    def fix(self, problem: Problem) -> Fix | None:
        if not (self.fixing and problem.fixable):
            return None
        if "repaired_by" not in problem.data:
            return self.default_fix
        return _repairing_fix(problem, self.settings) or self.default_fix

    def diagnostic(self, problem: Problem) -> Diagnostic:
        offset, length = self.where(problem)
        return Diagnostic(
            file=self.file,
            code=self.code,
            rule=self.name,
            severity=self.severity,
            message=problem.message,
            offset=offset,
            length=length,
            pointer=problem.pointer,
            fix=self.fix(problem),
            data=plain_data(problem.data) if problem.data else NO_DATA,
            key=problem.key,
        )

    def tally(self, kinds: Counter) -> list[Tally]:
        """The findings counted, by kind of fix (``kinds``: applicability or None -> count)."""
        return [
            Tally(self.file, self.code, self.name, self.severity, kind, count)
            for kind, count in sorted(kinds.items(), key=lambda item: "" if item[0] is None else item[0].value)
            if count
        ]


class _Rows:
    """A crowd's findings in one file: the ``Source`` their diagnostics read (``Diagnostic.of_row``).

    Only a crowd with offsets is held this way (``_in_order``); its rows carry no
    ``repaired_by``, so a row's fix is the rule's or none.
    """

    __slots__ = ("code", "crowd", "file", "offered", "rule", "severity")

    def __init__(self, stamp: _Stamp, crowd: Crowd) -> None:
        self.file, self.code, self.rule, self.severity = stamp.file, stamp.code, stamp.name, stamp.severity
        self.crowd = crowd
        self.offered = stamp.default_fix  # None where the file or the settings offer no fix

    def offset_of(self, row: int) -> int | None:
        return self.crowd.offset(row)

    def length_of(self, row: int) -> int | None:
        return self.crowd.length

    def fix_of(self, row: int) -> Fix | None:
        return self.offered if self.offered is not None and self.crowd.is_fixable(row) else None

    def said(self, row: int) -> Problem:
        return self.crowd.problem(row)

    def members(self, rows: Iterable[int]) -> Iterator[Diagnostic]:
        return (Diagnostic.of_row(self, row) for row in rows)


def _in_order(crowds: list[Crowd]) -> bool:
    """The crowds' rows, one after another, are in report order (each has offsets, and each starts
    after the last ends), so they are held as rows; otherwise they are made single findings."""
    ends = []
    for crowd in crowds:
        if crowd.offsets is None:
            return False
        if crowd.size:
            ends.append((int(crowd.offsets[0]), int(crowd.offsets[-1])))
    return all(ends[i][1] < ends[i + 1][0] for i in range(len(ends) - 1))


def _crowd_kinds(crowds: list[Crowd], stamp: _Stamp, kinds: Counter) -> None:
    """Counts the crowds' rows in ``kinds`` by the kind of fix each gets, as ``_counting`` counts problems."""
    offered = _kind(stamp.default_fix)
    for crowd in crowds:
        fixable = crowd.fixable_count() if offered is not None else 0
        kinds[offered] += fixable
        kinds[None] += crowd.size - fixable


def _diagnostic(entry, problem: Problem, model: Model | None, file: str, settings: Settings) -> Diagnostic:
    return _Stamp(entry, model, file, settings).diagnostic(problem)


def plain_data(data: dict) -> dict:
    """The JSON-ready part of a problem's data: numbers, text, booleans and lists of them."""
    if all(type(key) is str and _plain(value) for key, value in data.items()):
        return data  # the common case: nothing to leave out (the problem is not kept)
    kept = {}
    for key, value in data.items():
        if _plain(value):
            kept[str(key)] = value
        elif isinstance(value, (list, tuple)) and all(_plain(item) for item in value):
            kept[str(key)] = list(value)
    return kept


def _plain(value) -> bool:
    return value is None or type(value) in (bool, int, float, str)


def _repairing_fix(problem: Problem, settings: Settings) -> Fix | None:
    """The safe fix of the selected rule that repairs this finding too (``data["repaired_by"]``), if any.

    ``fix`` runs that rule first and the finding goes with it, so ``check`` counts
    it as ``fix`` does: among the safe fixes, not as an unsafe one held back.
    """
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    code = problem.data.get("repaired_by")
    if code not in settings.selected:
        return None
    rule = rules()[code].rule
    if rule.fix_applicability is not Applicability.SAFE:
        return None
    return Fix(
        Applicability.SAFE, f"repaired by the safe fix of {code} ({rule.name}): {rule.fix_summary or rule.summary}"
    )


def run_rules(ctx: Context, selected, most: int | None = None) -> dict[str, list[Problem]]:
    """Each selected rule's problems, by code; a rule that raises is an avalint bug. ``most``: stop once
    more than ``most`` problems were found in all (then ``most + 1`` are returned; salvage compares
    readings of a file by their number of findings, and need not count past a bound)."""
    found: dict[str, list[Problem]] = {}
    left = None if most is None else most + 1
    for code, problems in _found(ctx, selected):
        if left == 0:
            break
        taken = list(problems if left is None else islice(problems, left))
        found[code] = taken
        left = None if left is None else left - len(taken)
    return found


def _found(ctx: Context, selected, crowds: bool = False) -> Iterable[tuple[str, Iterable]]:
    """``(code, its problems as the rule yields them)`` of each selected rule that runs on the model;
    with ``crowds``, a rule's ``Crowd`` comes as it is, otherwise as its rows' problems.

    Running out of memory inside a rule (``--max-memory``) is the file's ``memory`` status, as while
    decoding: the ``MemoryError`` goes on as it is. Any other error of a rule is an avalint bug.
    """
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    with ctx.rules_running():
        recorded = ctx.anomaly_codes
        for code, entry in _runnable(rules(), frozenset(selected), ctx.model.stopped):
            if entry.rule.from_anomalies and code not in recorded:
                continue  # nothing of its code recorded: nothing to report (most files, most such rules)
            problems = _guarded(code, entry, ctx)
            first = next(problems, None)
            if first is not None:
                found = _chain(first, problems)
                yield code, found if crowds else each_problem(found)


def _chain(first, rest: Iterable) -> Iterable:
    yield first
    yield from rest


def _guarded(code: str, entry, ctx: Context):
    """The rule's problems; what it raises, as ``_found`` says."""
    try:
        yield from entry.module.check(ctx)
    except MemoryError:
        raise
    except Exception as error:  # noqa: BLE001 - turned into exit status 2, never a finding
        raise InternalError(f"rule {code} ({entry.rule.name}) failed: {type(error).__name__}: {error}") from error


# The rules to run, by (catalog, selection, decoding stopped): worked out once, not per file and rule.
# Each value holds its catalog, so the id in its key names no other one while it is kept.
_PLANS: dict[tuple[int, frozenset[str], bool], tuple[dict[str, RuleEntry], tuple[tuple[str, RuleEntry], ...]]] = {}
_PLANS_KEPT = 64


def _runnable(
    catalog: dict[str, RuleEntry], selected: frozenset[str], stopped: bool
) -> tuple[tuple[str, RuleEntry], ...]:
    """``(code, entry)`` of the rules that run on a model: selected, not AVA100's kind, and not needing
    the whole file when decoding stopped early; in code order."""
    key = (id(catalog), selected, stopped)
    held = _PLANS.get(key)
    if held is None or held[0] is not catalog:
        if len(_PLANS) >= _PLANS_KEPT:
            _PLANS.clear()
        plan = tuple(
            (code, entry) for code, entry in catalog.items()
            if code in selected and not entry.rule.reports_unreadable
            and not (stopped and entry.rule.needs_whole_file)
        )
        held = _PLANS[key] = (catalog, plan)
    return held[1]


def check_model(model: Model, settings: Settings | None = None, file: str = "-") -> Findings:
    """The diagnostics of a decoded model, sorted by offset; beyond ``settings.keep``, counted only."""
    settings = settings or Settings.default()
    ctx = Context(model, settings.options)
    if settings.keep is None or settings.keep.limit is None:
        # Each problem stamped as its rule yields it: the rules' problems are never all held beside the
        # diagnostics made of them.
        return diagnostics_of(_found(ctx, settings.selected, crowds=True), model, file, settings)
    return _kept(_found(ctx, settings.selected, crowds=True), model, file, settings, settings.keep)


def diagnostics_of(
    found: dict[str, list[Problem]] | Iterable[tuple[str, Iterable]], model: Model | None, file: str,
    settings: Settings,
) -> Findings:
    """The diagnostics of the problems ``found`` by the selected rules (by code, or ``(code, problems)``
    pairs as they come, where a ``Crowd`` may stand for many), sorted by offset."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    catalog = rules()
    runs = [
        _run(_Stamp(catalog[code], model, file, settings), items)
        for code, items in (found.items() if isinstance(found, dict) else found)
        if code in settings.selected
    ]
    # Each run is one rule's, in report order; runs differ in code, so offset and code order them.
    return Findings(heapq.merge(*runs, key=_order) if len(runs) > 1 else chain.from_iterable(runs))


def _order(d: Diagnostic) -> tuple:
    offset = d.offset
    return (offset is None, offset or 0, d.code)


def _run(stamp: _Stamp, items: Iterable) -> list[Diagnostic]:
    """One rule's diagnostics in a file, in report order. The rows of crowds in order are held as rows,
    and so are ``CrowdRow`` problems (a fixer's lists of them); other problems are single findings."""
    single: list[Diagnostic] = []
    crowds: list[Crowd] = []
    rows = _HeldRows(stamp)
    for item in items:
        if isinstance(item, Crowd):
            crowds.append(item)
        elif not rows.take(item):
            single.append(stamp.diagnostic(item))
    if crowds and not _in_order(crowds):
        for problem in each_problem(crowds):
            if not rows.take(problem):
                single.append(stamp.diagnostic(problem))
        crowds = []
    single.sort(key=Diagnostic.sort_key)
    held: list[Diagnostic] = []
    for crowd in crowds:
        held.extend(_Rows(stamp, crowd).members(range(crowd.size)))
    runs = [run for run in (single, held, rows.in_order()) if run]
    if len(runs) < 2:
        return runs[0] if runs else []
    # Single problems beside a crowd (AVA202's control points after its vertices): each key made once.
    return list(heapq.merge(*runs, key=Diagnostic.sort_key))


class _HeldRows:
    """``CrowdRow`` problems of crowds with offsets, held as rows of their crowd (``Diagnostic.of_row``)."""

    def __init__(self, stamp: _Stamp) -> None:
        self.stamp = stamp
        self.sources: dict[int, _Rows] = {}
        self.held: list[Diagnostic] = []
        self.ordered = True
        self.last = -1

    def take(self, problem: Problem) -> bool:
        """Holds ``problem`` if it is such a row (True), else leaves it (False)."""
        if not isinstance(problem, CrowdRow):
            return False
        crowd, row = problem.crowd, problem.row
        offsets = crowd.offsets
        if offsets is None:
            return False
        source = self.sources.get(id(crowd))
        if source is None:
            source = self.sources[id(crowd)] = _Rows(self.stamp, crowd)
        offset = int(offsets[row])
        self.ordered = self.ordered and offset > self.last
        self.last = offset
        self.held.append(Diagnostic.of_row(source, row))
        return True

    def in_order(self) -> list[Diagnostic]:
        if not self.ordered:
            self.held.sort(key=Diagnostic.sort_key)
        return self.held


def _kept(found, model: Model, file: str, settings: Settings, keep: Keep) -> Findings:
    """The first findings ``keep`` holds, built; the others counted as the rules yield them, so a
    rule's million findings are never all in memory at once."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    catalog = rules()
    limit = keep.limit or 0
    held: list[Diagnostic] = []
    counted: list[Tally] = []
    for code, items in found:
        stamp = _Stamp(catalog[code], model, file, settings)
        kinds: Counter = Counter()
        first = _first(stamp, items, limit, kinds)
        for d in first:
            kinds[_kind(d.fix)] -= 1
        held.extend(first)
        counted.extend(stamp.tally(kinds))
    held.sort(key=Diagnostic.sort_key)
    if keep.per_file is not None and len(held) > keep.per_file:
        counted.extend(_tallied(held[keep.per_file:]))
        del held[keep.per_file:]
    diagnostics = Findings(held)
    diagnostics.omitted = tuple(merge_tallies(counted))
    return diagnostics


def _first(stamp: _Stamp, items: Iterable, limit: int, kinds: Counter) -> list[Diagnostic]:
    """The ``limit`` first of one rule's findings, built; every one counted in ``kinds`` by its kind of fix.
    Problems are counted as they come; a crowd's rows are counted from its columns."""
    crowds: list[Crowd] = []

    def problems() -> Iterator[Problem]:
        for item in items:
            if isinstance(item, Crowd):
                crowds.append(item)
            else:
                yield item

    built = [stamp.diagnostic(problem) for problem in _smallest(_counting(problems(), stamp, kinds), stamp, limit)]
    if not crowds:
        return built
    if _in_order(crowds):
        _crowd_kinds(crowds, stamp, kinds)
        rows: list[Diagnostic] = []
        for crowd in crowds:
            rows.extend(_Rows(stamp, crowd).members(range(min(crowd.size, limit - len(rows)))))
    else:
        more = _smallest(_counting(each_problem(crowds), stamp, kinds), stamp, limit)
        rows = [stamp.diagnostic(problem) for problem in more]
    return heapq.nsmallest(limit, built + rows, key=Diagnostic.sort_key) if built else rows


def _smallest(problems: Iterable[Problem], stamp: _Stamp, limit: int) -> list[Problem]:
    return heapq.nsmallest(limit, problems, key=stamp.sort_key) if limit else _drain(problems)


def _drain(problems: Iterable[Problem]) -> list[Problem]:
    """Nothing held: every problem only counted (``nsmallest`` of none would not even count them)."""
    for _ in problems:
        pass
    return []


def _kind(fix: Fix | None) -> Applicability | None:
    return None if fix is None else fix.applicability


def _counting(problems: Iterable[Problem], stamp: _Stamp, kinds: Counter) -> Iterable[Problem]:
    """``problems``, each counted in ``kinds`` by the kind of fix it gets."""
    fix = stamp.fix
    for problem in problems:
        kinds[_kind(fix(problem))] += 1
        yield problem


def _tallied(diagnostics: Iterable[Diagnostic]) -> list[Tally]:
    counts = Counter((d.file, d.code, d.rule, d.severity, _kind(d.fix)) for d in diagnostics)
    return [Tally(file, code, rule, severity, fix, count)
            for (file, code, rule, severity, fix), count in counts.items()]


def capped(diagnostics: list[Diagnostic], keep: Keep | None) -> Findings:
    """``diagnostics`` (all of a file's, sorted) as ``check_model`` would hold them under ``keep``:
    for results that were held whole (a cache's)."""
    if isinstance(diagnostics, Findings) and diagnostics.omitted:
        return diagnostics
    if keep is None or keep.limit is None:
        return diagnostics if isinstance(diagnostics, Findings) else Findings(diagnostics)
    seen: Counter = Counter()
    held: list[Diagnostic] = []
    left: list[Diagnostic] = []
    for d in diagnostics:
        seen[d.code] += 1
        (held if keep.per_code is None or seen[d.code] <= keep.per_code else left).append(d)
    if keep.per_file is not None:
        left += held[keep.per_file:]
        del held[keep.per_file:]
    found = Findings(held)
    found.omitted = tuple(merge_tallies(_tallied(left)))
    return found


class Contents:
    """A file's bytes, handed over once.

    Whoever decodes them takes them, so a large file is not held twice (as
    bytes and as the model) while the rules run.
    """

    __slots__ = ("_data", "size")

    def __init__(self, data: bytes) -> None:
        self._data: bytes | None = data
        self.size = len(data)

    @property
    def held(self) -> bool:
        """The bytes are still here (not handed over yet)."""
        return self._data is not None

    def peek(self) -> bytes:
        if self._data is None:
            raise RuntimeError("the file's bytes were already handed over")
        return self._data

    def take(self) -> bytes:
        data = self.peek()
        self._data = None
        return data


def check_bytes(data: bytes | Contents, settings: Settings | None = None, file: str = "-") -> Findings:
    """Decode and check; given ``Contents``, the bytes are let go once decoded."""
    # Imported here for start-up time: only this path needs it.
    from avalint.format.decode import loads

    settings = settings or Settings.default()
    limit = settings.options.max_texture_pixels
    model = loads(data.take() if isinstance(data, Contents) else data, max_texture_pixels=limit)
    return check_model(model, settings, file)


def unreadable(file: str, error: OSError, settings: Settings | None = None) -> list[Diagnostic]:
    """The finding of the rule that reports unreadable paths (AVA100), when it is selected."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import unreadable_rule

    settings = settings or Settings.default()
    entry = unreadable_rule()
    if entry.code not in settings.selected:
        return []
    reason = error.strerror or type(error).__name__
    problem = Problem("", f"{file} could not be read: {reason}")
    return [_diagnostic(entry, problem, None, file, settings)]


def check_file(path: str | os.PathLike, settings: Settings | None = None, file: str | None = None) -> list[Diagnostic]:
    """Read and check one file; an unreadable path is AVA100, not an exception."""
    # Imported here for start-up time: only this path needs it.
    from avalint.core.reading import read_regular

    name = os.fspath(path) if file is None else file
    try:
        data, _ = read_regular(path)  # never a FIFO or a device (docs/safety.md)
    except OSError as error:
        return unreadable(name, error, settings)
    contents = Contents(data)
    del data  # the model holds what the rules need: the file's bytes need not outlive decoding
    return check_bytes(contents, settings, name)
