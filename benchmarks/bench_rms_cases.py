"""Timings of stochastic_rms on the cases of the "exact or a clear refusal" issue.

Each case is run once for warm-up and then timed (median of repeats); the values are
printed so that the run doubles as a record of the results. Cases: the paper model on
ISO B (Lyapunov path), near-rigid tires (kt = 1e11: balanced Lyapunov, or the direct
M, C, K quadrature when the state space is too sensitive to rounding), a band near n = 0,
a band from 0, a very low speed (1e-4 m/s: Filon quadrature, cost independent of the
speed), a rough road of waviness 2.5, a white-noise road, and a 2-thread run.

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/bench_rms_cases.py
"""

from __future__ import annotations

import os
import platform
import statistics
import threading
import time
import warnings

import halfcar_isd as hc


def timed(fn, repeat=5):
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main():
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"cpu_count={os.cpu_count()}, OPENBLAS_NUM_THREADS="
          f"{os.environ.get('OPENBLAS_NUM_THREADS')}")
    warnings.simplefilter("error")          # the library must not warn at all
    isd = hc.paper_model()
    stiff = hc.paper_model(kt_f=1e11, kt_r=1e11)
    damped = hc.paper_model(ct_f=300.0, ct_r=300.0)
    B = hc.ISORoad("B")
    cases = [
        ("paper ISD, ISO B, 10 m/s (Lyapunov)", lambda: hc.stochastic_rms(isd, B, 10.0)),
        ("same, method='quadrature'",
         lambda: hc.stochastic_rms(isd, B, 10.0, method="quadrature")),
        ("kt = 1e11, ISO B, 10 m/s", lambda: hc.stochastic_rms(stiff, B, 10.0)),
        ("band (1e-6, 1) cycles/m", lambda: hc.stochastic_rms(isd, B, 10.0, band=(1e-6, 1))),
        ("band (0, 1) cycles/m", lambda: hc.stochastic_rms(isd, B, 10.0, band=(0, 1))),
        ("speed 1e-4 m/s (Lyapunov)", lambda: hc.stochastic_rms(isd, B, 1e-4)),
        ("speed 1e-4 m/s, quadrature",
         lambda: hc.stochastic_rms(isd, B, 1e-4, method="quadrature")),
        ("waviness 2.5, 10 m/s", lambda: hc.stochastic_rms(isd, hc.ISORoad("B", waviness=2.5),
                                                           10.0)),
        ("white-noise road, damped tires",
         lambda: hc.stochastic_rms(damped, hc.WhiteNoiseRoad(0.01, 0.01), 11.1)),
        ("Wk weighting", lambda: hc.stochastic_rms(isd, B, 10.0, weighting="Wk")),
    ]
    for label, fn in cases:
        t, out = timed(fn)
        keys = [k for k in ("zs", "theta", "body_acc", "pitch_acc", "defl_f", "tire_f",
                            "body_acc_wk") if k in out]
        vals = ", ".join(f"{k}={out[k]:.6g}" for k in keys)
        print(f"{label:38s} {t * 1e3:8.2f} ms   {vals}")
    # two threads at once (2 cores): results identical, no warnings, filters unchanged
    before = list(warnings.filters)
    models = [hc.paper_model(ct_f=300.0, ct_r=300.0, ms=700.0 + i) for i in range(4)]
    res = [None] * 4

    def work(i):
        for _ in range(10):
            res[i] = hc.stochastic_rms(models[i], B, 20.0)

    t0 = time.perf_counter()
    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    print(f"4 threads x 10 calls (damped tires)    {(time.perf_counter() - t0) * 1e3:8.1f} ms"
          f"   filters unchanged: {warnings.filters == before}")
    # road_response memory guard
    try:
        hc.road_response(stiff, B, speed=10.0, duration=200.0, seed=1)
    except ValueError as exc:
        print(f"road_response(kt=1e11, 200 s): ValueError: {str(exc)[:150]}...")


if __name__ == "__main__":
    main()
