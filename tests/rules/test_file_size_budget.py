"""AVA606 file-size-budget: a file larger than max-file-size bytes, whatever it holds."""

from avalint import dumps
from avalint.analysis.engine import Settings, check_model
from avalint.analysis.options import Options
from avalint.format import samples
from tests.rules.rule_helpers import found, message_through_the_command_line

DATA = dumps(samples.cube())


def test_not_set_reports_nothing():
    assert found(DATA, {"AVA606"}) == []


def test_over_and_at_the_budget():
    assert found(DATA, {"AVA606"}, max_file_size=len(DATA) - 1) == [("AVA606", "")]
    assert found(DATA, {"AVA606"}, max_file_size=len(DATA)) == []


def test_a_file_that_does_not_decode_is_judged_too():
    assert found(b"not an ava file at all", {"AVA606"}, max_file_size=10) == [("AVA606", "")]


def test_a_model_built_in_memory_has_no_file_size():
    settings = Settings(frozenset({"AVA606"}), options=Options(max_file_size=0))
    assert check_model(samples.cube(), settings) == []


def test_the_message_names_value_limit_and_file(tmp_path, monkeypatch):
    message = message_through_the_command_line(tmp_path, monkeypatch, DATA, "max-file-size = 1000\n", "AVA606")
    assert f"{len(DATA)} bytes" in message and "1000" in message and "avalint.toml" in message
