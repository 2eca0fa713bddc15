# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Every field of MeshOptions (and of the option structs it holds) is a keyword of mesh():
read off the C++ headers, so a field added there without its keyword fails here."""

import re

import afdmesh
from conftest import ROOT

INCLUDE = ROOT / "mesher" / "include" / "afd"
# Fields set otherwise: the element kind is mesh()'s `elements`, per-region kinds
# `region_elements`, the curve midpoints come from the domain's own curves.
NOT_KEYWORDS = {"quads_kind": "elements", "quads_region_kind": "region_elements", "quads_curve_midpoint": None,
                "max_memory_bytes": "max_memory", "estimate_order": "set from order= and the materials' orders",
                "estimate_analysis": "the command line's --analysis (mesh() writes no analysis file)",
                "on_estimate": "a C++ callback for callers that show the estimate before the run (afdmesh); Python has progress="}
# The quad limits of the mixed re-smoothing: convert_to_quads sets them from QuadOptions
# (quads_max_angle_deviation_deg, quads_max_quality, the mixed regions) and the triangle
# smoothing ignores them, so a keyword would be silently overridden.
for prefix in ("smoothing_", "quads_smoothing_"):
    for field in ("quad_max_angle_deviation_deg", "quad_max_quality", "quad_limit_regions"):
        NOT_KEYWORDS[prefix + field] = "set by convert_to_quads"


def fields(header, struct):
    """Data members of `struct` in `header`: declarations `type name [= value];` at the
    struct's top level (no functions)."""
    text = (INCLUDE / header).read_text()
    start = re.search(r"struct\s+" + struct + r"\b[^;{]*\{", text)
    assert start, (header, struct)
    depth, i = 1, start.end()
    body = []
    while depth:
        c = text[i]
        depth += c == "{"
        depth -= c == "}"
        if depth == 1 and c not in "{}":
            body.append(c)
        elif depth > 1:
            pass
        i += 1
    body = re.sub(r"//[^\n]*", "", "".join(body))
    names = []
    for statement in body.split(";"):
        s = " ".join(statement.split())
        if not s or "(" in s.split("=")[0] or s.startswith(("using ", "friend ", "static ")):
            continue
        m = re.match(r"(?:[\w:<>,\s*&]+?)\s+(\w+)\s*(?:\{[^}]*\}|=.*)?$", s)
        if m:
            names.append(m.group(1))
    return names


def test_every_mesh_option_is_a_keyword():
    repair = fields("domain/validate.h", "RepairOptions")
    front = fields("pipeline/interior_front.h", "FrontOptions")
    smoothing = fields("pipeline/smoothing.h", "SmoothingOptions")
    quads = fields("quads/quads.h", "QuadOptions")
    mesh = fields("mesher.h", "MeshOptions")
    assert {"merge_duplicates", "spacing", "max_iterations", "max_angle_deviation_deg", "max_elements"} <= \
        set(repair + front + smoothing + quads + mesh)
    wanted = list(repair)
    for name in mesh:
        if name == "front":
            wanted += [f"front_{f}" for f in front]
        elif name == "smoothing":
            wanted += [f"smoothing_{f}" for f in smoothing]
        elif name == "quads":
            for q in quads:
                wanted += [f"quads_smoothing_{f}" for f in smoothing] if q == "smoothing" else [f"quads_{q}"]
        else:
            wanted.append(name)
    known = afdmesh.options()
    missing = [w for w in wanted if w not in known and w not in NOT_KEYWORDS]
    # A new field: add its keyword to option_table() in python/src/mesh.cpp (or, for a
    # field the library sets itself, to NOT_KEYWORDS above with the reason).
    assert missing == [], f"MeshOptions fields without a keyword of afdmesh.mesh(): {missing}"
    assert "region_elements" in known and "progress" in known
