"""The Dask back end of :func:`halfcar_isd.distributed.map_chunks`.

The contract is the package's (:mod:`halfcar_isd.distributed`).

Dask is imported only when a scheduler other than ``None`` is used.
"""

from __future__ import annotations

import atexit
import contextlib
import contextvars
import importlib
import os
import re
import sys
import time
import traceback
import warnings
from collections.abc import Callable, Iterable, Iterator
from itertools import islice
from typing import Any

from .._base.notes import chunk_failed

__all__ = ["LOCAL_SCHEDULERS", "SchedulerUnreachable", "map_chunks", "resolve_scheduler",
           "session"]

LOCAL_SCHEDULERS = ("threads", "processes", "synchronous")
_ADDRESS = re.compile(r"^(?:[a-z][a-z0-9+.-]*://\S+|[\w.-]+:\d+)$", re.IGNORECASE)
_INSTALL = 'pip install "halfcar_isd[dask]"'


def _need(module, scheduler):
    try:
        return importlib.import_module(module)
    except ImportError as err:
        raise ImportError(f"scheduler={scheduler!r} needs Dask ({module} is not installed): "
                          f"{_INSTALL}") from err


def resolve_scheduler(scheduler: Any) -> tuple[str, Any]:
    """Classify ``scheduler`` as a local scheduler, a client, an address or a cluster.

    Strings are checked before Dask is imported, so a typo fails fast whether or not
    Dask is installed.

    Returns
    -------
    tuple
        ``('local', name)``, ``('client', Client)``, ``('address', str)`` or
        ``('cluster', cluster)``.

    Raises
    ------
    ValueError
        A string that is neither a local scheduler name nor an address.
    TypeError
        Any other object that is not a ``distributed.Client`` or a cluster.
    ImportError
        Dask (or ``distributed``) is not installed.

    Examples
    --------
    >>> resolve_scheduler('tcp://10.0.0.5:8786')
    ('address', 'tcp://10.0.0.5:8786')
    >>> resolve_scheduler('thread')
    Traceback (most recent call last):
    ...
    ValueError: scheduler 'thread' is not 'threads', 'processes', 'synchronous' or a Dask ...
    """
    if isinstance(scheduler, str):
        if scheduler in LOCAL_SCHEDULERS:
            return "local", scheduler
        if _ADDRESS.match(scheduler):
            return "address", scheduler
        raise ValueError(f"scheduler {scheduler!r} is not 'threads', 'processes', "
                         "'synchronous' or a Dask scheduler address such as 'tcp://host:8786'")
    mod = type(scheduler).__module__ or ""
    if mod.split(".")[0] == "distributed" or hasattr(scheduler, "scheduler_address"):
        distributed = _need("distributed", scheduler)
        if isinstance(scheduler, distributed.Client):
            return "client", scheduler
        if hasattr(scheduler, "scheduler_address"):
            return "cluster", scheduler
    raise TypeError("scheduler must be None (in-process), 'threads', 'processes', "
                    "'synchronous', a dask.distributed.Client, a Dask cluster or an address "
                    f"'tcp://host:8786'; got {type(scheduler).__name__} {scheduler!r}")


class SchedulerUnreachable(ConnectionError, ValueError):
    """No Dask scheduler answers at the address (or the cluster) given as ``scheduler``.

    A ``ConnectionError`` (an ``OSError``, what Dask raises) and a ``ValueError`` (a
    bad ``scheduler`` value). The failed ``distributed.Client`` is released before this
    is raised: nothing of it is left to wait at interpreter exit.
    """


def _connect(distributed, target, scheduler):
    """``distributed.Client(target)``, or :class:`SchedulerUnreachable` naming it.

    A ``Client`` whose connection fails stays referenced by the frames of Dask's
    exception (its ``__init__`` is one of them) for as long as that exception lives,
    and is finalised only then (at exit, if the caller keeps the error). The frames are
    cleared and the error is raised anew, without Dask's exception attached: the
    failed client is released here.
    """
    try:
        return distributed.Client(target, set_as_default=False)
    except OSError as err:                  # refused, timed out, unknown host
        cause = f"{type(err).__name__}: {err}"
        chain: BaseException | None
        chain, seen = err, set()
        while chain is not None and id(chain) not in seen:
            seen.add(id(chain))
            if chain.__traceback__ is not None:
                traceback.clear_frames(chain.__traceback__)
            chain = chain.__cause__ or chain.__context__
        del err, chain
    what = (f"the scheduler address {scheduler!r}" if isinstance(scheduler, str)
            else f"the cluster {type(scheduler).__name__} {_short(scheduler)}")
    timeout = _dask_connect_timeout()
    raise SchedulerUnreachable(
        f"scheduler={_short(scheduler)}: cannot connect to a Dask scheduler at {what} "
        f"({cause}); start the scheduler (dask scheduler), check the host and port, or "
        f"use scheduler=None to compute in this process (Dask's connect timeout is "
        f"{timeout}: distributed.comm.timeouts.connect)")


