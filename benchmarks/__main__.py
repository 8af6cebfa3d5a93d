"""``python -m benchmarks``: every figure of the speed targets, beside its anchor, measured in this run."""

from __future__ import annotations

import argparse
import io
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from benchmarks import measure
from benchmarks import workloads as W

ROWS: list[tuple[str, str, str, str, str, str]] = []


def row(figure: str, ours: str, anchor: str, ratio: str, target: str, met: bool | None) -> None:
    verdict = "n/a" if met is None else ("met" if met else "MISSED")
    ROWS.append((figure, ours, anchor, ratio, target, verdict))
    print(f"  {figure}: {ours} | anchor {anchor} | {ratio} | target {target}: {verdict}", flush=True)


def read_speed(path: Path, repeat: int) -> float:
    size = path.stat().st_size
    return size / measure.median_time(path.read_bytes, repeat) / 1e6


def bench_decode(repeat: int) -> None:
    import avalint

    for name, build in (("w1_geometry.ava", W.w1_geometry), ("w2_textures.ava", W.w2_textures)):
        path = W.cached(name, build)
        data = path.read_bytes()

        def decode(data: bytes = data) -> None:
            model = avalint.loads(data)
            for texture in model.patches.textures.values():
                _ = texture.pixels

        speed = len(data) / measure.median_time(decode, repeat) / 1e6
        anchor = read_speed(path, repeat)
        target = "≥ 150 MB/s" if name.startswith("w1") else "(figure only)"
        met = speed >= 150 if name.startswith("w1") else None
        row(f"decode {name} ({len(data) / 1e6:.1f} MB)", f"{speed:.0f} MB/s", f"read {anchor:.0f} MB/s",
            f"{speed / anchor:.2f}× read", target, met)


def bench_w1_check(repeat: int) -> None:
    from avalint.analysis.engine import Settings, check_file

    path = W.cached("w1_geometry.ava", W.w1_geometry)
    size = path.stat().st_size
    settings = Settings.default()
    findings = check_file(path, settings)
    speed = size / measure.median_time(lambda: check_file(path, settings), repeat) / 1e6
    anchor = read_speed(path, repeat)
    row(f"W1 check, {len(settings.selected)} default rules ({len(findings)} findings)", f"{speed:.0f} MB/s",
        f"read {anchor:.0f} MB/s", f"{speed / anchor:.2f}× read", "≥ 150 MB/s", speed >= 150)
    _, base = measure.run_child(
        "import avalint.analysis.engine, avalint.analysis.registry; avalint.analysis.registry.rules()"
    )
    _, peak = measure.run_child(f"from avalint.analysis.engine import check_file; check_file({str(path)!r})")
    net = peak - base
    row("W1 check peak memory, in-process", f"{peak / 1e6:.0f} MB ({net / 1e6:.0f} MB over imports)",
        f"file {size / 1e6:.0f} MB", f"{peak / size:.2f}× file ({net / size:.2f}× net)", "≤ 3× file", peak <= 3 * size)
    # The command itself, text output and all, as a user runs it.
    command = (
        "import sys\nfrom avalint.cli import cli\n"
        f"try:\n    cli(['check', '--isolated', '--no-cache', {str(path)!r}])\nexcept SystemExit:\n    pass"
    )
    _, peak = measure.run_child(command)
    row("W1 avalint check peak memory (command line)", f"{peak / 1e6:.0f} MB", f"file {size / 1e6:.0f} MB",
        f"{peak / size:.2f}× file", "≤ 3× file", peak <= 3 * size)


def _textures():
    import avalint

    model = avalint.loads(W.cached("w2_textures.ava", W.w2_textures).read_bytes())
    return [(t.chunk, t.width, t.height) for _, t in sorted(model.patches.textures.items())]


