# SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
"""The GIL is released while meshing: other Python threads run meanwhile, and two
threads meshing two domains finish sooner than one after the other.

Wall-clock speed-ups on a shared machine say little on their own (another job may hold
the second core), so each claim is measured against what this machine gives at the
moment:
- test_python_runs_while_meshing: how much a pure-Python thread runs while another
  thread is inside mesh(), against its rate alone. With the GIL held it would be 0 (the
  Python thread blocks); released, it gets its share of a core.
- test_two_threads_faster_than_sequential: the speed-up of two meshing threads over the
  best sequential run, against the speed-up of a workload known to release the GIL
  (numpy's sort, sized to take as long), measurements alternated, medians: with a spare
  core, at least half of its gain."""

import re
import threading
import time

import numpy as np

import afdmesh
from conftest import checked, plate_with_hole, rectangle

PTS, SEGS = rectangle(1.0, 1.0)
H = 0.0035  # ~ 190 000 triangles, ~ 0.2 s on an idle core


def _python_share_during(call, rounds=3):
    """How much a pure-Python thread ran while call() ran in this one: the loop
    iterations it made inside the call's window (less 5 ms at each end, the switch
    interval), against its rate alone; best of `rounds`."""
    stop = threading.Event()
    stamps = []

    def python_loop():
        n = 0
        while not stop.is_set():
            n += 1
            if n % 1000 == 0:
                stamps.append(time.perf_counter())

    def iterations_in(lo, hi):
        return 1000 * sum(lo < t < hi for t in stamps)

    best = 0.0
    for _ in range(rounds):
        stop.clear()
        stamps.clear()
        spinner = threading.Thread(target=python_loop)
        spinner.start()
        time.sleep(0.05)  # the spinner alone: its rate
        w0 = time.perf_counter()
        call()
        w1 = time.perf_counter()
        time.sleep(0.05)
        stop.set()
        spinner.join()
        if not stamps or w1 - w0 < 0.05:
            continue
        rate = iterations_in(stamps[0], w0 - 0.005) / max(w0 - 0.005 - stamps[0], 1e-3)
        inside = iterations_in(w0 + 0.005, w1 - 0.005)
        best = max(best, inside / (rate * (w1 - w0 - 0.01)))
    return best


def test_python_runs_while_meshing():
    checked(afdmesh.mesh(PTS, SEGS, h=0.05))
    meshing = _python_share_during(lambda: afdmesh.mesh(PTS, SEGS, h=H, threads=1))
    # The measurement tells a call that holds the GIL (the re module's search does,
    # ~0.4 s on a 300 MB buffer) from one that does not.
    text = b"a" * (300 * 10**6)
    holding = _python_share_during(lambda: re.search(b"ab", text), rounds=1)
    print(f"Python thread's share of a core: while meshing {meshing:.2f}, during re.search {holding:.2f}")
    assert holding < 0.1, holding
    # Released: ~1 on an idle 2-core machine, >= ~0.3 with two other jobs running.
    assert meshing > 0.2, meshing


def _pair_time(work_a, work_b, parallel):
    """Wall time of work_a() and work_b(): one after the other, or in two threads."""
    t0 = time.perf_counter()
    if parallel:
        threads = [threading.Thread(target=work_a), threading.Thread(target=work_b)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
    else:
        work_a()
        work_b()
    return time.perf_counter() - t0


def test_two_threads_faster_than_sequential():
    """Two different domains: the unit square and a plate with a hole, about as many
    triangles each."""
    h = 0.005  # ~ 90 000 triangles each, ~ 0.1 s on an idle core
    hole_pts, hole_segs, holes = plate_with_hole(r=0.3, n=48, w=1.2, h=1.0)
    results = {"square": set(), "plate": set()}
    # One thread inside each call (threads=1): the mesher's own threads (the quality
    # measures use every core by default) would take the spare core that this test
    # measures the released GIL by.

    def square():
        results["square"].add(afdmesh.mesh(PTS, SEGS, h=h, threads=1).n_triangles)

    def plate():
        results["plate"].add(afdmesh.mesh(hole_pts, hole_segs, holes=holes, h=h, threads=1).n_triangles)

    checked(afdmesh.mesh(hole_pts, hole_segs, holes=holes, h=0.05))
    # The reference: numpy's sort, which releases the GIL and is CPU-bound, sized to take
    # as long as one meshing call (so both sample the machine's load alike).
    t0 = time.perf_counter()
    square()
    t_mesh = time.perf_counter() - t0
    probe = np.random.default_rng(1).random(1_000_000)
    t0 = time.perf_counter()
    np.sort(probe)
    t_sort = time.perf_counter() - t0
    data = np.random.default_rng(1).random(int(1_000_000 * min(max(t_mesh / t_sort, 0.5), 20)))

    def sort_work():
        np.sort(data)

    # Rounds alternate the four measurements; medians of each.
    times = {k: [] for k in ("ref_seq", "ref_par", "seq", "par")}
    for _ in range(5):
        times["ref_seq"].append(_pair_time(sort_work, sort_work, False))
        times["seq"].append(_pair_time(square, plate, False))
        times["ref_par"].append(_pair_time(sort_work, sort_work, True))
        times["par"].append(_pair_time(square, plate, True))
    med = {k: float(np.median(v)) for k, v in times.items()}
    ref_speedup, speedup = med["ref_seq"] / med["ref_par"], med["seq"] / med["par"]
    # The same meshes whether made alone or beside another thread.
    assert len(results["square"]) == 1 and len(results["plate"]) == 1
    print(f"speed-up: meshing {speedup:.2f}, numpy sort {ref_speedup:.2f}")
    if ref_speedup < 1.3:
        # No spare core now (other jobs): a held GIL and a released one both give ~1;
        # test_python_runs_while_meshing is the check then. Only no collapse here.
        assert speedup > 0.75, (speedup, ref_speedup, med)
    else:
        # A spare core: two meshing threads must use it (a held GIL gives ~1.0); half of
        # the reference's gain may be lost to memory bandwidth and noise.
        assert speedup > 1.0 + 0.5 * (ref_speedup - 1.0) - 0.05, (speedup, ref_speedup, med)
