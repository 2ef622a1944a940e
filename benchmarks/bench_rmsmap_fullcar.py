"""Batched exact RMS map of a full car on a constant-coherence two-track road vs
per-point ``stochastic_rms``.

A 21x21 grid (series-inerter struts at all corners, stiffness x inertance) on a
two-track ISO B road with coherence 0.6 at 20 m/s: the time per point of
``rms_map`` (batched sum/difference channels), the number of fallbacks, the largest
relative difference against ``stochastic_rms`` on a sample of points, and the
per-point time of ``stochastic_rms`` on that sample (same road, same outputs).

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/bench_rmsmap_fullcar.py
"""

from __future__ import annotations

import os
import time

import numpy as np

import halfcar_isd as hc
from halfcar_isd import layouts

OUTS = ("body_acc", "pitch_acc", "roll_acc", "defl_fl", "defl_rr", "tire_fl", "tire_rr")


def build(k, b):
    strut = layouts.series_inerter(k, 1500.0, b)
    return hc.FullCar(hc.FullCarParams(), struts=strut,
                      antiroll={"front": hc.Spring(15e3), "rear": hc.Spring(8e3)})


def main():
    print(f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} cores")
    road = hc.TwoTrackRoad(hc.ISORoad("B"), track_width=1.5, coherence=0.6)
    ks, bs = np.geomspace(2e4, 1.2e5, 21), np.geomspace(20.0, 500.0, 21)
    hc.rms_map(build, x=("k", ks[:2]), y=("b", bs[:2]), road=road, speed=20.0,
               outputs=OUTS)                                   # warm-up (imports)
    hc.stochastic_rms(build(ks[0], bs[0]), road, 20.0, outputs=OUTS)
    t = time.perf_counter()
    rm = hc.rms_map(build, x=("k", ks), y=("b", bs), road=road, speed=20.0, outputs=OUTS)
    t_map = time.perf_counter() - t
    n = ks.size * bs.size
    print(f"rms_map 21x21: {t_map:.3f} s = {1e3 * t_map / n:.3f} ms/point, "
          f"n_fallback = {rm.n_fallback}")
    rng = np.random.default_rng(0)
    sample = [(int(i), int(j)) for i, j in zip(rng.integers(0, 21, 20), rng.integers(0, 21, 20),
                                                strict=True)]
    worst, t_pt = 0.0, 0.0
    for i, j in sample:
        car = build(ks[j], bs[i])
        t = time.perf_counter()
        ref = hc.stochastic_rms(car, road, 20.0, outputs=OUTS)
        t_pt += time.perf_counter() - t
        worst = max(worst, max(abs(rm[o].peak[i, j] - ref[o]) / ref[o] for o in OUTS))
    t_pt /= len(sample)
    print(f"stochastic_rms: {1e3 * t_pt:.1f} ms/point ({len(sample)} points); "
          f"ratio {t_pt / (t_map / n):.0f}x; largest relative difference {worst:.1e}")
    print(f"load average {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
