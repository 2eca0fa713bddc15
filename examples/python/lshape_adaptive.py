#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Adaptive P1 finite elements on the L-shape, in plain numpy/scipy with afdmesh's helpers.

The problem of examples/lshape_adaptive (C++, deal.II): -Laplace(u) = 0 on
Omega = (-1, 1)^2 minus [0, 1) x (-1, 0], u = r^(2/3) sin(2 theta / 3) on the boundary (also
the exact solution). Its gradient is singular at the re-entrant corner, so uniform meshes
converge like n_dofs^(-1/3) in the H1 seminorm and well graded ones like n_dofs^(-1/2).

Every cycle of the loop is the one the C++ remesh_tri method runs (afd::AdaptiveLoop):

1. mesh: afdmesh.mesh() from the six corners and their markers, first uniform (h = 0.25),
   then from density points;
2. solve: P1 stiffness matrix assembled with numpy, Dirichlet data from the exact
   solution, scipy's sparse direct solver;
3. estimate: afdmesh.recovery_estimate (Zienkiewicz-Zhu patch recovery) from the nodal
   values;
4. sizes: afdmesh.size_from_error with a budget of 1.8 times the current cells (at most
   60 000), each cell's size taken as the edge of the equilateral triangle of its area
   and scaled by the cells the mesher made per cell the size model predicted;
5. transfer: afdmesh.FieldEvaluator carries the solution to the new nodes (the start of
   an iterative solver, or the old state of a time step; here it only shows how).

Run:  PYTHONPATH=build/python python3 examples/python/lshape_adaptive.py --out out/lshape_py
      [--compare out/lshape/convergence.csv]   # the C++ run's rows, to compare per cycle
