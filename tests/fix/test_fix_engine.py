"""The fix engine and ``avalint.fix``: every fix of the catalog, rounds, refusal, verification (SPEC §2, §7)."""

from __future__ import annotations

import types
from dataclasses import replace

import numpy as np
import pytest

import avalint
from avalint.analysis.engine import InternalError, Settings, check_bytes
from avalint.analysis.registry import RuleEntry, rules
from avalint.analysis.rule import Problem, Rule
from avalint.core.diagnostics import Applicability, Severity
from avalint.format import samples
from avalint.format.decode import loads
from avalint.format.encode import dumps
from avalint.repair.fixer import VerificationError, content_difference, fix_bytes
from tests.fix.fix_defects import DEFECTS, boned_cube, end_id, rle_overrun_unfixable, with_chunk


def fixable_codes(data: bytes, applicability: str | None = None) -> set[str]:
    return {
        d.code for d in check_bytes(data)
        if d.fix is not None and (applicability is None or d.fix.applicability.value == applicability)
    }


def errors(data: bytes) -> list[tuple[str, str]]:
    return sorted((d.code, d.pointer) for d in check_bytes(data) if d.severity is Severity.ERROR)


def test_every_fixable_code_of_the_catalog_has_a_defect_here():
    catalog = {code for code, entry in rules().items() if entry.rule.fix_applicability is not None}
    assert catalog == set(DEFECTS)
    for code, (_, applicability) in DEFECTS.items():
        assert rules()[code].rule.fix_applicability.value == applicability


@pytest.mark.parametrize("code", sorted(DEFECTS))
def test_each_fix_repairs_its_finding_and_is_idempotent(code):
    build, applicability = DEFECTS[code]
    data = build()
    assert code in fixable_codes(data, applicability)
    result = avalint.fix(data, unsafe=applicability == "unsafe")
    assert code in [applied.code for applied in result.applied]
    assert result.changed and result.refused is None
    assert code not in {d.code for d in check_bytes(result.data)}
    assert set(errors(result.data)) <= set(errors(data))
    assert [(d.code, d.pointer) for d in result.remaining] == [(d.code, d.pointer) for d in check_bytes(result.data)]
    again = avalint.fix(result.data, unsafe=True)
    assert not again.changed and again.applied == () and again.data == result.data


@pytest.mark.parametrize("code", sorted(c for c, (_, a) in DEFECTS.items() if a == "unsafe"))
def test_unsafe_fixes_wait_for_unsafe_and_are_counted(code):
    data = DEFECTS[code][0]()
    result = avalint.fix(data)
    assert code not in [applied.code for applied in result.applied]
    assert code in {d.code for d in result.remaining}
    assert result.unsafe_available >= 1
    assert avalint.fix(data, unsafe=True).unsafe_available == 0


@pytest.mark.parametrize("code", sorted(c for c, (_, a) in DEFECTS.items() if a == "safe"))
def test_safe_fixes_keep_the_content(code):
    data = DEFECTS[code][0]()
    result = avalint.fix(data)
    assert [applied.applicability for applied in result.applied] == [Applicability.SAFE] * len(result.applied)
    assert content_difference(loads(data), loads(result.data)) is None


def test_a_file_with_nothing_to_fix_is_returned_as_it_was():
    data = dumps(boned_cube())
    result = avalint.fix(data, unsafe=True)
    assert result.data is result.original or result.data == data
    assert not result.changed and result.applied == () and result.remaining == ()


def test_what_no_fix_touches_keeps_its_bytes():
    # An unfixable overrun keeps its stored chunk byte for byte while the end id is repaired.
    data = rle_overrun_unfixable()
    broken = loads(data)
    damaged = dumps(replace(broken, end_id=b"QQQQ"))
    result = avalint.fix(damaged)
    assert [applied.code for applied in result.applied] == ["AVA105"]
    assert result.data == data
    assert ("AVA301", "/patches/0/texture/rows/0/red") in [(d.code, d.pointer) for d in result.remaining]
    assert not any(d.fix for d in result.remaining if d.code == "AVA301")


def test_stored_bone_flags_survive_when_ava501_is_not_selected():
    model = boned_cube()
    model.bones[0] = replace(model.bones[0], stored_flags=(3, 0))
    data = dumps(replace(model, end_id=b"ZZZZ"))
    result = avalint.fix(data, ignore=["AVA501"])
    assert [applied.code for applied in result.applied] == ["AVA105"]
    assert loads(result.data).bones[0].stored_flags == (3, 0)
    assert avalint.fix(data).data == dumps(boned_cube())


