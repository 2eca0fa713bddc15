#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""afdmesh against Shewchuk's Triangle, side by side in one run: the unit square at a
uniform size, whole processes (reading the input, meshing, quality; no output files),
the same triangle count, alternating runs, medians.

    python3 benchmarks/vs_triangle.py [--repeat R] [--threads 1,2] [N ...]

N are target triangle counts (default 1e6 1e7). Triangle is compiled at benchmark time
from ../shared/peers/triangle (its build script, -O3, into build/peers/) and run with
its best quality switches for this job, -pzq30a<A>NEP (no output files); A is
calibrated so that it makes N triangles. afdmesh runs with --threads T for each T given
(its parts follow MeshOptions::part_triangles, so every T makes the same mesh). Prints
seconds, triangles per second, peak resident bytes per triangle (getrusage of the
child), and the ratios to Triangle.
"""
import argparse
import re
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PEER = os.path.join(ROOT, "..", "shared", "peers", "triangle")


def run(cmd):
    """Wall seconds, peak resident bytes (this child's own, by wait4) and stdout of one
    child process."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        t0 = time.perf_counter()
        child = subprocess.Popen(cmd, stdout=out, stderr=err, text=True)
        _, status, usage = os.wait4(child.pid, 0)
        seconds = time.perf_counter() - t0
        child.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        if child.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed ({child.returncode}):\n{err.read()[-2000:]}")
        return seconds, usage.ru_maxrss * 1024, out.read() + err.read()


def triangle_count(stdout):
    for line in stdout.splitlines():
        if "Mesh triangles:" in line:
            return int(line.split(":")[1])
    sys.exit("no triangle count in Triangle's statistics:\n" + stdout[-2000:])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--afdmesh", default=os.path.join(ROOT, "build", "bin", "afdmesh"))
    ap.add_argument("--peer-max", type=float, default=2e7,
                    help="run Triangle only up to this many triangles (it needs about 214 bytes each)")
    ap.add_argument("sizes", nargs="*", type=float, default=[1e6, 1e7])
    args = ap.parse_args()
    threads = [int(t) for t in args.threads.split(",")]

    peer_dir = os.path.join(ROOT, "build", "peers")
    os.makedirs(peer_dir, exist_ok=True)
    triangle = os.path.join(peer_dir, "triangle")
    if not os.path.exists(triangle):
        subprocess.run(["bash", os.path.join(PEER, "build.sh"), peer_dir], check=True)

    work = tempfile.mkdtemp(prefix="vs_triangle_")
    poly = os.path.join(work, "square.poly")
    with open(poly, "w") as f:
        f.write("4 2 0 0\n0 0 0\n1 1 0\n2 1 1\n3 0 1\n4 0\n0 0 1\n1 1 2\n2 2 3\n3 3 0\n0\n")  # -z: from 0
    square = os.path.join(ROOT, "examples", "inputs", "unit_square.json")

    # Triangle's count goes as 1/A: one calibration run (the area in fixed notation:
    # Triangle reads no exponents).
    a0 = 1e-5
    _, _, out = run([triangle, "-pzq30a%.15fNEP" % a0, poly])
    per_unit = triangle_count(out) * a0

    print("| triangles | mesher | s (median) | triangles/s | ns / (n log2 n) | bytes/triangle | speed vs Triangle |")
    print("|---|---|---|---|---|---|---|")
    for n in args.sizes:
        area = per_unit / n
        h = (1.0 / (0.4330127018922193 * n)) ** 0.5
        configs = [("Triangle -pzq30a", [triangle, "-pzq30a%.15fNEP" % area, poly])] if n <= args.peer_max else []
        for t in threads:
            # Not --quiet: the summary line gives the count (progress goes to a file,
            # which costs nothing measurable); no report file to write.
            configs.append((f"afdmesh --threads {t}", [args.afdmesh, square, "--h", "%.12g" % h, "--threads",
                                                      str(t)]))
        times = {name: [] for name, _ in configs}
        peaks, counts = {}, {}
        for _ in range(args.repeat):
            for name, cmd in configs:  # alternating, so that the machine's load is shared
                seconds, peak, out = run(cmd)
                times[name].append(seconds)
                peaks.setdefault(name, peak)
                if name.startswith("Triangle"):
                    counts[name] = triangle_count(out)
                else:
                    counts[name] = int(re.search(r"afdmesh: \d+ nodes, (\d+) triangles", out).group(1))
        peer = configs[0][0] if configs[0][0].startswith("Triangle") else None
        base = statistics.median(times[peer]) / counts[peer] if peer else None
        for name, _ in configs:
            m = statistics.median(times[name])
            c = counts[name]
            speed = c / m
            growth = m * 1e9 / (c * math.log2(c))
            ratio = f"{speed * base:.2f}×" if base else "–"
            print(f"| {c:,} | {name} | {m:.2f} | {speed / 1e3:.0f} k | {growth:.0f} | {peaks[name] / c:.0f} | {ratio} |")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