"""

import argparse
import csv
import math
import pathlib
import time

import numpy as np
import scipy.sparse
import scipy.sparse.linalg

import afdmesh

ALPHA = 2.0 / 3.0
C_EQUILATERAL = math.sqrt(3.0) / 4.0  # area of the equilateral triangle of edge 1


# --- the problem -----------------------------------------------------------------------

def l_shape():
    """The L-shape's corners and its six sides with markers 1..6 (as l_shape_domain() in
    C++), counter-clockwise."""
    corners = np.array([[0, 0], [1, 0], [1, 1], [-1, 1], [-1, -1], [0, -1]], dtype=float)
    segments = np.array([[i, (i + 1) % 6, 6 - i] for i in range(6)])
    return corners, segments


def exact(p):
    r = np.hypot(p[..., 0], p[..., 1])
    theta = np.mod(np.arctan2(p[..., 1], p[..., 0]), 2 * np.pi)
    return r**ALPHA * np.sin(ALPHA * theta)


def exact_gradient(p):
    """grad u = alpha r^(alpha - 1) (sin((alpha - 1) theta), cos((alpha - 1) theta))."""
    r = np.hypot(p[..., 0], p[..., 1])
    theta = np.mod(np.arctan2(p[..., 1], p[..., 0]), 2 * np.pi)
    s = ALPHA * r ** (ALPHA - 1)
    return np.stack([s * np.sin((ALPHA - 1) * theta), s * np.cos((ALPHA - 1) * theta)], axis=-1)


# --- P1 finite elements in numpy ---------------------------------------------------------

def triangle_quadrature(n=5):
    """A conical-product rule on the reference triangle (Stroud 1971, §2.7): n x n
    Gauss-Legendre points on the square mapped by (u, v) -> (u, v (1 - u)), weights times
    the Jacobian 1 - u; exact to total degree 2n - 2 (8 for n = 5)."""
    x, w = np.polynomial.legendre.leggauss(n)
    x, w = 0.5 * (x + 1), 0.5 * w
    u, v = np.meshgrid(x, x, indexing="ij")
    wu, wv = np.meshgrid(w, w, indexing="ij")
    points = np.column_stack([u.ravel(), (v * (1 - u)).ravel()])
    weights = (wu * wv * (1 - u)).ravel()
    return points, weights


QUAD_POINTS, QUAD_WEIGHTS = triangle_quadrature()


def p1_geometry(points, triangles):
    """Corner coordinates, areas and the gradients of the three hat functions per triangle."""
    x = points[triangles]  # (t, 3, 2)
    d1, d2 = x[:, 1] - x[:, 0], x[:, 2] - x[:, 0]
    det = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    g1 = np.column_stack([d2[:, 1], -d2[:, 0]]) / det[:, None]
    g2 = np.column_stack([-d1[:, 1], d1[:, 0]]) / det[:, None]
    grads = np.stack([-g1 - g2, g1, g2], axis=1)  # (t, 3, 2)
    return x, 0.5 * det, grads


def solve_poisson(mesh):
    """The P1 solution with u = exact on every boundary node."""
    points, triangles = mesh.points, mesh.triangles.astype(np.int64)
    _, area, grads = p1_geometry(points, triangles)
    local = area[:, None, None] * np.einsum("tik,tjk->tij", grads, grads)
    rows = np.repeat(triangles, 3, axis=1).ravel()
    cols = np.tile(triangles, (1, 3)).ravel()
    n = len(points)
    stiffness = scipy.sparse.csr_matrix((local.ravel(), (rows, cols)), shape=(n, n))
    boundary = (mesh.vertex_flags & 2) != 0  # on an input segment: the whole boundary here
    u = np.zeros(n)
    u[boundary] = exact(points[boundary])
    free = ~boundary
    rhs = -stiffness[free][:, boundary] @ u[boundary]
    u[free] = scipy.sparse.linalg.spsolve(stiffness[free][:, free].tocsc(), rhs)
    return u


def errors(mesh, u):
    """The true H1-seminorm and L2 errors of the P1 solution u."""
    points, triangles = mesh.points, mesh.triangles.astype(np.int64)
    x, area, grads = p1_geometry(points, triangles)
    grad_h = np.einsum("ti,tik->tk", u[triangles], grads)  # constant per triangle
    lam = np.column_stack([1 - QUAD_POINTS.sum(axis=1), QUAD_POINTS])  # (q, 3) barycentric
    q = np.einsum("qi,tik->tqk", lam, x)  # quadrature points (t, q, 2)
    w = 2 * area[:, None] * QUAD_WEIGHTS[None, :]
    h1 = (w * ((exact_gradient(q) - grad_h[:, None, :]) ** 2).sum(axis=-1)).sum()
    l2 = (w * (exact(q) - np.einsum("qi,ti->tq", lam, u[triangles])) ** 2).sum()
    return math.sqrt(h1), math.sqrt(l2)


# --- the adaptive loop ---------------------------------------------------------------------

def run(max_cells=60000, growth=1.8, initial_h=0.25, max_refine=4.0, n_nearest=4, max_cycles=30):
    corners, segments = l_shape()
    mesh = afdmesh.mesh(corners, segments, h=initial_h)
    # Cells made per cell of the size model (sqrt(3)/4 h^2 each), first from the uniform mesh.
    cells_per_model_cell = mesh.n_triangles / (mesh.area / (C_EQUILATERAL * initial_h**2))
    rows, meshes = [], []
    transferred = None
    for cycle in range(max_cycles):
        t0 = time.perf_counter()
        u = solve_poisson(mesh)
        # How far the old solution carried over is from the new one (an iterative
        # solver would start from it).
        change = float(np.abs(u - transferred).max()) if transferred is not None else float("nan")
        h1, l2 = errors(mesh, u)
        estimate = afdmesh.recovery_estimate(mesh, u)
        rows.append({"method": "python_remesh_tri", "cycle": cycle, "n_cells": mesh.n_triangles,
                     "n_dofs": mesh.n_nodes, "h1_error": h1, "l2_error": l2,
                     "estimate": estimate["global_error"], "max_change": change,
                     "seconds": time.perf_counter() - t0})
        meshes.append(mesh)
        print(f"cycle {cycle:2d}: {mesh.n_triangles:6d} cells {mesh.n_nodes:6d} dofs  H1 error {h1:.4e}"
              f"  estimate {estimate['global_error']:.4e}  max |u - transferred| {change:.1e}")
        if 1.2 * mesh.n_triangles >= max_cells or cycle + 1 == max_cycles:
            break
        # Sizes: area-equivalent edge lengths, a budget of `growth` times the cells.
        area = afdmesh.cell_areas(mesh)
        sizes = afdmesh.size_from_error(mesh, estimate["cell_error"],
                                        target_n_cells=min(growth * mesh.n_triangles, max_cells),
                                        cell_size=np.sqrt(area / C_EQUILATERAL), order=1,
                                        max_refine=max_refine)
        density = sizes["density"].copy()
        density[:, 2] *= math.sqrt(cells_per_model_cell)
        new = afdmesh.mesh(corners, segments, density=density, n_nearest=n_nearest)
        cells_per_model_cell *= new.n_triangles / sizes["predicted_n_cells"]
        transferred = afdmesh.FieldEvaluator(mesh).values(u, new.points)
        mesh = new
    return rows, meshes


def slope(rows, last=6):
    """Least-squares slope of log H1 error against log n_dofs over the last cycles."""
    d = np.log([r["n_dofs"] for r in rows[-last:]])
    e = np.log([r["h1_error"] for r in rows[-last:]])
    return np.polyfit(d, e, 1)[0]


def read_reference(path):
    with open(path) as f:
        return [{k: (float(v) if k not in ("method", "element") else v) for k, v in r.items()}
                for r in csv.DictReader(f) if r["method"] == "remesh_tri" and r.get("element", "P1") == "P1"]


def plot(rows, meshes, reference, out):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    d = np.array([r["n_dofs"] for r in rows])
    ax.loglog(d, [r["h1_error"] for r in rows], "o-", color="#1f77b4", label="Python loop (afdmesh module)")
    if reference:
        ax.loglog([r["n_dofs"] for r in reference], [r["h1_error"] for r in reference], "x--", color="#d62728",
                  label="C++ remesh_tri (lshape_adaptive)")
    ref = rows[-1]["h1_error"] * (d / d[-1]) ** -0.5
    ax.loglog(d, ref, ":", color="gray", label="slope -1/2")
    ax.loglog(d, rows[0]["h1_error"] * (d / d[0]) ** (-1 / 3), "-.", color="lightgray", label="slope -1/3 (uniform)")
    ax.set_xlabel("degrees of freedom")
    ax.set_ylabel("H1 seminorm error")
    ax.set_title("L-shape, adaptive P1 remeshing")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "convergence.png", dpi=120)
    plt.close(fig)

    mesh = min(meshes, key=lambda m: abs(m.n_triangles - 3000))
    fig, axes = plt.subplots(1, 2, figsize=(10, 5))
    for ax, zoom in zip(axes, (1.0, 0.05)):
        ax.triplot(mesh.points[:, 0], mesh.points[:, 1], mesh.triangles, lw=0.3, color="k")
        ax.set_xlim(-zoom, zoom)
        ax.set_ylim(-zoom, zoom)
        ax.set_aspect("equal")
        ax.set_title(f"{mesh.n_triangles} triangles" + ("" if zoom == 1 else f", |x|, |y| < {zoom}"))
    fig.tight_layout()
    fig.savefig(out / "mesh.png", dpi=80)
    plt.close(fig)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/lshape_py"))
    parser.add_argument("--max-cells", type=int, default=60000)
    parser.add_argument("--compare", type=pathlib.Path, help="convergence.csv of the C++ lshape_adaptive")
    parser.add_argument("--no-plots", action="store_true")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    rows, meshes = run(max_cells=args.max_cells)
    with open(args.out / "convergence.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print(f"H1 error slope over the last 6 cycles: {slope(rows):.3f}")
    reference = read_reference(args.compare) if args.compare else None
    if reference:
        print(f"C++ remesh_tri slope over its last 6 cycles: {slope(reference):.3f}")
        print("cycle  dofs (Python / C++)   H1 error (Python / C++)")
        for a, b in zip(rows, reference):
            print(f"{a['cycle']:5d}  {a['n_dofs']:6d} / {int(b['n_dofs']):6d} ({a['n_dofs'] / b['n_dofs'] - 1:+.1%})"
                  f"   {a['h1_error']:.4e} / {b['h1_error']:.4e} ({a['h1_error'] / b['h1_error'] - 1:+.1%})")
    if not args.no_plots:
        plot(rows, meshes, reference, args.out)
        print(f"wrote {args.out}/convergence.csv, convergence.png, mesh.png")
    else:
        print(f"wrote {args.out}/convergence.csv")


if __name__ == "__main__":
    main()