def test_rounds_go_on_until_nothing_is_fixable():
    # Dropping the patch with a bad corner leaves vertices no other patch uses (AVA205).
    model = samples.grid(2, 1)
    model.patches.corners[1, 2] = 77
    result = avalint.fix(dumps(model), unsafe=True)
    assert [applied.code for applied in result.applied] == ["AVA201", "AVA205"]
    fixed = loads(result.data)
    assert len(fixed.patches) == 1 and len(fixed.vertices) == 4
    assert result.remaining == ()


def test_welding_hands_the_spare_vertex_over_to_ava205():
    from tests.fix.fix_defects import coincident_vertices

    data = coincident_vertices()
    both = avalint.fix(data, unsafe=True)
    assert [applied.code for applied in both.applied] == ["AVA206", "AVA205"]
    assert both.remaining == ()
    alone = avalint.fix(data, unsafe=True, select=["AVA206"])
    assert [applied.code for applied in alone.applied] == ["AVA206"]
    # The welded vertex stays, unused, still coincident: reported, not an internal error.
    assert [(d.code, d.pointer) for d in alone.remaining] == [("AVA206", "/vertices/6")]
    assert 6 not in loads(alone.data).patches.corners


@pytest.mark.parametrize("cut", [1, 5, 200])
def test_a_file_that_does_not_decode_fully_is_refused_untouched(cut):
    data = end_id()[:-cut]
    result = avalint.fix(data, unsafe=True)
    assert result.refused is not None and "not fixed" in result.refused
    assert result.data == data and not result.changed and result.applied == ()
    assert {d.code for d in result.remaining} & {"AVA103", "AVA104"}


def test_bad_magic_is_refused():
    data = b"X" + end_id()[1:]
    result = avalint.fix(data)
    assert result.refused is not None and not result.changed
    assert "AVA101" in {d.code for d in result.remaining}


def test_the_api_reads_a_path_and_never_writes(tmp_path):
    path = tmp_path / "model.ava"
    path.write_bytes(end_id())
    result = avalint.fix(path)
    assert result.file == str(path) and result.changed
    assert path.read_bytes() == end_id()


def test_the_api_selects_like_the_command_line():
    model = boned_cube()
    model.bones[0] = replace(model.bones[0], stored_flags=(2, 0))
    data = dumps(replace(model, end_id=b"XXXX"))
    assert [a.code for a in avalint.fix(data, select=["AVA5"]).applied] == ["AVA501"]
    assert [a.code for a in avalint.fix(data, select="AVA105").applied] == ["AVA105"]
    assert [a.code for a in avalint.fix(data, ignore=["AVA1"]).applied] == ["AVA501"]
    with pytest.raises(ValueError):
        avalint.fix(data, select=["AVA999"])


# -- verification with rules that break the contract -------------------------------


def _fake(code: str, check, fix, *, applicability=Applicability.SAFE, severity=Severity.WARNING):
    rule = Rule(code=code, name="fake-rule", severity=severity, fix_applicability=applicability, summary="a fake rule")
    return RuleEntry(rule, types.SimpleNamespace(__name__=f"fake_{code}", __doc__="", RULE=rule, check=check, fix=fix))


@pytest.fixture
def with_rule(monkeypatch):
    """Add a rule to the catalog for one test; returns the Settings selecting everything plus it."""

    def install(entry: RuleEntry) -> Settings:
        catalog = {**rules(), entry.code: entry}
        monkeypatch.setattr("avalint.analysis.registry.rules", lambda: catalog)
        return Settings(frozenset(c for c, e in catalog.items() if e.rule.default_enabled))

    return install


def _always(ctx):
    return [Problem("/reserved", "always wrong")]


def test_a_fix_that_raises_is_an_internal_error(with_rule):
    def fix(model, problems, ctx):
        raise KeyError("boom")

    settings = with_rule(_fake("AVA198", _always, fix))
    with pytest.raises(InternalError, match="AVA198"):
        fix_bytes(dumps(boned_cube()), settings)


