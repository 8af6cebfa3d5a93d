"""The Python API as a library user meets it: only ``import avalint``, nothing internal.

One input rule for load/check/fix, the same options everywhere, safe writing,
a model that stays true after edits, named attributes, value equality, and
JSON-ready results.
"""

import pytest

import avalint

CORPUS = __file__.rsplit("/tests/", 1)[0] + "/corpus"
CUBE = f"{CORPUS}/valid/textured_cube.ava"
COLOR = f"{CORPUS}/invalid/AVA402_color_out_of_range.ava"
OVERRUN = f"{CORPUS}/invalid/AVA301_overrun_stream_packed.ava"
TRAILING = f"{CORPUS}/invalid/AVA106_trailing_data.ava"
COINCIDENT = f"{CORPUS}/invalid/AVA206_coincident_vertices.ava"


def read(path):
    with open(path, "rb") as handle:
        return handle.read()


def raises(kind, call, *args, **kwargs):
    """The exception ``call`` raises, asserting its type."""
    try:
        call(*args, **kwargs)
    except kind as error:
        return error
    raise AssertionError(f"{call.__name__} did not raise {kind.__name__}")


def codes(diagnostics):
    return [(d.code, d.pointer) for d in diagnostics]


def square(**fields):
    """One flat patch on four vertices, built by hand."""
    corners = [[0, 1, 2, 3]]
    vertices = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    return avalint.Model(vertices=vertices, patches=avalint.Patches(corners), **fields)


# -- one input rule ---------------------------------------------------------------------


def test_bytes_like_are_contents_and_str_or_pathlike_are_paths(tmp_path):
    data = read(COLOR)
    expected = codes(avalint.check(COLOR))
    assert expected == [("AVA402", "/patches/0/attributes/color_r")]
    for source in (data, bytearray(data), memoryview(data)):
        assert codes(avalint.check(source)) == expected
        assert avalint.load(source) == avalint.loads(data)
        assert avalint.fix(source, unsafe=True).changed
    copy = tmp_path / "copy.ava"
    copy.write_bytes(data)
    assert codes(avalint.check(copy)) == expected and codes(avalint.check(str(copy))) == expected
    # A path given as bytes is contents, not a path: this is not an AVA file.
    assert "AVA101" in [d.code for d in avalint.check(COLOR.encode())]


def test_a_binary_file_object_is_read_and_left_open(tmp_path):
    for call in (avalint.load, avalint.check, avalint.fix):
        with open(COLOR, "rb") as handle:
            call(handle)
            assert not handle.closed
    with open(COLOR, "rb") as handle:
        (diagnostic,) = avalint.check(handle)
    assert diagnostic.file == COLOR  # the file object's name
    with open(COLOR, encoding="latin-1") as text:
        assert "binary mode" in str(raises(TypeError, avalint.check, text))


def test_an_int_is_rejected_everywhere_and_closes_nothing():
    with open(COLOR, "rb") as handle:
        for call in (avalint.load, avalint.check, avalint.fix):
            error = raises(TypeError, call, handle.fileno())
            assert isinstance(error, avalint.Error) and "source" in str(error)
        assert handle.read(1) == b"B"  # the descriptor is still open
    assert "bytes" in str(raises(TypeError, avalint.loads, "robot.ava"))


def test_check_takes_a_model_and_name_sets_the_file_name():
    model = avalint.load(COLOR)
    (diagnostic,) = avalint.check(model, name="robot.ava")
    assert (diagnostic.file, diagnostic.code, diagnostic.offset) == ("robot.ava", "AVA402", 281)
    assert avalint.check(read(COLOR), name="robot.ava")[0].file == "robot.ava"
    assert avalint.check(read(COLOR))[0].file == "-"
    assert avalint.fix(read(COLOR), name="robot.ava").file == "robot.ava"
    assert "name" in str(raises(TypeError, avalint.check, model, name=3))


