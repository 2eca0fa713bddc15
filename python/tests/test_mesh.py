# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""afdmesh.mesh() from arrays and the Mesh object's views, report and writers."""

import gc
import json
import sys

import numpy as np
import pytest

import afdmesh
from conftest import checked, plate_with_hole, rectangle


def test_rectangle_views_are_zero_copy_and_read_only():
    pts, segs = rectangle()
    m = checked(afdmesh.mesh(pts, segs, h=0.1))
    assert m.points.shape == (m.n_nodes, 2) and m.points.dtype == np.float64
    assert m.triangles.shape == (m.n_triangles, 3) and m.triangles.dtype == np.uint32
    assert m.n_triangles > 300 and m.n_quads == 0 and m.quads.shape == (0, 4)
    # The same memory every time: a view of the C++ mesh, not a copy.
    a, b = m.points, m.points
    assert np.shares_memory(a, b)
    assert a.__array_interface__["data"][0] == b.__array_interface__["data"][0]
    assert a.base is m and m.triangles.base is m  # the Mesh owns the memory
    assert not a.flags.writeable and not m.triangles.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    # Area of the triangles = the rectangle's.
    p, t = m.points, m.triangles.astype(np.int64)
    e1, e2 = p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]]
    area = 0.5 * (e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    assert (area > 0).all()
    assert area.sum() == pytest.approx(2.0, rel=1e-12)
    assert m.area == pytest.approx(2.0, rel=1e-12) and m.domain_area == pytest.approx(2.0, rel=1e-12)


def test_view_outlives_the_python_mesh():
    pts, segs = rectangle()
    m = afdmesh.mesh(pts, segs, h=0.2)
    expected = np.array(m.points)
    points = m.points
    del m
    gc.collect()
    afdmesh.mesh(pts, segs, h=0.05)  # reuse freed memory if the view did not keep it
    np.testing.assert_array_equal(points, expected)


def test_boundary_edges_carry_markers_and_segments():
    pts, segs = rectangle(2.0, 1.0)
    m = checked(afdmesh.mesh(pts, segs, h=0.1))
    e, mk, sg = m.boundary_edges, m.boundary_markers, m.boundary_segments
    assert e.shape == (len(mk), 2) and len(sg) == len(mk)
    assert set(mk.tolist()) == {1, 2, 3, 4}
    np.testing.assert_array_equal(mk, segs[sg, 2])
    p = m.points
    # Marker 1 is y = 0, marker 2 is x = 2, ... and the edges of a side add up to its length.
    for marker, (axis, value, length) in {1: (1, 0.0, 2.0), 2: (0, 2.0, 1.0), 3: (1, 1.0, 2.0), 4: (0, 0.0, 1.0)}.items():
        edges = e[mk == marker].astype(np.int64)
        assert np.all(p[edges][:, :, axis] == value)
        assert np.linalg.norm(p[edges[:, 1]] - p[edges[:, 0]], axis=1).sum() == pytest.approx(length, rel=1e-12)
    assert m.input_vertex.shape == (4,)
    np.testing.assert_array_equal(m.points[m.input_vertex], pts)


def test_holes_and_regions():
    pts, segs, holes = plate_with_hole()
    # An interface x = 0.5 splits the plate: regions 7 (left) and 9 (right).
    pts2 = np.vstack([pts, [[0.5, 0.0], [0.5, 1.0]]])
    n = len(pts)
    segs2 = segs.copy()
    segs2[0] = [0, n, 1]  # bottom split at the interface
    segs2[2] = [2, n + 1, 3]  # top split at the interface
    extra = np.array([[n, 1, 1], [n + 1, 3, 3], [n, n + 1, 6]])
    segs2 = np.vstack([segs2, extra])
    regions = np.array([[0.25, 0.5, 7], [1.5, 0.5, 9]])
    m = checked(afdmesh.mesh(pts2, segs2, holes=holes, regions=regions, h=0.05))
    assert set(m.triangle_regions.tolist()) == {7, 9}
    hole_area = 0.5 * 24 * 0.25**2 * np.sin(2 * np.pi / 24)
    assert m.area == pytest.approx(2.0 - hole_area, rel=1e-12)
    assert 6 in set(m.boundary_markers.tolist()) and 5 in set(m.boundary_markers.tolist())
    c = m.points[m.triangles.astype(np.int64)].mean(axis=1)
    assert np.all((c[:, 0] < 0.5) == (m.triangle_regions == 7))


def test_density_points_grade_the_mesh():
    pts, segs = rectangle()
    density = np.array([[0.0, 0.0, 0.02], [2.0, 1.0, 0.2], [2.0, 0.0, 0.2], [0.0, 1.0, 0.2]])
    m = checked(afdmesh.mesh(pts, segs, density=density))
    p, t = m.points, m.triangles.astype(np.int64)
    c = p[t].mean(axis=1)
    edge = np.linalg.norm(p[t[:, 1]] - p[t[:, 0]], axis=1)
    near, far = np.linalg.norm(c, axis=1) < 0.1, np.linalg.norm(c, axis=1) > 1.5
    assert edge[near].mean() < 0.5 * edge[far].mean()
    # The weighted form (eq. (2)) with a fourth column is accepted too.
    checked(afdmesh.mesh(pts, segs, density=np.column_stack([density, np.zeros(4)]), weighted=True))


def test_quads_and_order_two():
    pts, segs = rectangle()
    mixed = checked(afdmesh.mesh(pts, segs, h=0.1, elements="mixed"))
    assert mixed.n_quads > 0 and mixed.quads.shape == (mixed.n_quads, 4)
    assert mixed.quad_regions.shape == (mixed.n_quads,)
    allq = checked(afdmesh.mesh(pts, segs, h=0.1, elements="quad"))
    assert allq.n_triangles == 0 and allq.n_quads > 0
    p2 = checked(afdmesh.mesh(pts, segs, h=0.2, order=2))
    assert p2.triangle_midside.shape == (p2.n_triangles, 3)
    assert (p2.triangle_order == 2).all()
    t, mid = p2.triangles.astype(np.int64), p2.triangle_midside.astype(np.int64)
    np.testing.assert_allclose(p2.points[mid[:, 0]], 0.5 * (p2.points[t[:, 0]] + p2.points[t[:, 1]]), atol=1e-14)
    q2 = checked(afdmesh.mesh(pts, segs, h=0.2, elements="quad", order=2))
    assert q2.quad_midside.shape == (q2.n_quads, 4) and (q2.quad_order == 2).all()


def test_options_as_keywords_change_the_mesh():
    pts, segs = rectangle()
    base = afdmesh.mesh(pts, segs, h=0.1)
    no_smooth = checked(afdmesh.mesh(pts, segs, h=0.1, smoothing_max_iterations=0, smoothing_equilateral_iterations=0))
    assert not np.array_equal(base.points, no_smooth.points) or base.n_nodes != no_smooth.n_nodes
    alias = afdmesh.mesh(pts, segs, h=0.1, smoothing_iterations=0, equilateral_iterations=0)
    np.testing.assert_array_equal(alias.points, no_smooth.points)
    with pytest.raises(afdmesh.BudgetError):
        afdmesh.mesh(pts, segs, h=0.01, max_elements=1000)
    assert set(afdmesh.options()) >= {
        "merge_duplicates", "duplicate_tolerance", "drop_zero_length", "split_on_segment", "merge_overlaps",
        "split_crossings", "max_repair_rounds", "front_spacing", "front_merge_move", "front_equal_legs",
        "front_budget_factor", "front_boundary_growth", "front_boundary_step", "smoothing_max_iterations",
        "smoothing_tolerance",
        "smoothing_flips", "smoothing_keep_worst_shape", "smoothing_equilateral_iterations",
        "smoothing_slide_boundary", "max_elements", "improvement_rounds", "min_angle_deg",
        "region_elements", "quads_max_angle_deviation_deg", "quads_max_quality", "quads_augment",
        "quads_patches", "quads_shape_iterations", "quads_all_quad_size_factor", "progress"}


def test_unknown_and_bad_options():
    pts, segs = rectangle()
    with pytest.raises(TypeError, match="front_spacing"):
        afdmesh.mesh(pts, segs, h=0.1, front_spaceing=0.7)
    with pytest.raises(afdmesh.OptionError, match="front_spacing"):
        afdmesh.mesh(pts, segs, h=0.1, front_spacing=3.0)
    with pytest.raises(afdmesh.OptionError, match="True or False"):
        afdmesh.mesh(pts, segs, h=0.1, smoothing_flips=1)
    with pytest.raises(afdmesh.OptionError, match="front_boundary_step"):
        afdmesh.mesh(pts, segs, h=0.1, front_boundary_step=0.5)
    with pytest.raises(afdmesh.OptionError, match="integer"):
        afdmesh.mesh(pts, segs, h=0.1, improvement_rounds=1.5)
    with pytest.raises(afdmesh.OptionError, match="element kind"):
        afdmesh.mesh(pts, segs, h=0.1, elements="hex")
    with pytest.raises(afdmesh.OptionError):
        afdmesh.mesh(pts, segs, h=0.1, order=3)
    with pytest.raises(afdmesh.OptionError, match="h or density"):
        afdmesh.mesh(pts, segs, h=0.1, density=[[0, 0, 0.1]])
    with pytest.raises(afdmesh.OptionError, match="no element size"):
        afdmesh.mesh(pts, segs)
    with pytest.raises(afdmesh.OptionError, match="unknown repair"):
        afdmesh.mesh(pts, segs, h=0.1, repair=["everything"])


def test_report_is_the_cli_report(tmp_path):
    pts, segs = rectangle()
    m = afdmesh.mesh(pts, segs, h=0.1)
    r = m.report()
    assert r["counts"]["triangles"] == m.n_triangles and r["counts"]["vertices"] == m.n_nodes
    assert 0 < r["quality"]["f_T"]["mean"]["value"] < 0.2
    assert r["quality"]["min_angle_deg"] > 30
    assert 0.95 < r["size_conformity"]["share_in_range"] <= 1
    m.write_report(str(tmp_path / "r.json"))
    assert json.loads((tmp_path / "r.json").read_text()) == r


def test_write_every_format(tmp_path):
    pts, segs = rectangle()
    m = afdmesh.mesh(pts, segs, h=0.2)
    for ext in ("msh", "vtu", "svg"):
        m.write(str(tmp_path / f"m.{ext}"))
        assert (tmp_path / f"m.{ext}").stat().st_size > 100
    assert (tmp_path / "m.msh").read_text().startswith("$MeshFormat\n4.1")
    m.write(str(tmp_path / "q.svg"), colour="quality")
    m.write(str(tmp_path / "one.msh"), one_tag=True)
    with pytest.raises(afdmesh.OptionError, match="unsupported output"):
        m.write(str(tmp_path / "m.stl"))
    with pytest.raises(afdmesh.OptionError):
        m.write(str(tmp_path / "missing" / "m.msh"))
    svg = m._repr_svg_()
    assert svg.lstrip().startswith(("<?xml", "<svg")) and "</svg>" in svg


def test_to_meshio_round_trip(tmp_path):
    meshio = pytest.importorskip("meshio")
    pts, segs = rectangle()
    m = afdmesh.mesh(pts, segs, h=0.2, elements="mixed")
    mm = m.to_meshio()
    assert isinstance(mm, meshio.Mesh)
    cells = {c.type: c.data for c in mm.cells}
    np.testing.assert_array_equal(cells["triangle"], m.triangles)
    np.testing.assert_array_equal(cells["quad"], m.quads)
    np.testing.assert_array_equal(cells["line"], m.boundary_edges)
    np.testing.assert_array_equal(mm.points, m.points)
    # meshio reads our own .msh back with the same nodes.
    m.write(str(tmp_path / "m.msh"))
    back = meshio.read(str(tmp_path / "m.msh"))
    np.testing.assert_array_equal(back.points[:, :2], m.points)


def test_per_region_orders_conform_and_reach_meshio(tmp_path):
    # A linear square around a quadratic disk: the transition elements on the interface
    # share the disk's midside nodes; meshio gets them as polygons through all nodes,
    # and .msh as 6-node triangles (plus a chord-midpoint node per linear edge).
    meshio = pytest.importorskip("meshio")
    path = tmp_path / "mixed.json"
    path.write_text(json.dumps({
        "loops": [{"region": 1, "points": [[0, 0], [2, 0], [2, 2], [0, 2]], "markers": 1},
                  {"region": 2, "circle": {"centre": [1, 1], "radius": 0.55}}],
        "materials": [{"region": 1, "order": 1}, {"region": 2, "order": 2}], "h": 0.2}))
    m = checked(afdmesh.read(str(path)).mesh())
    order = np.asarray(m.triangle_order)
    mid = np.asarray(m.triangle_midside)
    transition = (order == 1) & (mid != 0xFFFFFFFF).any(axis=1)
    assert transition.sum() > 8
    assert (mid[order == 2] != 0xFFFFFFFF).all()
    mm = m.to_meshio()
    kinds = {}
    for c in mm.cells:
        kinds[c.type] = kinds.get(c.type, 0) + len(c.data)
    assert kinds["triangle6"] == (order == 2).sum()
    assert kinds["polygon"] == transition.sum()
    assert kinds["triangle"] == ((order == 1) & ~transition).sum()
    m.write(str(tmp_path / "m.msh"))
    back = meshio.read(str(tmp_path / "m.msh"))
    np.testing.assert_array_equal(back.points[: len(m.points), :2], m.points)
    assert sum(len(c.data) for c in back.cells if c.type == "triangle6") == (order == 2).sum() + transition.sum()


def test_progress_callback_and_abort():
    pts, segs = rectangle()
    seen = []
    checked(afdmesh.mesh(pts, segs, h=0.1, progress=lambda stage, f: seen.append((stage, f))))
    assert len(seen) >= 5 and seen[-1] == ("done", 1.0)

    class Stop(Exception):
        pass

    def stop(stage, fraction):
        if stage != seen[0][0]:
            raise Stop(stage)

    with pytest.raises(Stop):
        afdmesh.mesh(pts, segs, h=0.1, progress=stop)
    with pytest.raises(afdmesh.OptionError, match="callable"):
        afdmesh.mesh(pts, segs, h=0.1, progress=3)


def test_progress_moves_within_the_long_stages():
    pts, segs = rectangle()
    seen = []
    # The rectangle at h = 0.01: about 10^4 triangles.
    checked(afdmesh.mesh(pts, segs, h=0.01, progress=lambda stage, f: seen.append((stage, f))))
    for stage in ("interior nodes", "triangulation", "smoothing", "quality"):
        fractions = [f for s, f in seen if s == stage]
        assert fractions[0] == 0.0 and len(fractions) > 10, (stage, fractions)
        assert fractions == sorted(fractions) and fractions[-1] < 1.0, (stage, fractions)


def test_memory_budget():
    pts, segs = rectangle()
    # MemAvailable on Linux; 0 (unknown) elsewhere.
    assert afdmesh.available_memory() > 2**26 or not sys.platform.startswith("linux")
    with pytest.raises(afdmesh.BudgetError, match="memory budget of 1 KiB"):
        afdmesh.mesh(pts, segs, h=0.1, max_memory=1024)
    checked(afdmesh.mesh(pts, segs, h=0.1, max_memory=2**30))
    with pytest.raises(afdmesh.OptionError, match="max_memory"):
        afdmesh.mesh(pts, segs, h=0.1, max_memory=-1)


def test_help_explains_every_argument():
    doc = afdmesh.mesh.__doc__
    for name in ("points", "segments", "holes", "regions", "h", "density", "elements", "order", "options"):
        assert f"{name} :" in doc or f"**{name}" in doc, name


def test_quality_per_cell_matches_the_report():
    pts, segs = rectangle()
    for elements in ("tri", "mixed"):
        m = afdmesh.mesh(pts, segs, h=0.1, elements=elements)
        f = m.quality()
        assert f.shape == (m.n_triangles + m.n_quads,)
        r = m.report()["quality"]
        assert f[:m.n_triangles].mean() == pytest.approx(r["f_T"]["mean"]["value"], rel=1e-12)
        assert f[:m.n_triangles].max() == pytest.approx(r["f_T"]["max"]["value"], rel=1e-12)
        if m.n_quads:
            assert f[m.n_triangles:].mean() == pytest.approx(r["f_Q"]["mean"]["value"], rel=1e-12)


def test_region_h_max_bounds_a_region():
    pts, segs = rectangle()
    pts = np.vstack([pts, [[1.0, 0.0], [1.0, 1.0]]])
    segs = np.array([[0, 4, 1], [4, 1, 1], [1, 2, 2], [2, 5, 3], [5, 3, 3], [3, 0, 4], [4, 5, 7]])
    regions = [[0.5, 0.5, 1], [1.5, 0.5, 2]]
    m = checked(afdmesh.mesh(pts, segs, regions=regions, h=0.2, region_h_max={2: 0.05}))
    size = afdmesh.cell_sizes(m)  # mean edge length per triangle
    r = m.triangle_regions
    assert size[r == 2].max() < 0.05 * 1.4
    assert size[r == 1].max() > 0.15 and np.median(size[r == 1]) > 1.5 * np.median(size[r == 2])
    with pytest.raises(afdmesh.OptionError):
        afdmesh.mesh(pts, segs, regions=regions, h=0.2, region_h_max={2: -1.0})
    with pytest.raises(afdmesh.InputError):  # no part of the domain is region 9
        afdmesh.mesh(pts, segs, regions=regions, h=0.2, region_h_max={9: 0.05})


def test_parts_on_threads_make_the_same_mesh():
    """part_triangles= cuts the domain into parts meshed apart (threads=): the mesh is the
    same for every thread count, and its partition tells how the cuts came out."""
    pts, segs = rectangle(2.0, 1.0)
    one = checked(afdmesh.mesh(pts, segs, h=0.01, part_triangles=5000, threads=1))
    two = checked(afdmesh.mesh(pts, segs, h=0.01, part_triangles=5000, threads=2))
    assert one.partition["parts"] >= 5
    assert one.partition["threads"] == 1 and two.partition["threads"] == 2
    assert one.partition["cut_nodes"] > 0
    assert np.array_equal(one.points, two.points)
    assert np.array_equal(one.triangles, two.triangles)
    assert one.times["parts"] > 0
    whole = checked(afdmesh.mesh(pts, segs, h=0.01, part_triangles=0))
    assert whole.partition["parts"] == 1
    with pytest.raises(afdmesh.OptionError):
        afdmesh.mesh(pts, segs, h=0.01, part_triangles=-1)
    with pytest.raises(afdmesh.OptionError):
        afdmesh.mesh(pts, segs, h=0.01, threads=-2)


def test_front_method_frontal_delaunay():
    """front_method='frontal-delaunay' (as --front-method): a valid mesh, far closer to a
    lattice on a uniform field than the advancing front's; bad names and ratios refused."""
    pts, segs, holes = plate_with_hole(r=0.3, n=48, w=3.0, h=2.0)
    a = checked(afdmesh.mesh(pts, segs, holes=holes, h=0.04))
    f = checked(afdmesh.mesh(pts, segs, holes=holes, h=0.04, front_method="frontal-delaunay"))
    mean = lambda m: m.report()["quality"]["f_T"]["mean"]["value"]
    assert mean(f) < 0.7 * mean(a), (mean(f), mean(a))
    assert f.area == pytest.approx(a.area, rel=1e-12)
    with pytest.raises(afdmesh.OptionError, match="front_method"):
        afdmesh.mesh(pts, segs, holes=holes, h=0.1, front_method="rebay")
    with pytest.raises(afdmesh.OptionError, match="front_method"):
        afdmesh.mesh(pts, segs, holes=holes, h=0.1, front_method=1)
    with pytest.raises(afdmesh.OptionError, match="front_accept_ratio"):
        afdmesh.mesh(pts, segs, holes=holes, h=0.1, front_method="frontal-delaunay", front_accept_ratio=0.9)


def test_front_boundary_step_sizes_next_to_fine_input():
    """Input vertices 0.5 h apart on one side: by default the size next to them steps to
    0.85 h, so more edges keep the h asked for than when it grades from 0.5 h
    (front_boundary_step=1)."""
    h, n = 0.1, 20
    pts = np.array([(i / n, 0.0) for i in range(n + 1)] + [(1.0, 1.0), (0.0, 1.0)])
    segs = np.array([(i, (i + 1) % len(pts)) for i in range(len(pts))])

    def in_range(m):
        p, t = m.points, m.triangles.astype(np.int64)
        e = np.unique(np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1), axis=0)
        r = np.linalg.norm(p[e[:, 0]] - p[e[:, 1]], axis=1) / h
        return np.mean((r >= 0.7) & (r <= 1.4))

    stepped = checked(afdmesh.mesh(pts, segs, h=h))
    graded = checked(afdmesh.mesh(pts, segs, h=h, front_boundary_step=1))
    assert in_range(stepped) > in_range(graded) + 0.02, (in_range(stepped), in_range(graded))
    assert stepped.report()["quality"]["min_angle_deg"] > 30
    with pytest.raises(afdmesh.OptionError, match="front_boundary_step"):
        afdmesh.mesh(pts, segs, h=h, front_boundary_step=float("nan"))


