"""What the fuzz target checks for every input (issue 8, "Done when").

``check_input(data)`` raises ``AssertionError`` (or lets an avalint bug escape)
when any of these fails:

- check, info-like decoding and fix end in diagnostics or a refusal: no
  exception escapes (an ``InternalError`` is an avalint bug too);
- a safe fix keeps the content (vertices, patches, pixels, bones: a texture's
  bytes when its pixels are not all it holds) and leaves every finding that
  only an unsafe fix repairs, or none, in place and not fixable by a safe fix;
- ``fix`` is idempotent, with and without unsafe fixes: fixing its output
  applies nothing and returns the same bytes;
- ``check`` after ``fix`` offers no fix of the kind that was applied (a safe
  fix after ``fix``; any fix after ``fix --unsafe-fixes``).
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from avalint.analysis.engine import Settings, check_bytes, run_rules
from avalint.analysis.registry import rules
from avalint.analysis.rule import Context
from avalint.core.diagnostics import Applicability
from avalint.format.codec import rle
from avalint.format.decode import loads
from avalint.repair.fixer import content_difference, fix_bytes


def every_rule() -> Settings:
    return Settings(frozenset(rules()))


def _faithful(texture) -> bool:
    """Re-packing from the pixels keeps every byte the chunk says, checked from the scan itself."""
    if not texture.stored:
        return True
    if not texture.has_pixels:
        return False
    scan = rle.scan(texture.chunk, texture.width, texture.height)
    if scan.stream_exact:
        return True
    return scan.ok or (not len(scan.overruns) and scan.truncated_offset is None and scan.slack == 0)


def _textures_kept(before, after) -> None:
    for index, texture in before.patches.textures.items():
        other = after.patches.textures[index]
        if texture.chunk == other.chunk:
            continue
        assert _faithful(texture), f"patch {index}: a safe fix re-packed a texture whose pixels are not all it holds"
        assert np.array_equal(texture.pixels, other.pixels), f"patch {index}: a safe fix changed pixels"


def _unsafe_counts(data: bytes, settings: Settings) -> Counter:
    """Per code, the findings that no safe fix repairs (AVA303 on a stream-exact texture is AVA301's)."""
    catalog = rules()
    found = run_rules(Context(loads(data)), settings.selected)
    return Counter(
        code
        for code, problems in found.items()
        for problem in problems
        if (catalog[code].rule.fix_applicability is not Applicability.SAFE or not problem.fixable)
        and "repaired_by" not in problem.data
    )


def _check_fix(data: bytes, settings: Settings, unsafe: bool) -> None:
    result = fix_bytes(data, settings, unsafe=unsafe)
    if result.refused is not None:
        assert result.data == data and not result.applied
        return
    again = fix_bytes(result.data, settings, unsafe=unsafe)
    assert not again.applied and again.data == result.data, (
        f"fix (unsafe={unsafe}) is not idempotent: a second call applied {[a.code for a in again.applied]}"
    )
    for diagnostic in check_bytes(result.data, settings):
        if diagnostic.fix is None:
            continue
        assert unsafe is False and diagnostic.fix.applicability is Applicability.UNSAFE, (
            f"after fix (unsafe={unsafe}) check still offers to fix {diagnostic.code} at {diagnostic.pointer}"
        )
    if not unsafe and result.changed:
        before, after = loads(data), loads(result.data)
        difference = content_difference(before, after)
        assert difference is None, f"a safe fix changed the content: {difference}"
        _textures_kept(before, after)
        lost = _unsafe_counts(data, settings) - _unsafe_counts(result.data, settings)
        assert not lost, f"a safe fix removed findings only an unsafe fix repairs: {dict(lost)}"


def check_input(data: bytes) -> None:
    settings = every_rule()
    check_bytes(data, settings)
    model = loads(data)
    for texture in model.patches.textures.values():
        if texture.has_pixels:
            texture.pixels  # noqa: B018 - decoding must not raise
    for unsafe in (False, True):
        _check_fix(data, settings, unsafe)
