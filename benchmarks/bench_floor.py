"""Benchmark: the map engines against the batched eigensolver floor, every channel.

Run (from the repository root)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_floor.py            # 21x21 maps, 41x41 rms
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_floor.py --n 41 --rms-n 41
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_floor.py --inputs zr_f F_s --outputs zs

On the paper's half car (``js = ms lf lr``: every pole is double), on a grid of
``k1 x b`` (c = 1100 N s/m), in one run:

1. the floor: the grid's first-order state matrices (the ones the peak engine
   diagonalises), timed as bare batched ``np.linalg.eigvals``, ``np.linalg.eig`` and
   ``eig`` followed by ``np.linalg.inv`` of the eigenvector matrices (best of 5), and
   what every exact modal map computes before it evaluates a single frequency (the
   first-order assembly, ``eig``, ``inv`` and the eigenvalues' condition numbers);
2. :func:`~halfcar_isd.response_map` per grid point for every input/output channel
   (force and road inputs), printed as microseconds per point and as ratios to the
   floor (the goal: at most 1.3 x bare ``eig``) and to the least exact work of 1.
   ('least'), with the number of points that the peak engine searched one by one by
   direct solves;
3. :func:`~halfcar_isd.rms_map` (ISO 8608 class B, 40 km/h, six outputs) per point,
   its fallback points (computed one by one by ``stochastic_rms``) and the share of
   the map's time they take (the map timed with and without the fallback).

The machine load (``os.getloadavg()``) is printed at the start and at the end: on a
shared machine only the ratios within one run are meaningful.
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
from halfcar_isd._base.linalg import eig_conditions
from halfcar_isd.analysis import peaks as peak_engine
from halfcar_isd.analysis.rmsmap import rms_points
from halfcar_isd.analysis.sweep import response_map
from halfcar_isd.vehicles.firstorder import first_order

SPEED = 40 / 3.6
RMS_OUTS = ("body_acc", "pitch_acc", "defl_f", "defl_r", "tire_f", "tire_r")


def build(k1, b):
    return hc.paper_model(k1=k1, b=b, c=1100.0)


def best_of(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def grid_matrices(ks, bs):
    """The grid's first-order state matrices (those the peak engine diagonalises)."""
    mck = build(ks[None, :], bs[:, None]).matrices()
    sub = mck.take(np.arange(mck.size)).select("F_s", "zs")
    return np.concatenate([g.A for g in first_order(sub)])


def floor(A, repeat=5):
    """Per point times of eigvals, eig, eig + inv of the matrices ``A`` (best of ``repeat``)."""
    n = A.shape[0]

    def eig_inv():
        _, V = np.linalg.eig(A)
        return np.linalg.inv(V)

    t_vals, _ = best_of(lambda: np.linalg.eigvals(A), repeat)
    t_eig, _ = best_of(lambda: np.linalg.eig(A), repeat)
    t_inv, _ = best_of(eig_inv, repeat)
    return t_vals / n, t_eig / n, t_inv / n


def least_exact(ks, bs, repeat=5):
    """Per point time of what any exact modal map computes before its first frequency:
    the first-order form of the grid's models, ``eig``, the inverse of the eigenvector
    matrices and the eigenvalues' condition numbers (the rounding levels that every
    classification and refusal rests on); best of ``repeat``."""
    mck = build(ks[None, :], bs[:, None]).matrices()
    sub = mck.take(np.arange(mck.size)).select("F_s", "zs")

    def run():
        for g in first_order(sub):
            _, V = np.linalg.eig(g.A)
            eig_conditions(V, np.linalg.inv(V))

    return best_of(run, repeat)[0] / mck.size


