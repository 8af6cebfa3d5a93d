"""A reader that goes away early (``avalint check | head``) is not an avalint bug."""

from click.testing import CliRunner

import avalint
from avalint import samples
from avalint.cli import cli
from avalint.commands import check


class _ClosedPipe:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def write(self, text):
        raise BrokenPipeError(32, "Broken pipe")


def test_a_closed_pipe_ends_quietly_with_status_2(tmp_path, monkeypatch):
    path = tmp_path / "cube.ava"
    path.write_bytes(avalint.dumps(samples.cube()))
    monkeypatch.setattr(check, "open_output", lambda output: _ClosedPipe())
    result = CliRunner().invoke(cli, ["check", "--no-cache", str(path)])
    assert result.exit_code == 2
    assert result.output == ""