def bench_w2(repeat: int) -> None:
    from PIL import Image

    from avalint.format.codec import rle

    textures = _textures()
    total = sum(len(chunk) for chunk, _, _ in textures)

    def ours():
        for chunk, width, height in textures:
            rle.scan(chunk, width, height)
            rle.decode_rows(chunk, width, height)

    def pillow():
        for chunk, width, height in textures:
            Image.frombytes("L", (width, 4 * height), chunk, "packbits", "L").tobytes()

    t_ours, t_pil = measure.median_time(ours, repeat), measure.median_time(pillow, repeat)
    ratio = t_pil / t_ours
    row(f"W2 decode + validate 64 textures ({total / 1e6:.1f} MB RLE; native={rle.NATIVE})",
        f"{total / t_ours / 1e6:.0f} MB/s", f"Pillow {total / t_pil / 1e6:.0f} MB/s", f"{ratio:.2f}× Pillow",
        "≥ 0.7× (goal 1.0×)", ratio >= 0.7)


def _libtiff_packbits(planes: np.ndarray) -> tuple[int, bytes]:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(planes, "L").save(buffer, "TIFF", compression="packbits")
    return buffer.tell(), buffer.getvalue()


def bench_canonical(repeat: int) -> None:
    from PIL import Image, TiffImagePlugin

    from avalint.format.codec import rle

    planes = [rle.decode_rows(chunk, w, h) for chunk, w, h in _textures()]
    worst = 0.0
    for plane in planes:
        ours = len(rle.encode_rows(plane))
        _, tiff = _libtiff_packbits(plane)
        image = Image.open(io.BytesIO(tiff))
        assert isinstance(image, TiffImagePlugin.TiffImageFile)
        theirs = sum(image.tag_v2[279])  # StripByteCounts: the PackBits data alone
        worst = max(worst, ours / theirs)
    t_ours = measure.median_time(lambda: [rle.encode_rows(p) for p in planes], repeat)
    t_tiff = measure.median_time(lambda: [_libtiff_packbits(p) for p in planes], repeat)
    row("canonical re-encoding size, worst texture", f"{worst:.4f}× libtiff's bytes", "libtiff PackBits",
        f"{worst:.4f}", "never larger (≤ 1.0)", worst <= 1.0)
    row("canonical re-encoding time, 64 textures", f"{t_ours * 1e3:.0f} ms", f"libtiff {t_tiff * 1e3:.0f} ms",
        f"{t_ours / t_tiff:.2f}× libtiff's time", "≤ 2×", t_ours <= 2 * t_tiff)


def _avalint(*args: str) -> list[str]:
    return [sys.executable, "-m", "avalint", *args]


def _check(*args: str) -> list[str]:
    """``avalint check`` with the benchmarks' configuration (``W.config``), run in the scratch directory:
    the project root, where the cache goes, is then the scratch directory, never the repository."""
    return _avalint("check", "--config", str(W.config()), *args)


def bench_w3(repeat: int) -> None:
    # Run in the scratch directory with --isolated: the project root, where the
    # cache goes, is then the scratch directory, never the repository.
    scratch = W.scratch()
    directory = scratch / "w3"
    if not (directory / "model_1999.ava").exists():
        W.w3_many_files(directory)
    cube = W.cached("cube.ava", W.small_valid)
    cache = scratch / ".avalint_cache"
    if cache.exists():
        shutil.rmtree(cache)
    check = _check("-j", "2", "-q")
    start = measure.command_wall([*check, "--no-cache", str(cube)], repeat, cwd=scratch)
    wall = measure.command_wall([*check, "--no-cache", str(directory)], repeat, cwd=scratch)
    row("W3 avalint check -j 2, 2 000 files, no cache", f"{wall:.2f} s", f"check of a cube {start:.2f} s",
        f"{(wall - start) / 2:.2f} ms/file beyond", "≤ 2 s", wall <= 2.0)
    measure.command_wall([*check, str(directory)], 1, cwd=scratch)  # fills the cache
    warm = measure.command_wall([*check, str(directory)], repeat, cwd=scratch)
    row("W3 again, unchanged, with the cache", f"{warm:.2f} s", f"check of a cube {start:.2f} s",
        f"{(warm - start) / 2:.2f} ms/file beyond", "(figure only)", None)
    shutil.rmtree(cache, ignore_errors=True)


