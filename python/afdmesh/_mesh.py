# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""mesh(), read() and the Python side of Mesh (report, meshio, notebook picture)."""

import difflib
import json
import os

from . import _afdmesh
from ._afdmesh import Input, Mesh


def options():
    """The keyword options of :func:`mesh` and :meth:`Input.mesh`: a dict name -> description.

    Every ``MeshOptions`` field of the C++ library is there, nested fields by
    ``<struct>_<field>`` (``front_spacing``, ``smoothing_max_iterations``,
    ``quads_max_angle_deviation_deg``, ...), with the density field's options
    (``n_nearest``, ``weighted``, ``h_min``, ``h_max``, ``gradation``), the names the JSON
    input and the command line use for the same fields (``spacing``, ``smoothing_iterations``,
    ``flips``, ``quad_angle``, ``repair``, ...) and ``progress``.
    """
    return dict(_afdmesh._options())


def _check_options(function, given):
    known = _afdmesh._options()
    for name in given:
        if name not in known:
            close = difflib.get_close_matches(name, list(known), n=3)
            hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
            raise TypeError(f"{function}() got an unknown option {name!r}{hint} (afdmesh.options() lists them)")


def mesh(points, segments, holes=None, regions=None, h=None, density=None, elements="tri", order=1, **options):
    """Meshes the planar straight-line graph given by arrays.

    Parameters
    ----------
    points : array_like, (n, 2)
        The input points, real numbers (any real dtype, any strides; copied). NaN or
        infinite coordinates raise :class:`NonFiniteError`; two equal points raise
        :class:`DuplicatePointError` unless ``merge_duplicates=True``.
    segments : array_like of integers, (m, 2) or (m, 3)
        Boundary and constraint segments as indices into ``points`` (0-based); a third
        column is the segment's marker (boundary id, 0 without), which the boundary edges
        of the mesh carry (``Mesh.boundary_markers``). Outer boundaries, hole outlines,
        interfaces between regions and interior constraints are all segments. Indices out
        of range raise :class:`InputError` naming the segment; float arrays a ``TypeError``.
    holes : array_like, (k, 2), optional
        A point inside each hole: the part of the plane around it, up to the segments, is
        not meshed. A hole point outside the points' bounding box raises
        :class:`HoleOutsideError` (it could remove nothing).
    regions : array_like, (r, 3), optional
        Region seeds x, y, id: the part around each point gets that region id
        (``Mesh.triangle_regions``). What is enclosed by segments and has no seed is
        region 0; what is connected to the outside is not meshed (Triangle's rule for a
        .poly file).
    h : float, optional
        Uniform target edge length (> 0).
    density : array_like, (k, 3) or (k, 4), optional
        Density points x, y, h[, w]: the size field interpolated from the nearest
        ``n_nearest`` of them by inverse distance, eq. (1), or with the weights w by eq. (2)
        when ``weighted=True``. Exactly one of ``h`` and ``density`` must be given.
    elements : {"tri", "mixed", "quad"}
        Triangles only; triangles merged into quads where good enough; or all quads
        (merged, then every element split; the triangles are made at 2h so the quads'
        edges are about h). ``region_elements={id: kind}`` sets kinds per region.
    order : {1, 2}
        2 adds midside nodes (6-node triangles, 8-node quads), on the true curve for
        curved segments (``Mesh.triangle_midside``, ``Mesh.quad_midside``).
    **options
        Any option of :func:`options` (every ``MeshOptions`` field), e.g.
        ``front_spacing=0.7``, ``max_elements=10**6``, ``merge_duplicates=True``,
        ``repair="all"``, ``gradation=0.3``, or ``progress=callback``: a callable
        ``(stage: str, fraction: float)`` called at the start of every stage (raising in it
        aborts the run with that exception; Ctrl-C also aborts between stages). An unknown
        keyword raises ``TypeError``; a bad value :class:`OptionError`.

    Returns
    -------
    Mesh
        numpy views of the result (no copies), ``report()``, ``write()``, ...

    The pipeline runs without holding the GIL, so threads can mesh different domains
    at the same time.
    """
    _check_options("mesh", options)
    return _afdmesh._mesh(points, segments, holes, regions, h, density, elements, order, dict(options))


def read(path):
    """Reads an input file as the command line does: afdmesh's JSON (``.json``: loops,
    holes, regions, curves, constraints, density points, options and the analysis model;
    docs/input-format.md) or Triangle's ``.poly`` (with its ``.node`` when the .poly has
    no vertices). Returns an :class:`Input`; ``Input.mesh()`` meshes it. Malformed files
    raise :class:`ParseError` with file and line (or JSON path). Density files
    (``--density``) are read by :func:`read_density`.
    """
    return _afdmesh._read(os.fspath(path))


def read_density(path):
    """Reads a density file (lines ``x y h [w]``, ``#`` comments) as ``afdmesh --density`` does.

    Returns a (k, 4) float64 array of x, y, h, w (w = 0 where not given), which
    ``mesh(density=...)`` takes. Malformed lines raise :class:`ParseError` with the line.
    """
    return _afdmesh._read_density(os.fspath(path))


def from_json(document, source="<json>"):
    """An :class:`Input` from JSON text or from a dict in the format of ``read()``'s .json files."""
    text = document if isinstance(document, str) else json.dumps(document)
    return _afdmesh._read_json_string(text, source)


def _input_mesh(self, h=None, density=None, elements=None, order=None, **options):
    """Meshes the input as ``afdmesh INPUT`` would.

    The sizes are ``h`` if given, else ``density`` if given, else the file's density
    points, else the file's ``h``. ``elements`` ("tri", "mixed", "quad") and ``order``
    (1, 2) set every region, as --elements and --order do (None: the file's). The file's
    options hold unless a keyword of :func:`options` overrides them. Returns a
    :class:`Mesh` whose stage sets and analysis model come from the file.
    """
    _check_options("Input.mesh", options)
    return self._mesh(h, density, elements, order, dict(options))


