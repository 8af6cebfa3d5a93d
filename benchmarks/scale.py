"""The scale figures: choosing W4's files (a list, --changed-since), W4 on a local Dask cluster, from a tar
archive and from memory://, a hung file."""

from __future__ import annotations

import os
import subprocess
import sys
import tarfile
from collections.abc import Callable
from pathlib import Path

from benchmarks import measure
from benchmarks import workloads as W

HUNG = 200  # files in the hung-file figure


def _avalint(*args: str) -> list[str]:
    # The benchmarks' configuration, not --isolated: the scratch directory is usually gitignored, and a
    # walk that respects .gitignore would find no file there.
    return [sys.executable, "-m", "avalint", "check", "--config", str(W.config()), "-q", "--no-cache", *args]


def w4() -> Path:
    return W.w4_many_files(W.scratch() / "w4")


def listed(directory: Path) -> Path:
    """W4's names in a file, one a line, as ``git ls-files`` would write them."""
    path = directory.parent / "w4.list"
    if not path.exists():
        path.write_text("".join(f"w4/{name}\n" for name in sorted(os.listdir(directory))))
    return path


def repository(directory: Path, changed: int = 10) -> Path:
    """W4 committed in a git repository, ``changed`` of its files edited since."""
    git = ["git", "-c", "user.name=bench", "-c", "user.email=bench@example.org", "-c", "commit.gpgsign=false"]
    if not (directory / ".git").exists():
        subprocess.run([*git, "init", "-q", "-b", "main"], cwd=directory, check=True)
        subprocess.run([*git, "add", "-A"], cwd=directory, check=True)
        subprocess.run([*git, "commit", "-q", "-m", "W4"], cwd=directory, check=True)
    other = (directory / "model_0000.ava").read_bytes()  # the textured one: the others are cubes
    for index in range(1, changed + 1):
        (directory / f"model_{index:04d}.ava").write_bytes(other)
        (directory / f"untracked_{index}.ava").write_bytes(other)
    return directory


def archive(directory: Path) -> Path:
    path = directory.parent / "w4.tar"
    if not path.exists():
        with tarfile.open(path, "w") as tar:
            for name in sorted(os.listdir(directory)):
                if name.endswith(".ava"):
                    tar.add(directory / name, arcname=name)
    return path


def hung_directory() -> Path:
    return W.w3_many_files(W.scratch() / "hung", HUNG, findings=True)


# W4 put in fsspec's memory file system, then checked from there or from disk, timed in the same process:
# memory:// lives in one process (and the workers forked from it).
IN_MEMORY = """
import os, sys, time
import fsspec
from avalint.cli import main
directory, where, jobs, config = sys.argv[1:5]
if where == "memory":
    fs = fsspec.filesystem("memory")
    for name in sorted(name for name in os.listdir(directory) if name.endswith(".ava")):
        with open(os.path.join(directory, name), "rb") as handle:
            fs.pipe(f"/w4/{name}", handle.read())
    directory = "memory://w4/"
sys.argv = ["avalint", "check", "--config", config, "-q", "--no-cache", "-j", jobs, directory]
start = time.perf_counter()
try:
    main()
except SystemExit as done:
    assert done.code in (0, 1, None), done.code
print(time.perf_counter() - start)
"""


def in_process(directory: Path, where: str) -> float:
    """Seconds of checking W4 with -j 2 ``where`` ("disk" or "memory"), timed inside the process."""
    out = subprocess.run([sys.executable, "-c", IN_MEMORY, str(directory), where, "2", str(W.config())],
                         capture_output=True, text=True, check=True)
    return float(out.stdout.split()[-1])


def alternated(first: Callable[[], float], second: Callable[[], float], repeat: int) -> tuple[float, float]:
    """Medians of two measurements taken in turn (first, second, first, …): a load that drifts (others
    share the machine) weighs on both alike."""
    import statistics

    pairs = [(first(), second()) for _ in range(repeat)]
    return statistics.median(a for a, _ in pairs), statistics.median(b for _, b in pairs)


def checked_files(arguments: list[str], cwd: Path, env: dict | None = None) -> tuple[float, set[str], int]:
    """(wall seconds, the files with findings, exit status) of one json-lines run."""
    import json
    import time

    start = time.perf_counter()
    out = subprocess.run(arguments, cwd=cwd, capture_output=True, text=True, env={**os.environ, **(env or {})})
    wall = time.perf_counter() - start
    return wall, {json.loads(line)["file"] for line in out.stdout.splitlines()}, out.returncode


def run(repeat: int, row) -> None:
    directory = w4()
    scratch = directory.parent
    cube = W.cached("cube.ava", W.small_valid)
    one = measure.command_wall(_avalint(str(cube)), repeat, cwd=scratch)

    def timed(*arguments: str, cwd: Path = scratch) -> Callable[[], float]:
        return lambda: measure.command_wall(_avalint(*arguments), 1, cwd=cwd)

    walk, from_list = alternated(timed("-j", "2", "w4"), timed("-j", "2", "--files-from", str(listed(directory))),
                                 repeat)
    row("W4 check -j 2, 20 000 files from --files-from", f"{from_list:.2f} s", f"directory walk {walk:.2f} s",
        f"{from_list / walk:.2f}× the walk", "no cost growing per file", from_list <= 1.1 * walk)
    repository(directory)
    changed = measure.command_wall(_avalint("--changed-since", "HEAD"), repeat, cwd=directory)
    row("W4 --changed-since, 20 changed of 20 010 files (git)", f"{changed:.2f} s", f"check of a cube {one:.2f} s",
        f"{changed - one:.2f} s beyond one file", "selection ≪ checking all", changed <= walk / 4)
    walk, dask = alternated(timed("-j", "2", "w4"), timed("-j", "2", "--scheduler", "local", "w4"), repeat)
    row("W4 --scheduler local, 2 workers (cluster start included)", f"{dask:.2f} s", f"-j 2 {walk:.2f} s",
        f"{dask / walk:.2f}×", "≤ 1.5×", dask <= 1.5 * walk)
    walk, tar = alternated(timed("-j", "2", "w4"), timed("-j", "2", str(archive(directory))), repeat)
    row("W4 check -j 2 from a tar archive", f"{tar:.2f} s", f"on disk {walk:.2f} s", f"{tar / walk:.2f}×",
        "≤ 1.3×", tar <= 1.3 * walk)
    disk, memory = alternated(lambda: in_process(directory, "disk"), lambda: in_process(directory, "memory"), repeat)
    row("W4 check -j 2 from memory:// (timed in-process)", f"{memory:.2f} s", f"on disk {disk:.2f} s",
        f"{memory / disk:.2f}×", "≤ 1.3×", memory <= 1.3 * disk)
    hung = hung_directory()
    arguments = _avalint("--select", "AVA105", "--output-format", "json-lines", "--timeout", "2", "-j", "2", str(hung))
    hanging = f"{hung}/model_0003.ava"
    _, expected, _ = checked_files(arguments, scratch)  # the files with findings (AVA105), none hanging
    wall, files, status = checked_files(arguments, scratch, {"AVALINT_TEST_FAULT": f"hang:{hanging}"})
    row(f"{HUNG} files, one hanging in a read, --timeout 2", f"{wall:.2f} s, exit {status}",
        f"{len(expected) - 1} other files with findings", f"{len(files & expected)} of them reported",
        "every other one, exit 2", files == expected - {hanging} and status == 2)