def _short(obj):
    text = repr(obj)
    return text if len(text) <= 80 else text[:77] + "..."


def _dask_connect_timeout():
    try:
        import dask

        return dask.config.get("distributed.comm.timeouts.connect")
    except (ImportError, KeyError):           # pragma: no cover - no dask config
        return "unknown"


# ------------------------------------------------------------------ sessions

_SESSION: contextvars.ContextVar[dict[str, Any] | None] = contextvars.ContextVar(
    "halfcar_isd_dask_session", default=None)


def _same(a, b):
    return a is b or (isinstance(a, str) and isinstance(b, str) and a == b)


@contextlib.contextmanager
def session(scheduler: Any) -> Iterator[None]:
    """Keep one pool (or client) for every :func:`map_chunks` call inside the block.

    An optimiser maps one population per generation; started per call, Dask's local
    process pool (or the client of a cluster object) would be started and shut down
    every generation. Inside ``with session(scheduler):`` the calls with this
    ``scheduler`` share one: ``'processes'`` gets one process pool, a cluster object one
    client, closed when the block ends. Other schedulers need nothing (the threaded
    scheduler's pool is Dask's own, a client is the caller's, an address is connected
    once and reused anyway). Nested sessions use the outer one. Results are those of
    separate calls, bit for bit: the same function computes the same chunks.

    Examples
    --------
    >>> with session('threads'):
    ...     map_chunks(abs, [-1, 2], 'threads', progress=False)
    [1, 2]
    """
    outer = _SESSION.get()
    if scheduler is None or (outer is not None and _same(outer["scheduler"], scheduler)):
        yield
        return
    kind, target = resolve_scheduler(scheduler)
    state = {"scheduler": scheduler}
    if kind == "local" and target == "processes":
        dask = _need("dask", target)
        state["pool"] = _process_pool(dask)
    elif kind == "cluster":
        state["client"] = _connect(_need("distributed", scheduler), target, scheduler)
    token = _SESSION.set(state)
    try:
        yield
    finally:
        _SESSION.reset(token)
        if "pool" in state:
            state["pool"].shutdown(cancel_futures=True)
        if "client" in state:
            state["client"].close()


def _shared(scheduler, what):
    """The ``what`` ('pool' or 'client') of the enclosing :func:`session`, or None.

    A process pool broken by a worker's death is replaced (a separate call would have
    started a new one as well).
    """
    state = _SESSION.get()
    if state is None or not _same(state["scheduler"], scheduler):
        return None
    if what == "pool" and getattr(state.get("pool"), "_broken", False):
        state["pool"].shutdown(cancel_futures=True)
        state["pool"] = _process_pool(_need("dask", scheduler))
    return state.get(what)


def _workers(dask):
    return dask.config.get("num_workers", None) or os.cpu_count() or 1


def _process_pool(dask):
    from concurrent.futures import ProcessPoolExecutor

    from dask.multiprocessing import get_context

    return ProcessPoolExecutor(_workers(dask), mp_context=get_context())


def _run(fn, chunk, index, record):
    """Worker side: ``(fn(chunk), warnings)``; an exception is tagged with its chunk."""
    try:
        if not record:
            return fn(chunk), ()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            value = fn(chunk)
    except Exception as err:
        try:
            err.halfcar_isd_chunk = index  # type: ignore[attr-defined]  # kept by pickling
        except AttributeError:             # pragma: no cover - exceptions with __slots__
            pass
        raise
    seen = dict.fromkeys((w.category, str(w.message)) for w in caught)
    return value, tuple(seen)


def _reissue(caught):
    for category, message in caught:
        warnings.warn(message, category, stacklevel=4)


def map_chunks(fn: Callable[[Any], Any], chunks: Iterable[Any], scheduler: Any, *,
               label: str | None = None, describe: Callable[[Any], str] | None = None,
               on_result: Callable[[int, Any], object] | None = None,
               total: int | None = None, progress: bool | None = None,
               window: int | None = None, retries: int = 1) -> list[Any] | None:
    """Dask back end of :func:`halfcar_isd.distributed.dispatch.map_chunks` (same contract).

    Parameters
    ----------
    fn, chunks, label, describe, on_result, total, progress
        As in :func:`halfcar_isd.distributed.dispatch.map_chunks`.
    scheduler : str, distributed.Client or cluster
        See the module notes; ``None`` is handled by the caller (in-process).
    window : int, optional
        Chunks in flight at once (default: twice the scheduler's threads, at least 2).
    retries : int
        Retries of a task that raised (distributed schedulers). A worker's death is
        handled by the scheduler, independently of this.

    Returns
    -------
    list or None
        The results in chunk order, or ``None`` when ``on_result`` is given.
    """
    kind, target = resolve_scheduler(scheduler)
    results: Any = {} if on_result is None else None     # index -> result, or None

    def deliver(i, value, caught):
        _reissue(caught)
        if results is None:
            on_result(i, value)  # type: ignore[misc]  # given when results is None
        else:
            results[i] = value

    if kind == "local":
        _map_local(fn, chunks, target, deliver, label, describe, total, window,
                   _shared(scheduler, "pool"))
    elif kind == "client":
        _map_client(target, fn, chunks, deliver, label, describe, total, progress, window,
                    retries)
    elif kind == "address":
        _map_client(_connected(target), fn, chunks, deliver, label, describe, total,
                    progress, window, retries)
    elif (client := _shared(scheduler, "client")) is not None:
        _map_client(client, fn, chunks, deliver, label, describe, total, progress, window,
                    retries)
    else:
        distributed = _need("distributed", scheduler)
        with _connect(distributed, target, scheduler) as client:
            _map_client(client, fn, chunks, deliver, label, describe, total, progress,
                        window, retries)
    return None if results is None else [results[i] for i in range(len(results))]


