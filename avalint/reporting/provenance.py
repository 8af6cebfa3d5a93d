"""What a run checked and how: the provenance the ``report`` and ``sarif`` formats carry.

For each file: its SHA-256 (of the bytes checked, taken as they were read), a
short ``info`` summary (of the file read again, when it still has that SHA-256;
a file that changed meanwhile says so), the rules that ran
and those that did not with the reason; for the run: the command line, start
and end times, and the resolved configuration. Data only: ``avalint.cli``
gathers it, the reporters write it.
"""

from __future__ import annotations

from dataclasses import fields

# Why a selected rule did not run on a file.
PER_FILE_IGNORES = "per-file-ignores"
NEEDS_WHOLE_FILE = "needs_whole_file"
UNREADABLE = "unreadable"


def summary(data: bytes, max_texture_pixels: int) -> tuple[dict, bool]:
    """The ``info`` counts of a file and whether its decoding stopped early (AVA103, AVA104)."""
    # Imported here for start-up time: only this path needs it.
    from avalint.format.decode import loads

    model = loads(data, max_texture_pixels=max_texture_pixels)
    counts = {
        "vertices": int(len(model.vertices)),
        "patches": len(model.patches),
        "textures": len(model.patches.textures),
        "bones": len(model.bones),
        "complete": bool(model.complete),
    }
    return counts, bool(model.stopped)


def rules_of(selected_for_run: frozenset[str], selected: frozenset[str], stopped: bool, readable: bool) -> dict:
    """``{"run": [codes], "skipped": [{code, reason}]}`` for one file."""
    # Imported here for start-up time: only this path needs it.
    from avalint.analysis.registry import rules

    catalog = rules()
    ran: list[str] = []
    skipped: list[dict[str, str]] = []
    for code in sorted(selected_for_run):
        entry = catalog[code]
        if code not in selected:
            skipped.append({"code": code, "reason": PER_FILE_IGNORES})
        elif entry.rule.reports_unreadable:
            ran.append(code)
        elif not readable:
            skipped.append({"code": code, "reason": UNREADABLE})
        elif stopped and entry.rule.needs_whole_file:
            skipped.append({"code": code, "reason": NEEDS_WHOLE_FILE})
        else:
            ran.append(code)
    return {"run": ran, "skipped": skipped}


def options_of(options) -> dict:
    """Every rule option by its configuration key, as JSON values."""
    found = {}
    for f in fields(options):
        if f.name == "sources":
            continue
        value = getattr(options, f.name)
        found[f.name.replace("_", "-")] = list(value) if isinstance(value, tuple) else value
    return found
