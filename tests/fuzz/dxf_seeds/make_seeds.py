#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Writes the seeds of fuzz_dxf: small drawings made with python3-ezdxf, cut down to
their ENTITIES section (what the reader reads; libFuzzer's inputs are at most 4096
bytes), each followed by a NUL byte and its side file (fuzz_dxf.cpp splits there; an
empty one: the layer names' naming rule).

Run: /usr/bin/python3 tests/fuzz/dxf_seeds/make_seeds.py (the seeds are committed).
"""
import json
import os
import tempfile

import ezdxf

HERE = os.path.dirname(os.path.abspath(__file__))


def entities_only(doc):
    """The drawing's ENTITIES section as a minimal DXF text."""
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "d.dxf")
        doc.saveas(path)
        lines = open(path).read().splitlines()
    pairs = list(zip(lines[0::2], lines[1::2]))
    start = next(i for i, (c, v) in enumerate(pairs) if c.strip() == "2" and v == "ENTITIES")
    end = next(i for i in range(start, len(pairs)) if pairs[i][0].strip() == "0" and pairs[i][1] == "ENDSEC")
    keep = [("0", "SECTION")] + pairs[start:end + 1] + [("0", "EOF")]
    # Drop the subclass markers and owner handles (100, 330): smaller seeds, same geometry.
    keep = [(c, v) for c, v in keep if c.strip() not in ("100", "330", "370", "6", "62")]
    return "".join(f"{c.strip()}\n{v}\n" for c, v in keep)


def seed(name, build, side):
    doc = ezdxf.new("R2010")
    build(doc.modelspace())
    text = entities_only(doc) + "\0" + (json.dumps(side) if side is not None else "")
    assert len(text) <= 4096, (name, len(text))
    with open(os.path.join(HERE, name + ".bin"), "w") as out:
        out.write(text)


def region(r):
    return {"kind": "region", "region": r}


def lines(msp):
    for a, b in [((0, 0), (1, 0)), ((1, 0), (1, 1)), ((1, 1), (0, 1)), ((0, 1), (0, 0))]:
        msp.add_line(a, b, dxfattribs={"layer": "R"})


def bulges(msp):
    msp.add_lwpolyline([(0, 0, 0, 0, 0), (2, 0, 0, 0, 1), (2, 1, 0, 0, 0), (0, 1, 0, 0, -0.4)], format="xyseb",
                       close=True, dxfattribs={"layer": "R"})
    msp.add_circle((1, 0.5), 0.25, dxfattribs={"layer": "H"})


def polyline(msp):
    msp.add_polyline2d([(0, 0, 0.5), (3, 0, 0), (3, 2, 0), (0, 2, 0)], format="xyb", close=True,
                       dxfattribs={"layer": "R"})
    msp.add_arc((5, 1), 1, -90, 90, dxfattribs={"layer": "Q"})
    msp.add_line((5, 2), (5, 0), dxfattribs={"layer": "Q"})


def splines(msp):
    msp.add_lwpolyline([(4, 0), (4, -1), (0, -1), (0, 0)], dxfattribs={"layer": "R"})
    msp.add_open_spline([(0, 0), (1, 1), (3, -0.5), (4, 0)], degree=3, dxfattribs={"layer": "R"})
    msp.add_lwpolyline([(6, 0), (6, -1), (9, -1), (9, 0)], dxfattribs={"layer": "Q"})
    msp.add_spline([(6, 0), (7, 0.5), (8, 0.3), (9, 0)], dxfattribs={"layer": "Q"})


def staged(msp):
    msp.add_lwpolyline([(-5, -6), (5, -6), (5, 0), (-5, 0)], close=True, dxfattribs={"layer": "R"})
    msp.add_line((-5, -6), (5, -6), dxfattribs={"layer": "M"})
    msp.add_lwpolyline([(1, -3, 0, 0, 1), (-1, -3, 0, 0, 0)], format="xyseb", close=True,
                       dxfattribs={"layer": "S"})
    msp.add_circle((0, -3), 1, dxfattribs={"layer": "W"})
    msp.add_line((2, -1), (4, -2), dxfattribs={"layer": "C"})
    msp.add_text("note", dxfattribs={"layer": "I"})


seed("lines", lines, {"layers": {"R": region(1)}})
seed("bulges", bulges, {"layers": {"R": region(1), "H": {"kind": "hole"}}})
seed("polyline-arc", polyline, {"layers": {"R": region(1), "Q": region(2)}, "tolerance": 1e-9})
seed("splines", splines, {"layers": {"R": region(1), "Q": region(2)}})
seed("staged", staged, {
    "layers": {"R": region(1), "M": {"kind": "boundary", "marker": 1}, "W": {"kind": "boundary", "marker": 4},
               "S": {"kind": "stage"}, "C": {"kind": "constraint", "marker": 7}, "I": {"kind": "ignore"}},
    "materials": [{"region": 1, "name": "clay"}],
    "boundary_conditions": [{"marker": 1}], "loads": [{"marker": 4, "pressure": 1}],
    "stages": [{"layer": "S", "name": "heading"}], "h": 0.5})


def named(msp):
    msp.add_lwpolyline([(0, 0), (2, 0), (2, 1), (0, 1)], close=True, dxfattribs={"layer": "REGION_1_clay"})
    msp.add_line((0, 0), (2, 0), dxfattribs={"layer": "BOUNDARY_3"})
    msp.add_lwpolyline([(1.5, 0.5, 0, 0, 1), (0.5, 0.5, 0, 0, 1)], format="xyseb", close=True,
                       dxfattribs={"layer": "STAGE_1_top"})
    msp.add_line((0.2, 0.2), (0.4, 0.3), dxfattribs={"layer": "CONSTRAINT_7"})


seed("naming-rule", named, None)
