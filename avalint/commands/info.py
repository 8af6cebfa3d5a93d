"""``avalint info FILE``: what a file holds (counts, bounding box, textures, the bone tree, anomalies).

``summarize`` builds the data (what ``--json`` prints); ``render`` draws it for
people. ``budgets`` holds each budget of SPEC §2 group 6 (the configuration's,
with ``--profile`` and ``per-file-profiles``) beside the file's value: pass,
fail, "not set", or "unknown" where the decoding does not tell the value. The
bone tree is walked iteratively (R13: a chain of 100 000 bones must not recurse)
and drawn to at most ``MAX_DEPTH`` levels and ``MAX_BONE_LINES`` lines; the JSON
keeps every bone as a flat list with parents.
"""

from __future__ import annotations

import json
import sys

import click

from avalint.commands.common import Failure, echo, reporting_errors
from avalint.options import OPTIONS
from avalint.wording import plural

MAX_DEPTH = 16
MAX_BONE_LINES = 200
MAX_TEXTURE_LINES = 50
MAX_ANOMALY_LINES = 50


def _name(raw: bytes) -> str:
    from avalint.reporters import printable

    return printable(raw.decode("ascii", "backslashreplace"))


def _float(value) -> float | None:
    import math

    value = float(value)
    return value if math.isfinite(value) else None


def budget_rows(model, options) -> list[dict]:
    """Each budget: its limit (None: not set), the file's value, and pass / fail / not set / unknown."""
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


def summarize(data: bytes, file: str, options=None) -> dict:
    """Everything ``info`` reports, as JSON-ready data (budgets under ``options``, default: none set)."""
    import numpy as np

    from avalint.codec.decode import loads
    from avalint.options import Options

    model = loads(data)
    vertices = model.vertices
    finite = np.isfinite(vertices).all(axis=1) if len(vertices) else np.zeros(0, bool)
    box = None
    if finite.any():
        low, high = vertices[finite].min(axis=0), vertices[finite].max(axis=0)
        box = {
            "min": [float(x) for x in low],
            "max": [float(x) for x in high],
            "diagonal": _float(np.linalg.norm(high.astype(np.float64) - low.astype(np.float64))),
            "non_finite_vertices": int(len(vertices) - finite.sum()),
        }
    textures = []
    for index in sorted(model.patches.textures):
        texture = model.patches.textures[index]
        textures.append({
            "patch": index,
            "width": texture.width,
            "height": texture.height,
            "pixels": texture.width * texture.height if texture.dimensions_valid else None,
            "size": len(texture.chunk) if texture.stored else None,
            "decodable": texture.decodable,
        })
    bones = [
        {
            "index": index,
            "name": _name(bone.name),
            "parent": bone.parent,
            "vertices": int(len(bone.vertices)),
        }
        for index, bone in enumerate(model.bones)
    ]
    anomalies = [
        {"code": a.code, "pointer": a.pointer, "offset": a.offset, "length": a.length, "message": a.message}
        for a in model.anomalies
    ]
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
            "vertices": int(len(vertices)),
            "patches": int(len(model.patches)),
            "textures": len(textures),
            "bones": len(bones),
            "bone_roots": sum(1 for bone in bones if bone["parent"] is None),
            "trailing_bytes": len(model.trailing),
            "anomalies": len(anomalies),
        },
        "end_id": None if model.end_id is None else model.end_id.hex(),
        "bounding_box": box,
        "textures": textures,
        "bones": bones,
        "anomalies": anomalies,
        "budgets": budget_rows(model, options or Options()),
    }


def bone_tree_lines(bones: list[dict], max_depth: int = MAX_DEPTH, max_lines: int = MAX_BONE_LINES) -> list[str]:
    """The bone tree drawn with box characters, iteratively, within the depth and line caps."""
    children: dict[int | None, list[int]] = {}
    for bone in bones:
        parent = bone["parent"]
        if parent is not None and not 0 <= parent < len(bones):
            parent = None
        children.setdefault(parent, []).append(bone["index"])
    # Descendant counts without recursion: in pre-order a parent precedes its children.
    below = [0] * len(bones)
    for bone in reversed(bones):
        parent = bone["parent"]
        if parent is not None and 0 <= parent < len(bones) and parent < bone["index"]:
            below[parent] += below[bone["index"]] + 1
    lines: list[str] = []
    drawn = 0
    roots = children.get(None, [])
    stack = [(index, "", k == len(roots) - 1, 0) for k, index in reversed(list(enumerate(roots)))]
    while stack:
        index, prefix, last, depth = stack.pop()
        if len(lines) >= max_lines:
            lines.append(f"… and {plural(len(bones) - drawn, 'more bone')} not drawn (see --json)")
            break
        bone = bones[index]
        branch = "└── " if last else "├── "
        count = bone["vertices"]
        lines.append(f"{prefix}{branch}{bone['name'] or '(no name)'}  #{index}, {plural(count, 'vertex', 'vertices')}")
        drawn += 1
        kids = children.get(index, [])
        if not kids:
            continue
        inner = prefix + ("    " if last else "│   ")
        if depth + 1 >= max_depth:
            hidden = below[index]
            lines.append(f"{inner}└── … {plural(hidden, 'deeper bone')} not drawn (see --json)")
            drawn += hidden
            continue
        stack.extend((kid, inner, k == len(kids) - 1, depth + 1) for k, kid in reversed(list(enumerate(kids))))
    return lines


