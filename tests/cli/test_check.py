"""``avalint check``: exit status, inputs (files, directories, stdin, unreadable paths), -j, errors."""

from __future__ import annotations

import json
import os

import pytest

from tests.cli.cli_helpers import ONLY, avalint, clean_bytes, cut_bytes, end_id_bytes, write


def findings(result) -> list[tuple[str, str, str, int | None]]:
    return [(d["file"], d["code"], d["pointer"], d["offset"]) for d in json.loads(result.stdout)]


# -- exit status (SPEC §4) -------------------------------------------------------


def test_clean_file_exits_0(project, invoke):
    write(project / "good.ava", clean_bytes())
    result = invoke("check", *ONLY, "good.ava")
    assert result.exit_code == 0
    assert "All checks passed" in result.stdout


def test_error_finding_exits_1_and_names_code_and_pointer(project, invoke):
    data = end_id_bytes()
    write(project / "bad.ava", data)
    result = invoke("check", *ONLY, "--output-format", "json", "bad.ava")
    assert result.exit_code == 1
    assert findings(result) == [("bad.ava", "AVA105", "/end_id", len(data) - 4)]


def test_exit_zero_keeps_findings_but_exits_0(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    result = invoke("check", *ONLY, "--exit-zero", "--output-format", "json", "bad.ava")
    assert result.exit_code == 0
    assert [code for _, code, _, _ in findings(result)] == ["AVA105"]


@pytest.mark.parametrize(
    ("level", "fail_on", "status"),
    [
        ("info", None, 0),  # info never fails unless --fail-on info
        ("info", "warning", 0),
        ("info", "info", 1),
        ("warning", None, 0),
        ("warning", "warning", 1),
        ("error", "error", 1),
    ],
)
def test_fail_on_threshold(project, invoke, level, fail_on, status):
    write(project / "bad.ava", end_id_bytes())
    write(project / "avalint.toml", f'select = ["AVA105"]\nseverity = {{ AVA105 = "{level}" }}\n'.encode())
    args = ["check", "--output-format", "json", "bad.ava"]
    if fail_on:
        args += ["--fail-on", fail_on]
    result = invoke(*args)
    assert result.exit_code == status
    assert [d["severity"] for d in json.loads(result.stdout)] == [level]


def test_bad_option_exits_2(project, invoke):
    assert invoke("check", "--output-format", "xml", ".").exit_code == 2
    assert invoke("check", "--fail-on", "fatal", ".").exit_code == 2
    assert invoke("check", "--jobs", "-1", ".").exit_code == 2


def test_unknown_selector_on_the_command_line_exits_2_naming_it(project, invoke):
    result = invoke("check", "--isolated", "--select", "AVA105,AVA999", ".")
    assert result.exit_code == 2
    assert "AVA999" in result.stderr and "--select" in result.stderr
    result = invoke("check", "--isolated", "--ignore", "BOGUS", ".")
    assert result.exit_code == 2
    assert "BOGUS" in result.stderr and "--ignore" in result.stderr


def test_rule_that_raises_is_exit_2_with_one_line_not_a_finding(project, invoke, monkeypatch):
    import avalint.rules.end_id_mismatch as module

    def broken(ctx):
        raise ZeroDivisionError("boom")

    monkeypatch.setattr(module, "check", broken)
    # A wrong end id: AVA105's anomaly is recorded, so the engine runs its check (it skips it otherwise).
    write(project / "good.ava", end_id_bytes())
    result = invoke("check", *ONLY, "--output-format", "json", "good.ava")
    assert result.exit_code == 2
    assert json.loads(result.stdout) == []  # the file is not checked: no finding stands for the bug
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "good.ava: not checked (error)" in lines[0] and "AVA105" in lines[0]
    assert "Traceback" not in result.stderr

    verbose = invoke("check", *ONLY, "--verbose", "good.ava")
    assert verbose.exit_code == 2
    assert "Traceback" in verbose.stderr and "ZeroDivisionError" in verbose.stderr


def test_unexpected_exception_is_exit_2(project, invoke, monkeypatch):
    import avalint.analysis.engine

    def broken(*args, **kwargs):
        raise KeyError("surprise")

    monkeypatch.setattr(avalint.analysis.engine, "check_bytes", broken)
    write(project / "good.ava", clean_bytes())
    result = invoke("check", *ONLY, "good.ava")
    assert result.exit_code == 2
    assert result.stderr.startswith("avalint: error: good.ava: not checked (error): internal error: KeyError")
    assert len(result.stderr.strip().splitlines()) == 1


# -- inputs ------------------------------------------------------------------------


def test_directory_is_searched_for_ava_files_in_sorted_order(project, invoke):
    write(project / "models" / "b.ava", end_id_bytes())
    write(project / "models" / "a.ava", end_id_bytes(3, 1))
    write(project / "models" / "sub" / "c.AVA", end_id_bytes(1, 1))
    write(project / "models" / "notes.txt", b"not a model")
    write(project / "models" / "sub" / "good.ava", clean_bytes())
    write(project / "models" / ".git" / "old.ava", end_id_bytes())  # never walked into
    result = invoke("check", *ONLY, "--output-format", "json", "models")
    assert result.exit_code == 1
    assert [(file, code) for file, code, _, _ in findings(result)] == [
        (os.path.join("models", "a.ava"), "AVA105"),
        (os.path.join("models", "b.ava"), "AVA105"),
        (os.path.join("models", "sub", "c.AVA"), "AVA105"),
    ]


def test_no_path_means_the_working_directory(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    result = invoke("check", *ONLY, "--output-format", "json")
    assert [(f, c) for f, c, _, _ in findings(result)] == [("bad.ava", "AVA105")]


def test_empty_directory_warns_and_exits_0(project, invoke):
    (project / "empty").mkdir()
    result = invoke("check", *ONLY, "empty")
    assert result.exit_code == 0
    assert "no .ava files" in result.stderr
    assert result.stdout == ""  # a warning, on standard error like every other


def test_unreadable_path_is_ava100_and_the_run_goes_on(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    write(project / "dir" / "good.ava", clean_bytes())
    os.symlink(project / "dir" / "nowhere.ava", project / "dir" / "broken.ava")  # into the walked tree
    result = invoke("check", *ONLY, "--output-format", "json", "missing.ava", "bad.ava", "dir")
    assert result.exit_code == 1
    assert [(f, c, p) for f, c, p, _ in findings(result)] == [
        ("missing.ava", "AVA100", ""),
        ("bad.ava", "AVA105", "/end_id"),
        (os.path.join("dir", "broken.ava"), "AVA100", ""),
    ]


def test_ignoring_ava100_skips_unreadable_paths_quietly(project, invoke):
    result = invoke("check", "--isolated", "--select", "AVA105", "--output-format", "json", "missing.ava")
    assert result.exit_code == 0
    assert json.loads(result.stdout) == []


def test_decoder_anomaly_of_a_cut_file_is_reported(project, invoke):
    write(project / "cut.ava", cut_bytes())
    result = invoke("check", "--isolated", "--select", "AVA103,AVA104", "--output-format", "json", "cut.ava")
    assert result.exit_code == 1
    codes = {code for _, code, _, _ in findings(result)}
    assert codes and codes <= {"AVA103", "AVA104"}


def test_same_file_twice_is_checked_once(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    result = invoke("check", *ONLY, "--output-format", "json", "bad.ava", "./bad.ava", ".")
    assert len(findings(result)) == 1


def test_stdin_through_a_real_process(project):
    data = end_id_bytes()
    result = avalint("check", *ONLY, "--output-format", "json", "-", cwd=project, input=data)
    assert result.returncode == 1, result.stderr
    assert [(d["file"], d["code"], d["offset"]) for d in json.loads(result.stdout)] == [("-", "AVA105", len(data) - 4)]

    named = avalint(
        "check", *ONLY, "--output-format", "json", "--stdin-filename", "robot.ava", "-", cwd=project, input=data
    )
    assert [d["file"] for d in json.loads(named.stdout)] == ["robot.ava"]


def test_stdin_with_the_runner(project, invoke):
    result = invoke("check", *ONLY, "--output-format", "concise", "-", input=clean_bytes())
    assert result.exit_code == 0


@pytest.mark.slow
def test_jobs_give_the_same_output_as_one_process(project):
    for index in range(7):
        data = end_id_bytes(index + 1, 2) if index % 2 else clean_bytes(index + 1, 1)
        write(project / "set" / f"m{index}.ava", data)
    args = ("check", *ONLY, "set", "missing.ava")
    for output_format in ("text", "json", "sarif"):
        one = avalint(*args, "--output-format", output_format, "-j", "1", cwd=project)
        two = avalint(*args, "--output-format", output_format, "-j", "2", cwd=project)
        assert one.returncode == two.returncode == 1, (one.stderr, two.stderr)
        assert _untimed(one.stdout, output_format) == _untimed(two.stdout, output_format)
        assert one.stdout


def _untimed(output: bytes, output_format: str):
    """The output without what differs from run to run: SARIF's invocation (its times, the -j given)."""
    if output_format != "sarif":
        return output
    document = json.loads(output)
    for run in document["runs"]:
        del run["invocations"]
    return document


def test_output_file_and_quiet(project, invoke):
    write(project / "bad.ava", end_id_bytes())
    result = invoke("check", *ONLY, "--output-format", "json", "-o", "report.json", "bad.ava")
    assert result.exit_code == 1
    assert result.stdout == ""
    assert [d["code"] for d in json.loads((project / "report.json").read_text())] == ["AVA105"]

    quiet = invoke("check", *ONLY, "-q", "bad.ava")
    assert "AVA105" in quiet.stdout and "Found" not in quiet.stdout
    silent = invoke("check", *ONLY, "-qq", "bad.ava")
    assert silent.exit_code == 1 and silent.stdout == ""


def test_output_to_an_unwritable_place_exits_2(project, invoke):
    write(project / "good.ava", clean_bytes())
    result = invoke("check", *ONLY, "-o", str(project / "no" / "such" / "dir" / "out.txt"), "good.ava")
    assert result.exit_code == 2
    assert "could not write" in result.stderr


def test_statistics_counts_per_code(project, invoke):
    write(project / "a.ava", end_id_bytes())
    write(project / "b.ava", end_id_bytes(3, 3))
    result = invoke("check", *ONLY, "--statistics", "--output-format", "json", "a.ava", "b.ava", "gone.ava")
    assert result.exit_code == 1
    rows = {row["code"]: (row["count"], row["fixable"]) for row in json.loads(result.stdout)}
    assert rows == {"AVA105": (2, 2), "AVA100": (1, 0)}

    text = invoke("check", *ONLY, "--statistics", "a.ava", "b.ava")
    lines = [line.split() for line in text.stdout.splitlines() if "AVA105" in line]
    assert lines and lines[0][:2] == ["2", "AVA105"]
    assert "the end id is" not in text.stdout  # counts instead of findings


def test_version_through_a_real_process_stays_light(project):
    import sys

    code = (
        "import sys\n"
        "from avalint.cli import cli\n"
        "try:\n"
        "    cli(['--version'])\n"
        "except SystemExit:\n"
        "    pass\n"
        "heavy = [m for m in ('rich', 'numpy', 'avalint.format.codec', 'avalint.analysis.registry')\n"
        "         if m in sys.modules]\n"
        "print('heavy:', heavy)\n"
    )
    import subprocess

    result = subprocess.run([sys.executable, "-c", code], cwd=project, capture_output=True, text=True, timeout=120)
    assert "avalint" in result.stdout
    assert "heavy: []" in result.stdout


@pytest.mark.slow
def test_progress_bar_goes_to_a_terminal_stderr_never_into_machine_output(project):
    import pty
    import subprocess
    import sys

    from avalint.workspace.pipeline import PROGRESS_FILES

    for index in range(PROGRESS_FILES):
        write(project / "many" / f"m{index:03}.ava", clean_bytes(1, 1))
    args = [sys.executable, "-m", "avalint", "check", *ONLY, "--output-format", "json", "many"]

    def stderr_of(*extra, command=args):
        controller, terminal = pty.openpty()
        try:
            result = subprocess.run([*command, *extra], cwd=project, stdout=subprocess.PIPE, stderr=terminal,
                                    timeout=300)
        finally:
            os.close(terminal)
        seen = b""
        try:
            while chunk := os.read(controller, 65536):
                seen += chunk
        except OSError:  # the terminal side is closed: everything has been read
            pass
        os.close(controller)
        return result, seen

    result, seen = stderr_of()
    assert result.returncode == 0
    assert json.loads(result.stdout) == []
    assert b"checking" in seen
    quiet, seen_quiet = stderr_of("-q")
    assert json.loads(quiet.stdout) == [] and b"checking" not in seen_quiet
    piped = avalint(*args[3:], cwd=project)  # stderr a pipe: no bar
    assert piped.stderr == b""
    # An archive's members are checked as it is listed: its bar shows once enough of them are checked.
    import tarfile

    for name, count in (("long.tar", PROGRESS_FILES), ("short.tar", 3)):
        with tarfile.open(project / name, "w") as tar:
            for index in range(count):
                tar.add(project / "many" / f"m{index:03}.ava", arcname=f"m{index:03}.ava")
    archive = [*args[:-1], "long.tar"]
    result, seen = stderr_of(command=archive)
    assert result.returncode == 0 and json.loads(result.stdout) == [] and b"checking" in seen
    result, seen = stderr_of(command=[*args[:-1], "short.tar"])
    assert result.returncode == 0 and b"checking" not in seen
