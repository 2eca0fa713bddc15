# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Shared fixtures of the afdmesh Python tests: the repository's inputs, the command line
(AFDMESH_CLI, set by scripts/test.sh; else build/bin/afdmesh beside the module) and the
invariant checker every mesh a test makes goes through."""

import os
import pathlib

import numpy as np
import pytest

import afdmesh

ROOT = pathlib.Path(__file__).resolve().parents[2]
INPUTS = ROOT / "examples" / "inputs"


def checked(mesh):
    """`mesh` after the invariant checker found nothing wrong with it."""
    problems = mesh.check()
    assert problems == [], problems
    return mesh


def rectangle(w=2.0, h=1.0):
    """Corner points and marked sides (markers 1..4) of the rectangle [0, w] x [0, h]."""
    points = np.array([[0, 0], [w, 0], [w, h], [0, h]], dtype=float)
    segments = np.array([[0, 1, 1], [1, 2, 2], [2, 3, 3], [3, 0, 4]])
    return points, segments


def plate_with_hole(r=0.25, n=24, w=2.0, h=1.0):
    """A w x h plate with a polygonal hole of radius r (marker 5) about its centre."""
    pts, segs = rectangle(w, h)
    t = 2 * np.pi * np.arange(n) / n
    hole = np.column_stack([w / 2 + r * np.cos(t), h / 2 + r * np.sin(t)])
    ring = np.column_stack([4 + np.arange(n), 4 + (np.arange(n) + 1) % n, np.full(n, 5)])
    return np.vstack([pts, hole]), np.vstack([segs, ring]), np.array([[w / 2, h / 2]])


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("AFDMESH_CLI")
    if path:
        assert pathlib.Path(path).is_file(), f"AFDMESH_CLI={path} does not exist"
        return path
    guess = pathlib.Path(afdmesh.__file__).resolve().parents[2] / "bin" / "afdmesh"
    if not guess.is_file():
        pytest.skip("the afdmesh command line is not built (set AFDMESH_CLI)")
    return str(guess)
