# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""afdmesh.read() for every input format of the command line, and the arrays against the
command line's own output for the same input: bit for bit."""

import json
import subprocess

import numpy as np
import pytest

import afdmesh
from conftest import INPUTS, ROOT, checked


def read_msh(path):
    """Nodes (by tag) and the 3-node triangles of a Gmsh 4.1 ASCII file, as written."""
    lines = path.read_text().splitlines()
    nodes, triangles = {}, []
    i = lines.index("$Nodes") + 2
    while lines[i] != "$EndNodes":
        _, _, _, n = map(int, lines[i].split())
        tags = [int(t) for t in lines[i + 1:i + 1 + n]]
        for k, tag in enumerate(tags):
            x, y, _ = lines[i + 1 + n + k].split()
            nodes[tag] = (float(x), float(y))  # shortest round-trip text: exact
        i += 1 + 2 * n
    i = lines.index("$Elements") + 2
    while lines[i] != "$EndElements":
        _, _, etype, n = map(int, lines[i].split())
        for k in range(n):
            if etype == 2:
                triangles.append([int(t) for t in lines[i + 1 + k].split()[1:]])
        i += 1 + n
    return nodes, triangles


def test_arrays_equal_the_cli_msh_bit_for_bit(cli, tmp_path):
    src = INPUTS / "fig8_part.json"
    subprocess.run([cli, str(src), "-o", str(tmp_path / "cli.msh"), "-o", str(tmp_path / "cli.vtu"),
                    "--report", str(tmp_path / "cli.json"), "--quiet"], check=True)
    m = checked(afdmesh.read(src).mesh())
    nodes, triangles = read_msh(tmp_path / "cli.msh")
    assert len(nodes) == m.n_nodes and len(triangles) == m.n_triangles > 2000
    # Node tags are 1-based mesh indices: every coordinate the same double.
    cli_points = np.array([nodes[t + 1] for t in range(m.n_nodes)])
    assert cli_points.tobytes() == np.ascontiguousarray(m.points).tobytes()
    # One region, so one surface entity: the triangles in the mesh's order, 1-based.
    assert set(m.triangle_regions.tolist()) == {1}
    np.testing.assert_array_equal(np.array(triangles, dtype=np.int64) - 1, m.triangles)
    # Mesh.write gives the very files of the command line.
    m.write(str(tmp_path / "py.msh"))
    m.write(str(tmp_path / "py.vtu"))
    assert (tmp_path / "py.msh").read_bytes() == (tmp_path / "cli.msh").read_bytes()
    assert (tmp_path / "py.vtu").read_bytes() == (tmp_path / "cli.vtu").read_bytes()
    # The report: the same but for the times.
    cli_report = json.loads((tmp_path / "cli.json").read_text())
    py_report = m.report()
    for r in (cli_report, py_report):
        r.pop("times_s")
        r.pop("triangles_per_second")
    assert py_report == cli_report


def test_arrays_input_equals_the_same_poly_file(cli, tmp_path):
    """mesh(points, segments, holes, regions) and the .poly of the same PSLG: one mesh."""
    poly = tmp_path / "plate.poly"
    poly.write_text(
        "8 2 0 1\n1 0 0 0\n2 3 0 0\n3 3 2 0\n4 0 2 0\n5 1 0.5 0\n6 2 0.5 0\n7 2 1.5 0\n8 1 1.5 0\n"
        "8 1\n1 1 2 1\n2 2 3 2\n3 3 4 3\n4 4 1 4\n5 5 6 5\n6 6 7 5\n7 7 8 5\n8 8 5 5\n"
        "1\n1 1.5 1.0\n"
        "1\n1 0.5 0.5 3 -1\n")
    from_file = afdmesh.read(poly)
    assert from_file.points.shape == (8, 2) and from_file.segments.shape == (8, 3)
    np.testing.assert_array_equal(from_file.holes, [[1.5, 1.0]])
    np.testing.assert_array_equal(from_file.regions, [[0.5, 0.5, 3]])
    a = checked(from_file.mesh(h=0.1))
    b = checked(afdmesh.mesh(from_file.points, from_file.segments, holes=from_file.holes,
                             regions=from_file.regions, h=0.1))
    assert a.points.tobytes() == b.points.tobytes()
    np.testing.assert_array_equal(a.triangles, b.triangles)
    assert set(a.triangle_regions.tolist()) == {3}
    assert a.area == pytest.approx(6 - 1, rel=1e-12)
    subprocess.run([cli, str(poly), "--h", "0.1", "-o", str(tmp_path / "cli.msh"), "--quiet"], check=True)
    a.write(str(tmp_path / "py.msh"))
    assert (tmp_path / "py.msh").read_bytes() == (tmp_path / "cli.msh").read_bytes()


