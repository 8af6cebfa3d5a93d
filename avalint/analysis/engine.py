"""Configuration + model -> diagnostics (the engine stamps, rules report)."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from itertools import islice
from typing import TYPE_CHECKING

from avalint.analysis.rule import Context, Options, Problem
from avalint.core.diagnostics import Applicability, Diagnostic, Fix, Severity
from avalint.core.errors import InternalError
from avalint.format.model import Model

if TYPE_CHECKING:
    from avalint.analysis.registry import RuleEntry


@dataclass(frozen=True)
class Settings:
    """What applies to one file: the rules selected, severity overrides, options."""

    selected: frozenset[str]
    severity: dict[str, Severity] = field(default_factory=dict)
    options: Options = field(default_factory=Options)
    unfixable: frozenset[str] = frozenset()  # codes whose fixes `fixable`/`unfixable` turn off

    @classmethod
    def default(cls) -> Settings:
        # Imported here for start-up time: only this path needs it.
        from avalint.analysis.registry import rules

        return cls(frozenset(code for code, entry in rules().items() if entry.rule.default_enabled))


def _diagnostic(entry, problem: Problem, model: Model | None, file: str, settings: Settings) -> Diagnostic:
    # Imported here for start-up time: only this path needs it.
    from avalint.format.pointer import locate

    rule = entry.rule
    offset, length = problem.offset, problem.length
    if offset is None and model is not None:
        offset, length = locate(model, problem.pointer)
    fix = None
    # `fix` refuses a file that does not decode fully (SPEC §7): offer nothing there.
    if rule.fix_applicability is not None and problem.fixable and rule.code not in settings.unfixable and (
        model is None or model.complete
    ):
        fix = _repairing_fix(problem, settings) or Fix(rule.fix_applicability, rule.fix_summary or rule.summary)
    return Diagnostic(
        file=file,
        code=rule.code,
        rule=rule.name,
        severity=settings.severity.get(rule.code, rule.severity),
        message=problem.message,
        offset=offset,
        length=length,
        pointer=problem.pointer,
        fix=fix,
        data=plain_data(problem.data),
        key=problem.key,
    )


def plain_data(data: dict) -> dict:
    """The JSON-ready part of a problem's data: numbers, text, booleans and lists of them."""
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
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    found: dict[str, list[Problem]] = {}
    left = None if most is None else most + 1
    with ctx.rules_running():
        recorded = ctx.anomaly_codes
        for code, entry in _runnable(rules(), frozenset(selected), ctx.model.stopped):
            if entry.rule.from_anomalies and code not in recorded:
                continue  # nothing of its code recorded: nothing to report (most files, most such rules)
            if left == 0:
                break
            try:
                problems = list(islice(entry.module.check(ctx), left))
            except Exception as error:  # noqa: BLE001 - turned into exit status 2, never a finding
                raise InternalError(
                    f"rule {code} ({entry.rule.name}) failed: {type(error).__name__}: {error}"
                ) from error
            if problems:
                found[code] = problems
                left = None if left is None else left - len(problems)
    return found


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


def check_model(model: Model, settings: Settings | None = None, file: str = "-") -> list[Diagnostic]:
    """The diagnostics of a decoded model, sorted by offset."""
    settings = settings or Settings.default()
    return diagnostics_of(run_rules(Context(model, settings.options), settings.selected), model, file, settings)


def diagnostics_of(
    found: dict[str, list[Problem]], model: Model | None, file: str, settings: Settings
) -> list[Diagnostic]:
    """The diagnostics of the problems ``found`` by the selected rules, sorted by offset."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    catalog = rules()
    diagnostics = [
        _diagnostic(catalog[code], problem, model, file, settings)
        for code, problems in found.items()
        if code in settings.selected
        for problem in problems
    ]
    diagnostics.sort(key=Diagnostic.sort_key)
    return diagnostics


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


def check_bytes(data: bytes | Contents, settings: Settings | None = None, file: str = "-") -> list[Diagnostic]:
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
