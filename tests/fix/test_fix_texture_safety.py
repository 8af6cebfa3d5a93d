"""A safe fix keeps the content of a texture whose pixels are not all its chunk holds (issue 8, items 5 and 6).

Re-packing from the decoded pixels pads truncated data (AVA303), drops slack
(AVA304) and clips overruns no reading repairs (AVA301). AVA302's safe fix must
leave such a chunk alone, the fixer's verification must refuse a safe round that
does it anyway, and the unsafe fixes of AVA303/AVA304 must not clip overruns
that have no fix.
"""

from __future__ import annotations

import json
import types
from dataclasses import replace

import pytest
from click.testing import CliRunner

from avalint.analysis.engine import Settings, check_bytes
from avalint.analysis.registry import RuleEntry, rules
from avalint.cli import cli
from avalint.format import samples
from avalint.format.encode import dumps
from avalint.repair.fixer import VerificationError, fix_bytes
from tests.fix.fix_defects import with_chunk

# 2 x 1 textures: 8 channel rows of 2 bytes.
NOOP_TRUNCATED = bytes.fromhex("80 01 0a 0b 01 0c 0d 01 0e 0f 01 10 11 01 12 13 01 14 15 01 07 07".replace(" ", ""))
NOOP_SLACK = bytes.fromhex("80 01 0a 0b 01 0c 0d 01 0e 0f 01 10 11 ff 00".replace(" ", ""))
# 1 x 1 texture, 4 channel rows of 1 byte: the first packet (a 2-byte literal) overruns its row,
# and the stream reading does not fill the texture exactly, so AVA301 has no fix.
NOOP_OVERRUN = bytes.fromhex("80 01 0a 0b 00 0c 00 0d 00 0e".replace(" ", ""))

CASES = {
    "truncated": (2, 2, NOOP_TRUNCATED, "AVA303"),
    "slack": (2, 1, NOOP_SLACK, "AVA304"),
    "overrun": (1, 1, NOOP_OVERRUN, "AVA301"),
}


def textured(width: int, height: int, chunk: bytes) -> bytes:
    return dumps(with_chunk(samples.grid(1, 1), 0, width, height, chunk))


def findings(data: bytes) -> dict[str, bool]:
    """code -> whether a fix is offered, for the texture findings."""
    return {d.code: d.fix is not None for d in check_bytes(data) if d.code.startswith("AVA30")}


@pytest.mark.parametrize("case", CASES)
def test_noop_in_a_texture_with_a_lossy_defect_has_no_safe_fix(case):
    width, height, chunk, other = CASES[case]
    data = textured(width, height, chunk)
    found = findings(data)
    assert found["AVA302"] is False and other in found


@pytest.mark.parametrize("case", CASES)
def test_a_safe_fix_leaves_such_a_chunk_alone(case, tmp_path):
    width, height, chunk, other = CASES[case]
    path = tmp_path / "model.ava"
    data = textured(width, height, chunk)
    path.write_bytes(data)
    result = CliRunner().invoke(cli, ["fix", "--isolated", str(path)], catch_exceptions=False)
    assert result.exit_code in (0, 1), result.output  # AVA304 is a warning
    assert path.read_bytes() == data
    assert other in {d.code for d in check_bytes(path.read_bytes())}


def test_a_texture_its_chunk_cannot_fill_gets_no_fix_and_fix_does_not_crash(tmp_path):
    # R12: 17 x 1 pixels need 68 bytes; the 1-byte chunk "80" yields at most 64.
    path = tmp_path / "model.ava"
    data = textured(17, 1, b"\x80")
    path.write_bytes(data)
    check = CliRunner().invoke(cli, ["check", "--isolated", "--no-cache", "--output-format", "json", str(path)])
    assert check.exit_code == 1, check.output
    noop = [d for d in json.loads(check.stdout) if d["code"] == "AVA302"]
    assert len(noop) == 1 and noop[0]["fix"] is None
    for args in ([], ["--unsafe-fixes"]):
        result = CliRunner().invoke(cli, ["fix", "--isolated", *args, str(path)], catch_exceptions=False)
        assert result.exit_code == 1, result.output
        assert path.read_bytes() == data


@pytest.mark.parametrize("code", ["AVA303", "AVA304"])
def test_an_unsafe_repack_does_not_clip_an_overrun_that_has_no_fix(code):
    # Truncated (or with slack) and an overrun no reading repairs: padding or dropping would also cut the overrun.
    chunk = {"AVA303": bytes.fromhex("01 0a 0b 00 0c"), "AVA304": bytes.fromhex("01 0a 0b 00 0c 00 0d 00 0e 00 0f 00")}[
        code
    ]
    data = textured(1, 1, chunk)
    found = findings(data)
    assert found.get(code) is False and found.get("AVA301") is False
    result = fix_bytes(data, unsafe=True)
    assert result.data == data


def test_verification_refuses_a_safe_repack_that_pads_a_truncated_texture(monkeypatch):
    # The AVA302 fix as it was: every no-op finding offered, whatever else is wrong with the texture.
    catalog = dict(rules())
    entry = catalog["AVA302"]

    def check(ctx):
        for problem in entry.module.check(ctx):
            problem.fixable = True
            yield problem

    module = type(entry.module)("rle_noop_unguarded")
    module.__dict__.update(vars(entry.module))
    module.check = check
    catalog["AVA302"] = RuleEntry(entry.rule, module)
    monkeypatch.setattr("avalint.analysis.registry.rules", lambda: catalog)
    settings = Settings(frozenset(code for code, e in catalog.items() if e.rule.default_enabled))
    for case in CASES:
        width, height, chunk, other = CASES[case]
        with pytest.raises(VerificationError, match="safe but changed the content") as caught:
            fix_bytes(textured(width, height, chunk), settings)
        assert caught.value.code == "AVA302"


def test_verification_refuses_a_safe_round_after_which_an_unsafe_finding_is_gone(monkeypatch):
    # The content is the same (a bone's vertex set, not the repetition of its indices), but one of two
    # AVA502 findings, which only an unsafe fix repairs, vanished in a safe round.
    from avalint.analysis.edit import rebuilt
    from avalint.analysis.rule import Problem, Rule
    from avalint.core.diagnostics import Applicability, Severity

    def check(ctx):
        return [Problem("/bones/0", "twice")] if len(ctx.model.bones[0].vertices) == 2 else []

    def fix(model, problems, ctx):
        bones = [replace(model.bones[0], vertices=model.bones[0].vertices[:1]), *model.bones[1:]]
        return rebuilt(model, bones=bones)

    rule = Rule(
        code="AVA198", name="fake-rule", severity=Severity.WARNING, fix_applicability=Applicability.SAFE, summary="fake"
    )
    module = types.SimpleNamespace(__name__="fake", __doc__="", RULE=rule, check=check, fix=fix)
    catalog = {**rules(), "AVA198": RuleEntry(rule, module)}
    monkeypatch.setattr("avalint.analysis.registry.rules", lambda: catalog)
    model = samples.grid(1, 1)
    model.bones = [replace(samples.bones_covering(4, 1)[0], vertices=[99, 99])]
    with pytest.raises(VerificationError, match="AVA502 at /bones/0/vertices/.* is gone") as caught:
        fix_bytes(dumps(model), Settings(frozenset(catalog)))
    assert caught.value.code == "AVA198"