def _report(self):
    """The quality report of ``afdmesh --report`` as a dict: counts (per region), quality
    (f_T min/mean/max with the equivalent angle ranges, angles, histograms; f_Q for
    quads), size conformity (edge length / h: median, 5th/95th percentile, share in
    [0.7, 1.4]), smoothing figures, repairs and the time of each stage.

    For a mesh made by :func:`split_into_quads` the quality is that of the quads; the
    size conformity and the times, which belong to the triangle mesh it was made from,
    are left out and ``"split_into_quads": True`` is set.
    """
    report = json.loads(self._report_json())
    if self.split:
        for key in ("size_conformity", "times_s", "triangles_per_second", "smoothing"):
            report.pop(key, None)
        report["split_into_quads"] = True
    return report


def _to_meshio(self):
    """The mesh as a ``meshio.Mesh`` (needs meshio: Debian's python3-meshio): cells
    "triangle"/"quad" (or "triangle6"/"quad8" for order 2; the transition elements
    between a linear and a quadratic region, which meshio has no type for, as "polygon"
    blocks through their corners and midside nodes in turn), cell data "region", and the
    boundary edges as "line" cells with cell data "marker" (0 on the elements)."""
    import meshio  # noqa: PLC0415 (optional dependency)
    import numpy as np

    blocks = {}  # (meshio type, nodes per cell) -> (cells, regions)

    def add(corners, midside, order, cell_regions):
        n = corners.shape[1]
        quadratic = {3: "triangle6", 4: "quad8"}[n]
        linear = {3: "triangle", 4: "quad"}[n]
        for c in range(len(corners)):
            mids = midside[c] if len(midside) else None
            if mids is not None and len(order) and order[c] == 2:
                key, nodes = (quadratic, 2 * n), list(corners[c]) + list(mids)
            elif mids is not None and (mids != 0xFFFFFFFF).any():
                nodes = []
                for k in range(n):
                    nodes.append(corners[c][k])
                    if mids[k] != 0xFFFFFFFF:
                        nodes.append(mids[k])
                key = ("polygon", len(nodes))
            else:
                key, nodes = (linear, n), list(corners[c])
            cells, regions = blocks.setdefault(key, ([], []))
            cells.append(nodes)
            regions.append(cell_regions[c])

    if self.n_triangles:
        add(np.asarray(self.triangles), np.asarray(self.triangle_midside),
            np.asarray(self.triangle_order), np.asarray(self.triangle_regions))
    if self.n_quads:
        add(np.asarray(self.quads), np.asarray(self.quad_midside),
            np.asarray(self.quad_order), np.asarray(self.quad_regions))
    cells, regions, markers = [], [], []
    for (kind, _), (block, block_regions) in blocks.items():
        cells.append((kind, np.asarray(block, dtype=np.int64)))
        regions.append(np.asarray(block_regions, dtype=np.int32))
        markers.append(np.zeros(len(block), dtype=np.int32))
    if len(self.boundary_edges):
        cells.append(("line", np.asarray(self.boundary_edges)))
        regions.append(np.zeros(len(self.boundary_edges), dtype=np.int32))
        markers.append(np.asarray(self.boundary_markers))
    return meshio.Mesh(np.asarray(self.points), cells, cell_data={"region": regions, "marker": markers})


def _repr_svg_(self):
    """The mesh as SVG, coloured by region: what a Jupyter notebook shows."""
    return self._svg("region", 600.0)


def _svg(self, colour="region", width=600):
    """The mesh as an SVG string, coloured by ``colour`` ("region" or "quality")."""
    if colour not in ("region", "quality"):
        raise _afdmesh.OptionError(f"colour must be 'region' or 'quality', got {colour!r}")
    return self._svg(colour, float(width))


def _repr(self):
    kind = f"{self.n_triangles} triangles" + (f", {self.n_quads} quads" if self.n_quads else "")
    return f"<afdmesh.Mesh: {self.n_nodes} nodes, {kind}>"


Input.mesh = _input_mesh
Input.__repr__ = lambda self: f"<afdmesh.Input {self.source!r}: {len(self.points)} points, {len(self.segments)} segments>"
Mesh.report = _report
Mesh.to_meshio = _to_meshio
Mesh._repr_svg_ = _repr_svg_
Mesh.svg = _svg
Mesh.__repr__ = _repr
Mesh.__doc__ = """A mesh made by :func:`mesh` or :meth:`Input.mesh`.

Its arrays are read-only numpy views of the C++ mesh (no copies; each keeps the Mesh
alive): ``points`` (n, 2) float64, ``triangles`` (t, 3) and ``quads`` (q, 4) uint32
counter-clockwise, ``triangle_regions`` / ``quad_regions`` int32, higher-order nodes
``triangle_midside`` (t, 3), ``quad_midside`` (q, 4), ``quad_centre``, ``triangle_order`` /
``quad_order``, the boundary edges ``boundary_edges`` (e, 2) with ``boundary_markers`` and
``boundary_segments``, ``vertex_flags``, ``neighbors``, ``input_vertex`` and the stage sets
``stages``. Copy an array (``np.array(m.points)``) to change it.

Methods: ``report()`` (the --report dict), ``write(path)`` (.msh, .vtu, .svg),
``write_report()``, ``write_analysis()``, ``analysis()`` (the analysis model as arrays),
``check()`` (the invariant checker), ``to_meshio()``, ``svg()``; in a notebook the mesh shows
itself as a picture.
"""
