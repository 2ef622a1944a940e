"""Benchmark: one pool per optimisation, and what failed Dask connections leave at exit.

Run (from the repository root; needs ``pip install -e ".[dask]"``)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dask_sessions.py
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dask_sessions.py --skip-exit
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dask_sessions.py --failures 3 --timeout 30s

1. ``optimize_layout('conventional', ...)`` (quarter car, fixed k, seed 0) in process,
   on ``'threads'`` and on ``'processes'``; for ``'processes'`` once as it runs (one
   pool for the whole optimisation, :func:`halfcar_isd.distributed.session`) and once
   with the session's pool disabled (a pool per sweep, the behaviour before: each
   generation of the differential evolution started and stopped its own pool). It
   reports the wall time, the number of sweeps and of pools started, and whether the
   result equals the in-process one bit for bit.
2. In fresh interpreters, ``--failures`` failed connections to a closed localhost port
   (Dask's connect timeout ``--timeout``), the errors kept alive as a notebook keeps
   them: once through the toolbox (``rms_points(..., scheduler=address)``) and once with
   ``distributed.Client(address)`` directly (what the toolbox did before). It reports
   how many ``Client`` objects are still alive after ``gc.collect()`` and how long the
   interpreter takes from the end of the script to its exit.

``uptime`` is printed before and after: on a shared machine the load decides the times.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

_EXIT_SCRIPT = r"""
import gc, socket, sys, time
import numpy as np
import distributed
import halfcar_isd as hc
from halfcar_isd.analysis.rmsmap import rms_points

s = socket.socket(); s.bind(("127.0.0.1", 0)); port = s.getsockname()[1]; s.close()
address = f"tcp://127.0.0.1:{port}"
veh = hc.QuarterCarParams()
errors = []
for _ in range(int(sys.argv[2])):
    try:
        if sys.argv[1] == "toolbox":
            rms_points(lambda k, c: hc.QuarterCar(veh, hc.conventional(k, c)),
                       {"k": np.array([6e4]), "c": np.array([2e3])}, hc.ISORoad(Gd0=1e-4),
                       25.0, scheduler=address)
        else:
            distributed.Client(address, set_as_default=False)
    except OSError as err:
        errors.append(err)
gc.collect()
alive = sum(isinstance(o, distributed.Client) for o in gc.get_objects())
print(f"ALIVE {alive} END {time.time()!r}", flush=True)
"""


def _uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return "uptime: not available"


def _optimise(scheduler):
    import halfcar_isd as hc

    return hc.optimize_layout("conventional", hc.QuarterCarParams(ms=250, mu=35, kt=150e3),
                              hc.ISORoad(Gd0=1e-4), 25.0, fixed={"k": 60e3}, seed=0,
                              scheduler=scheduler)


def bench_optimiser():
    from halfcar_isd.distributed import cluster as hdist

    counts = {"sweeps": 0, "pools": 0}
    map_chunks, pool = hdist.map_chunks, hdist._process_pool

    def counted_map(*args, **kwargs):
        counts["sweeps"] += 1
        return map_chunks(*args, **kwargs)

    def counted_pool(dask):
        counts["pools"] += 1
        return pool(dask)

    hdist.map_chunks, hdist._process_pool = counted_map, counted_pool
    shared = hdist._shared
    ref = None
    try:
        for label, scheduler, per_sweep in (("in process", None, False),
                                            ("threads", "threads", False),
                                            ("processes, one pool", "processes", False),
                                            ("processes, pool per sweep", "processes", True)):
            counts.update(sweeps=0, pools=0)
            hdist._shared = (lambda *a: None) if per_sweep else shared
            t0 = time.perf_counter()
            res = _optimise(scheduler)
            dt = time.perf_counter() - t0
            ref = res if ref is None else ref
            same = (res.params == ref.params and res.value == ref.value
                    and res.nfev == ref.nfev)
            print(f"  {label:<27} {dt:8.2f} s  {counts['sweeps']:3d} sweeps  "
                  f"{counts['pools']:3d} pools  value {res.value!r}  identical: {same}")
    finally:
        hdist.map_chunks, hdist._process_pool, hdist._shared = map_chunks, pool, shared


def bench_exit(failures, timeout):
    env = {**os.environ, "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": timeout}
    for how in ("toolbox", "client"):
        out = subprocess.run([sys.executable, "-c", _EXIT_SCRIPT, how, str(failures)],
                             env=env, capture_output=True, text=True, timeout=3600)
        end = time.time()
        line = [ln for ln in out.stdout.splitlines() if ln.startswith("ALIVE")]
        if not line:
            print(f"  {how}: failed (status {out.returncode}): {out.stderr[-500:]}")
            continue
        _, alive, _, t_end = line[0].split()
        print(f"  {how:<8} {failures} failed connections: {alive} Client objects alive "
              f"with the errors kept; exit took {end - float(t_end):.2f} s "
              f"(status {out.returncode})")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--failures", type=int, default=3)
    ap.add_argument("--timeout", default="2s", help="Dask's connect timeout (default 2s)")
    ap.add_argument("--skip-exit", action="store_true")
    args = ap.parse_args(argv)
    print(_uptime())
    print("optimize_layout('conventional', quarter car, fixed k = 60 kN/m, seed 0):")
    bench_optimiser()
    if not args.skip_exit:
        print(f"failed connections (connect timeout {args.timeout}):")
        bench_exit(args.failures, args.timeout)
    print(_uptime())


if __name__ == "__main__":
    main()
