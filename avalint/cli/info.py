"""``avalint info PATH…``: what a file holds (counts, bounding box, textures, the bone tree, anomalies).

Paths are found as ``check`` finds them (directories walked, the same excludes),
each file summarized with its own configuration (the closest, ``--config``,
``--isolated``, ``--profile``). ``summarize`` builds the data (what ``--json``
prints, one object a line per file: JSON Lines); ``render`` draws it for people.
``budgets`` holds each budget of SPEC §2 group 6 (the configuration's, with
``--profile`` and ``per-file-profiles``) beside the file's value: pass,
fail, "not set", or "unknown" where the decoding does not tell the value. The
bone tree is walked iteratively (R13: a chain of 100 000 bones must not recurse)
and drawn to at most ``MAX_DEPTH`` levels and ``MAX_BONE_LINES`` lines; the JSON
keeps every bone as a flat list with parents.
"""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING, Any

import click

from avalint.analysis.options import OPTIONS, Options
from avalint.cli.common import EXIT_FAILURE, CommonOptions, echo, reporting_errors, resolve
from avalint.cli.pictures import configuration_options
from avalint.core.wording import plural
from avalint.reporting.reporters import printable
from avalint.workspace.checking import read_input
from avalint.workspace.pipeline import planned

if TYPE_CHECKING:
    import numpy as np

    from avalint.format.model import Model

MAX_DEPTH = 16
MAX_BONE_LINES = 200
MAX_TEXTURE_LINES = 50
MAX_ANOMALY_LINES = 50


def _name(raw: bytes) -> str:

    return printable(raw.decode("ascii", "backslashreplace"))


def _float(value) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def budget_rows(model, options) -> list[dict]:
    """Each budget: its limit (None: not set), the file's value, and pass / fail / not set / unknown."""
    # Imported here for start-up time: only this path needs it.
    from avalint.rules._budget import LOWER_BOUNDS, MEASURES

    rows = []
    for key, measure in MEASURES.items():
        limit = getattr(options, OPTIONS[key].attribute)
        value = measure(model)
        at_least = model.stopped and key in LOWER_BOUNDS
        if limit is None:
            result = "not set"
        elif value is None or (at_least and value <= limit):
            result = "unknown"  # a lower bound within the limit says nothing
        else:
            result = "fail" if value > limit else "pass"
        rows.append({
            "option": key, "limit": limit, "value": value, "at_least": at_least, "result": result,
            "set_in": options.source(key),
        })
    return rows


def summarize(data: bytes, file: str, options: Options | None = None) -> dict[str, Any]:
    """Everything ``info`` reports, as JSON-ready data (budgets under ``options``, default: none set)."""
    # Imported here for start-up time: only this path needs it.
    from avalint.format.decode import loads

    model = loads(data)
    textures, bones, anomalies = _textures(model), _bones(model), _anomalies(model)
    return {
        "file": file,
        "size": len(data),
        "complete": model.complete,
        "header": {
            "magic": model.magic.hex(),
            "id": model.header_id.hex(),
            "id_text": _name(model.header_id),
            "version": model.version,
        },
        "counts": {
            "vertices": int(len(model.vertices)),
            "patches": int(len(model.patches)),
            "textures": len(textures),
            "bones": len(bones),
            "bone_roots": sum(1 for bone in bones if bone["parent"] is None),
            "trailing_bytes": len(model.trailing),
            "anomalies": len(anomalies),
        },
        "end_id": None if model.end_id is None else model.end_id.hex(),
        "bounding_box": _bounding_box(model.vertices),
        "textures": textures,
        "bones": bones,
        "anomalies": anomalies,
        "budgets": budget_rows(model, options or Options()),
    }


def _bounding_box(vertices: np.ndarray) -> dict[str, Any] | None:
    """The box of the finite vertices and its diagonal (None when no vertex is finite)."""
    # Imported here for start-up time: only this path needs it.
    import numpy as np

    finite = np.isfinite(vertices).all(axis=1) if len(vertices) else np.zeros(0, bool)
    if not finite.any():
        return None
    low, high = vertices[finite].min(axis=0), vertices[finite].max(axis=0)
    return {
        "min": [float(x) for x in low],
        "max": [float(x) for x in high],
        "diagonal": _float(np.linalg.norm(high.astype(np.float64) - low.astype(np.float64))),
        "non_finite_vertices": int(len(vertices) - finite.sum()),
    }


