"""The contract every rule module in ``avalint.rules`` fulfils (one rule, one module).

A rule module defines:

``RULE``
    a ``Rule``: code, name, default severity, fix applicability, a one-line
    summary, the keys of the options it reads (each declared once, with its
    default and doc, in ``avalint.analysis.options``), and whether it is on by default.
``check(ctx: Context) -> Iterable[Problem | Crowd]``
    finds the rule's problems in ``ctx.model`` (a ``Crowd`` stands for many of
    them, where there may be millions). Rules never read configuration,
    print, or mutate the model or shared state; the engine stamps file, code,
    name and severity on what they yield.
``fix(model: Model, problems: list[Problem], ctx: Context) -> Model``
    optional, present exactly when ``RULE.fix_applicability`` is set: returns a *new* model in
    which the given (fixable) problems are repaired; its input is left untouched.

The module docstring is the rule's documentation, with the sections
``What it checks``, ``Why it matters``, ``Example``, ``Fix`` and ``Options``.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from avalint.analysis.options import OPTIONS, Options
from avalint.core.diagnostics import Applicability, Severity
from avalint.format.codes import CODES, Code
from avalint.format.model import Anomaly, Model

if TYPE_CHECKING:
    from avalint.analysis.facts import Facts

__all__ = [
    "DOC_SECTIONS", "Check", "Context", "Crowd", "CrowdRow", "FixFunction", "Options", "Problem", "Rule",
    "each_problem", "problems_from_anomalies",
]

DOC_SECTIONS = ("What it checks", "Why it matters", "Example", "Fix", "Options")


@dataclass(frozen=True)
class Rule:
    code: str
    name: str
    severity: Severity
    fix_applicability: Applicability | None  # the kind of its fix (SPEC §2), None when it has none
    summary: str
    fix_summary: str | None = None
    options: tuple[str, ...] = ()  # the keys of the options it reads (avalint.analysis.options)
    default_enabled: bool = True
    # A rule that reports an absence (nothing uses a vertex, no bone covers it,
    # no neighbour shares an edge) cannot judge a file whose decoding stopped
    # early (AVA103, AVA104): what it looks for may stand in the unread part.
    needs_whole_file: bool = False
    # A finding of it means the file does not decode fully (AVA101–AVA104): the model is not
    # complete, and `fix` refuses the file (SPEC §7).
    partial_decoding: bool = False
    # Decoding stops at its finding (AVA103, AVA104): what follows in the file is not read.
    stops_decoding: bool = False
    # It reports a path that could not be read (AVA100): the engine reports it before any
    # decoding (``engine.unreadable``) and never runs its check on a model.
    reports_unreadable: bool = False
    # Its fix removes or reorders vertices or patches, so the indices other fixes hold move:
    # it runs after every fix that keeps them, the renumbering fixes in the order of this number.
    renumbering: int | None = None
    # What of the model its findings name, for the pictures: "edge" (a patch side: its data's patch and
    # side, or edges), "vertex" (its data's vertex), or None (the patch its data or pointer names).
    marks: str | None = None
    # Its findings are the decoder's anomalies of its code and nothing else (``problems_from_anomalies``):
    # with none of them recorded it has nothing to report, and the engine does not run it.
    from_anomalies: bool = False

    @classmethod
    def decoded(cls, entry: Code, **declared: Any) -> Rule:
        """The rule of a code the decoder reports: code, name, severity and how decoding goes on from its
        entry in ``avalint.format.codes``, the rest as declared (its findings are the decoder's, by default)."""
        declared.setdefault("from_anomalies", True)
        return cls(
            code=entry.code, name=entry.name, severity=entry.severity,
            partial_decoding=entry.partial_decoding, stops_decoding=entry.stops_decoding, **declared,
        )

    def __post_init__(self) -> None:
        entry = CODES.get(self.code)
        if entry is not None and (entry.name, entry.severity, entry.partial_decoding, entry.stops_decoding) != (
            self.name, self.severity, self.partial_decoding, self.stops_decoding
        ):
            raise ValueError(f"{self.code} is a decoder code: build its rule with Rule.decoded(codes entry)")
        unknown = [key for key in self.options if key not in OPTIONS]
        if unknown:
            raise ValueError(f"{self.code} names unknown options {unknown}; avalint.analysis.options declares them")
        if self.stops_decoding and not self.partial_decoding:
            raise ValueError(f"{self.code} stops decoding, so the file does not decode fully: set partial_decoding")
        if self.marks not in (None, "edge", "vertex"):
            raise ValueError(f"{self.code}: marks is 'edge', 'vertex' or None, not {self.marks!r}")
        if self.renumbering is not None and self.fix_applicability is None:
            raise ValueError(f"{self.code} has no fix, so its fix cannot renumber")

    def option_defaults(self) -> dict[str, Any]:
        """The defaults of the options this rule reads, by key."""
        return {key: OPTIONS[key].default for key in self.options}


@dataclass
class Problem:
    """One finding as a rule sees it.

    ``offset``/``length`` may be left None: the engine then locates ``pointer``
    in the decoded file's layout. ``fixable`` False marks an instance the rule's
    fix cannot repair (AVA301 when the stream does not yield exactly
    width × height × 4 bytes); ``data`` carries what the fix needs; ``key``
    tells apart several findings of the rule at one pointer (the side of a
    patch), so that each has its own fingerprint (SPEC §8).
    """

    pointer: str
    message: str
    offset: int | None = None
    length: int | None = None
    fixable: bool = True
    data: dict[str, Any] = field(default_factory=dict)
    # Tells apart findings of one rule at the same pointer (SPEC §8 fingerprints).
    key: str = ""


class Crowd:
    """Findings of one rule that may number in the millions (one a vertex), yielded as one item.

    Row ``i`` is the ``Problem`` that ``explain(i)`` makes, with ``offsets[i]``,
    ``length`` and ``fixable[i]``; nothing of it is built until something reads it. Held
    as findings, a crowd's rows cost a few bytes each in its columns instead of a
    message, a pointer and data each (SPEC §3's fields come out the same).
    ``offsets``: each row's byte offset in the file, strictly increasing (rows in the
    order reports list them), or None where the model has no layout (the rows are
    then located by pointer, as single problems are). ``explain`` must be a module
    function or a ``functools.partial`` of one (a crowd crosses processes), and its
    problems carry no ``repaired_by``.
    """

    __slots__ = ("_last", "explain", "fixable", "length", "offsets", "size")

    def __init__(self, size: int, explain: Callable[[int], Problem], offsets: np.ndarray | None,
                 length: int | None, fixable: np.ndarray | None = None) -> None:
        if offsets is not None and (len(offsets) != size or (size > 1 and not bool(np.all(np.diff(offsets) > 0)))):
            raise ValueError("a crowd's offsets are one a row, strictly increasing")
        if fixable is not None and len(fixable) != size:
            raise ValueError("a crowd's fixable column has one value a row")
        self.size, self.explain, self.offsets, self.length = size, explain, offsets, length
        self.fixable = fixable
        self._last: tuple[int, Problem] | None = None

    def __len__(self) -> int:
        return self.size

    def __getstate__(self) -> tuple:
        return (self.size, self.explain, self.offsets, self.length, self.fixable)

    def __setstate__(self, state: tuple) -> None:
        self.size, self.explain, self.offsets, self.length, self.fixable = state
        self._last = None

    def offset(self, row: int) -> int | None:
        return None if self.offsets is None else int(self.offsets[row])

    def is_fixable(self, row: int) -> bool:
        return True if self.fixable is None else bool(self.fixable[row])

    def fixable_count(self) -> int:
        return self.size if self.fixable is None else int(np.count_nonzero(self.fixable))

    def problem(self, row: int) -> Problem:
        """Row ``row`` as a ``Problem`` (the last one asked for is kept: a report reads several fields)."""
        last = self._last
        if last is not None and last[0] == row:
            return last[1]
        said = self.explain(row)
        offset = self.offset(row)
        problem = Problem(said.pointer, said.message, offset, None if offset is None else self.length,
                          self.is_fixable(row), said.data, said.key)
        self._last = (row, problem)
        return problem

    def problems(self) -> Iterator[Problem]:
        """Every row as a ``Problem``, in order: each a row of the crowd, its fields worked out when read
        (a fix given a million of them holds a million rows, not a million messages)."""
        for row in range(self.size):
            yield CrowdRow(self, row)


class CrowdRow(Problem):
    """Row ``row`` of ``crowd`` as a ``Problem``: its offset and whether it is fixable read from the
    columns, the rest from the crowd's ``problem(row)``; it cannot be changed. A list of them (what a
    fix is given) is held by the engine as rows again."""

    __slots__ = ("_crowd", "_row")
    _crowd: Crowd
    _row: int

    def __init__(self, crowd: Crowd, row: int) -> None:
        object.__setattr__(self, "_crowd", crowd)
        object.__setattr__(self, "_row", row)

    @property
    def crowd(self) -> Crowd:
        return self._crowd

    @property
    def row(self) -> int:
        return self._row

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"a crowd's row cannot be changed (setting {name!r}); make a Problem of it")

    def __reduce__(self) -> tuple:
        return (CrowdRow, (self._crowd, self._row))

    @property
    def pointer(self) -> str:  # type: ignore[override]
        return self._crowd.problem(self._row).pointer

    @property
    def message(self) -> str:  # type: ignore[override]
        return self._crowd.problem(self._row).message

    @property
    def offset(self) -> int | None:  # type: ignore[override]
        return self._crowd.offset(self._row)

    @property
    def length(self) -> int | None:  # type: ignore[override]
        return None if self._crowd.offsets is None else self._crowd.length

    @property
    def fixable(self) -> bool:  # type: ignore[override]
        return self._crowd.is_fixable(self._row)

    @property
    def data(self) -> dict[str, Any]:  # type: ignore[override]
        return self._crowd.problem(self._row).data

    @property
    def key(self) -> str:  # type: ignore[override]
        return self._crowd.problem(self._row).key