def _pillow_decode_time(repeat: int) -> float:
    from PIL import Image

    textures = _textures()

    def pillow():
        for chunk, width, height in textures:
            Image.frombytes("L", (width, 4 * height), chunk, "packbits", "L").tobytes()

    return measure.cpu_time(pillow, repeat)


def bench_cli(repeat: int) -> None:
    """The command as users run it (no cache, json to a file) beside the in-process ``avalint.check``.

    In CPU time (user + system): wall time on a machine shared with other work
    moves by several times from run to run, the CPU a command takes does not.
    """
    import avalint

    scratch = W.scratch()
    check = _check("--no-cache", "--output-format", "json", "-o", str(scratch / "cli.json"))
    cube_path = W.cached("cube.ava", W.small_valid)
    cube = [*check, str(cube_path)]
    for name, build in (("w1_geometry.ava", W.w1_geometry), ("w2_textures.ava", W.w2_textures)):
        path = W.cached(name, build)
        avalint.check(path)
        inside = measure.cpu_time(lambda path=path: avalint.check(path), repeat)
        # The file's command and a cube's in turn: the start-up subtracted is the one of the same moment.
        # Beside them, a script making the same call once (a fresh process, as the command is), and a cube's.
        (beyond, start), (fresh, _) = measure.commands_beyond(
            [([*check, str(path)], cube), (_api_once(path), _api_once(cube_path))], repeat, cwd=scratch
        )
        row(f"  check of a cube (start-up of the command line), CPU, beside {name}", f"{start:.2f} s", "-", "-",
            "(figure only)", None)
        row(f"{name} avalint check (command line), CPU beyond start-up", f"{beyond:.2f} s",
            f"avalint.check {inside:.2f} s", f"{beyond / inside:.2f}× in-process", "≤ 1.1×", beyond <= 1.1 * inside)
        row(f"  {name}: the same beside a script calling avalint.check once, its start-up subtracted alike",
            f"{beyond:.2f} s", f"avalint.check, first call {fresh:.2f} s", f"{beyond / fresh:.2f}× in-process",
            "(figure only)", None)
        _where_it_goes(name, [*check, str(path)], lambda path=path: avalint.check(path), repeat, scratch, cube)
        if name.startswith("w1"):
            speed = path.stat().st_size / beyond / 1e6
            anchor = path.stat().st_size / measure.cpu_time(path.read_bytes, repeat) / 1e6
            row("W1 avalint check (command line), CPU, start-up subtracted", f"{speed:.0f} MB/s",
                f"read {anchor:.0f} MB/s", f"{speed / anchor:.3f}× read", "≥ 0.15×", speed >= 0.15 * anchor)
        else:
            pillow = _pillow_decode_time(repeat)
            row("W2 avalint check (command line, default rules), CPU, start-up subtracted", f"{beyond:.2f} s",
                f"Pillow decoding the rows {pillow:.2f} s", f"{pillow / beyond:.2f}× Pillow", "≥ 1.0×",
                pillow >= beyond)


def _api_once(path: Path) -> list[str]:
    """A script that checks ``path`` with one call of ``avalint.check``: the API as the command runs, in a
    fresh process whose memory is all touched for the first time."""
    return [sys.executable, "-c", "import sys, avalint; avalint.check(sys.argv[1])", str(path)]


def _where_it_goes(name: str, command: list[str], inside, repeat: int, scratch: Path, cube: list[str]) -> None:
    """The command line beyond start-up split into user time, system time and page faults, beside the
    in-process call's: a fresh process touches every page of its memory for the first time."""
    user, system, faults = measure.usage_beyond(command, cube, repeat, cwd=scratch)
    in_user, in_system, in_faults = measure.usage(inside, repeat)
    row(f"  {name}: user time beyond start-up (command line)", f"{user:.2f} s", f"avalint.check {in_user:.2f} s",
        f"{user / in_user:.2f}× in-process", "(figure only)", None)
    row(f"  {name}: system time and page faults beyond start-up (command line)",
        f"{system:.2f} s, {faults:,} faults".replace(",", " "),
        f"avalint.check {in_system:.2f} s, {in_faults:,} faults".replace(",", " "), "-", "(figure only)", None)


