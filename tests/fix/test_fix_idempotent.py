"""One ``fix`` call reaches the fixed point, with and without unsafe fixes (SPEC §7; issue 8, item 7)."""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

from avalint.analysis.engine import check_bytes
from avalint.cli import cli
from avalint.format import samples
from avalint.format.encode import dumps
from avalint.format.model import Model


def welded_and_unused() -> bytes:
    """grid(2, 1) whose patch 1 uses vertex 6, a copy of vertex 1, plus an unused vertex 7."""
    model = samples.grid(2, 1)
    vertices = np.vstack([model.vertices, model.vertices[1], [[5.0, 5.0, 5.0]]]).astype(np.float32)
    patches = model.patches.copy()
    patches.corners[1, 0] = 6  # patch 1 is [1, 2, 5, 4]: corner 0 is vertex 1
    return dumps(Model(vertices=vertices, patches=patches))


def fix(path, *args):
    result = CliRunner().invoke(cli, ["fix", "--isolated", *args, str(path)], catch_exceptions=False)
    assert result.exit_code in (0, 1), result.output
    return path.read_bytes()


@pytest.mark.parametrize("ignore", [[], ["--ignore", "AVA205"]])
def test_unsafe_fixes_reach_their_fixed_point_in_one_call(tmp_path, ignore):
    path = tmp_path / "model.ava"
    path.write_bytes(welded_and_unused())
    once = fix(path, "--unsafe-fixes", *ignore)
    assert fix(path, "--unsafe-fixes", *ignore) == once
    check = CliRunner().invoke(cli, ["fix", "--isolated", "--check", "--unsafe-fixes", *ignore, str(path)])
    assert check.exit_code == 0, check.output
    selected = {"AVA205", "AVA206"} - {"AVA205" if ignore else ""}
    left = [d for d in check_bytes(once) if d.code in selected]
    assert all(d.fix is None for d in left), left  # nothing a fix claims to repair is left


def test_the_weld_removes_the_vertices_it_leaves_unused(tmp_path):
    path = tmp_path / "model.ava"
    path.write_bytes(welded_and_unused())
    fixed = fix(path, "--unsafe-fixes")
    assert {d.code for d in check_bytes(fixed)} & {"AVA205", "AVA206"} == set()
    assert fixed == dumps(samples.grid(2, 1))
