"""Benchmark: batched exact RMS (rms_points / rms_map) vs stochastic_rms vs a simulation.

Side by side in one run, on the paper's ISD half car (ISO 8608 class B, 40 km/h):

1. ``rms_points`` over a grid of ``k1 x b`` (41 x 41 = 1681 points; batched modal
   Lyapunov with the wheelbase cross-covariance, outputs body_acc, pitch_acc, defl_f/r,
   tire_f/r), per grid point, fallbacks to ``stochastic_rms`` included; also for a
   coupled car (js = 1300 kg m^2, lf = 1.1 m, lr = 1.4 m);
2. one ``stochastic_rms(model)`` call (median of 20) on a grid point;
3. ``road_response`` long enough for a 1 % standard error of the body-acceleration RMS
   (duration from a 200 s pilot run by batch means, then the full run timed).

Then the optimiser timings: one 2-parameter quarter-car optimisation (series inerter,
Smith & Wang car), the 12-stiffness x 4-layout study, and the network search up to 4
elements (``--search5``: up to 5).

Run:  OPENBLAS_NUM_THREADS=1 python benchmarks/bench_rmsmap.py [--search5] [--no-sim]
"""

import os
import platform
import sys
import time

import numpy as np

import halfcar_isd as hc
from halfcar_isd.analysis.response import road_response
from halfcar_isd.analysis.rmsmap import rms_points

V = 40 / 3.6
BATCH = 10.0
OUTS = ("body_acc", "pitch_acc", "defl_f", "defl_r", "tire_f", "tire_r")


def rel_se_rms(resp, key="body_acc", skip=2.0):
    t = resp.time
    y = resp.outputs[resp.output_labels.index(key)][t >= skip]
    dt = t[1] - t[0]
    nb = int(len(y) * dt // BATCH)
    ms = np.array([np.mean(b**2) for b in np.array_split(y[: int(nb * BATCH / dt)], nb)])
    return np.std(ms, ddof=1) / np.sqrt(nb) / (2 * np.mean(ms)), float(np.sqrt(np.mean(y**2)))


def paper_car(k1, b):
    return hc.paper_model(k1=k1, b=b)


def coupled_car(k1, b):
    p = hc.HalfCarParams(js=1300.0, lf=1.1, lr=1.4)
    s = hc.layouts.paper_isd(k1, 10e3, 1100.0, b)
    return hc.HalfCar(p, s, s)


def grid_timing(build, label, road):
    K1, B = np.meshgrid(np.linspace(20e3, 100e3, 41), np.linspace(20, 220, 41))
    params = {"k1": K1.ravel(), "b": B.ravel()}
    rms_points(build, {k: v[:8] for k, v in params.items()}, road, V, OUTS)   # warm-up
    t0 = time.perf_counter()
    vals, nf = rms_points(build, params, road, V, OUTS, progress=False)
    t = (time.perf_counter() - t0) / K1.size
    print(f"rms_points {label:<28}: {t * 1e6:8.1f} us per point ({K1.size} points, "
          f"{nf} fell back to stochastic_rms)")
    return t, vals


def main():
    args = set(sys.argv[1:])
    print(f"machine: {platform.platform()}, cpu_count={os.cpu_count()}, python "
          f"{platform.python_version()}, OPENBLAS_NUM_THREADS="
          f"{os.environ.get('OPENBLAS_NUM_THREADS')}, load {os.getloadavg()}")
    road = hc.ISORoad("B")
    t_grid, _ = grid_timing(paper_car, "paper car (js = ms lf lr)", road)
    t_grid2, _ = grid_timing(coupled_car, "coupled car (js = 1300)", road)
    model = paper_car(60e3, 120.0)
    hc.stochastic_rms(model, road, V)
    ts = []
    for _ in range(20):
        t0 = time.perf_counter()
        exact = hc.stochastic_rms(model, road, V)
        ts.append(time.perf_counter() - t0)
    t_one = float(np.median(ts))
    print(f"stochastic_rms(model), one call          : {t_one * 1e6:8.1f} us (median of 20)")
    print(f"ratio one call / batched point           : paper car {t_one / t_grid:.0f}x, "
          f"coupled car {t_one / t_grid2:.0f}x (goal >= 30x)")
    if "--no-sim" not in args:
        sys_ = model.system()
        L = model.params.lf + model.params.lr
        pilot = road_response(sys_, road, V, 200.0, seed=100, wheelbase=L)
        se_pilot, _ = rel_se_rms(pilot)
        duration = float(np.ceil((200.0 - 2.0) * (se_pilot / 0.01) ** 2 + 2.0))
        t0 = time.perf_counter()
        resp = road_response(sys_, road, V, duration, seed=101, wheelbase=L)
        t_sim = time.perf_counter() - t0
        se, sim_rms = rel_se_rms(resp)
        print(f"road_response {duration:6.0f} s simulated        : {t_sim * 1e3:8.0f} ms "
              f"(sampling error {100 * se:.2f} %, deviation "
              f"{100 * (sim_rms / exact['body_acc'] - 1):+.2f} % from exact)")
        print(f"ratio simulation / batched point         : paper car {t_sim / t_grid:.0f}x, "
              f"coupled car {t_sim / t_grid2:.0f}x (goal >= 8000x)")
    veh = hc.QuarterCarParams(ms=250, mu=35, kt=150e3)
    sw = hc.ISORoad(Gd0=1e-4)
    t0 = time.perf_counter()
    res = hc.optimize_layout("series_inerter", veh, sw, 25.0, fixed={"k": 60e3},
                             bounds={"c": (10, 1e5), "b": (0.1, 1000)},
                             constraints={"defl": 0.05}, seed=0)
    print(f"optimize_layout series_inerter (2 params): {time.perf_counter() - t0:8.2f} s "
          f"({res.nfev} evaluations)")
    t0 = time.perf_counter()
    res = hc.optimize_layout("paper_isd", veh, sw, 25.0, fixed={"k1": 60e3}, seed=0)
    print(f"optimize_layout paper_isd (3 params)     : {time.perf_counter() - t0:8.2f} s "
          f"({res.nfev} evaluations)")
    t0 = time.perf_counter()
    hc.layout_study(["conventional", "parallel_inerter", "series_inerter", "paper_isd"],
                    np.linspace(10e3, 120e3, 12), veh, sw, 25.0, progress=False)
    print(f"layout_study 12 stiffnesses x 4 layouts  : {time.perf_counter() - t0:8.2f} s")
    n = 5 if "--search5" in args else 4
    best = hc.search_layouts(n, vehicle=veh, road=sw, speed=25.0, static_stiffness=60e3,
                             progress=False)
    opt = sum(c["optimised"] for c in best.counts.values())
    print(f"search_layouts max_elements={n}           : {best.time:8.2f} s ({opt} networks "
          "optimised)")
    print(best.counts_table())
    print(best.table(5))


if __name__ == "__main__":
    main()
