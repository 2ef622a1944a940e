"""Sweeps on Dask: a real 2-worker LocalCluster (processes) and Dask's local schedulers.

Every result (response map, RMS map, layout study, network search, optimiser) is compared
bit for bit with the in-process run; a worker is killed in the middle of a map; user
errors must name the parameters of the failing chunk.
"""

import logging
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

import halfcar_isd as hc
from halfcar_isd.analysis.sweep import response_map
from halfcar_isd.distributed.dispatch import map_chunks
from halfcar_isd.vehicles.cars import paper_model

distributed = pytest.importorskip("distributed")

from halfcar_isd.distributed import cluster as hdist  # noqa: E402  (after the importorskip)

KS = np.linspace(20e3, 100e3, 9)
BS = np.linspace(20.0, 220.0, 13)
MAP = dict(x=("k1", KS), y=("b", BS), fixed={"c": 1100.0}, chunk=18)   # 2 rows per task


@pytest.fixture(scope="module")
def client():
    """The issue's ``Client(n_workers=2, threads_per_worker=1)``: a LocalCluster of processes."""
    with distributed.Client(n_workers=2, threads_per_worker=1, processes=True,
                            dashboard_address=":0", silence_logs=logging.ERROR) as c:
        assert len(c.nthreads()) == 2
        yield c


@pytest.fixture(scope="module")
def reference():
    return response_map(paper_model, **MAP)


def same(a, b):
    np.testing.assert_array_equal(a.peak, b.peak)
    np.testing.assert_array_equal(a.omega_peak, b.omega_peak)
    assert (a.x_name, a.y_name, a.fixed) == (b.x_name, b.y_name, b.fixed)


def messages(record):
    return [(w.category, str(w.message)) for w in record]


# ---- builds used on the workers (module level: picklable) -------------------------------
def dying_build(k1, b, c, flag):
    """Kills its worker process once (the first broadcast call on a worker for row 6)."""
    in_worker = True
    try:
        distributed.get_worker()
    except ValueError:
        in_worker = False
    if in_worker and np.any(np.asarray(b) == BS[6]) and not os.path.exists(flag):
        with open(flag, "w") as fh:
            fh.write(str(os.getpid()))
        os._exit(1)
    return paper_model(k1=k1, b=b, c=c)


def failing_build(k1, b, c):
    """Scalar-only build (float() fails on arrays) that raises for b = BS[8] only."""
    b = float(b)
    if b == BS[8]:
        raise ValueError(f"no model for b = {b:g} kg")
    return paper_model(k1=float(k1), b=b, c=c)


def broken_build(k1, b, c):
    """Raises an error the broadcast fallback does not catch, for the block with BS[6]."""
    if np.ndim(b) and np.any(np.asarray(b) == BS[6]):
        raise RuntimeError("solver diverged")
    return paper_model(k1=k1, b=b, c=c)


def warning_build(k1, b, c):
    if np.ndim(b):
        warnings.warn(f"broadcast build for b = {np.ravel(b)[0]:g}", UserWarning, stacklevel=2)
    return paper_model(k1=k1, b=b, c=c)


# ---- identity ---------------------------------------------------------------------------
def test_cluster_map_is_identical_to_in_process(client, reference):
    m = response_map(paper_model, scheduler=client, progress=False, **MAP)
    same(m, reference)
    assert not m.peak.flags.writeable


def test_address_string_and_cluster_object(client, reference):
    address = client.scheduler.address
    try:
        same(response_map(paper_model, scheduler=address, progress=False, **MAP), reference)
        connected = hdist._CLIENTS[address]
        assert connected is not client and connected.status == "running"
        same(response_map(paper_model, scheduler=address, progress=False, **MAP), reference)
        assert hdist._CLIENTS[address] is connected            # one connection, reused
    finally:
        hdist._close_clients()
    assert not hdist._CLIENTS
    same(response_map(paper_model, scheduler=client.cluster, progress=False, **MAP), reference)


