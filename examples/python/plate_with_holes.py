#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Mesh a plate with holes and look at it.

A 10 x 6 plate with a round hole (a 64-gon) and a square one, as numpy arrays; graded
towards the round hole by density points; then the mesh's numbers, its quality report
and a picture (triangles coloured by the paper's shape factor f_T, eq. (8)), and the
same mesh written for Gmsh / ParaView.

Run:  PYTHONPATH=build/python python3 examples/python/plate_with_holes.py --out out/plate_py
"""

import argparse
import pathlib

import numpy as np

import afdmesh


def plate():
    outer = np.array([[0, 0], [10, 0], [10, 6], [0, 6]], dtype=float)
    t = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    circle = np.column_stack([3 + 1.2 * np.cos(t), 3 + 1.2 * np.sin(t)])
    square = np.array([[6.5, 2], [8, 2], [8, 4], [6.5, 4]], dtype=float)
    points = np.vstack([outer, circle, square])

    def loop(first, n, marker):
        i = np.arange(n)
        return np.column_stack([first + i, first + (i + 1) % n, np.full(n, marker)])

    # markers: 1 bottom, 2 right, 3 top, 4 left, 5 the round hole, 6 the square one
    segments = np.vstack([np.column_stack([[0, 1, 2, 3], [1, 2, 3, 0], [1, 2, 3, 4]]),
                          loop(4, 64, 5), loop(68, 4, 6)])
    holes = np.array([[3.0, 3.0], [7.25, 3.0]])
    return points, segments, holes


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/plate_py"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    points, segments, holes = plate()
    # Sizes as density points on a grid: h = 0.05 on the round hole, growing by 0.12 per unit
    # distance up to 0.25 (the mesher interpolates between the points, eq. (1)).
    gx, gy = np.meshgrid(np.linspace(0, 10, 41), np.linspace(0, 6, 25))
    grid = np.column_stack([gx.ravel(), gy.ravel()])
    distance = np.abs(np.hypot(grid[:, 0] - 3, grid[:, 1] - 3) - 1.2)
    density = np.column_stack([grid, np.minimum(0.05 + 0.12 * distance, 0.25)])
    mesh = afdmesh.mesh(points, segments, holes=holes, density=density)
    problems = mesh.check()
    assert problems == [], problems

    report = mesh.report()
    q = report["quality"]
    print(mesh)
    print(f"f_T min / mean / max: {q['f_T']['min']['angle_range']} / {q['f_T']['mean']['angle_range']} / "
          f"{q['f_T']['max']['angle_range']}; angles {q['min_angle_deg']:.1f} to {q['max_angle_deg']:.1f} deg")
    print(f"edges within [0.7, 1.4] h: {100 * report['size_conformity']['share_in_range']:.1f} %; "
          f"meshed in {report['times_s']['total']:.3f} s")
    on_hole = mesh.boundary_edges[mesh.boundary_markers == 5]
    print(f"{len(on_hole)} edges on the round hole (marker 5), {np.count_nonzero(mesh.boundary_markers == 6)} "
          f"on the square one")

    # The picture: matplotlib straight from the views.
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p, tri = mesh.points, mesh.triangles.astype(np.int64)
    f_t = mesh.quality()  # eq. (8) per triangle
    fig, ax = plt.subplots(figsize=(10, 6.4))
    art = ax.tripcolor(p[:, 0], p[:, 1], tri, facecolors=f_t, cmap="viridis_r", edgecolors="k", linewidth=0.15,
                       vmin=0, vmax=0.5)
    for marker, colour in ((5, "#d62728"), (6, "#ff7f0e")):
        for e in mesh.boundary_edges[mesh.boundary_markers == marker]:
            ax.plot(p[e, 0], p[e, 1], color=colour, lw=1.2)
    fig.colorbar(art, ax=ax, label="f_T (eq. 8)", shrink=0.8)
    ax.set_aspect("equal")
    ax.set_title(f"{mesh.n_triangles} triangles, mean f_T {q['f_T']['mean']['value']:.3f}")
    fig.tight_layout()
    fig.savefig(args.out / "plate.png", dpi=80)
    plt.close(fig)
    # The solver's files.
    mesh.write(str(args.out / "plate.msh"))
    mesh.write(str(args.out / "plate.vtu"))
    print(f"wrote {args.out}/plate.png, plate.msh, plate.vtu")


if __name__ == "__main__":
    main()
