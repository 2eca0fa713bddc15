#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
# SPDX-License-Identifier: see the repository's LICENSE
"""FreeFEM's adaptmesh on the L-shape of examples/lshape_adaptive, and the comparison
with afdmesh's triangle remeshing at equal H1 error.

Runs lshape_adaptmesh.edp (FreeFem++-nw, Debian's freefem++) for P1 and P2 under
each adaptmesh setting of SETTINGS, keeps for each element the setting that needs
the fewest DoFs over the H1 errors of LEVELS (geometric mean), and writes in --out:

- convergence.csv: `method,element,cycle,n_cells,n_dofs,h1_error,l2_error` of the
  best setting (method `freefem_adaptmesh`, element P1 or P2);
- all_settings.csv: the same columns and `setting` for every run;
- with --ours (the convergence.csv of lshape_adaptive, which has the columns
  method,...,element), comparison.csv: at each level, the DoFs of remesh_tri on P1
  and P2 against FreeFEM's best, and the ratio.

DoFs at an H1 error: log(n_dofs) interpolated linearly in log(H1 error) between the
cycles around it, on the lower envelope of the curve (cycles that do not improve on
the best error so far are dropped), the same rule for both sides.

Exit status: 0 on success, 1 when FreeFEM fails or prints no cycles, 2 for bad
arguments.
"""
import argparse
import csv
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
EDP = os.path.join(HERE, "lshape_adaptmesh.edp")

# The adaptmesh settings tried (arguments of lshape_adaptmesh.edp). err: the
# interpolation-error tolerance of BAMG's Hessian metric, halved per step, two cycles
# per tolerance unless per-err says otherwise; ratio: the gradation bound; iso:
# isotropic metric; hessian (P2): of the solution or of its gradient.
SETTINGS = {
    "P1": {
        "ratio1.5": ["-ratio", "1.5"],
        "ratio2.0": ["-ratio", "2.0"],
        "ratio1.5_iso": ["-ratio", "1.5", "-iso", "1"],
    },
    "P2": {
        "u_ratio1.5": ["-hessian", "u", "-ratio", "1.5", "-err0", "0.001"],
        "u_ratio1.5_per3": ["-hessian", "u", "-ratio", "1.5", "-err0", "0.001", "-per-err", "3"],
    },
}
# Also tried, not run by default (--tried adds them): the Hessian of the P2
# solution's gradient, which follows the third derivatives the P2 error depends on,
# stalls here (the H1 error stays near 6e-3 from 4 000 to 50 000 DoFs).
TRIED = {"P2": {"grad_ratio1.5": ["-hessian", "grad", "-ratio", "1.5", "-err0", "0.01"]}}
# H1 errors the settings are ranked at and the comparison is made at.
LEVELS = {"P1": [2e-2, 1e-2, 5e-3], "P2": [1e-3, 3e-4, 2e-4]}
# Where each element's runs stop (P2 reaches the last level well before).
MAX_DOFS = {"P1": 40000, "P2": 100000}


def run_setting(element, args, max_dofs):
    """The cycles of one FreeFEM run, as dicts of the CSV columns."""
    command = ["FreeFem++-nw", "-v", "0", "-nw", EDP, "-degree", element[1], "-n-err", "14",
               "-max-dofs", str(max_dofs)] + args
    result = subprocess.run(command, capture_output=True, text=True, cwd=HERE)
    rows = []
    for line in result.stdout.splitlines():
        words = line.split()
        if len(words) == 6 and words[0] == "cycle":
            rows.append({"method": "freefem_adaptmesh", "element": element, "cycle": int(words[1]),
                         "n_cells": int(words[2]), "n_dofs": int(words[3]),
                         "h1_error": float(words[4]), "l2_error": float(words[5])})
    if result.returncode != 0 or not rows:
        sys.stderr.write(f"run_freefem: {' '.join(command)} failed (status {result.returncode}):\n"
                         f"{result.stderr[-2000:]}{result.stdout[-2000:]}\n")
        raise SystemExit(1)
    return rows


def dofs_at_error(rows, e):
    """n_dofs at H1 error e on the lower envelope of (n_dofs, h1), NaN outside it."""
    envelope = []
    for r in sorted(rows, key=lambda r: r["n_dofs"]):
        if not envelope or r["h1_error"] < envelope[-1][1]:
            envelope.append((r["n_dofs"], r["h1_error"]))
    for (n0, e0), (n1, e1) in zip(envelope, envelope[1:]):
        if e1 <= e <= e0:
            s = (math.log(e) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(n0) + s * (math.log(n1) - math.log(n0)))
    return math.nan