def test_cli_map_on_a_scheduler_address(client, tmp_path):
    """``halfcar-isd map --scheduler ADDRESS`` in a fresh process (no default client there)."""
    args = [sys.executable, "-m", "halfcar_isd", "map", "--x", "k1=2e4:1e5:9",
            "--y", "b=20:220:5", "--quiet"]
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1"}
    subprocess.run([*args, "--csv", str(tmp_path / "here.csv")], check=True, timeout=120,
                   env=env, capture_output=True)
    subprocess.run([*args, "--csv", str(tmp_path / "there.csv"), "--scheduler",
                    client.scheduler.address], check=True, timeout=120, env=env,
                   capture_output=True)
    assert (tmp_path / "there.csv").read_text() == (tmp_path / "here.csv").read_text()


@pytest.mark.parametrize("name", ["threads", "processes", "synchronous"])
def test_local_dask_schedulers_are_identical(name, reference):
    same(response_map(paper_model, scheduler=name, **MAP), reference)


def test_undamped_warnings_are_the_same_on_the_cluster(client):
    kw = dict(x=("c", [0.0, 500.0, 1000.0]), y=("b", [20.0, 60.0, 100.0, 140.0]),
              fixed={"k1": 22e3}, chunk=3)
    with warnings.catch_warnings(record=True) as here:
        warnings.simplefilter("always")
        ref = response_map(paper_model, **kw)
    with warnings.catch_warnings(record=True) as there:
        warnings.simplefilter("always")
        m = response_map(paper_model, scheduler=client, progress=False, **kw)
    same(m, ref)
    assert np.all(np.isinf(m.peak[:, 0]))
    assert messages(there) == messages(here)
    assert any("undamped mode" in msg for _, msg in messages(there))


def test_worker_warnings_are_reissued_on_the_client(client):
    with pytest.warns(UserWarning) as record:
        response_map(warning_build, scheduler=client, progress=False, **MAP)
    got = {str(w.message) for w in record}
    assert got == {f"broadcast build for b = {b:g}" for b in BS[::2]}     # first of 2 rows


def test_progress_line_names_the_scheduler(client, capsys):
    response_map(paper_model, scheduler=client, progress=True, **MAP)
    err = capsys.readouterr().err
    assert f"response_map: 7 chunks on Dask scheduler {client.scheduler.address}" in err
    assert "100.0%" in err


QCAR = hc.QuarterCarParams(ms=250, mu=35, kt=150e3)
ROAD = hc.ISORoad(Gd0=1e-4)


def qcar_series_inerter(c, b):
    return hc.QuarterCar(QCAR, hc.layouts.series_inerter(60e3, c, b))


def without_times(obj):
    """Results of optimisations minus their wall-clock ``time`` entries."""
    if isinstance(obj, dict):
        return {k: without_times(v) for k, v in obj.items() if k != "time"}
    if isinstance(obj, (list, tuple)):
        return [without_times(v) for v in obj]
    return obj


def assert_same_tree(a, b):
    if isinstance(a, dict):
        assert a.keys() == b.keys()
        for k in a:
            assert_same_tree(a[k], b[k])
    elif isinstance(a, list):
        assert len(a) == len(b)
        for x, y in zip(a, b, strict=True):
            assert_same_tree(x, y)
    elif isinstance(a, (float, np.ndarray, np.floating)):
        np.testing.assert_array_equal(a, b)
    else:
        assert a == b


def test_issue_api_block_on_the_cluster(client):
    """The four calls of the issue's API block, each identical to its in-process run."""
    kw = dict(x=("k1", KS[::2]), y=("b", BS[::3]), fixed={"c": 1100.0})
    same(hc.response_map(hc.paper_model, scheduler=client, progress=False, **kw),
         hc.response_map(hc.paper_model, progress=False, **kw))

    rkw = dict(x=("c", np.geomspace(3e2, 3e3, 5)), y=("b", np.geomspace(10, 300, 4)),
               road=ROAD, speed=25.0, outputs=("body_acc", "defl"), chunk=6)
    rm, rm0 = hc.rms_map(qcar_series_inerter, scheduler=client, **rkw), \
        hc.rms_map(qcar_series_inerter, **rkw)
    assert list(rm) == list(rm0) == ["body_acc", "defl"] and rm.n_fallback == rm0.n_fallback
    for name in rm0:
        np.testing.assert_array_equal(rm[name].peak, rm0[name].peak)
        assert np.all(np.isfinite(rm0[name].peak))

    skw = dict(layouts=["conventional", "parallel_inerter"], static_stiffness=[40e3, 80e3],
               vehicle=QCAR, road=ROAD, speed=25.0, progress=False)
    st, st0 = hc.layout_study(scheduler=client, **skw), hc.layout_study(**skw)
    np.testing.assert_array_equal(st.values, st0.values)
    np.testing.assert_array_equal(st.improvement, st0.improvement)
    assert_same_tree(without_times(st.results), without_times(st0.results))

    nkw = dict(max_elements=2, vehicle=QCAR, road=ROAD, speed=25.0, progress=False)
    best, best0 = hc.search_layouts(scheduler=client, **nkw), hc.search_layouts(**nkw)
    assert [r["expression"] for r in best.ranking] == [r["expression"] for r in best0.ranking]
    assert_same_tree(without_times(best.ranking), without_times(best0.ranking))