def test_a_missing_file_raises_read_error_from_load_check_and_fix(tmp_path):
    missing = tmp_path / "missing.ava"
    for call in (avalint.load, avalint.check, avalint.fix):
        error = raises(avalint.ReadError, call, missing)
        assert isinstance(error, OSError) and error.errno == 2 and error.filename == str(missing)
    assert raises(avalint.ReadError, avalint.check, tmp_path).filename == str(tmp_path)


# -- the same options everywhere ----------------------------------------------------------


def test_selection_and_severity_options_on_check_and_fix():
    data = read(OVERRUN)
    assert codes(avalint.check(data, select="AVA303")) == [("AVA303", "/patches/0/texture/rows/1/green")]
    assert [d.code for d in avalint.check(data, ignore=["AVA3"])] == []
    assert [d.code for d in avalint.check(data, select=["AVA303"], extend_select=["AVA301"])] == ["AVA301"] * 2 + [
        "AVA303"
    ]
    levels = {d.code: d.severity for d in avalint.check(data, severity={"AVA301": "info"})}
    assert levels == {"AVA301": avalint.Severity.INFO, "AVA303": avalint.Severity.ERROR}
    assert avalint.fix(data, ignore="AVA301").applied == ()
    assert [a.code for a in avalint.fix(data, select=["AVA301"]).applied] == ["AVA301"]
    fixed = avalint.fix(data, severity={"AVA3": "warning"})
    assert fixed.remaining == () and fixed.changed


def test_rule_options_are_keywords_of_check_and_fix():
    data = read(COLOR)
    assert avalint.check(data, color_range=(0.0, 2.0)) == []
    assert avalint.check(data, color_range=[0, 2]) == []
    assert not avalint.fix(data, unsafe=True, color_range=(0.0, 2.0)).changed
    assert len(avalint.check(read(COINCIDENT))) == 2
    assert len(avalint.check(read(COINCIDENT), coincident_tolerance=2.0)) > 2  # every vertex is near another


def test_wrong_types_are_type_errors_naming_the_parameter():
    data = read(COLOR)
    cases = [
        ("select", dict(select=3)),
        ("ignore", dict(ignore=[3])),
        ("extend_select", dict(extend_select=b"AVA1")),
        ("severity", dict(severity=["AVA301"])),
        ("edge_tolerance", dict(edge_tolerance="small")),
        ("color_range", dict(color_range=0.5)),
        ("max_texture_pixels", dict(max_texture_pixels=1.5)),
        ("config", dict(config=3)),
        ("unknown_option", dict(unknown_option=1)),
    ]
    for parameter, keywords in cases:
        for call in (avalint.check, avalint.fix):
            error = raises(TypeError, call, data, **keywords)
            assert parameter in str(error) and isinstance(error, avalint.Error), (parameter, str(error))
    assert "unsafe" in str(raises(TypeError, avalint.fix, data, unsafe="yes"))
    assert "partial" in str(raises(TypeError, avalint.dumps, avalint.Model(), partial="no"))


def test_wrong_values_are_value_errors_naming_the_parameter():
    data = read(COLOR)
    for parameter, keywords in (
        ("select", dict(select=["AVA999"])),
        ("severity", dict(severity={"AVA301": "fatal"})),
        ("edge_tolerance", dict(edge_tolerance=-1.0)),
        ("color_range", dict(color_range=(1.0, 0.0))),
    ):
        error = raises(avalint.ConfigError, avalint.check, data, **keywords)
        assert isinstance(error, ValueError) and parameter in str(error)


def project(tmp_path, monkeypatch, config, text, relative):
    """A project with one configuration file and the AVA402 sample at ``relative``; run from its root."""
    (tmp_path / config).write_text(text)
    target = tmp_path / relative
    target.parent.mkdir(parents=True)
    target.write_bytes(read(COLOR))
    monkeypatch.chdir(tmp_path)
    return target