def test_node_file_beside_the_poly(tmp_path):
    (tmp_path / "sq.node").write_text("4 2 0 0\n0 0 0\n1 1 0\n2 1 1\n3 0 1\n")
    (tmp_path / "sq.poly").write_text("0 2 0 0\n4 0\n0 0 1\n1 1 2\n2 2 3\n3 3 0\n0\n")
    m = checked(afdmesh.read(tmp_path / "sq.poly").mesh(h=0.2))
    assert m.area == pytest.approx(1.0)


def test_density_file_and_input_overrides(tmp_path):
    (tmp_path / "d.txt").write_text("# x y h\n0 0 0.02\n2 1 0.2 0.5\n")
    d = afdmesh.read_density(tmp_path / "d.txt")
    np.testing.assert_array_equal(d, [[0, 0, 0.02, 0], [2, 1, 0.2, 0.5]])
    inp = afdmesh.read(INPUTS / "unit_square.json")
    coarse = checked(inp.mesh(h=0.2))
    fine = checked(inp.mesh(h=0.05))
    assert fine.n_triangles > 10 * coarse.n_triangles
    checked(inp.mesh(density=d[:, :3] / [2, 1, 1]))
    q = checked(inp.mesh(h=0.2, elements="quad"))
    assert q.n_triangles == 0


def test_from_json_dict():
    doc = {"format": "afdmesh", "version": 1, "h": 0.2,
           "loops": [{"region": 4, "points": [[0, 0], [1, 0], [1, 1], [0, 1]], "markers": [1, 2, 3, 4]}]}
    m = checked(afdmesh.from_json(doc).mesh())
    assert set(m.triangle_regions.tolist()) == {4}
    assert set(m.boundary_markers.tolist()) == {1, 2, 3, 4}


def test_parse_errors_carry_file_and_line(tmp_path):
    bad = tmp_path / "bad.poly"
    bad.write_text("4 2 0 0\n0 0 0\n1 1 0\n2 1 x\n3 0 1\n")
    with pytest.raises(afdmesh.ParseError) as e:
        afdmesh.read(bad)
    assert e.value.file == str(bad) and e.value.line == 4
    with pytest.raises(afdmesh.ParseError):
        afdmesh.from_json('{"loops": [ }')
    with pytest.raises(afdmesh.ParseError):
        afdmesh.read(tmp_path / "missing.json")
    with pytest.raises(afdmesh.InputError):
        afdmesh.read(tmp_path / "unknown.stl")
    with pytest.raises(afdmesh.UnclosedLoopError):
        afdmesh.from_json({"format": "afdmesh", "version": 1, "h": 0.1, "loops": [{"points": [[0, 0], [1, 0]]}]}).mesh()


def test_curved_input_order_two_nodes_on_the_curve():
    arc = {"type": "arc", "centre": [0, 0]}
    corners = [[1, 0], [-0.5, 0.8660254037844386], [-0.5, -0.8660254037844386]]
    inp = afdmesh.from_json({"format": "afdmesh", "version": 1, "h": 0.1,
                             "loops": [{"region": 1, "points": corners, "curves": [arc] * 3, "markers": [3] * 3}]})
    assert inp.n_curves == 3
    m = checked(inp.mesh(order=2))
    assert (m.triangle_order == 2).all() and m.triangle_midside.shape == (m.n_triangles, 3)
    mid = m.triangle_midside.astype(np.int64)
    on_circle = np.unique(mid[(m.vertex_flags[mid] & 2) != 0])
    assert len(on_circle) == len(m.boundary_edges) > 40
    np.testing.assert_allclose(np.hypot(*m.points[on_circle].T), 1.0, atol=1e-14)


def test_every_example_input_reads_and_meshes():
    for path in sorted(INPUTS.glob("*.json")) + [ROOT / "examples" / "analysis_tunnel" / "input.json"]:
        inp = afdmesh.read(path)
        m = checked(inp.mesh(h=None) if inp.h or inp.density is not None else inp.mesh(h=0.5))
        assert m.n_triangles > 0, path
