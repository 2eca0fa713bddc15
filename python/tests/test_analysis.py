# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""The analysis model of a JSON input as arrays per node, edge and cell."""

import json
import subprocess

import numpy as np
import pytest

import afdmesh
from conftest import ROOT, checked

TUNNEL = ROOT / "examples" / "analysis_tunnel" / "input.json"


def test_tunnel_model_arrays(cli, tmp_path):
    inp = afdmesh.read(TUNNEL)
    assert inp.has_analysis
    m = checked(inp.mesh())
    a = m.analysis()
    n_cells = m.n_triangles + m.n_quads
    assert a["cell_region"].shape == (n_cells,) and set(a["cell_region"].tolist()) == {1, 2, 3}
    assert [x["name"] for x in a["materials"]] == ["dense sand", "stiff clay", "made ground"]
    assert a["materials"][0]["properties"]["E"] == 80e3
    # Fixities: marker 1 (bottom) fixed in x and y, marker 2 (sides) in x.
    bottom = a["fixed_nodes"][a["fixed_components"] == 3]
    assert len(bottom) > 5 and np.all(m.points[bottom, 1] == 0.0)
    sides = a["fixed_nodes"][a["fixed_components"] == 1]
    assert np.all(np.isin(m.points[sides, 0], [0.0, 40.0]))
    # The load: 20 per unit length downwards on the 10 m of marker 5.
    assert a["nodal_forces"].shape == (m.n_nodes, 2)
    np.testing.assert_allclose(a["nodal_forces"].sum(axis=0), [0.0, -200.0], rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(a["nodal_total"], a["distributed_total"], rtol=1e-12)
    assert set(a["loaded_edge_markers"].tolist()) == {5}
    assert a["loaded_edge_lengths"].sum() == pytest.approx(10.0)
    # Geostatic stress: sigma_yy = -gamma depth in the top layer.
    c = afdmesh.cell_centroids(m)
    top = c[:, 1] > 20
    np.testing.assert_allclose(a["cell_stress"][top, 1], -18 * (30 - c[top, 1]), rtol=1e-9)
    assert a["gauss_offsets"][-1] == len(a["gauss_stress"]) == len(a["gauss_points"])
    # Stages: the heading and the bench, each a set of triangles inside its outline.
    assert [s["name"] for s in m.stages] == ["top heading", "bench"]
    heading = m.stages[0]["triangles"].astype(np.int64)
    assert len(heading) > 0 and np.all(c[heading, 1] > 15 - 1e-9)
    assert np.all(a["cell_removed_by"][heading] == 0)
    # The same model as afdmesh --analysis.
    subprocess.run([cli, str(TUNNEL), "--analysis", str(tmp_path / "cli.json"), "--quiet"], check=True)
    m.write_analysis(str(tmp_path / "py.json"), svg=str(tmp_path / "py.svg"))
    assert "</svg>" in (tmp_path / "py.svg").read_text()
    assert json.loads((tmp_path / "py.json").read_text()) == json.loads((tmp_path / "cli.json").read_text())


def test_analysis_errors():
    doc = json.loads(TUNNEL.read_text())
    doc["loads"] = [{"marker": 42, "traction": [0, -1]}]
    with pytest.raises(afdmesh.InputError, match="42"):
        afdmesh.from_json(doc).mesh().analysis()


def test_stage_sets_through_repairs_match_the_cli(cli, tmp_path):
    """With repairs the segments are renumbered; the stage sets follow their pieces as the
    command line's do (the same .msh, stage groups included)."""
    subprocess.run([cli, str(TUNNEL), "--repair", "all", "-o", str(tmp_path / "cli.msh"), "--quiet"], check=True)
    m = checked(afdmesh.read(TUNNEL).mesh(repair="all"))
    assert all(len(s["triangles"]) > 0 for s in m.stages)
    m.write(str(tmp_path / "py.msh"))
    assert (tmp_path / "py.msh").read_bytes() == (tmp_path / "cli.msh").read_bytes()


def test_geostatic_stress_from_the_materials_with_water():
    # Two inclined layers under a slope, water table at z = 5 (docs/input-format.md).
    doc = {
        "loops": [
            {"region": 2, "points": [[0, 0], [20, 0], [20, 3], [0, 5]]},
            {"region": 1, "points": [[0, 5], [20, 3], [20, 6], [15, 6], [5, 10], [0, 10]]},
        ],
        "materials": [
            {"region": 1, "unit_weight": 18, "unit_weight_saturated": 20, "K0": 0.5},
            {"region": 2, "unit_weight": 19, "unit_weight_saturated": 21, "K0": 0.6},
        ],
        "initial_stress": {
            "geostatic": {"from": "materials", "water_table": {"level": 5, "unit_weight": 10}}
        },
        "h": 1.0,
    }
    m = checked(afdmesh.from_json(doc).mesh())
    a = m.analysis()
    assert a["materials"][0]["unit_weight_saturated"] == 20 and a["materials"][1]["K0"] == 0.6
    g, u = a["gauss_points"], a["gauss_pore_pressure"]
    assert u.shape == (len(g),) and a["cell_pore_pressure"].shape == (m.n_triangles + m.n_quads,)
    np.testing.assert_allclose(u, 10 * np.maximum(0.0, 5 - g[:, 1]), rtol=1e-12, atol=1e-9)
    # Points of the upper layer above the water: sigma_yy = -18 (ground - z).
    x, z = g[:, 0], g[:, 1]
    ground = np.where(x <= 5, 10, np.where(x <= 15, 10 - 0.4 * (x - 5), 6))
    dry = z > 5
    np.testing.assert_allclose(a["gauss_stress"][dry, 1], -18 * (ground[dry] - z[dry]), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(a["gauss_stress"][dry, 0], 0.5 * a["gauss_stress"][dry, 1], rtol=1e-9, atol=1e-9)
    # A water table above the ground is refused when the input is read.
    doc["initial_stress"]["geostatic"]["water_table"]["level"] = 7
    with pytest.raises(afdmesh.InputError, match="above the ground"):
        afdmesh.from_json(doc)