class Counter:
    """Counts the points the peak engine searches one by one (direct solves)."""

    def __init__(self):
        self.n = 0
        self.orig = peak_engine.peak_direct

    def __enter__(self):
        def counted(*a, **k):
            self.n += 1
            return self.orig(*a, **k)
        peak_engine.peak_direct = counted
        return self

    def __exit__(self, *exc):
        peak_engine.peak_direct = self.orig


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=21, help="response-map grid per axis (21)")
    ap.add_argument("--rms-n", type=int, default=41, help="rms_map grid per axis (41)")
    ap.add_argument("--inputs", nargs="*", default=None, help="inputs (default: all)")
    ap.add_argument("--outputs", nargs="*", default=None, help="outputs (default: all)")
    args = ap.parse_args(argv)
    import control as ct
    print(f"machine: {platform.platform()}, {os.cpu_count()} CPUs, python "
          f"{platform.python_version()}, numpy {np.__version__}, control {ct.__version__}, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    print(f"load at start: {tuple(round(x, 2) for x in os.getloadavg())}")
    n = args.n
    ks, bs = np.linspace(20e3, 100e3, n), np.linspace(20.0, 220.0, n)
    A = grid_matrices(ks, bs)
    ns = A.shape[-1]
    t_vals, t_eig, t_inv = floor(A)
    print(f"floor, {n}x{n} grid of {ns}x{ns} first-order matrices, per point: eigvals "
          f"{t_vals * 1e6:.1f} us, eig {t_eig * 1e6:.1f} us, eig+inv {t_inv * 1e6:.1f} us")
    t_least = least_exact(ks, bs)
    print(f"the least an exact modal map computes before its first frequency (first-order "
          f"assembly + eig + inv + eigenvalue condition numbers): {t_least * 1e6:.1f} us "
          f"per point = {t_least / t_eig:.2f} x eig")
    probe = build(20e3, 20.0).matrices()
    inputs = args.inputs or list(probe.inputs)
    outputs = args.outputs or list(probe.outputs)
    response_map(build, x=("k1", ks[:3]), y=("b", bs[:3]), progress=False)   # warm-up
    print(f"\nresponse_map per point ({n}x{n}); ratios to eig / eig+inv / eigvals of the "
          "same matrices, timed next to each map (best of 3, the map best of 3 when it "
          "takes under 2 s); 'direct': points searched one by one")
    worst = []
    for inp in inputs:
        for out in outputs:
            def one(inp=inp, out=out):
                return response_map(build, x=("k1", ks), y=("b", bs), input=inp,
                                    output=out, progress=False)
            with Counter() as cnt:
                t, _ = best_of(one, 1)
            if t < 2.0:
                t = min(t, best_of(one, 2)[0])
            t_vals, t_eig, t_inv = floor(A, 3)
            t_least = least_exact(ks, bs, 3)
            tp = t / (n * n)
            worst.append((tp / t_eig, tp / t_least, inp, out))
            print(f"  {inp:>5} -> {out:<10} {tp * 1e6:9.1f} us  {tp / t_eig:7.2f} x eig  "
                  f"{tp / t_inv:6.2f} x eig+inv  {tp / t_vals:6.2f} x eigvals  "
                  f"{tp / t_least:6.2f} x least  direct {cnt.n}")
    worst.sort()
    r = np.array([w[0] for w in worst])
    rl = np.array([w[1] for w in worst])
    print(f"  over {len(r)} channels: ratio to eig median {np.median(r):.2f}, max "
          f"{r.max():.2f} ({worst[-1][2]} -> {worst[-1][3]}); channels within 1.3 x eig: "
          f"{int(np.sum(r <= 1.3))}")
    print(f"  ratio to the least exact work ('least' above) median {np.median(rl):.2f}, "
          f"max {rl.max():.2f}; channels within 1.3 x of it: {int(np.sum(rl <= 1.3))}")

    m = args.rms_n
    K1, B = np.meshgrid(np.linspace(20e3, 100e3, m), np.linspace(20.0, 220.0, m))
    params = {"k1": K1.ravel(), "b": B.ravel()}
    road = hc.ISORoad("B")
    rms_points(build, {k: v[:8] for k, v in params.items()}, road, SPEED, RMS_OUTS)
    t_all, (_, nf) = best_of(lambda: rms_points(build, params, road, SPEED, RMS_OUTS,
                                                progress=False), 3)
    t_nof, _ = best_of(lambda: rms_points(build, params, road, SPEED, RMS_OUTS,
                                          progress=False, fallback=False), 3)
    share = max(t_all - t_nof, 0.0) / t_all if nf else 0.0     # no fallback: no share
    t_eig = floor(grid_matrices(np.linspace(20e3, 100e3, m), np.linspace(20.0, 220.0, m)),
                  3)[1]
    print(f"\nrms_map {m}x{m} ({len(RMS_OUTS)} outputs): {t_all / K1.size * 1e6:.1f} us per "
          f"point = {t_all / K1.size / t_eig:.2f} x eig (same grid); fallback points "
          f"{nf} ({nf / K1.size * 100:.2f} %), {share * 100:.0f} % of the map's time "
          f"(without them {t_nof / K1.size * 1e6:.1f} us per point)")
    print(f"load at end: {tuple(round(x, 2) for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
