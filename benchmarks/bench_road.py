"""Benchmark: evaluating an ISO 8608 road profile at arbitrary points and on a grid.

For class-B profiles of several lengths (K = 50 * length harmonics up to n_max = 50
cycles/m) it times

1. ``profile(x)`` at 3000 random points: the old direct sum of harmonics (the baseline,
   copied below as it was) against the new grid interpolation (first call, which builds
   the cached grid, and the best of later calls);
2. ``profile.sample(0, dx, n)``: the old ``scipy.signal.czt`` path against the new
   Bluestein transform with exact phase reduction (best of 3 calls each);

and reports the errors relative to the profile's RMS against the private reference
``_direct_sum`` (exact phase reduction) and, on the grid, against an exact rational phase
reduction at a few samples. Run by hand (the test suite never times anything):

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_road.py [length_m ...]
"""

import os
import platform
import sys
import time
from fractions import Fraction

import numpy as np

from halfcar_isd.roads import ISORoad, Profile

POINTS = 3000


def old_call(p, x):
    """The direct sum as ``HarmonicProfile._eval`` computed it before (the baseline)."""
    n = p.n
    flat = np.asarray(x, dtype=float).ravel() - p.x_min
    out = np.empty(flat.size)
    chunk = max(1, int(2e6 // max(n.size, 1)))
    for i in range(0, flat.size, chunk):
        xs = flat[i:i + chunk]
        out[i:i + chunk] = np.real(np.exp(2j * np.pi * np.outer(xs, n)) @ p.coef)
    return out.reshape(np.shape(x))


def old_sample(p, x0, dx, n):
    """``sample`` as it was: the direct sum when small, else ``scipy.signal.czt``."""
    from scipy.signal import czt

    if n * p.n.size < 4e6:
        return old_call(p, x0 + dx * np.arange(n))
    c = p.coef * np.exp(2j * np.pi * p.n * (x0 - p.x_min))
    w = np.exp(2j * np.pi * p.dn * dx)
    s = czt(c, m=n, w=w, a=1.0)
    j = np.arange(n)
    return np.real(s * np.exp(2j * np.pi * p.k0 * p.dn * dx * j))


def exact_on_grid(p, x0, dx, idx):
    """Heights at u_j = u0 + j dx/L with every phase reduced in rational arithmetic."""
    u0 = Fraction(float((x0 - p.x_min) * p.dn))
    alpha = Fraction(float(dx * p.dn))
    k = [int(v) for v in p.k0 + np.arange(p.amp.size)]
    out = []
    for j in idx:
        u = u0 + int(j) * alpha
        cycles = np.array([float((kk * u) % 1) for kk in k])
        out.append(float(np.sum(p.amp * np.cos(2 * np.pi * cycles + p.phase))))
    return np.array(out)


def timed(fn, *args, repeat=1):
    """Result and the best wall time of ``repeat`` calls (the machine is shared)."""
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn(*args)
        best = min(best, time.perf_counter() - t)
    return out, best


def main(lengths):
    print(f"python {platform.python_version()}, numpy {np.__version__}, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}, "
          f"{os.cpu_count()} cores")
    rng = np.random.default_rng(0)
    print(f"\n1. profile(x) at {POINTS} random points (errors relative to the RMS)")
    print(f"{'length m':>9} {'K':>7} {'old s':>8} {'old us/pt':>10} {'new 1st ms':>11} "
          f"{'new ms':>7} {'new us/pt':>10} {'speed-up':>9} {'p':>3} {'|new-ref|':>10} "
          f"{'bound':>9} {'|old-ref|':>10}")
    for length in lengths:
        p = ISORoad("B").profile(length, seed=1)
        x = rng.uniform(p.x_min, p.x_max, POINTS)
        z_old, t_old = timed(old_call, p, x)
        z_first, t_first = timed(p, x)
        z_new, t_new = timed(p, x, repeat=7)
        ref = p._direct_sum(x)
        grid = p._grid()
        assert np.array_equal(z_first, z_new)
        print(f"{length:9g} {p.amp.size:7d} {t_old:8.3f} {t_old / POINTS * 1e6:10.1f} "
              f"{t_first * 1e3:11.2f} {t_new * 1e3:7.2f} {t_new / POINTS * 1e6:10.3f} "
              f"{t_old / t_new:9.0f} {grid.order:3d} "
              f"{np.max(np.abs(z_new - ref)) / p.rms:10.1e} {grid.bound / p.rms:9.1e} "
              f"{np.max(np.abs(z_old - ref)) / p.rms:10.1e}")

    print("\n2. profile.sample(0, dx, n), dx = 1 cm (errors at 8 samples, exact phases)")
    print(f"{'length m':>9} {'K':>7} {'n':>7} {'old ms':>8} {'new ms':>8} "
          f"{'old err':>9} {'new err':>9}")
    for length in lengths:
        p = ISORoad("B").profile(length, seed=1)
        dx = 0.01
        n = int(length / dx)
        z_old, t_old = timed(old_sample, p, 0.0, dx, n, repeat=3)
        z_new, t_new = timed(Profile.sample, p, 0.0, dx, n, repeat=3)
        idx = np.unique(np.linspace(0, n - 1, 8).astype(int))
        exact = exact_on_grid(p, 0.0, dx, idx)
        print(f"{length:9g} {p.amp.size:7d} {n:7d} {t_old * 1e3:8.1f} {t_new * 1e3:8.1f} "
              f"{np.max(np.abs(z_old[idx] - exact)) / p.rms:9.1e} "
              f"{np.max(np.abs(z_new[idx] - exact)) / p.rms:9.1e}")


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]] or [100.0, 1000.0, 3000.0])
