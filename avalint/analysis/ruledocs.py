"""A rule's documentation, from its module's docstring, as every place shows it.

A rule module's docstring is ``CODE name`` and then the sections *What it
checks*, *Why it matters*, *Example*, *Fix* and *Options*, each a title on its
own line and an indented body, code written RST-style between double
backticks. ``document(entry)`` reads it once and gives the same words as
plain text (``avalint rule CODE``, SARIF ``help.text``), Markdown (the rule's
page of the documentation site, SARIF ``help.markdown``) and HTML (the
``html`` report). ``url(code)`` is the rule's page on the documentation site
named by the package's ``Documentation`` project URL, ``None`` without one.
"""

from __future__ import annotations

import html as _html
import re
import textwrap
from dataclasses import dataclass
from functools import lru_cache

from avalint.analysis.registry import RuleEntry, rules

_LITERAL = re.compile(r"``(.+?)``", re.S)
_SINGLE = re.compile(r"`([^`]+)`")
# Where each rule's page lives below the documentation site's root.
RULE_PAGE = "rules/{code}/"


@dataclass(frozen=True)
class Section:
    """One titled section of a rule's docstring: its body dedented, paragraphs split by blank lines."""

    title: str
    body: str

    def paragraphs(self) -> list[str]:
        return [part.strip("\n") for part in re.split(r"\n\s*\n", self.body) if part.strip()]


@dataclass(frozen=True)
class RuleDoc:
    """A rule's documentation in its three renderings; ``facts`` is the line of severity, fix and default."""

    code: str
    name: str
    facts: str
    sections: tuple[Section, ...]

    @property
    def header(self) -> str:
        return f"{self.code} {self.name}"

    def text(self) -> str:
        """Plain text: the header underlined, the facts, then each section with its body indented."""
        parts = [f"{self.header}\n{'=' * len(self.header)}\n{self.facts}"]
        for section in self.sections:
            body = textwrap.indent(_LITERAL.sub(r"`\1`", section.body), "    ")
            parts.append(f"{section.title}\n{body}")
        return "\n\n".join(parts) + "\n"

    def markdown(self, level: int = 2) -> str:
        """Markdown: a heading per section (``level`` hashes), code between single backticks."""
        hashes = "#" * level
        parts = [f"**{self.facts}**"]
        for section in self.sections:
            parts.append(f"{hashes} {section.title}\n\n{_markdown_body(section)}")
        return "\n\n".join(parts) + "\n"

    def html(self) -> str:
        """HTML: a heading per section, paragraphs, lists and ``<code>``, every word escaped."""
        parts = [f'<p class="facts">{_html.escape(self.facts)}</p>']
        for section in self.sections:
            parts.append(f"<h4>{_html.escape(section.title)}</h4>")
            for paragraph in section.paragraphs():
                items = _list_items(paragraph)
                if items is not None:
                    parts.append("<ul>" + "".join(f"<li>{_inline_html(item)}</li>" for item in items) + "</ul>")
                else:
                    parts.append(f"<p>{_inline_html(paragraph)}</p>")
        return "".join(parts)


def _list_items(paragraph: str) -> list[str] | None:
    """The items of a paragraph that is a ``- item`` list (an item may wrap), else None."""
    if not paragraph.startswith("- "):
        return None
    items: list[str] = []
    for line in paragraph.splitlines():
        if line.startswith("- "):
            items.append(line[2:])
        else:
            items[-1] += " " + line.strip()
    return items


def _markdown_body(section: Section) -> str:
    paragraphs = []
    for paragraph in section.paragraphs():
        items = _list_items(paragraph)
        if items is not None:
            paragraphs.append("\n".join(f"- {_inline_markdown(item)}" for item in items))
        else:
            paragraphs.append(_inline_markdown(" ".join(line.strip() for line in paragraph.splitlines())))
    return "\n\n".join(paragraphs)


def _inline_markdown(text: str) -> str:
    # Characters Markdown would read as emphasis or markup outside code are escaped.
    pieces = re.split(r"(``.+?``|`[^`]+`)", text)
    out = []
    for piece in pieces:
        if piece.startswith("``") and piece.endswith("``") and len(piece) > 4:
            out.append(f"`{piece[2:-2]}`")
        elif piece.startswith("`") and piece.endswith("`") and len(piece) > 2:
            out.append(piece)
        else:
            out.append(re.sub(r"([*_\[\]\\])", r"\\\1", piece).replace("<", "&lt;"))
    return "".join(out)


def _inline_html(text: str) -> str:
    text = " ".join(line.strip() for line in text.splitlines())
    out = []
    for piece in re.split(r"(``.+?``|`[^`]+`)", text):
        if piece.startswith("``") and piece.endswith("``") and len(piece) > 4:
            out.append(f"<code>{_html.escape(piece[2:-2])}</code>")
        elif piece.startswith("`") and piece.endswith("`") and len(piece) > 2:
            out.append(f"<code>{_html.escape(piece[1:-1])}</code>")
        else:
            out.append(_html.escape(piece))
    return "".join(out)


def sections(doc: str) -> tuple[Section, ...]:
    """The titled sections of a docstring after its first line: a title flush left, its body indented."""
    lines = doc.strip("\n").splitlines()[1:]
    found: list[tuple[str, list[str]]] = []
    for line in lines:
        if line and not line[0].isspace():
            found.append((line.strip(), []))
        elif found:
            found[-1][1].append(line)
    return tuple(Section(title, textwrap.dedent("\n".join(body)).strip("\n")) for title, body in found)


def facts(severity: str, fix: str | None, default_enabled: bool) -> str:
    """Severity, fix and default of a rule, in one line."""
    return f"severity: {severity}; fix: {fix or 'none'}; enabled by default: {'yes' if default_enabled else 'no'}"


def build(code: str, name: str, severity: str, fix: str | None, default_enabled: bool, doc: str) -> RuleDoc:
    """The documentation of a rule from its declaration's facts and its docstring."""
    return RuleDoc(code, name, facts(severity, fix, default_enabled), sections(doc))


def document(entry: RuleEntry) -> RuleDoc:
    """The documentation of a registered rule, from its module's docstring."""
    rule = entry.rule
    fix = rule.fix_applicability.value if rule.fix_applicability else None
    return build(rule.code, rule.name, rule.severity.value, fix, rule.default_enabled, entry.doc)


def of(code: str) -> RuleDoc:
    """The documentation of the rule with this code (``KeyError`` for an unknown one)."""
    return document(rules()[code])


@lru_cache(maxsize=1)
def documentation_root() -> str | None:
    """The ``Documentation`` URL of the installed package's metadata (``[project.urls]``), with a final slash."""
    # Imported here for start-up time: only this path needs it.
    from importlib import metadata

    try:
        urls = metadata.metadata("avalint").get_all("Project-URL") or []
    except metadata.PackageNotFoundError:
        return None
    for entry in urls:
        label, _, address = entry.partition(",")
        if label.strip().lower() == "documentation" and address.strip():
            return address.strip().rstrip("/") + "/"
    return None


def url(code: str) -> str | None:
    """The address of a rule's page on the documentation site, or None when no site is configured."""
    root = documentation_root()
    return None if root is None else root + RULE_PAGE.format(code=code)