def test_configuration_files_are_read_only_when_asked(tmp_path, monkeypatch):
    target = project(
        tmp_path, monkeypatch, ".avalint.toml", 'ignore = ["AVA402"]\nunsafe-fixes = true\n', "sub/colors.ava"
    )
    assert [d.code for d in avalint.check(target)] == ["AVA402"]
    assert avalint.check(target, config=True) == []
    assert avalint.check(target, config=tmp_path / ".avalint.toml") == []
    assert [d.code for d in avalint.check(target, config=True, extend_select=["AVA402"])] == ["AVA402"]
    assert not avalint.fix(target).changed  # AVA402's fix is unsafe: not run unless asked
    assert avalint.fix(target, config=True, select=["AVA402"]).changed  # unsafe-fixes = true
    assert not avalint.fix(target, config=True, select=["AVA402"], unsafe=False).changed
    error = raises(avalint.ConfigError, avalint.check, target, config=tmp_path / "none.toml")
    assert "none.toml" in str(error)


def test_per_file_ignores_apply_by_the_file_name_or_name(tmp_path, monkeypatch):
    legacy = project(
        tmp_path, monkeypatch, "avalint.toml", '[per-file-ignores]\n"legacy/*.ava" = ["AVA4"]\n', "legacy/colors.ava"
    )
    assert avalint.check(legacy, config=True) == []
    assert avalint.check(read(COLOR), config=True, name="legacy/x.ava") == []
    assert len(avalint.check(read(COLOR), config=True, name="new/x.ava")) == 1


# -- safe writing -----------------------------------------------------------------------


def test_dump_writes_a_path_atomically_and_a_file_object_without_closing_it(tmp_path):
    model = avalint.load(CUBE)
    target = tmp_path / "out.ava"
    target.write_bytes(b"old")
    target.chmod(0o640)
    avalint.dump(model, target)
    assert target.read_bytes() == read(CUBE) and (target.stat().st_mode & 0o777) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.ava"]  # no temporary file left
    with open(tmp_path / "other.ava", "wb") as handle:
        avalint.dump(model, handle)
        assert not handle.closed
    assert (tmp_path / "other.ava").read_bytes() == read(CUBE)
    assert "target" in str(raises(TypeError, avalint.dump, model, 1))
    target.chmod(0o440)
    assert isinstance(raises(avalint.WriteError, avalint.dump, model, target), avalint.Error)


def test_a_model_whose_decoding_stopped_is_written_only_with_partial():
    data = read(CUBE)[:877]
    model = avalint.loads(data)
    assert not model.complete
    error = raises(avalint.ModelError, avalint.dumps, model)
    assert isinstance(error, ValueError) and error.field == "complete" and error.pointer.startswith("/")
    assert "partial=True" in str(error)
    assert len(avalint.dumps(model, partial=True)) < len(data)
    assert raises(avalint.ModelError, avalint.dumps, avalint.loads(b"garbage")).field == "complete"
    # A wrong magic alone loses nothing: the file was read to its end and comes back as it was.
    bad_magic = read(f"{CORPUS}/invalid/AVA101_bad_magic.ava")
    assert avalint.dumps(avalint.loads(bad_magic)) == bad_magic


def test_dumps_refuses_what_it_cannot_write_faithfully_naming_field_and_pointer():
    def refused(edit):
        model = square(bones=[avalint.Bone(name=b"root"), avalint.Bone(name=b"arm", parent=0)])
        avalint.dumps(model)
        edit(model)
        error = raises(avalint.ModelError, avalint.dumps, model)
        return error.field, error.pointer

    def set_(attribute, value):
        return lambda model: setattr(model, attribute, value)

    assert refused(lambda m: setattr(m.bones[1], "name", b"a\0b")) == ("name", "/bones/1/name")
    assert refused(lambda m: setattr(m.bones[0], "name", "root")) == ("name", "/bones/0/name")
    assert refused(lambda m: setattr(m.patches, "controls", m.patches.controls[:0])) == ("patches.controls", "/patches")
    assert refused(lambda m: setattr(m.patches, "corners", m.patches.corners.astype("float64"))) == (
        "patches.corners",
        "/patches",
    )
    assert refused(set_("vertices", square().vertices.astype("float64"))) == ("vertices", "/vertices")
    assert refused(lambda m: m.patches.textures.update({1: avalint.Texture(1, 1, chunk=b"\x00\x00" * 4)})) == (
        "patches.textures",
        "/patches/textures",
    )
    assert refused(lambda m: setattr(m.bones[1], "parent", 1)) == ("parent", "/bones/1/parent")
    assert refused(set_("header_id", b"AV")) == ("header_id", "/header/id")
    assert refused(set_("end_id", "AVA1")) == ("end_id", "/end_id")
    assert refused(set_("trailing", None)) == ("trailing", "/trailing")


