# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""The adaptive helpers: recovery estimate, size_from_error, transfer, split_into_quads."""

import numpy as np
import pytest

import afdmesh
from conftest import checked, rectangle


def linear(p):
    return 1.0 + 2.0 * p[:, 0] - 3.0 * p[:, 1]


def test_recovery_is_exact_for_linear_fields_and_positive_otherwise():
    pts, segs = rectangle()
    m = checked(afdmesh.mesh(pts, segs, h=0.1))
    e = afdmesh.recovery_estimate(m, linear(m.points))
    assert e["cell_error"].shape == (m.n_triangles,)
    assert e["global_error"] < 1e-12
    np.testing.assert_allclose(e["recovered_gradient"][:, 0, :], np.tile([2.0, -3.0], (m.n_nodes, 1)), atol=1e-10)
    quad = m.points[:, 0] ** 2
    e2 = afdmesh.recovery_estimate(m, quad)
    # The exact P1 gradient error of x^2 on this mesh is about h / sqrt(12) * sqrt(area) * 2.
    assert 0.01 < e2["global_error"] < 0.2
    # Two components at once: the cell errors add up in squares.
    both = afdmesh.recovery_estimate(m, np.column_stack([linear(m.points), quad]))
    np.testing.assert_allclose(both["cell_error"], e2["cell_error"], rtol=1e-9, atol=1e-14)
    # The same from plain arrays.
    arrays = afdmesh.recovery_estimate((np.array(m.points), np.array(m.triangles)), quad)
    np.testing.assert_array_equal(arrays["cell_error"], e2["cell_error"])


def test_recovery_bad_input():
    pts, segs = rectangle()
    m = afdmesh.mesh(pts, segs, h=0.2)
    with pytest.raises(afdmesh.InputError, match="values"):
        afdmesh.recovery_estimate(m, np.zeros(m.n_nodes + 1))
    with pytest.raises(afdmesh.NonFiniteError):
        afdmesh.recovery_estimate(m, np.full(m.n_nodes, np.nan))
    with pytest.raises(afdmesh.InputError, match="cells"):
        afdmesh.recovery_estimate((np.array(m.points), np.array(m.triangles) + m.n_nodes), np.zeros(m.n_nodes))
    flipped = np.array(m.triangles)[:, ::-1]
    with pytest.raises(afdmesh.InputError):  # clockwise cells
        afdmesh.recovery_estimate((np.array(m.points), flipped), np.zeros(m.n_nodes))
    with pytest.raises(TypeError):
        afdmesh.recovery_estimate("mesh", np.zeros(3))
    with pytest.raises(afdmesh.OptionError):
        afdmesh.recovery_estimate(m, np.zeros(m.n_nodes), quad_sampling="random")
    p2 = afdmesh.mesh(pts, segs, h=0.2, order=2)
    with pytest.raises(afdmesh.InputError, match="order-2"):
        afdmesh.recovery_estimate(p2, np.zeros(p2.n_nodes))
    with pytest.raises(afdmesh.InputError, match="order-2"):
        afdmesh.FieldEvaluator(p2)


def test_size_from_error_meets_its_budget_and_remeshes():
    pts, segs = rectangle()
    m = checked(afdmesh.mesh(pts, segs, h=0.1))
    c = afdmesh.cell_centroids(m)
    error = np.exp(-10 * np.linalg.norm(c, axis=1)) * afdmesh.cell_areas(m)
    s = afdmesh.size_from_error(m, error, target_n_cells=2 * m.n_triangles)
    assert s["predicted_n_cells"] == pytest.approx(2 * m.n_triangles, rel=1e-6)
    assert s["density"].shape == (m.n_triangles, 4)
    np.testing.assert_allclose(s["density"][:, :2], c)
    h_old = afdmesh.cell_sizes(m)
    assert (s["h"] >= h_old / 4 * (1 - 1e-12)).all() and (s["h"] <= 2 * h_old * (1 + 1e-12)).all()
    near = np.linalg.norm(c, axis=1) < 0.3
    assert s["h"][near].mean() < s["h"][~near].mean()
    new = checked(afdmesh.mesh(pts, segs, density=s["density"]))
    assert new.n_triangles > m.n_triangles
    tol = afdmesh.size_from_error(m, error, tolerance=0.5 * np.sqrt((error**2).sum()))
    assert tol["predicted_error"] == pytest.approx(0.5 * np.sqrt((error**2).sum()), rel=1e-6)
    with pytest.raises(afdmesh.OptionError):
        afdmesh.size_from_error(m, error)  # neither tolerance nor budget
    with pytest.raises(afdmesh.InputError):
        afdmesh.size_from_error(m, error[:-1], target_n_cells=100)


def test_transfer_is_exact_for_linear_fields():
    pts, segs = rectangle()
    old = checked(afdmesh.mesh(pts, segs, h=0.2))
    new = checked(afdmesh.mesh(pts, segs, h=0.07))
    u = linear(old.points)
    v = afdmesh.transfer(old, u, new.points)
    np.testing.assert_allclose(v, linear(new.points), atol=1e-12)
    ev = afdmesh.FieldEvaluator(old)
    vals, grads = ev.values_and_gradients(np.column_stack([u, 2 * u]), new.points)
    assert vals.shape == (new.n_nodes, 2) and grads.shape == (new.n_nodes, 2, 2)
    np.testing.assert_allclose(grads[:, 0], np.tile([2.0, -3.0], (new.n_nodes, 1)), atol=1e-9)
    np.testing.assert_allclose(grads[:, 1], np.tile([4.0, -6.0], (new.n_nodes, 1)), atol=1e-9)
    cell, w, inside = ev.locate(np.array([[0.5, 0.5], [5.0, 5.0]]))
    assert inside.tolist() == [True, False] and (0 <= cell).all() and (cell < old.n_triangles).all()
    np.testing.assert_allclose(w.sum(axis=1), 1.0)
    with pytest.raises(afdmesh.InputError):
        ev.values(u[:-1], new.points)
    # Quads: through split_into_quads.
    q = checked(afdmesh.split_into_quads(old))
    uq = linear(q.points)
    np.testing.assert_allclose(afdmesh.transfer(q, uq, new.points), linear(new.points), atol=1e-12)


def test_split_into_quads():
    pts, segs = rectangle()
    m = afdmesh.mesh(pts, segs, h=0.2, regions=[[1.0, 0.5, 3]])
    q = checked(afdmesh.split_into_quads(m))
    assert q.n_quads == 3 * m.n_triangles and q.n_triangles == 0 and q.split
    assert q.area == pytest.approx(m.area, rel=1e-12)
    assert len(q.boundary_edges) == 2 * len(m.boundary_edges)
    assert set(q.quad_regions.tolist()) == {3}
    r = q.report()
    assert r["split_into_quads"] and "size_conformity" not in r
    assert r["counts"]["quads"] == q.n_quads and r["quality"]["f_Q"]["n"] == q.n_quads
    with pytest.raises(afdmesh.InputError):
        afdmesh.split_into_quads(q)
    with pytest.raises(afdmesh.InputError):
        afdmesh.split_into_quads(afdmesh.mesh(pts, segs, h=0.2, order=2))