_CLIENTS: dict[str, Any] = {}  # address -> the Client this module connected (one per address)


def _connected(address):
    """A running client on ``address``, connected once and reused by later sweeps.

    An optimiser calls :func:`map_chunks` once per generation: connecting each time
    would cost a connection handshake per call. The client is not made Dask's default
    (``set_as_default=False``) and is closed at interpreter exit.
    """
    client = _CLIENTS.get(address)
    if client is not None and client.status == "running":
        return client
    distributed = _need("distributed", address)
    if client is not None:
        client.close(timeout=1)
    if not _CLIENTS:
        atexit.register(_close_clients)
    client = _CLIENTS[address] = _connect(distributed, address, address)
    return client


def _close_clients():
    """Close the clients connected by address (at exit; also usable by tests)."""
    while _CLIENTS:
        _, client = _CLIENTS.popitem()
        client.close(timeout=1)


def _map_local(fn, chunks, name, deliver, label, describe, total, window, shared=None):
    """Batches of ``window`` chunks through ``dask.compute`` (one pool for the sweep, or
    the ``shared`` pool of the enclosing :func:`session`)."""
    dask = _need("dask", name)
    window = window or max(2, 2 * _workers(dask))
    pool = shared
    if name == "processes" and shared is None:
        pool = _process_pool(dask)
    record = name == "processes"
    it = enumerate(chunks)
    try:
        while batch := list(islice(it, window)):
            tasks = [dask.delayed(_run, pure=False)(fn, c, i, record) for i, c in batch]
            kw = {"pool": pool} if pool is not None else {}
            try:
                values = dask.compute(*tasks, scheduler=name, **kw)
            except Exception as err:
                i = getattr(err, "halfcar_isd_chunk", None)
                if i is not None:
                    c = dict(batch)[i]
                    chunk_failed(err, label, i, c, describe, total,
                                 f" on Dask's {name!r} scheduler")
                raise
            for (i, _), (value, caught) in zip(batch, values, strict=True):
                deliver(i, value, caught)
    finally:
        if pool is not None and shared is None:
            pool.shutdown(cancel_futures=True)


def _map_client(client, fn, chunks, deliver, label, describe, total, progress, window,
                retries):
    """Submit chunks with at most ``window`` in flight; deliver each as it completes."""
    distributed = _need("distributed", client)
    nthreads = sum(client.nthreads().values())

    def width():          # follows a cluster that grows (jobqueue/Kubernetes scaling up)
        return window or max(2, 2 * sum(client.nthreads().values()))

    where = f" on the Dask cluster {client.scheduler.address}"
    if progress is not False:
        of = f"{total} chunks" if total is not None else "chunks"
        link = getattr(client, "dashboard_link", None)
        sys.stderr.write(f"{label or 'map_chunks'}: {of} on Dask scheduler "
                         f"{client.scheduler.address} ({nthreads} threads)"
                         f"{f', dashboard {link}' if link else ''}\n")
        sys.stderr.flush()
    it = enumerate(chunks)
    flying = {}                                   # future -> (index, chunk)
    done = distributed.as_completed(loop=client.loop)   # not the default client
    prefix = f"{re.sub(r'[^0-9A-Za-z_.]+', '_', label or 'chunk')}-{os.urandom(4).hex()}"
    cap, checked = width(), time.monotonic()

    def submit():
        for i, c in islice(it, 1):
            f = client.submit(_run, fn, c, i, True, pure=False, retries=retries,
                              key=f"{prefix}-{i}")
            flying[f] = (i, c)
            done.add(f)
            return True
        return False

    try:
        while len(flying) < cap and submit():
            pass
        for f in done:
            i, c = flying.pop(f)
            try:
                value, caught = f.result()
            except Exception as err:
                chunk_failed(err, label, i, c, describe, total, where)
                raise
            f.release()
            deliver(i, value, caught)
            if time.monotonic() - checked > 1.0:
                cap, checked = width(), time.monotonic()
            while len(flying) < cap and submit():
                pass
    finally:
        if flying:
            client.cancel(list(flying))
