#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""H1 error against degrees of freedom from step6_remesh's convergence.csv, one panel
per element (P1, P2, Q1, Q2), remeshing against deal.II's refinement; prints the
README's table: the DoFs each method needs for a given H1 error (log-log
interpolation between cycles; "-" where a run does not reach it).

    python3 plot_convergence.py DIR/convergence.csv convergence.png
"""
import math
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def dofs_at(points, error):
    """n_dofs at which the curve (n_dofs, h1) first falls to `error`, or None."""
    for (n0, e0), (n1, e1) in zip(points, points[1:]):
        if e0 >= error >= e1 and e0 > e1:
            t = math.log(e0 / error) / math.log(e0 / e1)
            return math.exp(math.log(n0) + t * math.log(n1 / n0))
    return None


def print_table(runs, elements):
    """Markdown: per element and H1 error level, the DoFs of each method."""
    methods = ["remesh", "dealii_fixed_number", "dealii_fixed_fraction_0.3", "dealii_fixed_fraction_0.6",
               "dealii_optimize"]
    levels = {"P1": (1e-2, 3e-3), "P2": (1e-3, 1e-4), "Q1": (1e-2, 3e-3, 2e-3), "Q2": (1e-3, 1e-4, 5e-5)}
    print("| element | H1 error | " + " | ".join(methods) + " | remesh / best deal.II |")
    print("|---" * (len(methods) + 3) + "|")
    for element in elements:
        for level in levels[element]:
            dofs = [dofs_at(runs.get((element, m), []), level) for m in methods]
            best = min((d for d in dofs[1:] if d), default=None)
            ratio = f"{dofs[0] / best:.2f}" if dofs[0] and best else "-"
            cells = [f"{d:.0f}" if d else "-" for d in dofs]
            print(f"| {element} | {level:g} | " + " | ".join(cells) + f" | {ratio} |")


def main(csv_path, png_path):
    runs = defaultdict(list)  # (element, method) -> [(n_dofs, h1)]
    with open(csv_path, newline="") as f:
        for row in csv.DictReader(f):
            runs[(row["element"], row["method"])].append((int(row["n_dofs"]), float(row["h1_error"])))
    elements = [e for e in ("P1", "P2", "Q1", "Q2") if any(k[0] == e for k in runs)]
    fig, axes = plt.subplots(1, len(elements), figsize=(4.2 * len(elements), 4), squeeze=False)
    for ax, element in zip(axes[0], elements):
        for (e, method), points in sorted(runs.items()):
            if e != element:
                continue
            n, h1 = zip(*points)
            style = dict(marker="o", lw=2.2, color="black") if method == "remesh" else dict(marker=".", lw=1)
            ax.loglog(n, h1, label=method, **style)
        # The optimal rate of degree p: H1 error like n_dofs^(-p/2).
        p = int(element[1])
        n0, e0 = runs[(element, "remesh")][0]
        xs = [n0, max(x for x, _ in runs[(element, "remesh")])]
        ax.loglog(xs, [e0 * (x / n0) ** (-p / 2) for x in xs], "k:", lw=1, label=f"n_dofs^(-{p}/2)")
        ax.set_title(element)
        ax.set_xlabel("degrees of freedom")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    axes[0][0].set_ylabel("H1 seminorm of the error")
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    print_table(runs, elements)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