def bench_many(repeat: int) -> None:
    """W3 and W4 (many small files) through the command line with -j 2, beside one file's start-up.

    W3 in wall time as users see it; W4's cost per file and core in CPU time
    (the command's and its workers'), steady on a shared machine.
    """
    scratch = W.scratch()
    cube = W.cached("cube.ava", W.small_valid)
    check = _check("--no-cache", "-j", "2", "-q")
    start = measure.command_wall([*check, str(cube)], repeat, cwd=scratch)
    w3 = scratch / "w3"
    if not (w3 / "model_1999.ava").exists():
        W.w3_many_files(w3)
    wall = measure.command_wall([*check, str(w3)], repeat, cwd=scratch)
    row("W3 avalint check -j 2, 2 000 files", f"{wall:.2f} s", f"check of a cube {start:.2f} s",
        f"{wall / start:.2f}× start-up", "≤ 2.5×", wall <= 2.5 * start)
    w4 = W.w4_many_files(scratch / "w4")
    start = measure.command_cpu([*check, str(cube)], repeat, cwd=scratch)
    cpu = measure.command_cpu([*check, str(w4)], 1, cwd=scratch)  # once: it is the longest figure
    per_file = (cpu - start) / W.W4_FILES * 1e3
    row(f"W4 avalint check -j 2, {W.W4_FILES:,} small files, CPU (one run)".replace(",", " "), f"{cpu:.1f} s",
        f"check of a cube {start:.2f} s", f"{per_file:.2f} ms per file per core beyond start-up", "≤ 0.4 ms",
        per_file <= 0.4)


def bench_fix(repeat: int) -> None:
    """``avalint fix`` on W1 with one safe fix (a wrong end id): peak memory and CPU beside ``check``'s."""
    scratch = W.scratch()
    path = W.cached("w1_end_id.ava", W.w1_wrong_end_id)
    size = path.stat().st_size
    out = scratch / "w1_fixed.ava"
    fix = _avalint("fix", "--isolated", "-q", str(path), "-o", str(out))
    command = f"import sys\nfrom avalint.cli import cli\ntry:\n    cli({fix[3:]!r})\nexcept SystemExit:\n    pass"
    _, peak = measure.run_child(command)
    row("W1 avalint fix, one safe fix (end id), peak memory", f"{peak / 1e6:.0f} MB", f"file {size / 1e6:.0f} MB",
        f"{peak / size:.2f}× file", "≤ 3× file", peak <= 3 * size)
    fixing = measure.command_cpu(fix, repeat, cwd=scratch)
    checking = measure.command_cpu(_check("--no-cache", "-q", str(path)), repeat, cwd=scratch)
    row("W1 avalint fix, one safe fix (end id), CPU", f"{fixing:.2f} s", f"avalint check {checking:.2f} s",
        f"{fixing / checking:.2f}× check", "≤ 2× check", fixing <= 2 * checking)


def bench_hostile(repeat: int) -> None:
    from avalint.analysis.engine import check_file

    # Start-up here is that of the check command itself (interpreter, numpy, the rule
    # modules), measured on the smallest valid file, so "beyond" is what the hostile
    # content costs.
    cube = W.cached("cube.ava", W.small_valid)
    start = measure.command_wall(_avalint("check", "--no-cache", "-q", str(cube)), repeat)
    _, base = measure.run_child(f"from avalint.analysis.engine import check_file; check_file({str(cube)!r})")
    for name, build in (("hostile_vertices.ava", W.hostile_vertex_count), ("hostile_texture.ava", W.hostile_texture)):
        path = W.cached(name, build)
        wall = measure.command_wall(_avalint("check", "--no-cache", "-q", str(path)), repeat)
        _, peak = measure.run_child(f"from avalint.analysis.engine import check_file; check_file({str(path)!r})")
        beyond = wall - start
        net = peak - base
        inside = measure.median_time(lambda path=path: check_file(path), repeat)
        row(f"hostile {name} ({path.stat().st_size} bytes)",
            f"{beyond:+.3f} s beyond start-up ({inside * 1e3:.1f} ms in-process), {net / 1e6:+.1f} MB",
            f"check of a cube {start:.2f} s, {base / 1e6:.0f} MB", "-", "< 0.2 s and < 50 MB",
            beyond < 0.2 and net < 50e6)


