"""Salvage figures (SPEC §9): cut files and corrupted counts over 1 000 varied models each.

``python -m benchmarks salvage`` prints them with the large-file figures;
``python -m benchmarks.salvage --models 200`` prints the two sets alone, on
fewer models. Every miss of the corrupted counts is classified by kind of
count and cause; for the ambiguous ones (R16: the original reading and another
share the fewest findings), the findings of both readings are shown.
"""

from __future__ import annotations

import argparse
import struct
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

import avalint
from avalint.core.wording import plural
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.model import Layout
from avalint.repair.salvage import SalvageReport, salvage_bytes

MODELS = 1000
Row = Callable[[str, str, str, str, str, "bool | None"], None]


def varied_model(rng: np.random.Generator) -> bytes:
    """A grid of 1-16 x 1-16 patches with uneven heights, textures on some patches, 0-24 bones."""
    model = samples.grid(int(rng.integers(1, 17)), int(rng.integers(1, 17)), header_id=rng.bytes(4))
    vertices = model.vertices.copy()
    vertices[:, 2] = rng.normal(0, 1, len(vertices)).astype(np.float32)
    model = avalint.format.model.Model(vertices=vertices, patches=samples.patches_for(vertices, model.patches.corners),
                                header_id=model.header_id, reserved=rng.bytes(4))
    textured = rng.random(len(model.patches)) < rng.choice([0.0, 0.1, 0.5])
    images = {int(i): samples.mixed(int(rng.integers(1, 33)), int(rng.integers(3, 17)), seed=int(i))
              for i in np.flatnonzero(textured)}
    model = samples.with_textures(model, images)
    bones = int(rng.choice([0, 0, 1, 4, 24]))
    if bones:
        model.bones = samples.bones_covering(len(model.vertices), bones, chain=bool(rng.integers(2)))
    return avalint.dumps(model)


def layout_of(data: bytes) -> Layout:
    layout = avalint.loads(data).layout
    assert layout is not None  # a decoded model has one
    return layout