def _textures(model: Model) -> list[dict[str, Any]]:
    """Each texture by patch: its size, its pixel count when valid, its chunk size, whether it decodes."""
    found = []
    for index in sorted(model.patches.textures):
        texture = model.patches.textures[index]
        found.append({
            "patch": index,
            "width": texture.width,
            "height": texture.height,
            "pixels": texture.width * texture.height if texture.dimensions_valid else None,
            "size": len(texture.chunk) if texture.stored else None,
            "decodable": texture.decodable,
        })
    return found


def _bones(model: Model) -> list[dict[str, Any]]:
    """Every bone, flat, with its parent (the tree is drawn from this)."""
    return [
        {"index": index, "name": _name(bone.name), "parent": bone.parent, "vertices": int(len(bone.vertices))}
        for index, bone in enumerate(model.bones)
    ]


def _anomalies(model: Model) -> list[dict[str, Any]]:
    return [
        {"code": a.code, "pointer": a.pointer, "offset": a.offset, "length": a.length, "message": a.message}
        for a in model.anomalies
    ]


def bone_tree_lines(bones: list[dict], max_depth: int = MAX_DEPTH, max_lines: int = MAX_BONE_LINES) -> list[str]:
    """The bone tree drawn with box characters, iteratively, within the depth and line caps."""
    children = _children(bones)
    below = _descendants(bones)
    lines: list[str] = []
    drawn = 0
    roots = children.get(None, [])
    stack = [(index, "", k == len(roots) - 1, 0) for k, index in reversed(list(enumerate(roots)))]
    while stack:
        index, prefix, last, depth = stack.pop()
        if len(lines) >= max_lines:
            lines.append(f"… and {plural(len(bones) - drawn, 'more bone')} not drawn (see --json)")
            break
        lines.append(_bone_line(bones[index], index, prefix, last))
        drawn += 1
        kids = children.get(index, [])
        if not kids:
            continue
        inner = prefix + ("    " if last else "│   ")
        if depth + 1 >= max_depth:
            lines.append(f"{inner}└── … {plural(below[index], 'deeper bone')} not drawn (see --json)")
            drawn += below[index]
            continue
        stack.extend((kid, inner, k == len(kids) - 1, depth + 1) for k, kid in reversed(list(enumerate(kids))))
    return lines


def _children(bones: list[dict]) -> dict[int | None, list[int]]:
    """Each bone's children by index, the roots (and bones whose parent is out of range) under None."""
    children: dict[int | None, list[int]] = {}
    for bone in bones:
        parent = bone["parent"]
        if parent is not None and not 0 <= parent < len(bones):
            parent = None
        children.setdefault(parent, []).append(bone["index"])
    return children


def _descendants(bones: list[dict]) -> list[int]:
    """Each bone's number of descendants, without recursion: in pre-order a parent precedes its children."""
    below = [0] * len(bones)
    for bone in reversed(bones):
        parent = bone["parent"]
        if parent is not None and 0 <= parent < len(bones) and parent < bone["index"]:
            below[parent] += below[bone["index"]] + 1
    return below


def _bone_line(bone: dict, index: int, prefix: str, last: bool) -> str:
    branch = "└── " if last else "├── "
    vertices = plural(bone["vertices"], "vertex", "vertices")
    return f"{prefix}{branch}{bone['name'] or '(no name)'}  #{index}, {vertices}"


BUDGET_COLUMNS = ("option", "limit", "value", "result")


def budget_lines(rows: list[dict]) -> list[str]:
    """The budget table, when any budget is set: option, limit, the file's value, the result (with where
    the limit was set), under a line of column headers."""
    if all(row["limit"] is None for row in rows):
        return []
    width = max(len(row["option"]) for row in rows)
    option, limit, value, result = BUDGET_COLUMNS
    lines = ["budgets:", f"  {option:<{width}}  {limit:>12}  {value:>14}  {result}"]
    for row in rows:
        if row["limit"] is None:
            lines.append(f"  {row['option']:<{width}}  not set")
            continue
        value = "?" if row["value"] is None else ("≥ " if row["at_least"] else "") + str(row["value"])
        where = f"  ({row['set_in']})" if row["set_in"] else ""
        lines.append(f"  {row['option']:<{width}}  {row['limit']:>12}  {value:>14}  {row['result']}{where}")
    return lines


