"""Benchmark: the costly paths of the exact FRF peak search (``frf_peak``, ``response_map``).

Run (from the repository root)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_peak_paths.py
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_peak_paths.py --sizes 50,250,300,380 --repeat 5

Three cases, each timed as the median of ``--repeat`` runs (after one warm-up call), with
the number of points sent to the direct search (``peak_direct``) and the number of
frequencies at which the direct evaluators (refined solves of the model) were called:

1. ``frf_peak(paper_model(), 'zr_f', 'body_acc', omega_max=W)`` for W = 50 and 1000 rad/s.
   The paper car has ``js = ms lf lr``: every pole is double, and the partner of a merged
   repeated pole must not count as a dropped residue (that sent the point to the direct
   search).
2. ``frf_peak`` (``F_s`` to ``zs``, 0..50 rad/s) of a quarter car whose strut is ``N``
   series Kelvin cells ``Spring(1e5) | Damper(1e3)`` in parallel with ``Spring(2e4)``.
   From N of about 260 the eigenvector matrix of its ``N - 1``-fold pole at -100 1/s is
   ill-conditioned (above 1e8) and the point is searched by direct solves; their cost
   must grow smoothly with N. Timed: ``frf_peak`` of the assembled M, C, K
   (``model.matrices()``, whose time is printed apart; ``frf_peak(model)`` adds it).
   Sizes of 300 and more took minutes each before the fix: use ``--sizes`` to choose.
3. ``response_map`` of road-input channels of the paper car on an 11 x 11 grid
   (``k1`` 20e3..100e3 N/m x ``b`` 20..220 kg, ``c = 1100``): ms per grid point.

The machine line gives the CPU count and the load average at the start: on a shared
machine compare runs made at similar load, and prefer the median.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

import halfcar_isd as hc
from halfcar_isd.analysis import frequency as fr
from halfcar_isd.analysis import peaks as pk


class Counter:
    """Counts ``peak_direct`` calls and direct-evaluator frequencies (monkeypatched)."""

    def __init__(self):
        self.direct = 0
        self.freqs = 0
        self._orig = {}

    def _wrap_h(self, h):
        def hh(w, *a, **k):
            self.freqs += int(np.size(w))
            return h(w, *a, **k)

        for name in ("terms", "singular_k"):
            if hasattr(h, name):
                setattr(hh, name, getattr(h, name))
        return hh

    def install(self):
        self._orig = {n: getattr(pk, n) for n in ("peak_direct", "direct_h", "mck_exact")}
        pd, dh, me = (self._orig[n] for n in ("peak_direct", "direct_h", "mck_exact"))

        def peak_direct(*a, **k):
            self.direct += 1
            return pd(*a, **k)

        def direct_h(*a, **k):
            return self._wrap_h(dh(*a, **k))

        def mck_exact(*a, **k):
            factory = me(*a, **k)
            return lambda h1: self._wrap_h(factory(h1))

        pk.peak_direct, pk.direct_h, pk.mck_exact = peak_direct, direct_h, mck_exact

    def remove(self):
        for n, f in self._orig.items():
            setattr(pk, n, f)

    def reset(self):
        self.direct = self.freqs = 0


def timed(fn, repeat):
    fn()                                                  # warm-up
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return float(np.median(times)), out


def counted(fn):
    c = Counter()
    c.install()
    try:
        out = fn()
    finally:
        c.remove()
    return c, out


def kelvin_chain(n):
    cell = hc.Spring(1e5) | hc.Damper(1e3)
    s = cell
    for _ in range(n - 1):
        s = s + cell
    return hc.QuarterCar(hc.QuarterCarParams(), s | hc.Spring(2e4))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7, help="runs per timing (median; default 7)")
    ap.add_argument("--sizes", default="50,100,200,250,300,380",
                    help="Kelvin-chain sizes N, comma-separated (default 50,100,200,250,300,380)")
    ap.add_argument("--repeat-large", type=int, default=3,
                    help="runs per timing for chains of N >= 300 (default 3)")
    ap.add_argument("--skip", default="", help="cases to skip: paper, chain, map (comma-separated)")
    args = ap.parse_args(argv)
    skip = set(filter(None, args.skip.split(",")))
    load = os.getloadavg()
    print(f"machine: {platform.platform()}, {os.cpu_count()} CPUs, python "
          f"{platform.python_version()}, numpy {np.__version__}, load average "
          f"{load[0]:.1f} {load[1]:.1f} {load[2]:.1f}, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")

    if "paper" not in skip:
        model = hc.paper_model()
        for wmax in (50.0, 1000.0):
            def call(wmax=wmax):
                return fr.frf_peak(model, input="zr_f", output="body_acc", omega_max=wmax)

            t, (peak, w) = timed(call, args.repeat)
            c, _ = counted(call)
            print(f"paper car zr_f -> body_acc, omega_max={wmax:g}: {t * 1e3:8.2f} ms  "
                  f"peak {peak:.12g} at {w:.6g} rad/s; direct points {c.direct}, "
                  f"direct frequencies {c.freqs}")

    if "chain" not in skip:
        for n in (int(s) for s in args.sizes.split(",") if s):
            model = kelvin_chain(n)
            t0 = time.perf_counter()
            mck = model.matrices()
            t_asm = time.perf_counter() - t0

            def call(mck=mck):
                return fr.frf_peak(mck, "F_s", "zs")

            rep = args.repeat_large if n >= 300 else args.repeat
            c, (peak, w) = counted(call)
            t, _ = timed(call, rep) if rep > 1 else (None, None)
            if t is None:
                t0 = time.perf_counter()
                call()
                t = time.perf_counter() - t0
            print(f"Kelvin chain N={n:4d} (F_s -> zs): {t:9.3f} s  peak {peak:.12g} at "
                  f"{w:.6g} rad/s; direct points {c.direct}, direct frequencies {c.freqs} "
                  f"(assembly, not timed: {t_asm:.3f} s)")

    if "map" not in skip:
        ks, bs = np.linspace(20e3, 100e3, 11), np.linspace(20.0, 220.0, 11)
        for out in ("body_acc", "tire_f", "defl_f"):
            def call(out=out):
                return hc.response_map(hc.paper_model, x=("k1", ks), y=("b", bs),
                                       fixed={"c": 1100.0}, input="zr_f", output=out,
                                       progress=False)

            t, m = timed(call, max(1, args.repeat // 2))
            c, _ = counted(call)
            print(f"response_map 11x11 zr_f -> {out:8s}: {t / m.peak.size * 1e3:8.3f} ms per "
                  f"point ({t:.3f} s); direct points {c.direct}, direct frequencies {c.freqs}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
