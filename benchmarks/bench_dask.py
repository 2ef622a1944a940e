"""Benchmark: a large response map in-process vs on a local Dask cluster; overhead per task.

Run (from the repository root; needs ``pip install -e ".[dask]"``)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dask.py                  # 201 x 201 map
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dask.py --n 601 --workers 2
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dask.py --address tcp://host:8786
    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_dask.py --tuned         # see the docs

What it reports, each on the same ``n x n`` grid of the paper's map 1 (``k1 x b`` at
``c = 1100 N s/m``, peak of ``|zs/F_s|`` over 0..50 rad/s):

- the in-process time (``scheduler=None``, the default engine);
- the cluster start-up time (``LocalCluster`` with ``--workers`` processes, one thread
  each), then the time of the same map on it, after a small warm-up map (imports on
  the workers), and whether the result is identical bit for bit;
- the compute time the workers report (task stream): if it exceeds the in-process
  time, the workers were slowed by competition for the cores, not by Dask;
- the CPU time of the map in-process and in all worker processes together (the
  workers' own bookkeeping included), which the load does not change much;
- the client's traced memory peak (``tracemalloc``) during a cluster map, next to
  the size of the result arrays;
- the overhead per task: ``--tasks`` empty tasks through the same dispatch (submit,
  schedule, run, return), against the compute time of one block of the map.

``uptime`` is printed before and after: on a shared machine the load decides the
figures (the workers compete with everything else for the cores).
"""

from __future__ import annotations

import argparse
import logging
import os
import platform
import subprocess
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

from halfcar_isd.analysis.peaks import CHUNK
from halfcar_isd.analysis.sweep import response_map
from halfcar_isd.distributed.dispatch import map_chunks
from halfcar_isd.vehicles.cars import paper_model


def noop(chunk):
    """An empty task (returns its chunk)."""
    return chunk


def uptime():
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    except OSError:
        return f"load average {os.getloadavg()}"


def worker_cpu():
    """CPU seconds (user + system) used so far by this worker process."""
    import psutil

    t = psutil.Process().cpu_times()
    return t.user + t.system


def timed(fn):
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=201, help="grid points per axis (default 201)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--chunk", type=int, default=CHUNK, help=f"points per task ({CHUNK})")
    ap.add_argument("--tasks", type=int, default=400, help="empty tasks for the overhead")
    ap.add_argument("--address", help="use this running scheduler instead of a LocalCluster")
    ap.add_argument("--tuned", action="store_true",
                    help="workers without Dask's statistical profiler and without "
                         "MALLOC_TRIM_THRESHOLD_ (see docs/distributed.rst)")
    ap.add_argument("--repeat", type=int, default=2,
                    help="best of this many runs each, in-process and cluster interleaved")
    args = ap.parse_args(argv)

    import dask
    from distributed import Client, LocalCluster, get_task_stream

    if args.tuned:                    # before the cluster: the nanny reads it at spawn
        dask.config.set({"distributed.worker.profile.enabled": False,
                         "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None})

    n = args.n
    kw = dict(x=("k1", np.linspace(20e3, 100e3, n)), y=("b", np.linspace(20.0, 220.0, n)),
              fixed={"c": 1100.0}, chunk=args.chunk, progress=False)
    rows = max(1, args.chunk // n)
    blocks = -(-n // rows)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {sys.version.split()[0]}")
    print(f"before: {uptime()}")
    print(f"map {n} x {n} = {n * n} points, {blocks} tasks of {rows} rows ({rows * n} points)")

    if args.address:
        t_up, client, cluster = 0.0, Client(args.address), None
    else:
        t_up, cluster = timed(lambda: LocalCluster(
            n_workers=args.workers, threads_per_worker=1, processes=True,
            dashboard_address=":0", silence_logs=logging.ERROR))
        client = Client(cluster)
    try:
        nthreads = sum(client.nthreads().values())
        trim = set(client.run(lambda: os.environ.get("MALLOC_TRIM_THRESHOLD_")).values())
        print(f"workers: profiler {'off' if args.tuned else 'on'}, MALLOC_TRIM_THRESHOLD_ "
              f"{', '.join(map(str, trim))}")
        if cluster is not None:
            print(f"cluster start-up:     {t_up:8.2f} s   ({args.workers} processes x 1 thread)")
        warm = dict(kw, x=("k1", kw["x"][1][:8]), y=("b", kw["y"][1][:8]))
        t_warm, _ = timed(lambda: response_map(paper_model, scheduler=client, **warm))
        print(f"warm-up (8 x 8 map):  {t_warm:8.2f} s")
        t_local = t_dask = busy = cpu_local = cpu_dask = np.inf
        for _ in range(args.repeat):
            c0 = time.process_time()
            t, ref = timed(lambda: response_map(paper_model, **kw))
            t_local, cpu_local = min(t_local, t), min(cpu_local, time.process_time() - c0)
            w0 = sum(client.run(worker_cpu).values())
            with get_task_stream(client) as stream:
                t, m = timed(lambda: response_map(paper_model, scheduler=client, **kw))
            cpu_dask = min(cpu_dask, sum(client.run(worker_cpu).values()) - w0)
            if t < t_dask:
                t_dask = t
                busy = sum(s["stop"] - s["start"] for task in stream.data
                           for s in task["startstops"] if s["action"] == "compute")
        same = np.array_equal(m.peak, ref.peak) and np.array_equal(m.omega_peak, ref.omega_peak)
        print(f"in-process:           {t_local:8.2f} s   ({1e6 * t_local / n**2:.1f} us/point, "
              f"{1e3 * t_local / blocks:.1f} ms/task; best of {args.repeat})")
        print(f"cluster ({nthreads} threads):   {t_dask:8.2f} s   speed-up "
              f"{t_local / t_dask:.2f}x, identical bit for bit: {same} (best of {args.repeat})")
        print(f"  compute on workers: {busy:8.2f} s   (sum over tasks; {busy / t_local:.2f}x the "
              f"in-process time: above 1 = workers slowed by competing load)")
        print(f"  dispatch + idle:    {t_dask - busy / nthreads:8.2f} s   (elapsed - compute / "
              f"threads)")
        print(f"CPU time: in-process {cpu_local:.2f} s, all workers {cpu_dask:.2f} s "
              f"({cpu_dask / cpu_local:.2f}x; independent of the load)")

        import tracemalloc

        tracemalloc.start()
        response_map(paper_model, scheduler=client, **kw)
        peak_mem = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        print(f"client memory:        {peak_mem / 1e6:8.2f} MB traced peak during the cluster map "
              f"(result arrays {2 * 8 * n * n / 1e6:.2f} MB, one task's result "
              f"{2 * 8 * rows * n / 1e6:.3f} MB)")

        t_noop, _ = timed(lambda: map_chunks(noop, range(args.tasks), client, progress=False))
        per = t_noop / args.tasks
        print(f"overhead per task:    {1e3 * per:8.2f} ms  ({args.tasks} empty tasks, "
              f"{100 * per / (t_local / blocks):.1f} % of one map task)")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    print(f"after:  {uptime()}")


if __name__ == "__main__":
    main()
