"""Discovers the rule modules of ``avalint.rules`` (one module a rule)."""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Iterable
from dataclasses import dataclass
from functools import lru_cache
from typing import Protocol

from avalint.analysis.rule import Context, FixFunction, Problem, Rule
from avalint.core.errors import RegistryError
from avalint.format.codes import DECODE_FAILURES, DECODE_STOPS


class RuleModule(Protocol):
    """What a module of ``avalint.rules`` defines (``avalint.analysis.rule``); ``fix`` is optional."""

    __name__: str
    __doc__: str | None
    RULE: Rule

    def check(self, ctx: Context, /) -> Iterable[Problem]: ...


@dataclass(frozen=True)
class RuleEntry:
    rule: Rule
    module: RuleModule

    @property
    def code(self) -> str:
        return self.rule.code

    @property
    def doc(self) -> str:
        return (self.module.__doc__ or "").strip()

    @property
    def has_fix(self) -> bool:
        return self.fix_function is not None

    @property
    def fix_function(self) -> FixFunction | None:
        """The module's ``fix(model, problems, ctx)``, when it has one."""
        return getattr(self.module, "fix", None)


@lru_cache(maxsize=1)
def rules() -> dict[str, RuleEntry]:
    """Every rule, by code, in code order: each module of the rules package that defines ``RULE``."""
    # The rule modules are found at run time (the repository's rules/ folder, installed as avalint.rules).
    package = importlib.import_module("avalint.rules")

    found: dict[str, RuleEntry] = {}
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{package.__name__}.{info.name}")
        rule = getattr(module, "RULE", None)
        if not isinstance(rule, Rule) or not callable(getattr(module, "check", None)):
            raise RegistryError(f"rules/{info.name}.py defines no RULE and check()")
        if rule.code in found:
            raise RegistryError(
                f"{rule.code} is defined twice: {found[rule.code].module.__name__} and {module.__name__}"
            )
        found[rule.code] = RuleEntry(rule, module)
    return dict(sorted(found.items()))


def decode_failures() -> frozenset[str]:
    """The codes whose finding means a file does not decode fully (``avalint.format.codes``)."""
    return DECODE_FAILURES


def decode_stops() -> frozenset[str]:
    """The codes at whose finding decoding stops (``avalint.format.codes``)."""
    return DECODE_STOPS


def unreadable_rule() -> RuleEntry:
    """The rule that reports a path that could not be read (``Rule.reports_unreadable``)."""
    return next(entry for entry in rules().values() if entry.rule.reports_unreadable)


def by_name() -> dict[str, RuleEntry]:
    return {entry.rule.name: entry for entry in rules().values()}