def bench_crowd(repeat: int) -> None:
    """AVA206's search on 1 M vertices, without and with a crowd of 5 700 identical ones (issue 8, item 13)."""
    import avalint
    from avalint.analysis.facts import Facts
    from avalint.analysis.rule import Options

    seconds = {}
    for crowd in (0, 5_700):
        path = W.cached(f"h1_vertices_{crowd}.ava", lambda crowd=crowd: W.h1_vertices(crowd=crowd))
        model = avalint.loads(path.read_bytes())
        seconds[crowd] = measure.median_time(lambda model=model: Facts(model, Options()).coincident_with, repeat)
    row(
        "H1 AVA206 search, 1 M vertices, crowd of 5 700 identical",
        f"{seconds[5_700]:.2f} s",
        f"no crowd {seconds[0]:.2f} s",
        f"{seconds[5_700] / seconds[0]:.2f}× no crowd",
        "≤ 2× no crowd",
        seconds[5_700] <= 2 * seconds[0],
    )


def bench_bones(repeat: int) -> None:
    """Decode and check 100 000 small bones (issue 8, item 14): time and peak memory."""
    from avalint.analysis.engine import check_bytes

    path = W.cached("h2_bones.ava", W.h2_bones)
    data = path.read_bytes()
    wall = measure.median_time(lambda: check_bytes(data), repeat)
    anchor = read_speed(path, repeat)
    _, base = measure.run_child(
        "import avalint.analysis.engine, avalint.analysis.registry; avalint.analysis.registry.rules()"
    )
    _, peak = measure.run_child(f"from avalint.analysis.engine import check_file; check_file({str(path)!r})")
    row(
        f"H2 decode + check 100 000 bones ({len(data) / 1e6:.1f} MB)",
        f"{wall:.2f} s, {(peak - base) / 1e6:.0f} MB over imports",
        f"read {anchor:.0f} MB/s",
        f"{len(data) / wall / 1e6:.1f} MB/s",
        "≈ 1 s",
        wall <= 1.5,
    )


