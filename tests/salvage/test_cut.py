"""Cut files (SPEC §9): every record complete before the cut is kept byte for byte, nothing is invented.

Every cut point of a few fixed models (so every field boundary: inside counts,
the reserved field, bone names, texture chunks, the header), then any valid
model cut anywhere (Hypothesis). What must be kept comes from ``oracle``, which
reads the model's layout, not salvage.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import avalint
from avalint.core.errors import VerificationError
from avalint.format import samples
from avalint.format.codec import layout as L
from avalint.format.model import Bone, Patches
from avalint.repair.salvage import CutPlan, salvage_bytes
from tests.salvage.models import models
from tests.salvage.oracle import Layout, assert_keeps, complete_records


def rigged_textured_cube():
    model = samples.with_textures(samples.cube(), {1: samples.noise(3, 2, seed=1), 4: samples.gradient(5, 1)})
    model.bones = [
        Bone(b"root", None, (0, 0, 0), (0, 0, 0), (0, 1, 0), [0, 1, 2]),
        Bone(b"arm", 0, (1, 0, 0), (0, 0, 0), (0, 1, 0), [3, 4]),
        Bone(b"", 1, (1, 0, 0), (0, 0, 0), (0, 1, 0), []),
        Bone(b"leg", 0, (0, 1, 0), (0, 0, 0), (0, 0, 1), [5, 6, 7]),
    ]
    return model


def expectation(model, data: bytes, cut: int):
    """What salvaging ``data[:cut]`` must keep; None when the cut leaves a file that is no salvage case."""
    damaged = data[:cut]
    decoded = avalint.loads(damaged)
    if decoded.complete:
        return None
    stop = next(a for a in reversed(decoded.decoder_anomalies) if a.code in ("AVA103", "AVA104"))
    # §9: a count too large for the bytes, in a file that still ends on its header id, is taken as the
    # damage (the file is then cut at the count) unless the structure singles out another value.
    untrusted = stop.code == "AVA104" and stop.pointer in ("/vertices", "/patches") and damaged[-4:] == model.header_id
    if untrusted:
        assert stop.offset is not None  # a count's anomaly names the count's bytes
        return complete_records(model, stop.offset)
    return complete_records(model, cut)


def check_cut(model, data: bytes, cut: int) -> None:
    kept = expectation(model, data, cut)
    if kept is None:
        return
    out, report = salvage_bytes(data[:cut])
    assert report.exit_status == 1 or report.outcome == "restored"
    if cut < L.HEADER_SIZE:
        assert out is None and report.outcome == "nothing"
        return
    assert out is not None
    if report.outcome == "restored":  # the cut happened to leave a file with one working count
        assert report.correction is not None
        decoded = avalint.loads(out)
        assert decoded.complete and not decoded.trailing
        return
    assert_keeps(model, out, kept)
    assert (report.kept.vertices, report.kept.patches, report.kept.bones) == (
        kept.vertices, len(kept.patches), kept.bones)
    assert report.kept.bytes + report.dropped.bytes == cut


@pytest.mark.slow
@pytest.mark.parametrize("build", [rigged_textured_cube, samples.cube, lambda: samples.grid(2, 1)],
                         ids=["rigged_textured_cube", "cube", "grid"])
def test_every_cut_point_keeps_exactly_the_complete_records(build):
    model = build()
    data = avalint.dumps(model)
    for cut in range(len(data)):
        check_cut(model, data, cut)


def test_a_cut_inside_the_header_leaves_nothing_and_says_so():
    data = avalint.dumps(samples.cube())
    for cut in range(L.HEADER_SIZE):
        result = avalint.fix(data[:cut], salvage=True)
        assert result.salvage.outcome == "nothing" and result.refused
        assert result.data == data[:cut] and not result.changed


def test_bytes_a_writer_gets_wrong_are_refused_by_the_verification():
    data = avalint.dumps(samples.cube())[:700]  # inside patch 2
    wrote: list[bytes] = []

    def broken(plan: CutPlan, damaged: bytes) -> bytes:
        wrote.append(plan.encode(damaged)[:-1])  # the file's last byte is missing
        return wrote[-1]

    with pytest.raises(VerificationError, match="salvage wrote bytes that do not decode"):
        salvage_bytes(data, encode=broken)
    assert len(wrote) == 1 and not avalint.loads(wrote[0]).complete
    assert avalint.loads(salvage_bytes(data)[0]).complete  # what the plan itself writes passes


def test_patches_whose_corners_point_at_dropped_vertices_are_dropped_and_counted():
    model = samples.cube()
    corners = model.patches.corners.copy()  # the sample's arrays are shared: never edit them in place
    corners[2] = [0, 1, 9, 4]  # vertex 9 does not exist: the patch cannot be kept
    model.patches = Patches(corners, model.patches.controls, model.patches.attributes)
    data = avalint.dumps(model)
    cut = Layout.of(model).reserved + 2
    out, report = salvage_bytes(data[:cut])
    assert_keeps(model, out, complete_records(model, cut))
    assert report.kept.patches == 5 and report.dropped.patches == 1
    assert report.dropped.bytes == L.PATCH_SIZE + 2


def test_the_bone_tree_is_closed_by_the_flags_of_the_last_kept_records():
    model = rigged_textured_cube()
    data = avalint.dumps(model)
    cut = Layout.of(model).bone_ends[2] + 3  # inside the flags of 'leg', the second child of the root
    out, report = salvage_bytes(data[:cut])
    decoded = avalint.loads(out)
    assert [b.parent for b in decoded.bones] == [None, 0, 1]
    assert [b.stored_flags for b in decoded.bones] == [(1, 0), (1, 0), (0, 0)]
    assert "/bones/1/sibling: 1 -> 0 (the tree is closed after the kept bones)" in report.rewritten


@pytest.mark.slow
@settings(max_examples=150)
@given(models(), st.data())
def test_any_model_cut_anywhere_keeps_the_complete_records(model, data):
    raw = avalint.dumps(model)
    layout = Layout.of(model)
    boundaries = [L.HEADER_SIZE, layout.patch_count, layout.reserved, layout.end_id, *layout.patch_ends,
                  *layout.bone_ends, *layout.bone_count_fields, *layout.texture_size_fields.values()]
    near = st.sampled_from(boundaries).flatmap(lambda at: st.integers(at - 3, at + 5))
    cut = data.draw(st.one_of(st.integers(0, len(raw) - 1), near).filter(lambda c: 0 <= c < len(raw)))
    check_cut(model, raw, cut)
