#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""Weak scaling of meshing on MPI ranks: the same triangles per rank on 1, 2, 4, ...
ranks (bench_distributed_mesh under mpirun), each rank meshing its own parts of the unit
square and building its part of a parallel::fullydistributed triangulation
(mesh_distributed), against the way before it: every rank making the whole mesh and
to_distributed(mesh) partitioning it with METIS (--whole). Alternating runs, medians of
the slowest rank's times and the largest peak memory of a rank.

    python3 benchmarks/mpi_weak_scaling.py [--repeat R] [--per-rank N] [--ranks 1,2,4]

On a machine with fewer cores than ranks, the ranks share the cores (oversubscribed):
the times then grow with ranks / cores; memory per rank and what crosses the network
are what the table shows regardless.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_btl_vader_single_copy_mechanism="none", OMPI_MCA_rmaps_base_oversubscribe="1")


def run(bench, ranks, per_rank, whole):
    cmd = ["mpirun", "-np", str(ranks), "--allow-run-as-root", "--oversubscribe", bench,
           "--per-rank", str(per_rank)] + (["--whole"] if whole else [])
    p = subprocess.run(cmd, capture_output=True, text=True, env=ENV)
    if p.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({p.returncode}):\n{(p.stdout + p.stderr)[-2000:]}")
    line = [l for l in p.stdout.splitlines() if l.startswith("mode=")]
    if not line:
        sys.exit("no result line from bench_distributed_mesh:\n" + p.stdout[-2000:])
    return {k: (float(v) if re.match(r"^-?[0-9.e+]+$", v) else v)
            for k, v in (kv.split("=") for kv in line[-1].split())}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--per-rank", type=float, default=1e6)
    ap.add_argument("--ranks", default="1,2,4")
    ap.add_argument("--bench", default=os.path.join(ROOT, "build", "bin", "bench_distributed_mesh"))
    args = ap.parse_args()
    if not os.path.exists(args.bench):
        sys.exit(f"{args.bench} not found: build with -DAFD_WITH_DEALII=ON -DAFD_BUILD_BENCHMARKS=ON")
    ranks = [int(r) for r in args.ranks.split(",")]
    results = {}
    for _ in range(args.repeat):
        for r in ranks:
            for whole in (False, True):
                results.setdefault((r, whole), []).append(run(args.bench, r, args.per_rank, whole))
    cores = os.cpu_count()
    print(f"{args.per_rank:.0f} triangles per rank, {cores} cores, medians of {args.repeat} alternating runs\n")
    print("| ranks | way | triangles | parts | seconds (slowest rank) | mesh / join / deal.II s "
          "| triangles per rank min–max | peak MB per rank | bytes per owned triangle | words sent per rank |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in ranks:
        for whole in (False, True):
            runs = results[(r, whole)]
            med = {k: statistics.median(x[k] for x in runs) for k in runs[0] if isinstance(runs[0][k], float)}
            way = "whole on every rank + METIS" if whole else "own parts (mesh_distributed)"
            mesh_s = med["parts_s"] + med["setup_s"]
            print(f"| {r} | {way} | {med['triangles']:.0f} | {med['parts']:.0f} | {med['total_s']:.2f} "
                  f"| {mesh_s:.2f} / {med['join_s']:.2f} / {med['tria_s']:.2f} "
                  f"| {med['own_min']:.0f}–{med['own_max']:.0f} | {med['peak_rss_mb']:.0f} "
                  f"| {med['bytes_per_owned']:.0f} | {med['sent_mwords'] * 1e6:.0f} |")


if __name__ == "__main__":
    main()
