"""Small helpers several rule tests share."""

from avalint.analysis.engine import check_bytes
from avalint.core.diagnostics import Severity
from avalint.format.codec import layout as L


def errors(data):
    """(code, pointer) of every error-severity finding under the default rules."""
    return {(d.code, d.pointer) for d in check_bytes(data) if d.severity is Severity.ERROR}


def with_attribute(model, patch, name, value):
    """``model`` with one material attribute (R7 name) of one patch set, in place."""
    model.patches.attributes[patch, L.ATTRIBUTE_INDEX[name]] = value
    return model


def found(data, codes, **options):
    """(code, pointer) of what the rules ``codes`` report on ``data`` under these options."""
    from avalint.analysis.engine import Settings
    from avalint.analysis.options import Options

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


def fixed_by(rule, model, *, only_fixable: bool = False):
    """``model`` written and decoded, fixed by ``rule`` for what it finds (its fixable findings alone when
    ``only_fixable``), then written and decoded again: what ``fix`` would keep."""
    from avalint.analysis.rule import Context, each_problem
    from avalint.format.decode import loads
    from avalint.format.encode import dumps

    decoded = loads(dumps(model))
    ctx = Context(decoded)
    problems = [p for p in each_problem(rule.check(ctx)) if p.fixable or not only_fixable]
    return loads(dumps(rule.fix(decoded, problems, ctx)))


def skinned(*, below: int = 2, above: int = 1, list_size: int = 6, bones: int = 5):
    """Models of up to 8 vertices whose corners and bone vertex lists hold indices from ``-below`` to
    ``count + above`` (so some are out of range): a Hypothesis strategy."""
    import numpy as np
    from hypothesis import strategies as st

    from avalint.format.model import Bone, Model, Patches

    @st.composite
    def models(draw):
        count = draw(st.integers(0, 8))
        index = st.integers(-below, count + above)
        corners = draw(st.lists(st.lists(index, min_size=4, max_size=4), max_size=4))
        lists = draw(st.lists(st.lists(index, max_size=list_size), max_size=bones))
        skin = [Bone(name=b"b%d" % i, vertices=v) for i, v in enumerate(lists)]
        patches = Patches(np.array(corners, np.int32).reshape(-1, 4))
        return Model(vertices=np.zeros((count, 3)), patches=patches, bones=skin)

    return models()


def fix_checked(rule, model, expected: set[str]):
    """``rule`` finds exactly the ``expected`` pointers in ``model`` and its fix leaves none: the repaired model."""
    from avalint.analysis.rule import Context, each_problem

    ctx = Context(model)
    problems = list(each_problem(rule.check(ctx)))
    assert {p.pointer for p in problems} == expected
    repaired = rule.fix(model, problems, ctx)
    assert list(each_problem(rule.check(Context(repaired)))) == []
    return repaired


def fix_bytes_checked(rule, data: bytes, coverage: tuple[str, ...]) -> bytes:
    """``rule``'s fix of every finding in ``data``: the input model untouched, no finding of ``coverage``
    left and no error added. The fixed bytes."""
    from avalint.analysis.rule import Context, each_problem
    from avalint.format.decode import loads
    from avalint.format.encode import dumps

    model = loads(data)
    ctx = Context(model)
    after = dumps(rule.fix(model, list(each_problem(rule.check(ctx))), ctx))
    assert dumps(model) == data
    assert found(after, coverage) == []
    assert errors(after) <= errors(data)
    return after