def test_bone_names_given_as_str_are_encoded_as_ascii_or_refused():
    assert avalint.Bone(name="hip").name == b"hip"
    error = raises(avalint.ModelError, avalint.Bone, name="hüfte")
    assert error.field == "name" and "ASCII" in str(error)
    assert isinstance(raises(avalint.ModelError, avalint.Bone, name=b"a\0"), ValueError)


# -- a model built by hand, edited, written ---------------------------------------------------


def test_a_model_built_from_scratch_round_trips_and_checks_clean():
    model = square(bones=[avalint.Bone(name="root", vertices=[0, 1, 2, 3])])
    model.patches[0].attributes["color_r"] = 0.75
    model.patches[0].texture = avalint.Texture.from_pixels(avalint.load(CUBE).patches[0].texture.pixels)
    data = avalint.dumps(model)
    again = avalint.loads(data)
    assert again == model and avalint.dumps(again) == data
    assert again.patches[0].attributes["color_r"] == 0.75
    assert [d.code for d in avalint.check(data) if d.severity >= avalint.Severity.WARNING] == []


def test_the_anomalies_follow_the_edits():
    model = avalint.load(OVERRUN)
    assert {a.code for a in model.anomalies} == {"AVA301", "AVA303"}
    texture = model.patches[0].texture
    model.patches[0].texture = texture.repacked()
    assert [a.code for a in model.anomalies if a.code.startswith("AVA3")] == []
    assert [d.code for d in avalint.check(model)] == []
    trailing = avalint.load(TRAILING)
    assert [d.code for d in avalint.check(trailing)] == ["AVA106"]
    trailing.trailing = b""
    assert avalint.check(trailing) == []


def test_attributes_by_name_write_into_the_model():
    model = avalint.load(COLOR)
    attributes = model.patches[0].attributes
    assert (
        attributes["color_r"] == 1.5
        and len(attributes) == 16
        and list(attributes)[:3] == ["color_b", "color_g", "color_r"]
    )
    attributes["color_r"] = 1.0
    assert model.patches.attributes[0].tolist()[2] == 1.0 and avalint.check(model) == []
    error = raises(KeyError, lambda: attributes["red"])
    assert isinstance(error, avalint.Error)
    assert "'red'" in str(error) and "color_r" in str(error) and "spec_intensity" in str(error)


def test_patches_compare_by_value_and_arrays_are_writable():
    first, second = avalint.load(CUBE), avalint.load(CUBE)
    assert first.patches[0] == first.patches[0] == second.patches[0]
    assert first.patches[0] != first.patches[1]
    second.patches[0].controls[0, 0] += 1
    assert first.patches[0] != second.patches[0]
    second.vertices[0, 0] = 9.0
    assert avalint.loads(avalint.dumps(second)).vertices[0, 0] == 9.0
    pixels = first.patches[0].texture.pixels
    assert not pixels.flags.writeable  # a texture is replaced, never edited in place
    edited = pixels.copy()
    edited[0, 0] = (1, 2, 3, 4)
    first.patches[0].texture = avalint.Texture.from_pixels(edited)
    assert avalint.loads(avalint.dumps(first)).patches[0].texture.pixels[0, 0].tolist() == [1, 2, 3, 4]
    first.patches[0].texture = None
    assert 0 not in avalint.loads(avalint.dumps(first)).patches.textures


# -- results as data ---------------------------------------------------------------------------


