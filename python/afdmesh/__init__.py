# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""afdmesh: 2D finite element meshes by the combined advancing-front / Delaunay scheme.

Mesh from numpy arrays or from an input file, and get numpy arrays back::

    import numpy as np, afdmesh
    points = np.array([[0, 0], [2, 0], [2, 1], [0, 1]], dtype=float)
    segments = np.array([[0, 1, 1], [1, 2, 2], [2, 3, 3], [3, 0, 4]])   # a, b, marker
    m = afdmesh.mesh(points, segments, h=0.05)
    m.points, m.triangles, m.boundary_edges, m.boundary_markers   # views, no copies
    m.report()["quality"]["f_T"]["mean"]
    m.write("plate.msh")

    model = afdmesh.read("examples/inputs/tunnel_layers.json")
    m = model.mesh(order=2)
    m.analysis()["nodal_forces"]

The adaptive helpers of a finite element loop: :func:`recovery_estimate` (Zienkiewicz-Zhu
from nodal values), :func:`size_from_error` (error -> density points for the next mesh),
:class:`FieldEvaluator` / :func:`transfer` (nodal fields and gradients at new points) and
:func:`split_into_quads`. Errors are typed: :class:`InputError` and its subclasses carry
the location the C++ error names (file, line, loop, segment, vertex, where).

docs/using-from-python.md has the whole story; ``help(afdmesh.mesh)`` every argument.
"""

from ._afdmesh import (  # noqa: F401
    BudgetError,
    ContractError,
    DuplicatePointError,
    Error,
    FieldEvaluator,
    HoleOutsideError,
    Input,
    InputError,
    IntersectionError,
    Mesh,
    NonFiniteError,
    OptionError,
    ParseError,
    SizeFieldError,
    UnclosedLoopError,
    __version__,
    available_memory,
    cell_areas,
    cell_centroids,
    cell_sizes,
    recovery_estimate,
    size_from_error,
    split_into_quads,
    transfer,
)
from ._mesh import from_json, mesh, options, read, read_density  # noqa: F401

__all__ = [
    "BudgetError",
    "ContractError",
    "DuplicatePointError",
    "Error",
    "FieldEvaluator",
    "HoleOutsideError",
    "Input",
    "InputError",
    "IntersectionError",
    "Mesh",
    "NonFiniteError",
    "OptionError",
    "ParseError",
    "SizeFieldError",
    "UnclosedLoopError",
    "available_memory",
    "cell_areas",
    "cell_centroids",
    "cell_sizes",
    "from_json",
    "mesh",
    "options",
    "read",
    "read_density",
    "recovery_estimate",
    "size_from_error",
    "split_into_quads",
    "transfer",
]