def test_rms_map_refused_points_warn_the_same_on_the_cluster(client):
    """NaN points (refused by every method) give the in-process warning, first point first.

    The refused points are the undamped struts (c = 0: a pole on the imaginary axis, no
    stationary RMS), a refusal that is a fact of the model, not of the numerics."""
    c = np.concatenate([[0.0], np.geomspace(1e2, 1e4, 6)])
    kw = dict(x=("c", c), y=("b", np.geomspace(1, 1e3, 6)),
              road=ROAD, speed=25.0, outputs=("body_acc", "defl"), chunk=4)
    with warnings.catch_warnings(record=True) as here:
        warnings.simplefilter("always")
        ref = hc.rms_map(qcar_series_inerter, progress=False, **kw)
    with warnings.catch_warnings(record=True) as there:
        warnings.simplefilter("always")
        rm = hc.rms_map(qcar_series_inerter, scheduler=client, progress=False, **kw)
    assert np.isnan(ref["body_acc"].peak).sum() >= 2          # the case needs several
    assert np.array_equal(np.isnan(ref["body_acc"].peak), np.broadcast_to(c == 0, (6, 7)))
    for name in ref:
        np.testing.assert_array_equal(rm[name].peak, ref[name].peak)
    assert messages(there) == messages(here) and len(here) == 1


def test_optimiser_populations_on_the_cluster(client):
    kw = dict(layout="conventional", vehicle=QCAR, road=ROAD, speed=25.0, fixed={"k": 60e3},
              seed=0)
    res, res0 = hc.optimize_layout(scheduler=client, **kw), hc.optimize_layout(**kw)
    assert res.params == res0.params and res.value == res0.value and res.nfev == res0.nfev


# ---- the dispatch mechanism -------------------------------------------------------------
def test_map_chunks_order_and_bounded_window(client):
    pulled, seen = [0], []

    def source():
        for i in range(12):
            pulled[0] += 1
            yield -i

    def on_result(i, r):
        seen.append((i, r, pulled[0]))

    map_chunks(abs, source(), client, on_result=on_result, total=12, progress=False)
    assert sorted((i, r) for i, r, _ in seen) == [(i, i) for i in range(12)]
    # never more than the window (2 x 2 threads) submitted beyond what was delivered
    assert all(p - k <= 4 for k, (_, _, p) in enumerate(seen))
    assert map_chunks(abs, [-3, 1, -2], client, progress=False) == [3, 1, 2]
    assert map_chunks(abs, [-3, 1, -2], "threads") == [3, 1, 2]


def test_window_follows_a_cluster_that_grows(client):
    """Workers added during a sweep (a cluster scaling up) get chunks too."""
    import time

    pulled, gaps = [0], []

    def source():
        for _ in range(24):
            pulled[0] += 1
            yield 0.25                                    # seconds of time.sleep

    def on_result(i, r):
        if not gaps:
            client.cluster.scale(3)
            client.wait_for_workers(3, timeout=60)
            time.sleep(1.0)                               # the window is re-read each second
        gaps.append(pulled[0] - len(gaps) - 1)            # in flight after this delivery

    try:
        map_chunks(time.sleep, source(), client, on_result=on_result, progress=False)
    finally:
        client.cluster.scale(2)
    assert gaps[0] == 3 and max(gaps) == 5       # window 2 x 2 threads, then 2 x 3 (minus 1)
    client.wait_for_workers(2, timeout=60)
    deadline = time.monotonic() + 30
    while len(client.nthreads()) > 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    assert len(client.nthreads()) == 2