def test_front_gap_factor_keeps_thirty_degrees_across_a_narrow_gap():
    """A hole whose top edge climbs to 0.5 under the plate's top at h = 2: with the
    spacing bound of narrow gaps (default) every angle is at least 30 degrees, without
    it (front_gap_factor=0) not; a factor outside [0.25, 4] is refused by name."""
    pts = np.array([(0, 0), (40, 0), (40, 10), (0, 10), (5, 4), (35, 4), (35, 9.5), (5, 7)], dtype=float)
    segs = np.array([(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4)])
    holes = np.array([(20.0, 5.0)])
    bounded = checked(afdmesh.mesh(pts, segs, holes=holes, h=2.0))
    plain = checked(afdmesh.mesh(pts, segs, holes=holes, h=2.0, front_gap_factor=0))
    assert bounded.report()["quality"]["min_angle_deg"] >= 30
    assert plain.report()["quality"]["min_angle_deg"] < 29
    assert len(bounded.points) > len(plain.points)
    with pytest.raises(afdmesh.OptionError, match="gap_factor"):
        afdmesh.mesh(pts, segs, holes=holes, h=2.0, front_gap_factor=0.1)
    with pytest.raises(afdmesh.OptionError, match="front_gap_factor"):
        afdmesh.mesh(pts, segs, holes=holes, h=2.0, front_gap_factor=5)