def render(summary: dict) -> str:
    """``info``'s text for one file: what ``--json`` gives, drawn."""
    out = [*_header_lines(summary), *_box_lines(summary["bounding_box"]), *_texture_lines(summary["textures"])]
    if summary["bones"]:
        out.append("bones:")
        out.extend("  " + line for line in bone_tree_lines(summary["bones"]))
    out.extend(budget_lines(summary["budgets"]))
    out.extend(_anomaly_lines(summary["anomalies"]))
    return "\n".join(out) + "\n"


def _header_lines(summary: dict) -> list[str]:

    counts = summary["counts"]
    header = summary["header"]
    return [
        f"{printable(summary['file'])}: {plural(summary['size'], 'byte')}, AVA version {header['version']}, "
        f"id {header['id']} ({header['id_text']})" + ("" if summary["complete"] else ", NOT fully decoded"),
        f"  vertices {counts['vertices']}, patches {counts['patches']} ({counts['textures']} textured), "
        f"bones {counts['bones']} ({plural(counts['bone_roots'], 'root')}), trailing bytes {counts['trailing_bytes']}",
    ]


def _box_lines(box: dict | None) -> list[str]:
    if box is None:
        return ["  bounding box: none (no finite vertex)"]
    low = ", ".join(f"{x:g}" for x in box["min"])
    high = ", ".join(f"{x:g}" for x in box["max"])
    diagonal = "inf" if box["diagonal"] is None else f"{box['diagonal']:g}"
    out = [f"  bounding box: ({low}) to ({high}), diagonal {diagonal}"]
    if box["non_finite_vertices"]:
        left_out = plural(box["non_finite_vertices"], "non-finite vertex", "non-finite vertices")
        out.append(f"    ({left_out} left out)")
    return out


def _texture_lines(textures: list[dict]) -> list[str]:
    if not textures:
        return []
    out = ["textures:"]
    for texture in textures[:MAX_TEXTURE_LINES]:
        size = "? bytes" if texture["size"] is None else plural(texture["size"], "byte")
        state = "" if texture["decodable"] else " (not decodable)"
        out.append(f"  patch {texture['patch']}: {texture['width']} x {texture['height']}, {size} of RLE{state}")
    if len(textures) > MAX_TEXTURE_LINES:
        out.append(f"  … and {plural(len(textures) - MAX_TEXTURE_LINES, 'more texture')}")
    return out


def _anomaly_lines(anomalies: list[dict]) -> list[str]:
    if not anomalies:
        return []
    out = [f"anomalies ({len(anomalies)}; `avalint check` explains them):"]
    for anomaly in anomalies[:MAX_ANOMALY_LINES]:
        where = "" if anomaly["offset"] is None else f" at 0x{anomaly['offset']:x}"
        out.append(f"  {anomaly['code']}{where} {anomaly['pointer']}: {anomaly['message']}")
    if len(anomalies) > MAX_ANOMALY_LINES:
        out.append(f"  … and {len(anomalies) - MAX_ANOMALY_LINES} more")
    return out


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("paths", nargs=-1, required=True)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object per file, one a line (JSON Lines).")
@configuration_options
def info(paths: tuple[str, ...], as_json: bool, common: CommonOptions) -> None:
    """Summarize AVA files: counts, bounding box, textures, the bone tree, anomalies, budgets.

    Directories are searched for *.ava as check does (the same excludes); - reads standard input.
    """
    with reporting_errors(common.verbose):
        run = resolve(common)
        sources = run.sources(paths)
        if not sources:
            click.echo("avalint: warning: no .ava files found under the given paths", err=True)
        failed = 0
        for number, (source, settings) in enumerate(planned(run, sources)):
            try:
                data = read_input(source, settings.options.max_archive_member)
            except OSError as error:
                click.echo(f"avalint: error: cannot read {printable(source.display)}: {error.strerror or error}",
                           err=True)
                failed += 1
                continue
            summary = summarize(data, source.display, settings.options)
            if as_json:
                echo(json.dumps(summary, ensure_ascii=False))
            else:
                echo(("\n" if number else "") + render(summary), nl=False)
    raise click.exceptions.Exit(EXIT_FAILURE if failed else 0)