def megabytes(i):
    """A task whose result is 8 MB."""
    return np.full(1_000_000, float(i))


def test_client_memory_is_bounded_by_the_window(client):
    """20 results of 8 MB each are streamed: the client never holds them all."""
    import tracemalloc

    sums = {}
    tracemalloc.start()
    try:
        map_chunks(megabytes, range(20), client, progress=False,
                   on_result=lambda i, r: sums.__setitem__(i, float(r[0])))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert sums == {i: float(i) for i in range(20)}
    assert peak < 60e6, f"client peak {peak / 1e6:.0f} MB for 160 MB of results"


def test_scheduler_values_are_checked():
    with pytest.raises(ValueError, match="scheduler 'thread' is not 'threads'"):
        response_map(paper_model, scheduler="thread", **MAP)
    with pytest.raises(TypeError, match="scheduler must be None"):
        response_map(paper_model, scheduler=2, **MAP)
    assert hdist.resolve_scheduler("scheduler.example.org:8786")[0] == "address"


def test_missing_dask_is_a_clear_import_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "dask", None)        # import dask -> ImportError
    with pytest.raises(ImportError, match=r'pip install "halfcar_isd\[dask\]"'):
        response_map(paper_model, scheduler="threads", **MAP)


def test_in_process_run_never_imports_dask():
    code = ("import sys, numpy as np, halfcar_isd as hc\n"
            "from halfcar_isd.analysis.sweep import response_map\n"
            "response_map(hc.paper_model, x=('k1', [2e4, 4e4]), y=('b', [20.0, 50.0]))\n"
            "assert not [m for m in sys.modules if m.split('.')[0] in "
            "('dask', 'distributed')], 'dask imported'\n")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120,
                   env={**os.environ, "OPENBLAS_NUM_THREADS": "1"})


# ---- faults -----------------------------------------------------------------------------
@pytest.mark.parametrize("where", ["here", "cluster"])
def test_user_error_names_the_failing_point(client, where):
    scheduler = client if where == "cluster" else None
    with pytest.raises(ValueError, match=r"no model for b = 153\.333 kg") as info:
        response_map(failing_build, scheduler=scheduler, progress=False, **MAP)
    notes = "\n".join(getattr(info.value, "__notes__", []))
    assert "build raised at k1=20000, b=153.333, c=1100.0" in notes
    assert "raised while computing chunk 5 of 7 (b=153.333 .. 170 (2 rows), k1=20000 " \
           ".. 100000 (9 values), c=1100.0)" in notes
    assert ("on the Dask cluster tcp://" in notes) == (where == "cluster")


def test_user_error_in_a_broadcast_call_names_the_chunk(client):
    with pytest.raises(RuntimeError, match="solver diverged") as info:
        response_map(broken_build, scheduler=client, progress=False, **MAP)
    notes = "\n".join(info.value.__notes__)
    assert "response_map: raised while computing chunk 4 of 7 (b=120 .. 136.667 (2 rows)" in notes


def test_error_on_a_local_dask_scheduler_names_the_chunk():
    with pytest.raises(ValueError, match="no model") as info:
        response_map(failing_build, scheduler="threads", **MAP)
    assert "chunk 5 of 7 (b=153.333" in "\n".join(info.value.__notes__)


def test_a_worker_killed_mid_map_is_recomputed(client, reference, tmp_path):
    flag = tmp_path / "killed"
    m = response_map(dying_build, scheduler=client, progress=False,
                     **{**MAP, "fixed": {"c": 1100.0, "flag": str(flag)}})
    assert flag.exists()                                  # a worker really died
    np.testing.assert_array_equal(m.peak, reference.peak)
    np.testing.assert_array_equal(m.omega_peak, reference.omega_peak)
    client.wait_for_workers(2, timeout=60)                # the nanny restarted it


