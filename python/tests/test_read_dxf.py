# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""afdmesh.read() on DXF drawings (read_input picks the DXF reader by the extension)."""

import numpy as np
import pytest

import afdmesh
from conftest import INPUTS, checked


def test_tunnel_drawing_reads_and_meshes():
    inp = afdmesh.read(INPUTS / "dxf" / "tunnel_layered.dxf")
    assert inp.n_curves > 0
    m = checked(inp.mesh(h=None))
    assert set(np.unique(m.triangle_regions).tolist()) == {1, 2, 3}
    assert m.n_triangles > 1000


def test_open_outline_is_an_unclosed_loop_error(tmp_path):
    # A square whose last side stops short: a minimal hand-written drawing.
    pairs = [("0", "SECTION"), ("2", "ENTITIES")]
    for a, b in [((0, 0), (1, 0)), ((1, 0), (1, 1)), ((1, 1), (0, 1)), ((0, 1), (0, 0.5))]:
        pairs += [("0", "LINE"), ("8", "A"), ("10", a[0]), ("20", a[1]), ("11", b[0]), ("21", b[1])]
    pairs += [("0", "ENDSEC"), ("0", "EOF")]
    path = tmp_path / "open.dxf"
    path.write_text("".join(f"{c}\n{v}\n" for c, v in pairs))
    (tmp_path / "open.dxf.json").write_text('{"layers": {"A": {"kind": "region", "region": 1}}}')
    with pytest.raises(afdmesh.UnclosedLoopError) as e:
        afdmesh.read(path)
    assert e.value.file == str(path) and e.value.line == 5
    assert "layer 'A'" in str(e.value) and "(0, 0)" in str(e.value) and "(0, 0.5), 0.5 away" in str(e.value)
