"""Benchmark: exact stochastic RMS vs a simulation with 1 % sampling error on body_acc.

Runs both side by side on the paper's ISD half car (ISO 8608 class B road, 40 km/h):

1. ``stochastic_rms`` (Lyapunov + delay cross-covariance; all outputs), on the
   state-space system built once (both paths need it; building it by
   ``ct.interconnect`` is timed separately);
2. ``road_response`` long enough that the RMS of body acceleration has a 1 % standard
   error. The needed duration is estimated from a pilot run by batch means
   (``se(RMS)/RMS = se(mean square) / (2 mean square)``), then the full run is timed
   and its achieved sampling error reported.

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/bench_stochastic.py
"""

import os
import platform
import time

import numpy as np

import halfcar_isd as hc
from halfcar_isd.analysis.response import road_response
from halfcar_isd.analysis.stochastic import stochastic_rms
from halfcar_isd.roads import ISORoad

V = 40 / 3.6
BATCH = 10.0  # s, batch length for batch means (>> correlation time of body_acc)


def rel_se_rms(resp, key="body_acc", skip=2.0):
    t = resp.time
    y = resp.outputs[resp.output_labels.index(key)][t >= skip]
    dt = t[1] - t[0]
    nb = int(len(y) * dt // BATCH)
    ms = np.array([np.mean(b**2) for b in np.array_split(y[: int(nb * BATCH / dt)], nb)])
    return np.std(ms, ddof=1) / np.sqrt(nb) / (2 * np.mean(ms)), float(np.sqrt(np.mean(y**2)))


def main():
    model = hc.paper_model("isd")
    road = ISORoad("B")
    t0 = time.perf_counter()
    sys = model.system()
    t_build = time.perf_counter() - t0
    L = model.params.lf + model.params.lr
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"cpu_count={os.cpu_count()}, python {platform.python_version()}, "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    stochastic_rms(sys, road, V, wheelbase=L)  # warm-up (imports, first-call overhead)
    n = 50
    t0 = time.perf_counter()
    for _ in range(n):
        exact = stochastic_rms(sys, road, V, wheelbase=L)
    t_exact = (time.perf_counter() - t0) / n
    t0 = time.perf_counter()
    for _ in range(5):
        stochastic_rms(model, road, V)
    t_exact_model = (time.perf_counter() - t0) / 5

    pilot = road_response(sys, road, V, 200.0, seed=100, wheelbase=L)
    se_pilot, _ = rel_se_rms(pilot)
    duration = float(np.ceil((200.0 - 2.0) * (se_pilot / 0.01) ** 2 + 2.0))
    t0 = time.perf_counter()
    resp = road_response(sys, road, V, duration, seed=101, wheelbase=L)
    t_sim = time.perf_counter() - t0
    se, sim_rms = rel_se_rms(resp)

    print(f"stochastic_rms (all outputs)      : {t_exact * 1e3:8.2f} ms  "
          f"body_acc = {exact['body_acc']:.5f} m/s^2")
    print(f"road_response, {duration:7.0f} s simulated: {t_sim * 1e3:8.0f} ms  "
          f"body_acc = {sim_rms:.5f} m/s^2 (sampling error {100 * se:.2f} %, "
          f"deviation {100 * (sim_rms / exact['body_acc'] - 1):+.2f} %)")
    print(f"speed-up: {t_sim / t_exact:.0f}x (goal >= 100x)")
    print(f"(model.system() by ct.interconnect: {t_build * 1e3:.1f} ms; stochastic_rms(model) "
          f"including it: {t_exact_model * 1e3:.1f} ms, "
          f"{(t_sim + t_build) / t_exact_model:.0f}x vs road_response(model))")


if __name__ == "__main__":
    main()