# ---- issue 16: one pool per optimisation, failed connections leave nothing --------------
def test_an_optimisation_on_processes_starts_one_pool(monkeypatch):
    """Each generation of the differential evolution was its own sweep with its own
    process pool (56.7 s against 0.2 s in process). One pool serves the whole
    optimisation now; the result is the in-process one bit for bit."""
    started = []
    original = hdist._process_pool

    def counted(dask):
        started.append(1)
        return original(dask)

    monkeypatch.setattr(hdist, "_process_pool", counted)
    calls = []
    original_map = hdist.map_chunks
    monkeypatch.setattr(hdist, "map_chunks",
                        lambda *a, **k: calls.append(1) or original_map(*a, **k))
    kw = dict(layout="conventional", vehicle=QCAR, road=ROAD, speed=25.0, fixed={"k": 60e3},
              seed=0)
    res, res0 = hc.optimize_layout(scheduler="processes", **kw), hc.optimize_layout(**kw)
    assert len(calls) > 10 and len(started) == 1           # many sweeps, one pool
    assert res.params == res0.params and res.value == res0.value and res.nfev == res0.nfev
    assert hdist._SESSION.get() is None                    # the session ended with it


def test_an_optimisation_on_a_cluster_object_connects_once(client, monkeypatch):
    connects = []
    original = hdist._connect
    monkeypatch.setattr(hdist, "_connect",
                        lambda *a: connects.append(a[1]) or original(*a))
    kw = dict(layout="conventional", vehicle=QCAR, road=ROAD, speed=25.0, fixed={"k": 60e3},
              seed=0)
    res, res0 = hc.optimize_layout(scheduler=client.cluster, **kw), hc.optimize_layout(**kw)
    assert connects == [client.cluster]
    assert res.params == res0.params and res.value == res0.value


def test_sessions_nest_and_share_nothing_across_schedulers():
    with hdist.session("processes"):
        outer = hdist._SESSION.get()
        with hdist.session("processes"):                   # nested: the outer one
            assert hdist._SESSION.get() is outer
        with hdist.session("threads"):                     # another scheduler
            assert hdist._shared("processes", "pool") is None
            assert map_chunks(abs, [-1, 2], "threads") == [1, 2]
        assert map_chunks(abs, [-3, 4], "processes") == [3, 4]
        assert not outer["pool"]._shutdown_thread
    assert outer["pool"]._shutdown_thread                  # closed with the block
    assert hdist._SESSION.get() is None


_UNREACHABLE = r"""
import gc, socket, sys
import numpy as np
import distributed
import halfcar_isd as hc
from halfcar_isd.distributed import SchedulerUnreachable
from halfcar_isd.analysis.rmsmap import rms_points

s = socket.socket(); s.bind(("127.0.0.1", 0)); port = s.getsockname()[1]; s.close()
address = f"tcp://127.0.0.1:{port}"                    # nothing listens there
veh = hc.QuarterCarParams()
errors = []                                           # kept, as a notebook keeps them
for call in (lambda: rms_points(lambda k, c: hc.QuarterCar(veh, hc.conventional(k, c)),
                                {"k": np.array([6e4]), "c": np.array([2e3])},
                                hc.ISORoad(Gd0=1e-4), 25.0, scheduler=address),
             lambda: hc.response_map(hc.paper_model, x=("k1", [2e4, 4e4]),
                                     y=("b", [20.0, 50.0]), scheduler=address),
             lambda: hc.optimize_layout("conventional", veh, hc.ISORoad(Gd0=1e-4), 25.0,
                                        fixed={"k": 6e4}, scheduler=address)):
    try:
        call()
    except SchedulerUnreachable as err:
        errors.append(err)
assert len(errors) == 3, errors
for err in errors:
    assert isinstance(err, OSError) and isinstance(err, ValueError)
    assert f"cannot connect to a Dask scheduler at the scheduler address '{address}'" \
        in str(err), str(err)
    assert err.__context__ is None and err.__cause__ is None
gc.collect()
alive = [o for o in gc.get_objects() if isinstance(o, distributed.Client)]
assert not alive, alive                               # nothing left to close at exit
assert not distributed.client._global_clients
print("unreachable: ok")
"""


def test_a_failed_connection_leaves_no_client_behind():
    """Issue 16: each failed connection left its Client (referenced by the frames of
    Dask's error) to be finalised at interpreter exit, where Client.__del__ waited. In a
    fresh interpreter: three failed sweeps raise SchedulerUnreachable naming the address,
    and while the errors are still held no Client object exists. (Exit times: see the
    commit message; the timeout below only guards the test run.)"""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1",
           "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "1s"}
    out = subprocess.run([sys.executable, "-c", _UNREACHABLE], env=env, timeout=300,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
    assert "unreachable: ok" in out.stdout
