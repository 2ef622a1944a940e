"""Benchmark: response maps vs the plain python-control loop.

Run (from the repository root)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_maps.py            # 41x41 + paper maps
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_maps.py --big      # also 1000x1000 (memory)

The baseline is the loop a user would write without the toolbox's batched path:
for every grid point build the model, ``ct.ss`` of its state-space system,
``ct.frequency_response`` at 1001 frequencies in 0..50 rad/s and the maximum of
``|zs / F_s|``. (``model.matrices().state_space()`` is used for the system: it is
cheaper than ``model.system()``, so the ratio is conservative.) Both run in the
same process, one after the other, on the same 41x41 grid of the paper's map 1.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import control as ct
import numpy as np

from halfcar_isd.analysis.sweep import response_map
from halfcar_isd.paper.fig2 import paper_figure2_maps
from halfcar_isd.vehicles.cars import paper_model


def plain_loop(ks, bs, c=1100.0, n_omega=1001):
    omega = np.linspace(0.0, 50.0, n_omega)
    peak = np.empty((len(bs), len(ks)))
    for i, b in enumerate(bs):
        for j, k in enumerate(ks):
            sys_ = ct.ss(paper_model(k1=k, b=b, c=c).matrices().state_space())
            fr = ct.frequency_response(sys_, omega)
            peak[i, j] = fr.magnitude[sys_.output_index["zs"], sys_.input_index["F_s"]].max()
    return peak


def best_of(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=41, help="grid points per axis (default 41)")
    ap.add_argument("--big", action="store_true", help="also time a 1000x1000 map")
    args = ap.parse_args(argv)
    n = args.n
    ks, bs = np.linspace(20e3, 100e3, n), np.linspace(20.0, 220.0, n)
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, python {platform.python_version()}, numpy "
          f"{np.__version__}, control {ct.__version__}, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")

    def fast():
        return response_map(paper_model, x=("k1", ks), y=("b", bs), fixed={"c": 1100.0},
                            progress=False)

    fast()                                               # warm-up (imports, caches)
    t_fast, m = best_of(fast, 5)
    t_loop, ref = best_of(lambda: plain_loop(ks, bs), 1)
    ratio = t_loop / t_fast
    rel = (ref - m.peak) / m.peak
    print(f"{n}x{n} map (k1 x b, c = 1100): plain python-control loop {t_loop:.2f} s, "
          f"response_map {t_fast * 1e3:.1f} ms  ->  {ratio:.0f}x faster")
    print(f"  (loop peak - exact peak) / exact peak: from {rel.min():.3g} to {rel.max():.2g}, "
          f"median {np.median(rel):.2g} (the 1001-point grid misses lightly damped peaks)")

    t0 = time.perf_counter()
    paper_figure2_maps(n=101, progress=False)
    t_paper = time.perf_counter() - t0
    print(f"paper's two maps at 101x101 (Fig. 2): {t_paper:.2f} s in all")

    if args.big:
        kb, bb = np.linspace(20e3, 100e3, 1000), np.linspace(20.0, 220.0, 1000)
        t0 = time.perf_counter()
        big = response_map(paper_model, x=("k1", kb), y=("b", bb), fixed={"c": 1100.0})
        t_big = time.perf_counter() - t0
        rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024      # KiB -> MiB
        print(f"1000x1000 map: {t_big:.1f} s, peak RSS of the process {rss:.0f} MiB, "
              f"finite peaks {np.isfinite(big.peak).mean() * 100:.0f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