def budget_lines(rows: list[dict]) -> list[str]:
    """The budget table, when any budget is set: option, limit, the file's value, the result."""
    if all(row["limit"] is None for row in rows):
        return []
    width = max(len(row["option"]) for row in rows)
    lines = ["budgets:"]
    for row in rows:
        if row["limit"] is None:
            lines.append(f"  {row['option']:<{width}}  not set")
            continue
        value = "?" if row["value"] is None else ("≥ " if row["at_least"] else "") + str(row["value"])
        where = f"  ({row['set_in']})" if row["set_in"] else ""
        lines.append(f"  {row['option']:<{width}}  {row['limit']:>12}  {value:>14}  {row['result']}{where}")
    return lines


def render(summary: dict) -> str:
    from avalint.reporters import printable

    counts = summary["counts"]
    header = summary["header"]
    out = [
        f"{printable(summary['file'])}: {plural(summary['size'], 'byte')}, AVA version {header['version']}, "
        f"id {header['id']} ({header['id_text']})" + ("" if summary["complete"] else ", NOT fully decoded"),
        f"  vertices {counts['vertices']}, patches {counts['patches']} ({counts['textures']} textured), "
        f"bones {counts['bones']} ({plural(counts['bone_roots'], 'root')}), trailing bytes {counts['trailing_bytes']}",
    ]
    box = summary["bounding_box"]
    if box is None:
        out.append("  bounding box: none (no finite vertex)")
    else:
        low = ", ".join(f"{x:g}" for x in box["min"])
        high = ", ".join(f"{x:g}" for x in box["max"])
        diagonal = "inf" if box["diagonal"] is None else f"{box['diagonal']:g}"
        out.append(f"  bounding box: ({low}) to ({high}), diagonal {diagonal}")
        if box["non_finite_vertices"]:
            left_out = plural(box["non_finite_vertices"], "non-finite vertex", "non-finite vertices")
            out.append(f"    ({left_out} left out)")
    if summary["textures"]:
        out.append("textures:")
        for texture in summary["textures"][:MAX_TEXTURE_LINES]:
            size = "? bytes" if texture["size"] is None else plural(texture["size"], "byte")
            state = "" if texture["decodable"] else " (not decodable)"
            out.append(f"  patch {texture['patch']}: {texture['width']} x {texture['height']}, {size} of RLE{state}")
        if len(summary["textures"]) > MAX_TEXTURE_LINES:
            out.append(f"  … and {plural(len(summary['textures']) - MAX_TEXTURE_LINES, 'more texture')}")
    if summary["bones"]:
        out.append("bones:")
        out.extend("  " + line for line in bone_tree_lines(summary["bones"]))
    out.extend(budget_lines(summary["budgets"]))
    anomalies = summary["anomalies"]
    if anomalies:
        out.append(f"anomalies ({len(anomalies)}; `avalint check` explains them):")
        for anomaly in anomalies[:MAX_ANOMALY_LINES]:
            where = "" if anomaly["offset"] is None else f" at 0x{anomaly['offset']:x}"
            out.append(f"  {anomaly['code']}{where} {anomaly['pointer']}: {anomaly['message']}")
        if len(anomalies) > MAX_ANOMALY_LINES:
            out.append(f"  … and {len(anomalies) - MAX_ANOMALY_LINES} more")
    return "\n".join(out) + "\n"


@click.command(context_settings={"help_option_names": ["-h", "--help"]})
@click.argument("file")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@click.option("--config", "config", metavar="PATH", type=click.Path(dir_okay=False),
              help="Use this configuration file (its budgets) instead of looking for one.")
@click.option("--isolated", is_flag=True, help="Ignore every configuration file.")
@click.option("--profile", "profile", metavar="NAME", help="Lay this configuration profile over the others.")
@click.option("-v", "--verbose", is_flag=True, help="Tracebacks on internal errors.")
def info(file: str, as_json: bool, config: str | None, isolated: bool, profile: str | None, verbose: bool) -> None:
    """Summarize an AVA file: counts, bounding box, textures, the bone tree, anomalies, budgets (- reads stdin)."""
    with reporting_errors(verbose):
        from avalint.commands.common import CommonOptions, resolve
        from avalint.discovery import Source

        run = resolve(CommonOptions(config=config, isolated=isolated, profile=profile))
        options = run.settings_for(Source(file, None if file == "-" else file)).options
        if file == "-":
            data = sys.stdin.buffer.read()
        else:
            from avalint.reading import read_regular

            try:
                data, _ = read_regular(file)
            except OSError as error:
                raise Failure(f"cannot read {file}: {error.strerror or error}") from None
        summary = summarize(data, file, options)
        echo(json.dumps(summary, indent=2) if as_json else render(summary), nl=as_json)
