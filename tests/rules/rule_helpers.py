"""Small helpers several rule tests share."""

from avalint.codec import layout as L
from avalint.diagnostics import Severity
from avalint.engine import check_bytes


def errors(data):
    """(code, pointer) of every error-severity finding under the default rules."""
    return {(d.code, d.pointer) for d in check_bytes(data) if d.severity is Severity.ERROR}


def with_attribute(model, patch, name, value):
    """``model`` with one material attribute (R7 name) of one patch set, in place."""
    model.patches.attributes[patch, L.ATTRIBUTE_INDEX[name]] = value
    return model


def found(data, codes, **options):
    """(code, pointer) of what the rules ``codes`` report on ``data`` under these options."""
    from avalint.engine import Settings
    from avalint.options import Options

    settings = Settings(frozenset(codes), options=Options(**options))
    return [(d.code, d.pointer) for d in check_bytes(data, settings)]


def message_through_the_command_line(tmp_path, monkeypatch, data, config: str, code: str) -> str:
    """The message of ``code``'s one finding when ``avalint check`` runs with ``config`` as avalint.toml."""
    import json

    from click.testing import CliRunner

    from avalint.cli import cli

    monkeypatch.chdir(tmp_path)
    (tmp_path / "avalint.toml").write_text(config)
    (tmp_path / "model.ava").write_bytes(data)
    result = CliRunner().invoke(cli, ["check", "--output-format", "json", "model.ava"], catch_exceptions=False)
    messages = [d["message"] for d in json.loads(result.stdout) if d["code"] == code]
    assert len(messages) == 1, result.stdout
    return messages[0]
