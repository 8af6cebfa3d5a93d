"""The budget rules on any bytes: diagnostics, never an exception, and a value a finding names is the file's."""

from __future__ import annotations

from hypothesis import example, given, settings
from hypothesis import strategies as st

from avalint import dumps
from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.options import Options
from avalint.format import samples

BUDGETS = frozenset({"AVA601", "AVA602", "AVA603", "AVA604", "AVA605", "AVA606"})
TIGHT = Options(
    max_vertices=0, max_patches=0, max_texture_side=1, max_total_texture_pixels=0,
    max_bones=0, max_bone_depth=1, max_file_size=0,
)
SEED = dumps(samples.with_textures(samples.cube(), {0: samples.gradient(3, 2)}))


@settings(max_examples=100, deadline=None)
@given(st.binary(max_size=400), st.integers(0, len(SEED)))
@example(b"", len(SEED))
@example(b"\xff\xff\xff\x7f", 9)  # a vertex count of 2**31 - 1 spliced in
def test_any_bytes_end_in_diagnostics(splice, at):
    data = SEED[:at] + splice + SEED[at + len(splice):]
    diagnostics = check_bytes(data, Settings(BUDGETS | {"AVA103", "AVA104"}, options=TIGHT))
    assert all(d.code in BUDGETS | {"AVA103", "AVA104"} for d in diagnostics)
    assert ("AVA606", "") in {(d.code, d.pointer) for d in diagnostics}  # every file is over 0 bytes
