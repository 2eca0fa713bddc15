#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Writes tunnel_layered.dxf: a tunnel in layered ground, drawn as a CAD user would.

Run from anywhere: python3 examples/inputs/dxf/make_tunnel_dxf.py (needs python3-ezdxf).
The drawing and its side file tunnel_layered.dxf.json are committed; this script
documents how the drawing was made. What each layer is (materials, boundary markers,
excavation stages) is in the side file, not in the drawing.

  FILL       region 1: an open LWPOLYLINE (sides and base) closed by the SPLINE of the
             ground surface
  CLAY       region 2: a closed LWPOLYLINE
  SAND       region 3: a closed old-style POLYLINE (VERTEX/SEQEND)
  EXC_TOP    stage outline: the top heading, a closed LWPOLYLINE with a bulge (half circle)
  EXC_BENCH  stage outline: the bench, the other half
  BC_BASE    marker 1: a LINE along the base
  BC_SIDES   marker 2: two LINEs along the sides (each over three layers)
  SURFACE    marker 3: the surface SPLINE again (a surcharge acts on it)
  WALL       marker 4: a CIRCLE on the tunnel's outline (the excavated tunnel's wall)
  NOTES      ignored: a title and a dimension line
"""
import os

import ezdxf

HERE = os.path.dirname(os.path.abspath(__file__))
W, H = 30.0, 30.0  # half width, depth
FILL_BASE, CLAY_BASE = -3.0, -18.0
TUNNEL_C, TUNNEL_R = (0.0, -10.0), 4.0
# Ground surface: a clamped cubic B-spline from (-W, 0) to (W, 0), a low mound.
SURFACE = [(-W, 0.0), (-12.0, 1.2), (8.0, -0.6), (W, 0.0)]


def main():
    doc = ezdxf.new("R2010")
    msp = doc.modelspace()
    for name, colour in [("FILL", 2), ("CLAY", 30), ("SAND", 50), ("EXC_TOP", 1), ("EXC_BENCH", 5),
                         ("BC_BASE", 7), ("BC_SIDES", 7), ("SURFACE", 3), ("WALL", 6), ("NOTES", 8)]:
        doc.layers.add(name, color=colour)

    # Fill: sides and base as one open polyline, the surface as a spline.
    msp.add_lwpolyline([(-W, 0.0), (-W, FILL_BASE), (W, FILL_BASE), (W, 0.0)], dxfattribs={"layer": "FILL"})
    msp.add_open_spline(SURFACE, degree=3, dxfattribs={"layer": "FILL"})
    # Clay and sand: closed outlines (their shared edges are drawn again on each layer).
    msp.add_lwpolyline([(-W, FILL_BASE), (W, FILL_BASE), (W, CLAY_BASE), (-W, CLAY_BASE)], close=True,
                       dxfattribs={"layer": "CLAY"})
    msp.add_polyline2d([(-W, CLAY_BASE), (W, CLAY_BASE), (W, -H), (-W, -H)], close=True,
                       dxfattribs={"layer": "SAND"})
    # Excavation: top heading and bench, half circles with bulge 1 (180 degrees), and
    # the spring line between them drawn on both layers.
    cx, cy = TUNNEL_C
    r = TUNNEL_R
    msp.add_lwpolyline([(cx + r, cy, 0, 0, 1.0), (cx - r, cy, 0, 0, 0.0)], format="xyseb", close=True,
                       dxfattribs={"layer": "EXC_TOP"})
    msp.add_lwpolyline([(cx - r, cy, 0, 0, 1.0), (cx + r, cy, 0, 0, 0.0)], format="xyseb", close=True,
                       dxfattribs={"layer": "EXC_BENCH"})
    # Boundary markers: lines along the outline, the surface spline, the tunnel wall.
    msp.add_line((-W, -H), (W, -H), dxfattribs={"layer": "BC_BASE"})
    msp.add_line((-W, 0.0), (-W, -H), dxfattribs={"layer": "BC_SIDES"})
    msp.add_line((W, -H), (W, 0.0), dxfattribs={"layer": "BC_SIDES"})
    msp.add_open_spline(SURFACE, degree=3, dxfattribs={"layer": "SURFACE"})
    msp.add_circle(TUNNEL_C, TUNNEL_R, dxfattribs={"layer": "WALL"})
    # Annotations, on a layer the side file ignores.
    msp.add_text("Tunnel in layered ground", dxfattribs={"layer": "NOTES", "height": 1.0}).set_placement((-W, 3.0))
    msp.add_line((-W, 5.0), (W, 5.0), dxfattribs={"layer": "NOTES"})
    doc.saveas(os.path.join(HERE, "tunnel_layered.dxf"))


if __name__ == "__main__":
    main()
