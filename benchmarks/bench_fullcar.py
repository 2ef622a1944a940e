"""Timings and values of the full car: assembly, modes, FRF-peak map, exact two-track RMS.

Prints the modes at the default parameters and the exact RMS on the isotropic two-track
ISO B road at 20 m/s with ISD and conventional struts (the figures of docs/full_car.rst),
then the median time of each operation.

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/bench_fullcar.py
"""

from __future__ import annotations

import os
import statistics
import time

import numpy as np

import halfcar_isd as hc


def timed(fn, repeat=3):
    fn()
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main():
    print(f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} cores")
    p = hc.FullCarParams()
    road = hc.TwoTrackRoad(hc.ISORoad("B"), track_width=1.5, coherence="isotropic")
    keys = ("body_acc", "pitch_acc", "roll_acc", "phi", "defl_fl", "tire_fl", "point_acc_fl")
    res = {}
    for name, strut in (("conventional", hc.conventional()), ("paper_isd", hc.paper_isd())):
        car = hc.FullCar(p, struts=strut)
        print(f"\n{name}: {strut}\n{hc.modes(car)}")
        res[name] = hc.stochastic_rms(car, road, speed=20.0)
        t_sys = timed(lambda car=car: hc.FullCar(p, struts=car.corner_struts).system())
        t_rms = timed(lambda car=car: hc.stochastic_rms(car, road, speed=20.0))
        print(f"system() {1e3 * t_sys:.0f} ms, stochastic_rms (isotropic) {t_rms:.2f} s")
    print("\nexact RMS, isotropic two-track ISO B, 20 m/s:  conventional  paper_isd  ratio")
    for k in keys:
        a, b = res["conventional"][k], res["paper_isd"][k]
        print(f"  {k:14s} {a:12.5g} {b:10.5g} {b / a:6.3f}")

    def build(k1, b):
        return hc.FullCar(p, struts=hc.paper_isd(k1=k1, b=b))

    t_map = timed(lambda: hc.response_map(build, ("k1", np.linspace(2e4, 1e5, 21)),
                                          ("b", np.linspace(20.0, 220.0, 21)),
                                          input="M_roll", output="phi", progress=False),
                  repeat=1)
    print(f"\nresponse_map 21x21 on the full car (22 states): {t_map:.2f} s")


if __name__ == "__main__":
    main()