def test_fixes_that_undo_each_other_hit_the_round_bound(monkeypatch):
    # AVA198 wants the reserved field's first byte odd, AVA199 wants it even: each repairs its
    # own finding and creates the other's, so fixing never settles.
    def rule(code, wanted):
        def check(ctx):
            return [Problem("/reserved", "wrong parity")] if ctx.model.reserved[0] % 2 != wanted else []

        def fix(model, problems, ctx):
            reserved = bytes([(model.reserved[0] + 1) % 256]) + model.reserved[1:]
            return replace(model, reserved=reserved, layout=None, decoder_anomalies=[])

        return _fake(code, check, fix, applicability=Applicability.UNSAFE)

    catalog = {**rules(), "AVA198": rule("AVA198", 1), "AVA199": rule("AVA199", 0)}
    monkeypatch.setattr("avalint.analysis.registry.rules", lambda: catalog)
    settings = Settings(frozenset(catalog))
    with pytest.raises(InternalError, match="did not settle after 5 rounds; still fixing: AVA19[89]"):
        fix_bytes(dumps(boned_cube()), settings, unsafe=True, max_rounds=5)


def test_a_fix_that_changes_nothing_is_an_internal_error(with_rule):
    def fix(model, problems, ctx):
        return replace(model, layout=None, decoder_anomalies=[])

    settings = with_rule(_fake("AVA198", _always, fix))
    with pytest.raises(VerificationError, match="AVA198") as caught:
        fix_bytes(dumps(boned_cube()), settings)
    assert caught.value.code == "AVA198"


def test_a_safe_fix_that_changes_content_is_refused(with_rule):
    def check(ctx):
        return [Problem("/end_id", "x")] if ctx.model.vertices[0, 0] == 0 else []

    def fix(model, problems, ctx):
        vertices = model.vertices.copy()
        vertices[0, 0] = 0.5
        return replace(model, vertices=vertices, layout=None, decoder_anomalies=[])

    settings = with_rule(_fake("AVA198", check, fix))
    with pytest.raises(VerificationError, match="content") as caught:
        fix_bytes(dumps(boned_cube()), settings)
    assert caught.value.code == "AVA198"


def test_a_fix_that_introduces_an_error_is_refused(with_rule):
    def check(ctx):
        return [Problem("/end_id", "x")] if ctx.model.patches.corners[0, 0] < 1000 else []

    def fix(model, problems, ctx):  # an out-of-range corner: AVA201, an error that was not there
        patches = model.patches.copy()
        patches.corners = patches.corners.copy()
        patches.corners[0, 0] = 1000
        return replace(model, patches=patches, layout=None, decoder_anomalies=[])

    settings = with_rule(_fake("AVA198", check, fix, applicability=Applicability.UNSAFE))
    data = dumps(boned_cube())
    with pytest.raises(VerificationError, match="AVA201") as caught:
        fix_bytes(data, settings, unsafe=True)
    assert caught.value.code == "AVA198"


def test_a_fix_that_leaves_its_finding_is_refused(with_rule):
    def check(ctx):
        return [Problem("/reserved", "x")] if ctx.model.reserved != b"\xff" * 4 else []

    def fix(model, problems, ctx):  # changes the file, but not what was asked
        return replace(model, end_id=b"WXYZ", layout=None, decoder_anomalies=[])

    settings = with_rule(_fake("AVA198", check, fix, applicability=Applicability.UNSAFE, severity=Severity.INFO))
    with pytest.raises(VerificationError, match="did not repair /reserved"):
        fix_bytes(dumps(replace(boned_cube(), header_id=b"WXYZ")), settings, unsafe=True)


def test_a_fix_returning_something_else_than_a_model(with_rule):
    settings = with_rule(_fake("AVA198", _always, lambda model, problems, ctx: None))
    with pytest.raises(InternalError, match="did not return a new Model"):
        fix_bytes(dumps(boned_cube()), settings)


def test_content_difference_sees_pixels_bones_and_geometry():
    base = samples.with_textures(boned_cube(), {0: samples.gradient(4, 3)})
    assert content_difference(base, loads(dumps(base))) is None
    other = samples.gradient(4, 3)
    other[1, 2, 0] ^= 1
    assert "pixels" in content_difference(base, samples.with_textures(boned_cube(), {0: other}))
    moved = replace(base, vertices=base.vertices + np.float32(1))
    assert "vertices" in content_difference(base, moved)
    bones = list(base.bones)
    bones[1] = replace(bones[1], vertices=bones[1].vertices[:-1])
    assert "bones/1/vertices" in content_difference(base, replace(base, bones=bones))
    repeated = list(base.bones)
    repeated[1] = replace(repeated[1], vertices=np.concatenate([repeated[1].vertices, repeated[1].vertices[:1]]))
    assert content_difference(base, replace(base, bones=repeated)) is None


def test_with_chunk_helper_round_trips():
    model = with_chunk(samples.grid(1, 1), 0, 2, 1, b"\x01\x05\x06" * 4)
    assert loads(dumps(model)).patches.textures[0].chunk == b"\x01\x05\x06" * 4