def json_ready(value):
    if isinstance(value, dict):
        return all(isinstance(k, str) and json_ready(v) for k, v in value.items())
    if isinstance(value, list):
        return all(json_ready(v) for v in value)
    return value is None or type(value) in (str, int, float, bool)


def test_results_have_json_ready_to_dict():
    data = read(OVERRUN)
    (diagnostic, *_) = avalint.check(data)
    assert json_ready(diagnostic.to_dict()) and diagnostic.to_dict()["severity"] == "error"
    assert diagnostic.to_dict()["fix"] == {"applicability": "safe", "description": diagnostic.fix.description}
    anomaly = avalint.load(OVERRUN).anomalies[0]
    assert json_ready(anomaly.to_dict()) and anomaly.to_dict()["code"] == "AVA301"
    result = avalint.fix(data)
    as_dict = result.to_dict()
    assert json_ready(as_dict) and "data" not in as_dict and as_dict["changed"] is True
    assert as_dict["applied"] == [applied.to_dict() for applied in result.applied]
    assert json_ready(result.applied[0].to_dict()) and result.applied[0].to_dict()["code"] == "AVA301"
    assert bytes.fromhex(result.to_dict(data=True)["data"]) == result.data


def test_diagnostics_sort_by_file_then_offset():
    found = avalint.check(read(OVERRUN), name="b.ava") + avalint.check(read(COLOR), name="a.ava")
    ordered = sorted(found)
    assert [d.file for d in ordered] == ["a.ava"] + ["b.ava"] * 3
    assert [d.offset for d in ordered[1:]] == sorted(d.offset for d in ordered[1:])


def test_str_of_a_diagnostic_is_the_concise_line():
    (diagnostic,) = avalint.check(read(COLOR), name="robot.ava")
    assert str(diagnostic) == f"robot.ava:0x119: AVA402 [warning] {diagnostic.message}"
    assert "\n" not in str(diagnostic)


@pytest.mark.slow
def test_reprs_stay_short_whatever_the_file_size():
    model = square()
    model.vertices = model.vertices.repeat(3000, axis=0)  # 12 000 vertices, nearly all unused
    data = avalint.dumps(model)
    result = avalint.fix(data, unsafe=True, select=["AVA205", "AVA206"])
    assert len(result.original) > 100_000 and result.applied
    decoded = avalint.loads(data)
    for value in (result, *result.applied, model, model.patches, model.patches[0], decoded, decoded.layout):
        assert len(repr(value)) < 300, type(value).__name__
    unfixed = avalint.fix(data, select=["AVA4"])
    assert len(repr(avalint.fix(data, ignore=["AVA205", "AVA206"]))) < 300 and len(repr(unfixed)) < 300
    assert len(repr(avalint.Bone(name=b"x", vertices=list(range(5000))))) < 100


def test_budgets_are_options_too_and_a_message_says_where_a_limit_was_set(tmp_path, monkeypatch):
    target = project(tmp_path, monkeypatch, "avalint.toml", "max-vertices = 2\n", "models/colors.ava")
    assert avalint.check(target, select=["AVA6"]) == []
    (configured,) = avalint.check(target, select=["AVA6"], config=True)
    assert configured.code == "AVA601" and "avalint.toml" in configured.message
    (given,) = avalint.check(target, select=["AVA6"], config=True, max_vertices=3)
    assert "avalint.toml" not in given.message and "3" in given.message
    assert avalint.check(target, select=["AVA6"], config=True, max_vertices=None) == []
    assert "max_vertices" in str(raises(TypeError, avalint.check, target, max_vertices=2.5))


def test_a_salvaged_fix_result_is_json_ready_too():
    result = avalint.fix(read(CUBE)[:877], salvage=True)
    assert result.salvage is not None and json_ready(result.to_dict())
    assert result.to_dict()["salvage"]["outcome"] == result.salvage.outcome and len(repr(result)) < 300
    assert "salvage" in str(raises(TypeError, avalint.fix, read(CUBE), salvage="yes"))
