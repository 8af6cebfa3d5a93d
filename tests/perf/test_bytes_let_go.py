"""A file's bytes are let go once decoded, whatever path checks it: the run's per-file pipeline holds no
reference the engine does not (measured in bytes allocated, never in time)."""

from __future__ import annotations

import avalint
from avalint.analysis.engine import Contents, Settings, check_bytes
from avalint.format import samples
from avalint.workspace.checking import check_source
from avalint.workspace.discovery import iter_sources
from tests.tracing import peak_of


def test_the_pipeline_holds_no_more_of_a_file_than_the_engine(tmp_path):
    path = tmp_path / "grid.ava"
    path.write_bytes(avalint.dumps(samples.grid(200, 200)))  # 40 000 patches: about 10 MB
    size = path.stat().st_size
    settings = Settings.default()
    (source,) = iter_sources([str(path)])

    def engine() -> None:
        check_bytes(Contents(path.read_bytes()), settings, "grid.ava")

    def pipeline() -> None:
        check_source(source, settings)

    assert peak_of(pipeline) <= peak_of(engine) + size // 10


def test_the_api_holds_no_more_of_a_file_than_the_engine(tmp_path):
    path = tmp_path / "grid.ava"
    path.write_bytes(avalint.dumps(samples.grid(200, 200)))
    size = path.stat().st_size
    settings = Settings.default()

    def engine() -> None:
        check_bytes(Contents(path.read_bytes()), settings, "grid.ava")

    assert peak_of(lambda: avalint.check(path)) <= peak_of(engine) + size // 10
