#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Writes the example domains of examples/inputs/ (JSON, docs/input-format.md).

Run from anywhere: python3 examples/inputs/make_inputs.py. The JSON files are committed;
this script documents how they were made. Curves are polygons here (the analysis
geometry adds true arcs and splines).
"""
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def circle(cx, cy, r, n, start=0.0, clockwise=False):
    pts = []
    for i in range(n):
        t = start + 2 * math.pi * i / n
        if clockwise:
            t = -t
        pts.append([round(cx + r * math.cos(t), 12), round(cy + r * math.sin(t), 12)])
    return pts


def arc(cx, cy, r, t0, t1, n):
    """n+1 points from angle t0 to t1 inclusive."""
    return [[round(cx + r * math.cos(t0 + (t1 - t0) * i / n), 12),
             round(cy + r * math.sin(t0 + (t1 - t0) * i / n), 12)] for i in range(n + 1)]


def write(name, model):
    with open(os.path.join(HERE, name), "w") as f:
        json.dump(model, f, indent=1)
        f.write("\n")


# The 10 x 6 plate with a round and a square hole, uniform h = 0.05.
write("plate_two_holes.json", {
    "format": "afdmesh", "version": 1,
    "loops": [
        {"kind": "region", "region": 1, "points": [[0, 0], [10, 0], [10, 6], [0, 6]], "markers": [1, 2, 3, 4]},
        {"kind": "hole", "points": circle(3.0, 3.0, 1.0, 126), "markers": 5},
        {"kind": "hole", "points": [[6, 2], [8, 2], [8, 4], [6, 4]], "markers": 6},
    ],
    "h": 0.05,
})

# Figure 8 analogue: a machine part with two holes of different shapes and narrow walls,
# graded sizes (fine at the narrow walls).
outline = [[0, 0], [12, 0], [12, 2.5], [9.5, 2.5], [9.5, 4.5], [12, 4.5], [12, 7], [0, 7]]
slot = [[8.0, 1.0], [8.0, 6.0], [8.9, 6.0], [8.9, 1.0]]
write("fig8_part.json", {
    "format": "afdmesh", "version": 1,
    "loops": [
        {"kind": "region", "region": 1, "points": outline, "markers": 1},
        {"kind": "hole", "points": circle(3.5, 3.5, 1.8, 48), "markers": 2},
        {"kind": "hole", "points": slot, "markers": 3},
    ],
    "density": [[0, 0, 0.45], [12, 0, 0.45], [0, 7, 0.45], [12, 7, 0.45], [3.5, 3.5, 0.3],
                [9.2, 1.0, 0.12], [9.2, 3.5, 0.12], [9.2, 6.0, 0.12], [8.45, 0.5, 0.15],
                [8.45, 6.5, 0.15], [6, 3.5, 0.35]],
    "size": {"gradation": 0.3},
})

# Figures 16/17 analogue: a tunnel opening in three soil layers (materials 1-3).
W, H = 40.0, 30.0
write("tunnel_layers.json", {
    "format": "afdmesh", "version": 1,
    "loops": [
        {"kind": "region", "region": 1, "points": [[0, 0], [W, 0], [W, 10], [0, 10]], "markers": [1, 2, 0, 2]},
        {"kind": "region", "region": 2, "points": [[0, 10], [W, 10], [W, 20], [0, 20]], "markers": [0, 2, 0, 2]},
        {"kind": "region", "region": 3, "points": [[0, 20], [W, 20], [W, H], [0, H]], "markers": [0, 2, 3, 2]},
        {"kind": "hole", "points": circle(20.0, 15.0, 3.0, 64), "markers": 4},
    ],
    "density": [[20, 15, 0.3], [0, 0, 2.5], [W, 0, 2.5], [0, H, 2.0], [W, H, 2.0], [20, H, 1.0],
                [20, 0, 2.0], [10, 15, 1.5], [30, 15, 1.5]],
    "size": {"gradation": 0.25, "h_min": 0.3},
})

# Figure 18 analogue: a concave, curved domain with a U-shaped hole and very small h
# around the hole.
outer = []
n = 240
for i in range(n):
    t = 2 * math.pi * i / n
    r = 10 + 1.6 * math.cos(5 * t)
    outer.append([round(r * math.cos(t), 12), round(r * math.sin(t), 12)])
u = ([[-2.5, 3.0]] + arc(0, 0, 2.5, math.pi, 2 * math.pi, 40) + [[2.5, 3.0], [1.5, 3.0]]
     + arc(0, 0, 1.5, 2 * math.pi, math.pi, 24) + [[-1.5, 3.0]])
u = [p for i, p in enumerate(u) if i == 0 or p != u[i - 1]]
dens = [[x, y, 0.06] for x, y in u[::4]]
dens += [[x * 0.98, y * 0.98, 0.5] for x, y in outer[::12]]
write("fig18_curved.json", {
    "format": "afdmesh", "version": 1,
    "loops": [
        {"kind": "region", "region": 1, "points": outer, "markers": 1},
        {"kind": "hole", "points": u, "markers": 2},
    ],
    "density": dens,
    "size": {"gradation": 0.25},
})

# The unit square, for the benchmark and the quick start.
write("unit_square.json", {
    "format": "afdmesh", "version": 1,
    "loops": [{"kind": "region", "region": 1, "points": [[0, 0], [1, 0], [1, 1], [0, 1]], "markers": [1, 2, 3, 4]}],
    "h": 0.02,
})