def complete_before(data: bytes, cut: int) -> int:
    """Records (vertices, patches whose corners index kept vertices, bones) wholly before ``cut``."""
    model = avalint.loads(data)
    layout = layout_of(data)
    first = L.HEADER_SIZE + L.COUNT_SIZE  # the first vertex
    vertices = max(0, min(len(model.vertices), (cut - first) // L.VERTEX_SIZE))
    ends = [start + L.PATCH_SIZE + (L.TEXTURE_SIZE_FIELD + len(model.patches.textures[i].chunk)
                                    if i in model.patches.textures else 0)
            for i, start in enumerate(layout.patch_offsets.tolist())]
    patches = sum(end <= cut for end in ends) if vertices == len(model.vertices) else 0
    assert layout.reserved_offset is not None
    reserved = cut >= layout.reserved_offset + L.RESERVED_SIZE
    bones = sum(bone.end <= cut for bone in layout.bones) if reserved else 0
    return vertices + patches + bones


def kept_records(out: bytes | None) -> tuple[int, bool]:
    if out is None:
        return 0, True
    model = avalint.loads(out)
    return len(model.vertices) + len(model.patches) + len(model.bones), model.complete


def cut_files(seed: int = 1997, models: int = MODELS) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    complete = kept = whole = written = 0
    for _ in range(models):
        data = varied_model(rng)
        cut = int(rng.integers(0, len(data)))
        out, _ = salvage_bytes(data[:cut])
        complete += complete_before(data, cut)
        records, decodes = kept_records(out)
        kept += records
        written += out is not None
        whole += out is not None and decodes
    return {"recovered": kept / complete, "decodes": whole / written, "written": written}


def count_fields(data: bytes) -> list[tuple[str, int]]:
    """Every count field of a valid file: (kind, offset)."""
    layout = layout_of(data)
    assert layout.patch_count_offset is not None
    return [("vertices", L.HEADER_SIZE), ("patches", layout.patch_count_offset),
            *(("texture size", offset) for offset in layout.texture_size_offsets.values()),
            *(("bone vertices", bone.count_offset) for bone in layout.bones)]


BOUNDED = ("more than", "the walks")  # how the verdict of a search the bounds stopped begins


def miss(report: SalvageReport, original: int, restored: bool) -> str:
    """Why salvage did not give the original back.

    ``wrong value``: a value other than the original was taken (never allowed);
    ``ambiguous``: the original and another value work and share the fewest
    findings (R16 takes none); ``undecided``: the bounds of §9 stopped the search
    first; ``original not found``: the original, which works, was ruled out by
    the cheap checks or not decoded; ``no search``: the count was not searched.
    """
    search = report.search
    if restored:
        return "wrong value"
    if search is None:
        return "no search"
    if search.verdict.startswith(BOUNDED):
        return "undecided"
    if original not in search.values:
        return "original not found"
    return "ambiguous" if search.working >= 2 else "other"


@dataclass
class Counted:
    """The corrupted-count run: trials and misses by kind of count, times."""

    trials: Counter[str] = field(default_factory=Counter)
    restored: Counter[str] = field(default_factory=Counter)
    chosen: Counter[str] = field(default_factory=Counter)  # restored exactly by R16, among several working
    misses: Counter[tuple[str, str]] = field(default_factory=Counter)
    ties: Counter[str] = field(default_factory=Counter)  # kind: what the tied readings' findings are
    megabytes: float = 0.0
    salvage_s: float = 0.0
    check_s: float = 0.0

    @property
    def share(self) -> float:
        return sum(self.restored.values()) / sum(self.trials.values())


def findings(data: bytes) -> Counter[str]:
    """R16's count of a reading, by code: the default rules, every severity, group 6 left out."""
    return Counter(d.code for d in avalint.check(data, ignore=["AVA6"]))


def tie(damaged: bytes, offset: int, original: int, report: SalvageReport) -> str:
    """What the original reading and another with as few findings each report, e.g.
    ``AVA505 x1 / AVA501 x1`` (the original's findings, then the other's)."""
    assert report.search is not None
    counts = {c.value: c.findings for c in report.search.candidates}
    other = next(v for v, n in counts.items() if v != original and n == counts[original])

    def codes(value: int) -> str:
        candidate = bytearray(damaged)
        struct.pack_into("<i", candidate, offset, value)
        found = findings(bytes(candidate))
        return ", ".join(f"{code} x{n}" for code, n in sorted(found.items())) or "none"

    return f"{codes(original)} / {codes(other)}"


def corrupted_counts(seed: int = 1998, models: int = MODELS) -> Counted:
    from avalint.analysis.engine import check_bytes

    rng = np.random.default_rng(seed)
    counted = Counted()
    for _ in range(models):
        data = varied_model(rng)
        fields = count_fields(data)
        kind, offset = fields[int(rng.integers(len(fields)))]
        bad = int(rng.integers(-(2**31), -1)) if rng.integers(2) else int(rng.integers(len(data), 2**31 - 1))
        damaged = bytearray(data)
        struct.pack_into("<i", damaged, offset, bad)
        start = time.perf_counter()
        out, report = salvage_bytes(bytes(damaged))
        counted.salvage_s += time.perf_counter() - start
        start = time.perf_counter()
        check_bytes(data)
        counted.check_s += time.perf_counter() - start
        counted.megabytes += len(data) / 1e6
        counted.trials[kind] += 1
        if out == data:
            counted.restored[kind] += 1
            counted.chosen[kind] += report.search is not None and report.search.working >= 2
            continue
        original = struct.unpack_from("<i", data, offset)[0]
        why = miss(report, original, report.outcome == "restored")
        counted.misses[kind, why] += 1
        if why == "ambiguous":
            counted.ties[f"{kind}: {tie(bytes(damaged), offset, original, report)}"] += 1
    return counted


def corrupted_rows(row: Row, counted: Counted, models: int) -> None:
    """The corrupted-count figures: restored exactly (by kind), the misses by kind and cause, the ties."""
    trials = sorted(counted.trials.items())
    by_kind = ", ".join(f"{kind} {counted.restored[kind] / n:.1%} of {n}" for kind, n in trials)
    row(f"salvage of {models} models with one count corrupted: restored exactly", f"{counted.share:.2%}",
        by_kind, "-", "≥ 95 %", counted.share >= 0.95)
    chosen = sum(counted.chosen.values())
    row("  of which several values work and R16 takes the original (fewest findings)", plural(chosen, "file"),
        ", ".join(f"{kind} {n}" for kind, n in sorted(counted.chosen.items()) if n) or "-", "-", "(figure only)", None)
    misses = sum(counted.misses.values())
    wrong = sum(n for (_, why), n in counted.misses.items() if why == "wrong value")
    causes = ", ".join(f"{kind}: {why} {n}" for (kind, why), n in sorted(counted.misses.items())) or "-"
    row("  misses reported ambiguous or cut, never a wrong 'restored'", f"{misses - wrong} of {misses}", causes,
        "-", "every miss", wrong == 0)
    for reading, n in sorted(counted.ties.items()):
        kind, found = reading.split(": ", 1)
        row(f"    ambiguous {kind}: findings of the original / of a reading with as many", found,
            plural(n, "file"), "-", "(figure only)", None)
    ratio = counted.salvage_s / counted.check_s
    row("salvage time per MB (corrupted counts)", f"{counted.salvage_s / counted.megabytes * 1e3:.0f} ms/MB",
        f"check {counted.check_s / counted.megabytes * 1e3:.0f} ms/MB", f"{ratio:.2f}× check", "≤ 2× check",
        ratio <= 2)


def large_file(row: Row, data: bytes) -> None:
    """Seconds to salvage a large file with its vertex count corrupted, and cut in half."""
    damaged = bytearray(data)
    struct.pack_into("<i", damaged, L.HEADER_SIZE, -1)
    start = time.perf_counter()
    out, _ = salvage_bytes(bytes(damaged))
    count = time.perf_counter() - start
    start = time.perf_counter()
    salvage_bytes(data[: len(data) // 2])
    cut = time.perf_counter() - start
    megabytes = f"{len(data) / 1e6:.0f} MB"
    row(f"salvage W1 ({megabytes}), vertex count -1", f"{count:.1f} s", f"restored exactly: {out == data}", "-",
        "seconds", out == data and count < 10)
    row(f"salvage W1 ({megabytes}) cut in half", f"{cut:.1f} s", "-", "-", "seconds", cut < 10)


def run(row: Row, models: int = MODELS) -> Counted:
    """The cut-file and corrupted-count figures, one ``row`` each (figure, ours, anchor, ratio, target, met)."""
    cut = cut_files(models=models)
    row(f"salvage of {models} models cut at a random offset: complete records kept", f"{cut['recovered']:.2%}",
        "records complete before the cut", "-", "100 %", cut["recovered"] >= 1.0)
    row(f"salvage of {models} cut models: outputs that decode fully", f"{cut['decodes']:.2%}",
        f"{cut['written']} written (the rest cut in the header)", "-", "100 %", cut["decodes"] >= 1.0)
    counted = corrupted_counts(models=models)
    corrupted_rows(row, counted, models)
    return counted


def print_row(figure: str, ours: str, anchor: str, ratio: str, target: str, met: bool | None) -> None:
    verdict = "n/a" if met is None else ("met" if met else "MISSED")
    print(f"{figure}: {ours} | {anchor} | {ratio} | target {target}: {verdict}", flush=True)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(prog="python -m benchmarks.salvage", description=__doc__)
    parser.add_argument("--models", type=int, default=MODELS, help="models in each set (default: %(default)s)")
    run(print_row, parser.parse_args().models)