def best_setting(runs, levels):
    """The setting with the smallest geometric mean of DoFs over the levels every
    setting reaches (or, if there are none, over the levels each reaches)."""
    common = [e for e in levels if all(not math.isnan(dofs_at_error(rows, e)) for rows in runs.values())]

    def score(name):
        values = [dofs_at_error(runs[name], e) for e in (common or levels)]
        values = [math.log(v) for v in values if not math.isnan(v)]
        return sum(values) / len(values) if values else math.inf

    return min(runs, key=score), common


COLUMNS = ["method", "element", "cycle", "n_cells", "n_dofs", "h1_error", "l2_error"]


def read_ours(paths):
    """remesh_tri's rows per element (P1, P2) from lshape_adaptive's convergence.csv
    files; where several hold an element, the one reaching the smallest error."""
    ours = {}
    for path in paths:
        found = {}
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                if r["method"] == "remesh_tri" and r.get("element") in ("P1", "P2"):
                    found.setdefault(r["element"], []).append(
                        {"n_dofs": int(r["n_dofs"]), "h1_error": float(r["h1_error"])})
        for element, rows in found.items():
            if element not in ours or min(r["h1_error"] for r in rows) < min(r["h1_error"] for r in ours[element]):
                ours[element] = rows
    return ours


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="freefem_out", help="output directory (default freefem_out)")
    parser.add_argument("--ours", nargs="+", help="lshape_adaptive's convergence.csv (one or more runs), for "
                        "comparison.csv")
    parser.add_argument("--tried", action="store_true", help="also run the settings of TRIED")
    parser.add_argument("--elements", default="P1,P2", help="comma-separated: P1, P2 (default both)")
    parser.add_argument("--max-dofs", type=int,
                        help="each run stops after the first cycle above this (default: P1 40000, P2 100000)")
    options = parser.parse_args()
    elements = options.elements.split(",")
    if any(e not in SETTINGS for e in elements):
        parser.error("--elements takes P1 and P2")
    os.makedirs(options.out, exist_ok=True)

    best_rows = []
    with open(os.path.join(options.out, "all_settings.csv"), "w", newline="") as f:
        every = csv.writer(f)
        every.writerow(COLUMNS + ["setting"])
        for element in elements:
            runs = {}
            settings = dict(SETTINGS[element], **(TRIED.get(element, {}) if options.tried else {}))
            for name, args in settings.items():
                runs[name] = run_setting(element, args, options.max_dofs or MAX_DOFS[element])
                for r in runs[name]:
                    every.writerow([r[c] for c in COLUMNS] + [name])
                line = ", ".join(f"{e:g}: {dofs_at_error(runs[name], e):.0f}" for e in LEVELS[element])
                print(f"{element} {name:20s} DoFs at H1 error {line}")
            best, common = best_setting(runs, LEVELS[element])
            print(f"{element}: best setting {best} (ranked over H1 errors {common or LEVELS[element]})")
            best_rows += runs[best]
    with open(os.path.join(options.out, "convergence.csv"), "w", newline="") as f:
        out = csv.writer(f)
        out.writerow(COLUMNS)
        for r in best_rows:
            out.writerow([r[c] for c in COLUMNS])

    if options.ours:
        ours = read_ours(options.ours)
        with open(os.path.join(options.out, "comparison.csv"), "w", newline="") as f:
            out = csv.writer(f)
            out.writerow(["element", "h1_error", "remesh_tri_n_dofs", "freefem_n_dofs", "ratio"])
            for element in elements:
                freefem = [r for r in best_rows if r["element"] == element]
                for e in LEVELS[element]:
                    n_ours, n_ff = dofs_at_error(ours.get(element, []), e), dofs_at_error(freefem, e)
                    if math.isnan(n_ours) or math.isnan(n_ff):
                        continue
                    out.writerow([element, f"{e:g}", round(n_ours), round(n_ff), f"{n_ours / n_ff:.3f}"])
                    print(f"{element} H1 error {e:g}: remesh_tri {n_ours:.0f}, freefem_adaptmesh {n_ff:.0f}, "
                          f"ratio {n_ours / n_ff:.3f}")
    print(f"wrote {options.out}/convergence.csv, all_settings.csv" + (", comparison.csv" if options.ours else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
