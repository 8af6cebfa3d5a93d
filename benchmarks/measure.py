"""Small timing helpers: medians of repeated runs, subprocess wall time and peak memory."""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import time


def environment() -> dict[str, str]:
    """The environment of the commands measured: this one, but Python may write its bytecode
    caches (as an installed package has them), so a start-up is not a compile of every module."""
    return {name: value for name, value in os.environ.items() if name != "PYTHONDONTWRITEBYTECODE"}


def median_time(fn, repeat: int, clock=time.perf_counter) -> float:
    """Median of ``repeat`` runs of ``fn`` by ``clock`` (wall time unless told)."""
    times = []
    for _ in range(repeat):
        start = clock()
        fn()
        times.append(clock() - start)
    return statistics.median(times)


def run_child(code: str) -> tuple[float, int]:
    """(wall seconds, peak RSS bytes) of ``python -c code`` in a fresh process.

    The peak is VmHWM of the child's own address space: ``ru_maxrss`` would
    carry over the parent's resident size across exec on Linux.
    """
    start = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", code + "\nimport re, sys\n"
         "hwm = int(re.search(r'VmHWM:\\s+(\\d+)', open('/proc/self/status').read()).group(1))\n"
         "sys.stderr.write('\\nPEAK %d\\n' % hwm)"],
        capture_output=True, text=True, env=environment(),
    )
    wall = time.perf_counter() - start
    peak = next((int(line.split()[1]) * 1024 for line in out.stderr.splitlines() if line.startswith("PEAK ")), -1)
    if out.returncode not in (0, 1) or peak < 0:
        raise RuntimeError(f"child failed ({out.returncode}): {out.stderr.strip()[-500:]}")
    return wall, peak


def command_wall(args: list[str], repeat: int, env: dict | None = None, cwd=None) -> float:
    """Median wall time of a command that must exit 0 or 1 (a usage error or a crash is no figure)."""

    def run():
        out = subprocess.run(
            args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env or environment(), cwd=cwd
        )
        if out.returncode not in (0, 1):
            message = out.stderr.decode(errors="replace").strip()[-300:]
            raise RuntimeError(f"{' '.join(args[1:])} exited {out.returncode}: {message}")

    return median_time(run, repeat)


def cpu_time(fn, repeat: int) -> float:
    """Median CPU time (user + system) of ``fn`` in this process: steady when other work shares the cores."""
    return median_time(fn, repeat, time.process_time)


def command_cpu(args: list[str], repeat: int, cwd=None) -> float:
    """Median CPU time (user + system) of a command and the processes it waited for (its workers)."""

    def children() -> float:
        usage = resource.getrusage(resource.RUSAGE_CHILDREN)
        return usage.ru_utime + usage.ru_stime

    times = []
    for _ in range(repeat):
        before = children()
        command_wall(args, 1, cwd=cwd)
        times.append(children() - before)
    return statistics.median(times)


def command_usage(args: list[str], repeat: int, cwd=None) -> tuple[float, float, int]:
    """Medians of a command's user time, system time and minor page faults (with its workers'):
    where a fresh process's time goes beyond the instructions it runs."""
    runs = []
    for _ in range(repeat):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        command_wall(args, 1, cwd=cwd)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        runs.append((after.ru_utime - before.ru_utime, after.ru_stime - before.ru_stime,
                     after.ru_minflt - before.ru_minflt))
    return (statistics.median(run[0] for run in runs), statistics.median(run[1] for run in runs),
            int(statistics.median(run[2] for run in runs)))


def usage(fn, repeat: int) -> tuple[float, float, int]:
    """Medians of ``fn``'s user time, system time and minor page faults in this process."""
    runs = []
    for _ in range(repeat):
        before = resource.getrusage(resource.RUSAGE_SELF)
        fn()
        after = resource.getrusage(resource.RUSAGE_SELF)
        runs.append((after.ru_utime - before.ru_utime, after.ru_stime - before.ru_stime,
                     after.ru_minflt - before.ru_minflt))
    return (statistics.median(run[0] for run in runs), statistics.median(run[1] for run in runs),
            int(statistics.median(run[2] for run in runs)))


def command_beyond(args: list[str], base: list[str], repeat: int, cwd=None) -> tuple[float, float]:
    """Median CPU time of a command beyond that of ``base`` (the two run in turn, a pair at a time, so a
    load that drifts weighs on both alike), and ``base``'s median."""
    pairs = [(command_cpu(base, 1, cwd=cwd), command_cpu(args, 1, cwd=cwd)) for _ in range(repeat)]
    return statistics.median(b - a for a, b in pairs), statistics.median(a for a, _ in pairs)


def commands_beyond(
    pairs: list[tuple[list[str], list[str]]], repeat: int, cwd=None
) -> list[tuple[float, float]]:
    """For each ``(args, base)``: the median CPU time of ``args`` beyond ``base``'s, and ``base``'s median.
    All of them are run in turn, round after round, so a load that drifts weighs on each alike."""
    rounds = [[(command_cpu(base, 1, cwd=cwd), command_cpu(args, 1, cwd=cwd)) for args, base in pairs]
              for _ in range(repeat)]
    return [
        (statistics.median(r[k][1] - r[k][0] for r in rounds), statistics.median(r[k][0] for r in rounds))
        for k in range(len(pairs))
    ]


def usage_beyond(args: list[str], base: list[str], repeat: int, cwd=None) -> tuple[float, float, int]:
    """Medians of a command's user time, system time and page faults beyond ``base``'s, run in turn."""
    pairs = [(command_usage(base, 1, cwd=cwd), command_usage(args, 1, cwd=cwd)) for _ in range(repeat)]
    user, system, faults = ([b[k] - a[k] for a, b in pairs] for k in range(3))
    return statistics.median(user), statistics.median(system), int(statistics.median(faults))
