#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""afdmesh against Gmsh's Frontal-Delaunay (algorithm 6) on the same inputs and the same
size field, both meshes judged by the same code.

Inputs: every core example (examples/inputs/*.json) and the shared corpus's earcut
outlines (ring 0 the outer boundary, the rest holes, at h = diagonal / 40 as the corpus
test meshes them). The corpus's CDT graphs are not included: they are bare segment sets
(even-odd fill, dangling constraints) with no loop structure to give Gmsh.

Size field: `quality_probe field` gives the field the command line builds from the input
(uniform h, or the inverse-distance density of eq. (1) under its gradation limit, which
is bilinear on a grid); Gmsh gets it through gmsh.model.mesh.setSizeCallback with every
other size source off (Mesh.MeshSizeFromPoints = 0, MeshSizeFromCurvature = 0,
MeshSizeExtendFromBoundary = 0). The grid's interpolation here is checked against
`quality_probe sample` at random points.

Measures: `quality_probe measure` on both meshes: afdmesh's measure_quality (mean f_T,
eqs. (6)-(8); angles) and measure_size_conformity against the user's field (share of
edges with length / h(midpoint) in [0.7, 1.4]).

Gmsh settings tried (Mesh.Algorithm = 6 in each): Mesh.Smoothing 1 (default), 0, 10, and
10 with Mesh.Optimize = 1; "best" is the setting with the lowest mean f_T on that input.
afdmesh runs once per --front-method (default: both, advancing-front and
frontal-delaunay), every other option at its default.

Usage: /usr/bin/python3 benchmarks/quality_vs_gmsh.py [--build build] [--afdmesh BIN]
       [--methods advancing-front,frontal-delaunay] [--corpus DIR] [--only SUBSTRING]
       [--no-corpus] [--markdown]
(Debian's python3-gmsh; the python3 of a pyenv has no gmsh.)
"""
import argparse
import glob
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import time

import gmsh

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

SETTINGS = [
    ("smooth1", {"Mesh.Smoothing": 1}),
    ("smooth0", {"Mesh.Smoothing": 0}),
    ("smooth10", {"Mesh.Smoothing": 10}),
    ("smooth10+opt", {"Mesh.Smoothing": 10, "Mesh.Optimize": 1}),
]


class Field:
    """The input's size field as quality_probe gives it."""

    def __init__(self, probe, path):
        lines = subprocess.run([probe, "field", path], check=True, capture_output=True, text=True).stdout.split("\n")
        head = lines[0].split()
        self.uniform = None
        if head[0] == "uniform":
            self.uniform = float(head[1])
            return
        self.x0, self.y0, self.cell = map(float, head[1:4])
        self.nx, self.ny = int(head[4]), int(head[5])
        self.inv_cell = 1.0 / self.cell
        self.grid = [float(v) for v in lines[1:1 + self.nx * self.ny]]

    def h(self, x, y):
        # As DensitySizeField's interpolate(): clamped to the grid, then bilinear.
        if self.uniform is not None:
            return self.uniform
        nx, ny = self.nx, self.ny
        fx = min(max((x - self.x0) * self.inv_cell, 0.0), nx - 1.0)
        fy = min(max((y - self.y0) * self.inv_cell, 0.0), ny - 1.0)
        i, j = min(int(fx), nx - 2), min(int(fy), ny - 2)
        s, t = fx - i, fy - j
        g, k = self.grid, j * nx + i
        return (1 - t) * ((1 - s) * g[k] + s * g[k + 1]) + t * ((1 - s) * g[k + nx] + s * g[k + nx + 1])

    def check(self, probe, path, loops):
        """Largest relative difference from the C++ field at random points of the box."""
        xs = [p[0] for loop in loops for p in loop["points"]]
        ys = [p[1] for loop in loops for p in loop["points"]]
        rng = random.Random(1)
        pts = [(rng.uniform(min(xs), max(xs)), rng.uniform(min(ys), max(ys))) for _ in range(500)]
        out = subprocess.run([probe, "sample", path], input="".join(f"{x!r} {y!r}\n" for x, y in pts),
                             check=True, capture_output=True, text=True).stdout.split()
        return max(abs(self.h(x, y) - float(v)) / float(v) for (x, y), v in zip(pts, out))


def point_in_polygon(p, poly):
    inside = False
    n = len(poly)
    for i in range(n):
        (x1, y1), (x2, y2) = poly[i], poly[(i + 1) % n]
        if (y1 > p[1]) != (y2 > p[1]) and p[0] < x1 + (p[1] - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


def polygon_area(poly):
    return 0.5 * sum(poly[i][0] * poly[(i + 1) % len(poly)][1] - poly[(i + 1) % len(poly)][0] * poly[i][1]
                     for i in range(len(poly)))


def gmsh_geometry(loops):
    """Plane surfaces of the region loops (shared edges once), each hole in the smallest
    region loop holding it."""
    point_tag, line_tag = {}, {}

    def pt(p):
        key = (p[0], p[1])
        if key not in point_tag:
            point_tag[key] = gmsh.model.geo.addPoint(p[0], p[1], 0.0)
        return point_tag[key]

    def curve_loop(points):
        tags = [pt(p) for p in points]
        lines = []
        for a, b in zip(tags, tags[1:] + tags[:1]):
            if a == b:
                continue
            if (b, a) in line_tag:
                lines.append(-line_tag[(b, a)])
            else:
                if (a, b) not in line_tag:
                    line_tag[(a, b)] = gmsh.model.geo.addLine(a, b)
                lines.append(line_tag[(a, b)])
        return gmsh.model.geo.addCurveLoop(lines)

    regions = [lp["points"] for lp in loops if lp.get("kind", "region") == "region"]
    holes = [lp["points"] for lp in loops if lp.get("kind") == "hole"]
    region_loops = [curve_loop(r) for r in regions]
    owned = [[] for _ in regions]
    for h in holes:
        tag = curve_loop(h)
        best = None
        for i, r in enumerate(regions):
            if point_in_polygon(h[0], r) or all(point_in_polygon(q, r) for q in h[1:3]):
                if best is None or abs(polygon_area(r)) < abs(polygon_area(regions[best])):
                    best = i
        if best is not None:
            owned[best].append(tag)
    for rl, hl in zip(region_loops, owned):
        gmsh.model.geo.addPlaneSurface([rl] + hl)
    gmsh.model.geo.synchronize()


def extract_triangles():
    tags, coords, _ = gmsh.model.mesh.getNodes()
    index = {int(t): i for i, t in enumerate(tags)}
    pts = [(coords[3 * i], coords[3 * i + 1]) for i in range(len(tags))]
    tris = []
    types, _, nodes = gmsh.model.mesh.getElements(2)
    for etype, enodes in zip(types, nodes):
        if etype != 2:
            raise RuntimeError(f"element type {etype} in a triangle mesh")
        tris += [(index[int(enodes[k])], index[int(enodes[k + 1])], index[int(enodes[k + 2])])
                 for k in range(0, len(enodes), 3)]
    return pts, tris


def measure(probe, path, pts, tris):
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        f.write(f"{len(pts)} {len(tris)}\n")
        f.writelines(f"{x!r} {y!r}\n" for x, y in pts)
        f.writelines(f"{a} {b} {c}\n" for a, b, c in tris)
        name = f.name
    try:
        out = subprocess.run([probe, "measure", path, name], check=True, capture_output=True, text=True).stdout
    finally:
        os.unlink(name)
    return json.loads(out)


def run_gmsh(loops, field, settings):
    gmsh.clear()
    gmsh.model.add("m")
    gmsh_geometry(loops)
    gmsh.option.setNumber("Mesh.Algorithm", 6)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    for k, v in settings.items():
        gmsh.option.setNumber(k, v)
    gmsh.model.mesh.setSizeCallback(lambda dim, tag, x, y, z, *lc: field.h(x, y))
    t0 = time.perf_counter()
    gmsh.model.mesh.generate(2)
    seconds = time.perf_counter() - t0
    pts, tris = extract_triangles()
    return pts, tris, seconds


def run_afdmesh(afdmesh, path, tmp, method):
    msh = os.path.join(tmp, "afd.msh")
    report = os.path.join(tmp, "afd.json")
    t0 = time.perf_counter()
    subprocess.run([afdmesh, path, "-o", msh, "--report", report, "--quiet", "--front-method", method], check=True)
    seconds = time.perf_counter() - t0
    gmsh.clear()
    gmsh.open(msh)
    pts, tris = extract_triangles()
    with open(report) as f:
        rep = json.load(f)
    return pts, tris, seconds, rep


def earcut_inputs(corpus, tmp):
    """The valid earcut outlines as afdmesh JSON files at h = diagonal / 40."""
    out = []
    for path in sorted(glob.glob(os.path.join(corpus, "earcut", "*.json"))):
        name = os.path.basename(path)
        if name.startswith("_"):
            continue
        with open(path) as f:
            rings = json.load(f)
        loops = []
        for k, ring in enumerate(rings):
            pts = [[float(p[0]), float(p[1])] for p in ring]
            while len(pts) > 1 and pts[0] == pts[-1]:
                pts.pop()
            if len(pts) < 3:
                continue
            loops.append({"kind": "region" if k == 0 else "hole", "points": pts})
        if not loops:
            continue
        xs = [p[0] for lp in loops for p in lp["points"]]
        ys = [p[1] for lp in loops for p in lp["points"]]
        diag = math.hypot(max(xs) - min(xs), max(ys) - min(ys))
        model = {"format": "afdmesh", "version": 1, "loops": loops, "h": diag / 40.0}
        dest = os.path.join(tmp, "earcut_" + name)
        with open(dest, "w") as f:
            json.dump(model, f)
        out.append(("earcut/" + name[:-5], dest))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--corpus", default=os.path.join(ROOT, "..", "shared", "corpus"))
    ap.add_argument("--afdmesh", default="", help="the afdmesh binary (default: BUILD/bin/afdmesh)")
    ap.add_argument("--methods", default="advancing-front,frontal-delaunay",
                    help="afdmesh's --front-method values to run, comma-separated")
    ap.add_argument("--only", default="")
    ap.add_argument("--no-corpus", action="store_true")
    ap.add_argument("--markdown", action="store_true", help="the table as Markdown")
    args = ap.parse_args()
    afdmesh = args.afdmesh or os.path.join(args.build, "bin", "afdmesh")
    probe = os.path.join(args.build, "bin", "quality_probe")
    methods = [m for m in args.methods.split(",") if m]

    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        inputs = [("examples/" + os.path.basename(p)[:-5], p)
                  for p in sorted(glob.glob(os.path.join(ROOT, "examples", "inputs", "*.json")))]
        if not args.no_corpus and os.path.isdir(args.corpus):
            inputs += earcut_inputs(args.corpus, tmp)
        for name, path in inputs:
            if args.only and args.only not in name:
                continue
            with open(path) as f:
                loops = json.load(f)["loops"]
            ours = {}
            for method in methods:
                try:
                    pts, tris, secs, rep = run_afdmesh(afdmesh, path, tmp, method)
                except subprocess.CalledProcessError as e:
                    print(f"# {name}: afdmesh refused it (exit {e.returncode})", file=sys.stderr)
                    break
                a = measure(probe, path, pts, tris)
                # The same code as the command line's report: the two must agree.
                if abs(a["mean_f"] - rep["quality"]["f_T"]["mean"]["value"]) > 1e-5:
                    raise RuntimeError(f"{name}: measured mean f_T {a['mean_f']} but the report says "
                                       f"{rep['quality']['f_T']['mean']['value']}")
                a["seconds"] = secs
                ours[method] = a
                print(f"# {name}: afdmesh {method} {a['triangles']} triangles, mean f_T {a['mean_f']:.4f}, "
                      f"min angle {a['min_angle']:.1f}, in range {a['in_range']:.3f}, {secs:.2f} s", file=sys.stderr)
            if len(ours) < len(methods):
                print(f"# {name}: skipped", file=sys.stderr)
                continue
            field = Field(probe, path)
            field_err = field.check(probe, path, loops)
            if field_err > 1e-9:
                raise RuntimeError(f"{name}: the gridded field is {field_err:.2e} off quality_probe's")
            best = None
            for label, settings in SETTINGS:
                try:
                    pts, tris, secs = run_gmsh(loops, field, settings)
                except Exception as e:  # Gmsh's errors are plain Exceptions
                    print(f"# {name}: gmsh {label} failed: {e}", file=sys.stderr)
                    continue
                if not tris:
                    print(f"# {name}: gmsh {label} made no triangles", file=sys.stderr)
                    continue
                g = measure(probe, path, pts, tris)
                g["seconds"], g["setting"] = secs, label
                print(f"# {name}: gmsh {label}: {g['triangles']} triangles, mean f_T {g['mean_f']:.4f}, "
                      f"min angle {g['min_angle']:.1f}, in range {g['in_range']:.3f}, {secs:.2f} s", file=sys.stderr)
                if best is None or g["mean_f"] < best["mean_f"]:
                    best = g
            rows.append((name, ours, best))
    gmsh.finalize()

    def cell(r):
        return f"{r['mean_f']:.3f} / {r['min_angle']:.1f}° / {r['in_range']:.3f}"

    names = {"advancing-front": "afdmesh, advancing front", "frontal-delaunay": "afdmesh, frontal Delaunay"}
    heads = [names.get(m, "afdmesh " + m) for m in methods]
    if args.markdown:
        print(f"| input | triangles ({' / '.join(methods)} / Gmsh) | " + " | ".join(heads) +
              " | Gmsh Frontal-Delaunay, best | Gmsh setting |")
        print("|---|---|" + "---|" * len(methods) + "---|---|")
    else:
        print(f"{'input':36s} {'triangles':>22s}  " + "".join(f"{h[:30]:32s}" for h in heads) +
              f"{'gmsh best':30s} setting")
    wins = {m: 0 for m in methods}
    for name, ours, g in rows:
        gc = cell(g) if g else "failed"
        gn = g["triangles"] if g else 0
        gs = g["setting"] if g else "-"
        for m in methods:
            if g and ours[m]["mean_f"] <= g["mean_f"]:
                wins[m] += 1
        counts = " / ".join(str(ours[m]["triangles"]) for m in methods) + f" / {gn}"
        if args.markdown:
            print(f"| {name} | {counts} | " + " | ".join(cell(ours[m]) for m in methods) + f" | {gc} | {gs} |")
        else:
            print(f"{name:36s} {counts:>22s}  " + "".join(f"{cell(ours[m]):32s}" for m in methods) + f"{gc:30s} {gs}")
    n_cmp = sum(1 for _, _, g in rows if g)
    print()
    for m in methods:
        print(f"{names.get(m, m)}: mean f_T at most Gmsh's best on {wins[m]} of {n_cmp} inputs Gmsh meshed "
              f"({len(rows)} inputs)")


if __name__ == "__main__":
    main()
