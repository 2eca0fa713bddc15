#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Peak resident memory of whole afdmesh runs on the unit square writing .msh and .vtu,
per expected triangle, for each element kind and order: the figures behind
afd::estimate_peak_bytes (README, "Memory").

    python3 benchmarks/memory_peaks.py [--sizes 1e5,1e6,4e6,1.6e7] [--kinds tri,tri2,mixed,...]

Kinds: tri, tri2 (6-node), mixed, mixed2, quad, quad2 (all-quad; the expected count is of
the coarser triangles the quads are split from, about half the quads). Prints, per run,
the expected triangles afdmesh announced, its own estimate, the measured peak (wait4 of
the child) and bytes per expected triangle.
"""
import argparse
import math
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
KINDS = {"tri": [], "tri2": ["--order", "2"], "mixed": ["--elements", "mixed"],
         "mixed2": ["--elements", "mixed", "--order", "2"], "quad": ["--elements", "quad"],
         "quad2": ["--elements", "quad", "--order", "2"]}
UNITS = {"bytes": 1, "KiB": 1024, "MiB": 1024 ** 2, "GiB": 1024 ** 3, "TiB": 1024 ** 4}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="1e5,1e6,4e6,1.6e7")
    ap.add_argument("--kinds", default=",".join(KINDS))
    ap.add_argument("--afdmesh", default=os.path.join(ROOT, "build", "bin", "afdmesh"))
    args = ap.parse_args()
    print("| kind | target | expected triangles | estimate MB | peak MB | peak bytes per expected triangle |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for kind in args.kinds.split(","):
            for size in (float(s) for s in args.sizes.split(",")):
                # All-quad meshes are made of triangles of twice the size: the expected
                # count is of those, a quarter of what h asks for.
                h = math.sqrt(4 / (math.sqrt(3) * size))
                cmd = [args.afdmesh, os.path.join(ROOT, "examples", "inputs", "unit_square.json"), "--h",
                       repr(h), "-o", os.path.join(tmp, "p.msh"), "-o", os.path.join(tmp, "p.vtu")] + KINDS[kind]
                with tempfile.TemporaryFile("w+") as err:
                    child = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=err, text=True)
                    _, status, usage = os.wait4(child.pid, 0)
                    err.seek(0)
                    log = err.read()
                if os.waitstatus_to_exitcode(status) != 0:
                    sys.exit(f"{' '.join(cmd)} failed:\n{log[-2000:]}")
                m = re.search(r"expected about ([0-9.]+)( million)? triangles(?: \([^)]*\))?, peak memory about ([0-9.]+) (\w+)",
                              log)
                if not m:
                    sys.exit("no estimate line in:\n" + log[-2000:])
                expected = float(m.group(1)) * (1e6 if m.group(2) else 1)
                estimate = float(m.group(3)) * UNITS[m.group(4)]
                peak = usage.ru_maxrss * 1024
                print(f"| {kind} | {size:.2g} | {expected:.3g} | {estimate / 1e6:.0f} | {peak / 1e6:.0f} "
                      f"| {peak / expected:.0f} |", flush=True)


if __name__ == "__main__":
    main()