def each_problem(found: Iterable[Problem | Crowd]) -> Iterator[Problem]:
    """What a rule's ``check`` yields, every crowd's rows as problems."""
    for item in found:
        if isinstance(item, Crowd):
            yield from item.problems()
        else:
            yield item


class Context:
    """What a rule is given: the model, the options, and shared analyses (``facts``)
    computed once per file however many rules use them."""

    def __init__(self, model: Model, options: Options | None = None) -> None:
        self.model = model
        self.options = options or Options()
        self._by_code: dict[str, list[Anomaly]] | None = None  # while the rules run (``rules_running``)
        self._facts: Facts | None = None

    @property
    def facts(self) -> Facts:
        """The shared analyses, made on first use (a plain attribute: no lock taken per file)."""
        if self._facts is None:
            # Imported here for start-up time: only this path needs it.
            from avalint.analysis.facts import Facts

            self._facts = Facts(self.model, self.options)
        return self._facts

    def anomalies(self, code: str) -> Iterator[Anomaly]:
        """The decoder's anomalies of one code, in file order."""
        if self._by_code is not None:
            return iter(self._by_code.get(code, ()))
        return (a for a in self.model.anomalies if a.code == code)

    @property
    def anomaly_codes(self) -> Collection[str]:
        """The codes of the anomalies the decoder recorded."""
        if self._by_code is not None:
            return self._by_code.keys()
        return {a.code for a in self.model.anomalies}

    @contextmanager
    def rules_running(self) -> Iterator[None]:
        """While the rules of one check run (none changes the model), the anomalies are grouped by
        code once: a dozen rules each asking for theirs would otherwise each gather them all."""
        by_code: dict[str, list[Anomaly]] = {}
        for anomaly in self.model.anomalies:
            by_code.setdefault(anomaly.code, []).append(anomaly)
        self._by_code = by_code
        try:
            yield
        finally:
            self._by_code = None


# A rule module's two functions (see the module docstring).
Check = Callable[[Context], Iterable[Problem | Crowd]]
FixFunction = Callable[[Model, list[Problem], Context], Model]


def problems_from_anomalies(
    ctx: Context, code: str, fixable: bool | Callable[[Anomaly], bool] = True, advice: str = ""
) -> Iterator[Problem]:
    """The problems of a rule that reports what the decoder recorded.

    ``fixable`` is a bool, or a function of the anomaly deciding per instance;
    ``advice`` (what to do, e.g. "run `avalint fix` …") ends every message.
    """
    for anomaly in ctx.anomalies(code):
        yield Problem(
            anomaly.pointer,
            anomaly.message + (f"; {advice}" if advice else ""),
            anomaly.offset,
            anomaly.length,
            fixable(anomaly) if callable(fixable) else fixable,
            dict(anomaly.details),
        )
