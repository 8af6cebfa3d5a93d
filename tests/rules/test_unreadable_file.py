"""AVA100 unreadable-file: a path that cannot be read is a finding, and the run goes on."""

import os

import avalint
from avalint.analysis.engine import Settings, check_file
from avalint.format import samples

ONLY = Settings(frozenset({"AVA100"}))


def found(path):
    return [(d.code, d.pointer, d.offset, d.fix) for d in check_file(path, ONLY)]


def test_a_missing_path_a_directory_and_a_broken_link_fire(tmp_path):
    missing = tmp_path / "missing.ava"
    link = tmp_path / "broken.ava"
    os.symlink(tmp_path / "nowhere.ava", link)
    for path in (missing, tmp_path, link):
        assert found(path) == [("AVA100", "", None, None)]
    (diagnostic,) = check_file(missing, ONLY)
    assert str(missing) in diagnostic.message and diagnostic.severity == "error"


def test_a_readable_file_does_not_fire_even_when_it_is_not_an_ava_file(tmp_path):
    good = tmp_path / "cube.ava"
    good.write_bytes(avalint.dumps(samples.cube()))
    junk = tmp_path / "junk.ava"
    junk.write_bytes(b"not an AVA file")
    assert found(good) == [] and found(junk) == []


def test_not_selected_means_not_reported(tmp_path):
    assert check_file(tmp_path / "missing.ava", Settings(frozenset({"AVA105"}))) == []