def test_front_gap_budget_lifts_the_refusal_of_many_gap_nodes():
    """Two constraints 10^-3 apart along 8 at h = 1: the narrow gaps' nodes would be far
    more than 4 times the others, so by default they are refused (and reported); with
    front_gap_budget=0 they are placed and every angle is at least 30 degrees; a
    negative budget is refused by name."""
    pts = np.array([(0, 0), (10, 0), (10, 10), (0, 10), (1, 5), (9, 5), (1, 5.001), (9, 5.001)], dtype=float)
    segs = np.array([(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (6, 7)])
    refused = checked(afdmesh.mesh(pts, segs, h=1.0))
    placed = checked(afdmesh.mesh(pts, segs, h=1.0, front_gap_budget=0))
    assert refused.report()["counts"]["gap_nodes_refused"] > 0
    assert placed.report()["counts"]["gap_nodes_refused"] == 0
    assert placed.report()["counts"]["gap_nodes"] > 4 * refused.report()["counts"]["boundary_nodes"]
    assert placed.report()["quality"]["min_angle_deg"] >= 30
    assert refused.report()["quality"]["min_angle_deg"] < 30
    with pytest.raises(afdmesh.OptionError, match="front_gap_budget"):
        afdmesh.mesh(pts, segs, h=1.0, front_gap_budget=-1)
