# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""The Python examples (examples/python) run and show what their READMEs say."""

import csv
import importlib.util
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT

EXAMPLES = ROOT / "examples" / "python"


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_lshape_loop_converges_at_the_optimal_rate():
    pytest.importorskip("scipy")
    lshape = load("lshape_adaptive")
    rows, meshes = lshape.run(max_cells=12000)
    assert len(rows) >= 8
    assert -0.56 < lshape.slope(rows) < -0.46
    # The recovery estimate is within 10 % of the true error once the mesh is graded.
    for r in rows[3:]:
        assert abs(r["estimate"] / r["h1_error"] - 1) < 0.1
    for m in meshes:
        assert m.check() == []
    # The transferred old solution is close to the new one.
    assert all(r["max_change"] < 0.05 for r in rows[3:])


def test_lshape_exact_solution_and_quadrature():
    lshape = load("lshape_adaptive")
    p, w = lshape.triangle_quadrature()
    assert w.sum() == pytest.approx(0.5)
    # Exact to degree 8: the integral of x^a y^b over the triangle is a! b! / (a + b + 2)!.
    assert (w * p[:, 0] ** 3 * p[:, 1] ** 5).sum() == pytest.approx(6 * 120 / 3628800, rel=1e-12)
    assert (w * p[:, 0] ** 9).sum() != pytest.approx(362880 / 39916800, rel=1e-12)  # not degree 9
    pts = np.array([[0.3, 0.4], [-0.5, 0.2], [-0.1, -0.7]])
    eps = 1e-6
    for q in pts:
        g = lshape.exact_gradient(q)
        fd = [(lshape.exact(q + d) - lshape.exact(q - d)) / (2 * eps) for d in (np.array([eps, 0]), np.array([0, eps]))]
        np.testing.assert_allclose(g, fd, rtol=1e-6)


def test_scripts_run(tmp_path):
    pytest.importorskip("matplotlib")
    env = {"PYTHONPATH": ":".join(p for p in sys.path if p)}
    subprocess.run([sys.executable, str(EXAMPLES / "plate_with_holes.py"), "--out", str(tmp_path / "plate")],
                   check=True, env=env, capture_output=True)
    assert (tmp_path / "plate" / "plate.png").stat().st_size > 10000
    subprocess.run([sys.executable, str(EXAMPLES / "lshape_adaptive.py"), "--out", str(tmp_path / "lshape"),
                    "--max-cells", "3000"], check=True, env=env, capture_output=True)
    with open(tmp_path / "lshape" / "convergence.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) >= 5 and (tmp_path / "lshape" / "convergence.png").is_file()
