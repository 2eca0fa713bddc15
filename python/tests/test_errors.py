# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Typed errors with their location, and bad arrays: a clear exception, never a crash."""

import numpy as np
import pytest

import afdmesh
from conftest import checked, rectangle


def test_hierarchy():
    for cls in (afdmesh.ParseError, afdmesh.UnclosedLoopError, afdmesh.IntersectionError, afdmesh.HoleOutsideError,
                afdmesh.DuplicatePointError, afdmesh.NonFiniteError, afdmesh.SizeFieldError, afdmesh.OptionError):
        assert issubclass(cls, afdmesh.InputError)
    assert issubclass(afdmesh.InputError, afdmesh.Error) and issubclass(afdmesh.InputError, ValueError)
    assert issubclass(afdmesh.BudgetError, afdmesh.Error) and issubclass(afdmesh.ContractError, afdmesh.Error)
    assert issubclass(afdmesh.Error, RuntimeError)


def test_crossing_segments_name_both_and_the_crossing():
    pts = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.2, 0.5], [0.8, 0.5], [0.5, 0.2], [0.5, 0.8]], float)
    segs = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [6, 7]])
    with pytest.raises(afdmesh.IntersectionError) as e:
        afdmesh.mesh(pts, segs, h=0.1)
    err = e.value
    assert {err.segment, err.other_segment} == {4, 5}
    assert err.crossing == pytest.approx((0.5, 0.5))
    assert err.reason and str(err).endswith(err.reason) or err.reason in str(err)
    # The documented repair splits them.
    m = checked(afdmesh.mesh(pts, segs, h=0.1, split_crossings=True))
    assert any("cross" in r for r in m.repairs)


def test_duplicate_points_and_the_repair():
    pts, segs = rectangle()
    pts = np.vstack([pts, pts[:1]])
    segs = np.vstack([segs, [[0, 4, 0]]])
    with pytest.raises(afdmesh.DuplicatePointError) as e:
        afdmesh.mesh(pts, segs, h=0.2)
    assert e.value.vertex in (0, 4) and e.value.where == pytest.approx((0.0, 0.0))
    m = checked(afdmesh.mesh(pts, segs, h=0.2, merge_duplicates=True))
    assert m.repairs


def test_hole_outside_and_bad_sizes():
    pts, segs = rectangle()
    with pytest.raises(afdmesh.HoleOutsideError):
        afdmesh.mesh(pts, segs, holes=[[5.0, 5.0]], h=0.2)
    for h in (0.0, -1.0):
        with pytest.raises(afdmesh.OptionError):
            afdmesh.mesh(pts, segs, h=h)
    with pytest.raises(afdmesh.SizeFieldError):
        afdmesh.mesh(pts, segs, density=[[0.0, 0.0, -0.1]])
    with pytest.raises(afdmesh.SizeFieldError):  # every density point far away: other units?
        afdmesh.mesh(pts, segs, density=[[1e6, 1e6, 0.1]])


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates(bad):
    pts, segs = rectangle()
    pts[2, 1] = bad
    with pytest.raises(afdmesh.NonFiniteError) as e:
        afdmesh.mesh(pts, segs, h=0.2)
    assert e.value.vertex == 2 and "points" in str(e.value)
    with pytest.raises(afdmesh.NonFiniteError):
        afdmesh.mesh(*rectangle(), density=[[0.0, 0.0, bad]])


def test_bad_shapes_and_dtypes():
    pts, segs = rectangle()
    with pytest.raises(afdmesh.InputError, match=r"points: expected an \(n, 2\) array, got shape \(4, 3\)"):
        afdmesh.mesh(np.zeros((4, 3)), segs, h=0.1)
    with pytest.raises(afdmesh.InputError, match="got shape"):
        afdmesh.mesh(pts.ravel(), segs, h=0.1)
    with pytest.raises(afdmesh.InputError, match="segments"):
        afdmesh.mesh(pts, segs[:, :1], h=0.1)
    with pytest.raises(TypeError, match="segments: expected an array of integers, got dtype float64"):
        afdmesh.mesh(pts, segs.astype(float), h=0.1)
    with pytest.raises(TypeError, match="points"):
        afdmesh.mesh(pts.astype(complex), segs, h=0.1)
    with pytest.raises(TypeError, match="points"):
        afdmesh.mesh([["a", "b"]] * 4, segs, h=0.1)
    with pytest.raises(TypeError):
        afdmesh.mesh(pts.astype(object), segs, h=0.1)
    with pytest.raises(afdmesh.InputError, match="regions"):
        afdmesh.mesh(pts, segs, regions=[[0.5, 0.5]], h=0.1)
    with pytest.raises(afdmesh.InputError, match="not an integer"):
        afdmesh.mesh(pts, segs, regions=[[0.5, 0.5, 1.5]], h=0.1)


@pytest.mark.parametrize("index", [4, -1, 2**40])
def test_segment_index_out_of_range(index):
    pts, segs = rectangle()
    segs[1, 1] = index
    with pytest.raises(afdmesh.InputError, match="segment 1 refers to point") as e:
        afdmesh.mesh(pts, segs, h=0.1)
    assert e.value.segment == 1
    with pytest.raises(afdmesh.InputError, match="out of range"):
        afdmesh.mesh(pts, np.array([[0, 2**64 - 1]], dtype=np.uint64), h=0.1)


def test_non_contiguous_and_read_only_inputs_are_read_correctly():
    pts, segs = rectangle()
    expected = afdmesh.mesh(pts, segs, h=0.1)
    # Every other row and column of bigger arrays, and Fortran order: the same mesh.
    wide = np.zeros((8, 4))
    wide[::2, ::2] = pts
    big = np.zeros((4, 6), dtype=np.int32)
    big[:, ::2] = segs
    strided = afdmesh.mesh(wide[::2, ::2], big[:, ::2], h=0.1)
    fortran = afdmesh.mesh(np.asfortranarray(pts), np.asfortranarray(segs), h=0.1)
    ro_pts, ro_segs = pts.copy(), segs.copy()
    ro_pts.flags.writeable = False
    ro_segs.flags.writeable = False
    read_only = afdmesh.mesh(ro_pts, ro_segs, h=0.1)
    for m in (strided, fortran, read_only):
        np.testing.assert_array_equal(m.points, expected.points)
        np.testing.assert_array_equal(m.triangles, expected.triangles)
    # Integer coordinates and lists are converted.
    np.testing.assert_array_equal(afdmesh.mesh(pts.astype(int).tolist(), segs.tolist(), h=0.1).points.shape[1], 2)


def test_degenerate_inputs_raise():
    with pytest.raises(afdmesh.InputError):
        afdmesh.mesh(np.zeros((0, 2)), np.zeros((0, 2), dtype=int), h=0.1)
    with pytest.raises(afdmesh.InputError):  # a single zero-length segment
        afdmesh.mesh([[0, 0], [1, 0], [0, 1]], [[0, 0]], h=0.1)
    # Collinear points only: nothing is enclosed.
    with pytest.raises(afdmesh.InputError):
        afdmesh.mesh([[0, 0], [1, 0], [2, 0]], [[0, 1], [1, 2]], h=0.1)
