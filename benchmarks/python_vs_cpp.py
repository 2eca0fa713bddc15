#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Meshing from Python against the same call from C++: afdmesh.mesh(points, segments, h=H)
on the unit square at 10^6 triangles, against bench_mesh_call (the same steps in C++).

Each run is a fresh process that times one call from the inside (no start-up, no import),
Python and C++ alternated, so both see the same machine state (the first touches of fresh
memory dominate at this size on a virtual machine: a warm process would flatter either
side); the medians and the ratio are printed. The Python time includes building the
domain from the arrays, releasing and re-taking the GIL, wrapping the result and taking
the views m.points and m.triangles (no copies). Wall and CPU time of the call are both
reported: on a shared machine CPU time is less disturbed by other jobs.

Usage: PYTHONPATH=build/python python3 benchmarks/python_vs_cpp.py [--runs 7] [--triangles 1e6]
       [--cpp build/bin/bench_mesh_call]
"""

import argparse
import os
import statistics
import subprocess
import sys

PYTHON_CALL = r"""
import sys, time
import numpy as np
import afdmesh
n = float(sys.argv[1])
h = (1.0 / (0.4330127018922193 * n)) ** 0.5
points = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
segments = np.array([[0, 1, 1], [1, 2, 2], [2, 3, 3], [3, 0, 4]])
t0, c0 = time.perf_counter(), time.process_time()
m = afdmesh.mesh(points, segments, h=h)
p, t = m.points, m.triangles
seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
t1 = time.perf_counter()
views = [(m.points, m.triangles) for _ in range(1000)]
per_view = (time.perf_counter() - t1) / 2000
print(m.n_triangles, f"{seconds:.6f}", f"{cpu:.6f}", f"{per_view:.3e}", p.shape[0], t.shape[0])
"""


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=int, default=7)
    parser.add_argument("--triangles", type=float, default=1e6)
    parser.add_argument("--cpp", default=os.path.join("build", "bin", "bench_mesh_call"))
    args = parser.parse_args()

    cpp, py, cpp_cpu, py_cpu, per_view = [], [], [], [], []
    n_cpp = n_py = None
    for run in range(args.runs):
        # Alternate which side goes first, so neither always follows the other.
        order = ("cpp", "py") if run % 2 == 0 else ("py", "cpp")
        for side in order:
            if side == "cpp":
                out = subprocess.run([args.cpp, "--triangles", str(args.triangles)], check=True,
                                     capture_output=True, text=True).stdout.split()
                n_cpp = int(out[0])
                cpp.append(float(out[1]))
                cpp_cpu.append(float(out[2]))
            else:
                out = subprocess.run([sys.executable, "-c", PYTHON_CALL, str(args.triangles)], check=True,
                                     capture_output=True, text=True).stdout.split()
                n_py = int(out[0])
                py.append(float(out[1]))
                py_cpu.append(float(out[2]))
                per_view.append(float(out[3]))
        print(f"run {run}: C++ {cpp[-1]:.3f} s (CPU {cpp_cpu[-1]:.3f}), Python {py[-1]:.3f} s (CPU {py_cpu[-1]:.3f})",
              flush=True)
    assert n_cpp == n_py, (n_cpp, n_py)
    mc, mp = statistics.median(cpp), statistics.median(py)
    ratios = [p / c for p, c in zip(py, cpp)]
    print(f"{n_py} triangles, {args.runs} alternating runs each")
    print(f"C++    median {mc:.3f} s (range {min(cpp):.3f}-{max(cpp):.3f})")
    print(f"Python median {mp:.3f} s (range {min(py):.3f}-{max(py):.3f})")
    print(f"Python / C++: {mp / mc:.3f} (medians), median of the pairwise ratios {statistics.median(ratios):.3f}")
    cc, cp = statistics.median(cpp_cpu), statistics.median(py_cpu)
    cpu_ratios = [p / c for p, c in zip(py_cpu, cpp_cpu)]
    print(f"CPU time: C++ median {cc:.3f} s, Python median {cp:.3f} s, ratio {cp / cc:.3f}, median of the pairwise "
          f"ratios {statistics.median(cpu_ratios):.3f}")
    print(f"one view (m.points or m.triangles): {statistics.median(per_view) * 1e6:.2f} us")


if __name__ == "__main__":
    main()
