"""``avalint rules`` (every rule, as a table or ``--json``) and ``avalint rule CODE`` (its documentation)."""

from __future__ import annotations

import json

import click

from avalint.cli.common import Failure, echo, reporting_errors


def rule_rows() -> list[dict]:
    """Every rule as data: what ``rules --json`` prints."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules as registry
    from avalint.reporting.reporters import RuleInfo

    return [RuleInfo.of(entry).to_dict() for entry in registry().values()]


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.option("--json", "as_json", is_flag=True, help="Print the rules as a JSON array.")
@click.option("-v", "--verbose", is_flag=True, help="Tracebacks on internal errors.")
def rules(as_json: bool, verbose: bool) -> None:
    """List every rule: code, name, severity, fix, whether it is on by default, what it reports."""
    with reporting_errors(verbose):
        rows = rule_rows()
        if as_json:
            echo(json.dumps(rows, indent=2))
            return
        echo(_table(rows))


def _table(rows: list[dict]) -> str:
    name_width = max((len(row["name"]) for row in rows), default=4)
    lines = [f"{'code':<7} {'name':<{name_width}} {'severity':<8} {'fix':<6} {'default':<7} summary"]
    for row in rows:
        default = "on" if row["default_enabled"] else "off"
        lines.append(
            f"{row['code']:<7} {row['name']:<{name_width}} {row['severity']:<8} "
            f"{row['fix'] or '-':<6} {default:<7} {row['summary']}"
        )
    return "\n".join(lines)


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("code", required=False)
@click.option("--all", "every", is_flag=True, help="Show the documentation of every rule.")
@click.option("--json", "as_json", is_flag=True,
              help="Print the rule (with --all: every rule) as JSON: its data and its documentation.")
@click.option("-v", "--verbose", is_flag=True, help="Tracebacks on internal errors.")
def rule(code: str | None, every: bool, as_json: bool, verbose: bool) -> None:
    """Show the documentation of one rule, by code (AVA301) or name (rle-overrun); a prefix (AVA3) lists its rules."""
    with reporting_errors(verbose):
        # Imported here for start-up time: only this path needs it.
        from avalint.analysis.registry import rules as registry

        if every == (code is not None):
            raise click.UsageError("name one rule (CODE) or --all, not both" if every else "name a rule, or --all")
        entries = list(registry().values()) if every else _named(code or "", as_json)
        if entries is None:
            return
        if as_json:
            documents = [_document(entry) for entry in entries]
            echo(json.dumps(documents if every else documents[0], indent=2, ensure_ascii=False))
            return
        echo("\n\n".join(_documentation(entry) for entry in entries))


def _named(code: str, as_json: bool) -> list | None:
    """The one rule ``code`` names (by code or name); None once a prefix's rules are listed."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import by_name
    from avalint.analysis.registry import rules as registry

    catalog = registry()
    wanted = code.strip().upper()
    entry = catalog.get(wanted) or by_name().get(code.strip().lower())
    family = [row for row in rule_rows() if row["code"].startswith(wanted)] if wanted.startswith("AVA") else []
    if entry is None and family:
        # A prefix, as --select takes it (AVA3): the rules it names.
        echo(json.dumps(family, indent=2) if as_json else _table(family))
        return None
    if entry is None:
        # Imported here for start-up time: only this path needs it.
        import difflib

        close = difflib.get_close_matches(code, [*catalog, *by_name()], n=1)
        hint = f" (did you mean {close[0]}?)" if close else ""
        raise Failure(f"unknown rule {code!r}{hint}; `avalint rules` lists them all")
    return [entry]


def _document(entry) -> dict:
    """``rule --json``: the rule's row of ``rules --json`` and its documentation."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis import ruledocs  # imported here for start-up time, as the registry is
    from avalint.reporting.reporters import RuleInfo

    # The sections as ``avalint rule`` prints them, without the header and facts the row holds.
    sections = ruledocs.document(entry).text().split("\n\n", 1)[1]
    return {**RuleInfo.of(entry).to_dict(), "documentation": sections}


def _documentation(entry) -> str:
    """The rule's documentation as text: the same words as its page, the html report and SARIF's help."""
    from avalint.analysis import ruledocs  # imported here for start-up time, as the registry is

    return ruledocs.document(entry).text().rstrip("\n")
