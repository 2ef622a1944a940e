"""Memory of response maps: traced peak allocation against the grid size.

Run (from the repository root)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_memory.py           # 100x100, 200x200, 400x400
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_memory.py --big     # also 2000x2000 (minutes)

``response_map`` builds and solves the grid one block of rows (about ``chunk`` points) at
a time, so its peak memory beyond the two result arrays (``peak`` and ``omega_peak``,
16 bytes per grid point) should not grow with the grid. The script prints, for each
grid, the peak traced by :mod:`tracemalloc` (numpy's allocations included), the size
of the result arrays, and the difference: the working memory.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import tracemalloc

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

import halfcar_isd as hc


def run(n):
    ks, bs = np.linspace(20e3, 100e3, n), np.linspace(20.0, 220.0, n)
    tracemalloc.start()
    t0 = time.perf_counter()
    m = hc.response_map(hc.paper_model, x=("k1", ks), y=("b", bs), fixed={"c": 1100.0},
                        progress=False)
    elapsed = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    result = m.peak.nbytes + m.omega_peak.nbytes
    return elapsed, peak, result


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--big", action="store_true", help="also run a 2000x2000 map")
    args = ap.parse_args(argv)
    print(f"# {platform.platform()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
          f"numpy {np.__version__}, OPENBLAS_NUM_THREADS={os.environ['OPENBLAS_NUM_THREADS']}")
    print(f"{'grid':>11} {'time [s]':>9} {'traced peak [MiB]':>18} {'results [MiB]':>14} "
          f"{'working [MiB]':>14}")
    sizes = [100, 200, 400] + ([2000] if args.big else [])
    for n in sizes:
        t, peak, res = run(n)
        mib = 1 / 2**20
        print(f"{n:>5}x{n:<5} {t:9.2f} {peak * mib:18.1f} {res * mib:14.1f} "
              f"{(peak - res) * mib:14.1f}")


if __name__ == "__main__":
    main()