def bench_findings(repeat: int) -> None:
    """2 000 000 findings (1 000 000 coincident, unused vertices, no patch) through `check -q` (issue 27,
    item 2): wall time and peak memory of the whole command, and the bytes a held finding costs."""
    import gc
    import tracemalloc

    import avalint
    from avalint.analysis.engine import check_bytes
    from avalint.format.model import Model

    path = W.cached("crowd_1m.ava", lambda: avalint.dumps(Model(vertices=np.zeros((1_000_000, 3), np.float32))))
    code = (
        "import sys; from avalint.cli import main\n"
        f"sys.argv = ['avalint', 'check', '-q', '--isolated', '--no-cache', {str(path)!r}]\n"
        "try:\n    main()\nexcept SystemExit:\n    pass"
    )
    runs = [measure.run_child(code) for _ in range(max(1, min(repeat, 3)))]
    wall = sorted(run[0] for run in runs)[len(runs) // 2]
    peak = max(run[1] for run in runs)
    row("check -q of 1 M coincident unused vertices (2 M findings)", f"{wall:.1f} s, {peak / 1e6:.0f} MB",
        "before: 45-59 s, 2.3 GB", f"{peak / 2e6:.0f} B per finding", "≤ 20 s and ≤ 600 MB",
        wall <= 20 and peak <= 600e6)
    small = avalint.dumps(Model(vertices=np.zeros((100_000, 3), np.float32)))
    gc.collect()
    tracemalloc.start()
    held = check_bytes(small)
    gc.collect()
    size = tracemalloc.get_traced_memory()[0] / len(held)
    tracemalloc.stop()
    row("a held finding (AVA205/AVA206 of 100 000 vertices, every one held)", f"{size:.0f} B",
        "before: about 1.2 KB", "-", "≤ 150 B", size <= 150)
    bench_salvage_crowd(path)


def bench_salvage_crowd(path: Path) -> None:
    """`fix --salvage` of the crowd file cut at three quarters (issue 27, item 2: the findings on the
    kept vertices), beside `check -q` of the same cut file in the same run."""
    with tempfile.TemporaryDirectory() as scratch:
        cut = Path(scratch) / "cut.ava"
        data = path.read_bytes()
        cut.write_bytes(data[: len(data) * 3 // 4])
        size = cut.stat().st_size
        del data

        def command(*arguments: str) -> str:
            return (
                "import sys; from avalint.cli import main\n"
                f"sys.argv = ['avalint', *{arguments!r}, '--isolated', {str(cut)!r}]\n"
                "try:\n    main()\nexcept SystemExit:\n    pass"
            )

        check_wall, _ = measure.run_child(command("check", "-q", "--no-cache"))
        wall, peak = measure.run_child(command("fix", "--salvage"))
    row(f"fix --salvage of it cut at {size / 1e6:.0f} MB (the findings on the kept vertices)",
        f"{wall:.1f} s, {peak / 1e6:.0f} MB", f"check -q {check_wall:.1f} s", f"{wall / check_wall:.1f}×",
        "before: 21-26 s, 2.0 GB", None)


def bench_bones_ratio(repeat: int) -> None:
    """`check` of 100 000 bones against `check` of the same cube with one bone (issue 27, item 14): the
    command's CPU time (steady when other work shares the cores), then the in-process check beside a file
    of about the same size with one bone, where the per-bone work shows alone."""
    import avalint
    from avalint.analysis.engine import check_bytes
    from avalint.format import samples

    many_path = W.cached("h2_bones.ava", W.h2_bones)
    one_path = W.cached("h2_one_bone.ava", lambda: W.h2_bones(1))
    check = [sys.executable, "-m", "avalint", "check", "-q", "--isolated", "--no-cache"]
    many = measure.command_cpu([*check, str(many_path)], repeat)
    one = measure.command_cpu([*check, str(one_path)], repeat)
    row("check of 100 000 bones, whole command (CPU)", f"{many:.2f} s", f"one bone {one:.2f} s",
        f"{many / one:.1f}×", "≤ 5× (was 13.7×)", many <= 5 * one)
    model = samples.grid(158, 158)  # 24 964 patches: about the size of H2
    model.bones = samples.bones_covering(len(model.vertices), 1)
    same_size = avalint.dumps(model)
    bones = many_path.read_bytes()
    inside = measure.median_time(lambda: check_bytes(bones), repeat)
    single = measure.median_time(lambda: check_bytes(same_size), repeat)
    row(f"in-process check of 100 000 bones ({len(bones) / 1e6:.1f} MB)", f"{inside:.2f} s",
        f"one bone, {len(same_size) / 1e6:.1f} MB of patches: {single:.3f} s", f"{inside / single:.0f}×",
        "(figure only)", None)


def bench_fix_memory(repeat: int) -> None:
    """Peak memory of `fix` on textures that expand 64 : 1 (issue 8, item 15)."""
    path = W.cached("h3_expanding_textures.ava", W.h3_expanding_textures)
    size = path.stat().st_size
    pixels = 32 * 512 * 512 * 4
    _, base = measure.run_child(
        "import avalint.repair.fixer, avalint.analysis.registry; avalint.analysis.registry.rules()"
    )
    _, peak = measure.run_child(
        f"from avalint.repair.fixer import fix_bytes; fix_bytes(open({str(path)!r}, 'rb').read())"
    )
    net = peak - base
    row(
        f"H3 fix peak memory, 32 textures of 512 × 512 at 64 : 1 ({size / 1e6:.1f} MB file)",
        f"{net / 1e6:.0f} MB over imports",
        f"pixels {pixels / 1e6:.0f} MB",
        f"{net / pixels:.2f}× pixels",
        "< 1× pixels",
        net < pixels,
    )


def bench_startup(repeat: int) -> None:
    ours = measure.command_wall(_avalint("--version"), repeat)
    numpy = measure.command_wall([sys.executable, "-c", "import numpy"], repeat)
    row(
        "avalint --version start-up",
        f"{ours * 1e3:.0f} ms",
        f"import numpy {numpy * 1e3:.0f} ms",
        f"{ours / numpy:.2f}×",
        "≤ 1.3×",
        ours <= 1.3 * numpy,
    )


def bench_salvage(repeat: int) -> None:
    from benchmarks import salvage

    salvage.run(row)
    salvage.large_file(row, W.cached("w1_geometry.ava", W.w1_geometry).read_bytes())


def bench_export(repeat: int) -> None:
    from benchmarks import export

    export.run(repeat, row, W.cached("w1_geometry.ava", W.w1_geometry).read_bytes())


def bench_render(repeat: int) -> None:
    # Both commands as a user runs them, in the scratch directory (no configuration, no cache).
    scratch = W.scratch()
    path = W.cached("w1_geometry.ava", W.w1_geometry)
    out = scratch / "w1.png"
    check = measure.command_wall(_check("--no-cache", "-q", str(path)), repeat, cwd=scratch)
    render = measure.command_wall(_avalint("render", "--isolated", str(path), "-o", str(out)), repeat, cwd=scratch)
    row(
        "W1 avalint render, 800 × 800 (250 000 patches)",
        f"{render:.2f} s",
        f"avalint check {check:.2f} s",
        f"{render / check:.2f}× check",
        "≤ 3× check",
        render <= 3 * check,
    )


def bench_textures(repeat: int) -> None:
    scratch = W.scratch()
    path = W.cached("w2_textures.ava", W.w2_textures)
    out = scratch / "w2-textures"
    ours = measure.command_wall(_avalint("textures", "--isolated", str(path), "-o", str(out)), repeat, cwd=scratch)
    anchor = (
        "import io, avalint\nfrom PIL import Image\n"
        f"model = avalint.loads(open({str(path)!r}, 'rb').read())\n"
        "for texture in model.patches.textures.values():\n"
        "    Image.fromarray(texture.pixels, 'RGBA').save(io.BytesIO(), 'PNG', compress_level=6)\n"
    )
    theirs = measure.command_wall([sys.executable, "-c", anchor], repeat, cwd=scratch)
    row(
        "W2 avalint textures, 64 × 512² to PNG",
        f"{ours:.2f} s",
        f"decode + Pillow PNG {theirs:.2f} s",
        f"{ours / theirs:.2f}×",
        "≤ 1.5×",
        ours <= 1.5 * theirs,
    )


def bench_html(repeat: int) -> None:
    corpus = Path(__file__).resolve().parent.parent / "corpus"
    scratch = W.scratch()
    report = scratch / "corpus-report.html"
    files = len(list(corpus.rglob("*.ava")))
    check = [*_check("--no-cache", "-q", str(corpus)), "--output-format"]
    html = measure.command_wall([*check, "html", "-o", str(report)], repeat, cwd=scratch)
    text = measure.command_wall([*check, "text", "-o", str(scratch / "corpus-report.txt")], repeat, cwd=scratch)
    row(
        f"HTML report of corpus/ ({files} files)",
        f"{html:.2f} s, {report.stat().st_size / 1e3:.0f} kB",
        f"text report {text:.2f} s",
        f"{html / text:.2f}× text",
        "(figure only)",
        None,
    )
    # 2 000 files with findings: thumbnails for the first 200 only, the rest listed with their counts.
    many = scratch / "w3-findings"
    if not (many / "model_1999.ava").exists():
        W.w3_many_files(many, findings=True)
    check = [*_check("--no-cache", "-q", "-j", "2", str(many)), "--output-format"]
    html = measure.command_wall([*check, "html", "-o", str(report)], repeat, cwd=scratch)
    text = measure.command_wall([*check, "text", "-o", str(scratch / "many-report.txt")], repeat, cwd=scratch)
    row(
        "HTML report of 2 000 files with findings (200 thumbnails)",
        f"{html:.2f} s, {report.stat().st_size / 1e6:.1f} MB",
        f"text report {text:.2f} s",
        f"{html / text:.2f}× text",
        "(figure only)",
        None,
    )


def bench_heap(repeat: int) -> None:
    from benchmarks import heap

    heap.run(row)


def bench_scale(repeat: int) -> None:
    from benchmarks import scale

    scale.run(repeat, row)


BENCHES = {
    "decode": bench_decode,
    "w1": bench_w1_check,
    "w2": bench_w2,
    "canonical": bench_canonical,
    "w3": bench_w3,
    "cli": bench_cli,
    "many": bench_many,
    "hostile": bench_hostile,
    "startup": bench_startup,
    "salvage": bench_salvage,
    "crowd": bench_crowd,
    "bones": bench_bones,
    "findings": bench_findings,
    "bones-ratio": bench_bones_ratio,
    "fixmem": bench_fix_memory,
    "heap": bench_heap,
    "fix": bench_fix,
    "render": bench_render,
    "export": bench_export,
    "textures": bench_textures,
    "html": bench_html,
    "scale": bench_scale,
}


PERFORMANCE = Path(__file__).resolve().parent.parent / "docs" / "performance.md"
TABLE_START, TABLE_END = "<!-- benchmarks:table -->", "<!-- /benchmarks:table -->"


def markdown(rows: list[tuple[str, str, str, str, str, str]]) -> str:
    """The figures of this run as the performance page's table: each target beside its anchor, met or missed."""
    lines = ["| Figure | avalint | Anchor (same run) | Ratio | Target | |", "|---|---|---|---|---|---|"]
    lines += ["| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |" for cells in rows]
    return "\n".join(lines) + "\n"


def machine(seconds: float) -> str:
    """The machine and the run the figures come from, in one sentence."""
    import platform

    import numpy

    import avalint.format.codec.rle as rle

    try:
        from PIL import __version__ as pillow
    except ImportError:  # the bench extra is missing: its anchors failed and say so
        pillow = "missing"
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(time.time() - seconds))
    return (
        f"Measured on {started} ({seconds:.0f} s in all) on {platform.system()} {platform.machine()}, "
        f"{os.cpu_count()} CPUs ({platform.processor() or 'processor not named'}), "
        f"Python {platform.python_version()}, numpy {numpy.__version__}, Pillow {pillow}, "
        f"native PackBits {'built' if rle.NATIVE else 'missing'}; load average {load:.1f} at the end.\n"
    )


def update_docs(table: str, seconds: float, page: Path = PERFORMANCE) -> None:
    """Replace what stands between the performance page's benchmark markers with the machine and ``table``."""
    text = page.read_text(encoding="utf-8")
    start, end = text.index(TABLE_START) + len(TABLE_START), text.index(TABLE_END)
    page.write_text(text[:start] + "\n" + machine(seconds) + "\n" + table + text[end:], encoding="utf-8")


def arguments() -> argparse.ArgumentParser:
    """The command line of ``python -m benchmarks``."""
    parser = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    parser.add_argument("only", nargs="*", choices=[*BENCHES, []], help="figures to measure (default: all)")
    parser.add_argument("--repeat", type=int, default=5, help="runs per figure; the median is printed")
    parser.add_argument("--markdown", metavar="FILE", type=Path, help="also write the figures as a Markdown table")
    parser.add_argument("--update-docs", action="store_true",
                        help="replace docs/performance.md's table with this run's figures and machine")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = arguments().parse_args(argv)
    started = time.perf_counter()
    for name in args.only or BENCHES:
        print(f"[{name}]", flush=True)
        try:
            BENCHES[name](args.repeat)
        except Exception as error:  # a missing piece is reported, the other figures still run
            row(name, f"failed: {type(error).__name__}: {error}", "-", "-", "-", False)
    print(f"\n{'figure':<62} {'avalint':<34} {'anchor':<26} {'ratio':<24} {'target':<22} verdict")
    for figure, ours, anchor, ratio, target, verdict in ROWS:
        print(f"{figure:<62} {ours:<34} {anchor:<26} {ratio:<24} {target:<22} {verdict}")
    print(f"\n({time.perf_counter() - started:.0f} s; cpu count {os.cpu_count()})")
    table = markdown(ROWS)
    if args.markdown is not None:
        args.markdown.write_text(table, encoding="utf-8")
    if args.update_docs:
        update_docs(table, time.perf_counter() - started)
    return 0


if __name__ == "__main__":
    sys.exit(main())
