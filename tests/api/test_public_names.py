"""The public surface: every type a user needs is a name of ``avalint``, every
exception derives from ``avalint.Error``, and severities are ordered by rank."""

import avalint

PUBLIC_TYPES = (
    "Model",
    "Patches",
    "Patch",
    "Bone",
    "Texture",
    "Diagnostic",
    "Severity",
    "FixResult",
    "AppliedFix",
    "Anomaly",
    "Attributes",
)
ERRORS = (
    "ArgumentError",
    "ConfigError",
    "ModelError",
    "InternalError",
    "ReadError",
    "RegistryError",
    "TextureError",
    "UnknownNameError",
    "VerificationError",
    "WriteError",
)


def test_the_public_types_are_names_of_the_package_with_a_docstring():
    for name in (*PUBLIC_TYPES, "Error", *ERRORS):
        value = getattr(avalint, name)
        assert isinstance(value, type), name
        assert name in avalint.__all__ and name in dir(avalint)
        assert (value.__doc__ or "").strip(), f"{name} has no docstring"
    for name in ("load", "loads", "dump", "dumps", "check", "fix"):
        assert (getattr(avalint, name).__doc__ or "").strip(), f"{name} has no docstring"


def test_every_public_method_and_property_has_a_docstring():
    for name in avalint.__all__:
        value = getattr(avalint, name)
        if not isinstance(value, type):
            continue
        for attribute, member in vars(value).items():
            if attribute.startswith("_"):
                continue
            if isinstance(member, (staticmethod, classmethod)):
                member = member.__func__
            if isinstance(member, property) or callable(member):
                assert (member.__doc__ or "").strip(), f"{name}.{attribute} has no docstring"


def test_an_unknown_name_is_an_attribute_error():
    try:
        avalint.NoSuchThing  # noqa: B018
    except AttributeError as error:
        assert "NoSuchThing" in str(error)
    else:
        raise AssertionError("avalint.NoSuchThing did not raise")


def test_every_exception_derives_from_error_and_from_the_builtin_a_caller_expects():
    for name in ERRORS:
        assert issubclass(getattr(avalint, name), avalint.Error), name
    assert issubclass(avalint.VerificationError, avalint.InternalError)
    assert issubclass(avalint.WriteError, OSError) and issubclass(avalint.ReadError, OSError)
    assert issubclass(avalint.ConfigError, ValueError) and issubclass(avalint.ModelError, ValueError)
    assert issubclass(avalint.TextureError, ValueError) and issubclass(avalint.ArgumentError, TypeError)


def test_a_texture_that_cannot_be_decoded_raises_an_avalint_error():
    texture = avalint.Texture(0, 3, chunk=b"\x00")
    try:
        texture.pixels  # noqa: B018 - reading it is the test
    except avalint.Error as error:
        assert isinstance(error, avalint.TextureError)
    else:
        raise AssertionError("pixels of a 0 x 3 texture did not raise")


def test_a_bad_selection_raises_an_avalint_error_that_is_a_value_error():
    try:
        avalint.fix(avalint.dumps(avalint.Model()), select=["AVA999"])
    except avalint.Error as error:
        assert isinstance(error, ValueError) and "AVA999" in str(error)
    else:
        raise AssertionError("an unknown code was accepted")


def test_severities_are_ordered_by_rank_not_by_name():
    S = avalint.Severity
    assert S.ERROR > S.WARNING > S.INFO
    assert sorted([S.INFO, S.ERROR, S.WARNING]) == [S.INFO, S.WARNING, S.ERROR]
    assert max([S.INFO, S.ERROR, S.WARNING]) is S.ERROR and min(S) is S.INFO
    assert S.ERROR >= "warning" and "info" < S.WARNING and S.WARNING <= S.WARNING
    assert S.ERROR == "error" and {S.ERROR: 1}["error"] == 1 and str(S.ERROR) == "error"
