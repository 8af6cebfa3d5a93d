"""AVA601 vertex-budget: more vertices than max-vertices; judged only where the count decoded."""

import struct
import tracemalloc

from avalint import dumps
from avalint.format import samples
from tests.rules.rule_helpers import found, message_through_the_command_line

CUBE = dumps(samples.cube())  # 8 vertices


def test_not_set_reports_nothing():
    assert found(CUBE, {"AVA601"}) == []


def test_over_the_budget_is_one_finding_at_the_vertex_count():
    assert found(CUBE, {"AVA601"}, max_vertices=7) == [("AVA601", "/vertices")]
    assert found(CUBE, {"AVA601"}, max_vertices=0) == [("AVA601", "/vertices")]


def test_the_budget_itself_is_allowed():
    assert found(CUBE, {"AVA601"}, max_vertices=8) == []


def test_the_message_names_value_limit_and_the_configuration_file(tmp_path, monkeypatch):
    message = message_through_the_command_line(tmp_path, monkeypatch, CUBE, "max-vertices = 6\n", "AVA601")
    assert "8 vertices" in message and "6" in message and "max-vertices" in message
    assert "avalint.toml" in message


def test_a_file_cut_after_its_vertices_is_still_judged():
    cut = CUBE[: 9 + 4 + 8 * 12 + 2]  # inside the patch count
    assert found(cut, {"AVA103", "AVA601"}, max_vertices=4) == [("AVA601", "/vertices"), ("AVA103", "/patches")]


def test_a_claimed_count_the_bytes_cannot_hold_is_not_known_and_allocates_nothing():
    # 50 bytes claiming 2**31 - 1 vertices (SPEC §2 group 6): AVA104, no budget finding, no memory growth.
    data = (b"B" + b"AVA1" + struct.pack("<ii", 1, 2**31 - 1)).ljust(50, b"\0")
    tracemalloc.start()
    try:
        result = found(data, {"AVA104", "AVA601"}, max_vertices=10)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert result == [("AVA104", "/vertices")]
    assert peak < 1_000_000  # 2**31 vertices would be 25 GB
