# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""paper=True: exactly the paper's method, as afdmesh --paper (afd::paper_method)."""
import numpy as np
import pytest

import afdmesh

SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
SEGMENTS = np.array([[0, 1], [1, 2], [2, 3], [3, 0]])


def test_paper_method_smoothing_moves_nodes_only():
    # Without flips, clean-up or improvement rounds, the passes of eq. (9) move nodes
    # only: 0 and 2 passes give the same triangles at different points.
    raw = afdmesh.mesh(SQUARE, SEGMENTS, h=0.05, paper=True, smoothing_max_iterations=0)
    two = afdmesh.mesh(SQUARE, SEGMENTS, h=0.05, paper=True, smoothing_max_iterations=2)
    assert raw.check() == [] and two.check() == []
    assert np.array_equal(raw.triangles, two.triangles)
    assert not np.array_equal(raw.points, two.points)
    assert two.report()["quality"]["f_T"]["mean"]["value"] < raw.report()["quality"]["f_T"]["mean"]["value"]


def test_paper_method_is_not_the_default():
    ours = afdmesh.mesh(SQUARE, SEGMENTS, h=0.05)
    paper = afdmesh.mesh(SQUARE, SEGMENTS, h=0.05, paper=True)
    assert paper.check() == []
    f = lambda m: m.report()["quality"]["f_T"]["mean"]["value"]
    assert f(ours) < f(paper)
    same = afdmesh.mesh(SQUARE, SEGMENTS, h=0.05, paper=False)
    assert np.array_equal(same.points, ours.points)


def test_paper_needs_a_bool():
    with pytest.raises(afdmesh.OptionError, match="paper"):
        afdmesh.mesh(SQUARE, SEGMENTS, h=0.05, paper="yes")
