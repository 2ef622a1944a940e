"""Where chunks of a sweep are computed: in this process (default) or on Dask.

Every batched sweep (response maps, RMS maps, optimiser populations, layout studies,
network searches) splits its work into independent chunks and calls
:func:`map_chunks`. With ``scheduler=None`` the chunks are computed here, in order, one
at a time (memory bounded by one chunk). Any other ``scheduler`` is handed to
:mod:`halfcar_isd.distributed` (which imports Dask only then); the contract is the
same: ``fn`` is a picklable top-level function, each chunk a picklable description
(never a built ``StateSpace``), and the results come back in the order of ``chunks``
(or are handed to ``on_result`` as they arrive).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterable
from contextlib import AbstractContextManager
from typing import Any

from .._base.notes import chunk_failed
from .._base.progress import Progress

__all__ = ["map_chunks", "map_tasks", "session"]


def map_chunks(fn: Callable[[Any], Any], chunks: Iterable[Any], scheduler: Any = None, *,
               label: str | None = None, describe: Callable[[Any], str] | None = None,
               on_result: Callable[[int, Any], object] | None = None,
               total: int | None = None, progress: bool | None = None) -> list[Any] | None:
    """Apply ``fn`` to every chunk; return the results in order (or stream them).

    Parameters
    ----------
    fn : callable
        ``fn(chunk) -> result``; a module-level function (picklable).
    chunks : iterable
        Picklable chunk descriptions; consumed lazily (a generator is fine), so that
        only the chunks in flight exist at any time.
    scheduler : None, str, distributed.Client or cluster
        ``None`` (default) computes in this process, in order. ``'threads'``,
        ``'processes'``, ``'synchronous'`` (Dask's local schedulers), a
        ``distributed.Client``, a Dask cluster object, or a scheduler address such as
        ``'tcp://host:8786'``: see :func:`halfcar_isd.distributed.map_chunks`. Dask is
        imported only for those.
    label : str, optional
        What is being computed (for progress and error messages).
    describe : callable, optional
        ``describe(chunk) -> str`` naming a chunk's parameters; an exception raised by
        ``fn`` gets a note ``"<label>: raised while computing chunk i of n (<describe>)"``
        and is re-raised with its own type.
    on_result : callable, optional
        ``on_result(index, result)``, called once per chunk as its result arrives (in
        order here; in completion order on Dask). Then nothing is accumulated and
        :func:`map_chunks` returns ``None``: the caller writes each result into its
        preallocated arrays, so memory stays bounded by the result plus a few chunks.
    total : int, optional
        Number of chunks, if known (messages only).
    progress : bool, optional
        For Dask schedulers: ``False`` prints nothing; otherwise one line on stderr
        names the scheduler and its dashboard. (Progress bars of the callers are fed
        by ``on_result``.)

    Returns
    -------
    list or None
        ``[fn(c) for c in chunks]``, or ``None`` when ``on_result`` is given.

    Examples
    --------
    >>> map_chunks(abs, [-1, 2, -3])
    [1, 2, 3]
    >>> got = {}
    >>> map_chunks(abs, [-1, 2], on_result=got.__setitem__), got
    (None, {0: 1, 1: 2})
    """
    if scheduler is not None:
        from .cluster import map_chunks as dask_map_chunks

        return dask_map_chunks(fn, chunks, scheduler, label=label, describe=describe,
                               on_result=on_result, total=total, progress=progress)
    results: Any = [] if on_result is None else None       # list, or None: streamed
    for i, c in enumerate(chunks):
        try:
            r = fn(c)
        except Exception as err:
            chunk_failed(err, label, i, c, describe, total)
            raise
        if on_result is None:
            results.append(r)
        else:
            on_result(i, r)
    return results


def session(scheduler: Any) -> AbstractContextManager[None]:
    """Context in which every :func:`map_chunks` call with ``scheduler`` shares one pool.

    For callers that map many times in a row (an optimiser: one population per
    generation). ``None`` needs nothing; Dask schedulers: see
    :func:`halfcar_isd.distributed.session` (Dask is imported only then).

    Examples
    --------
    >>> with session(None):
    ...     map_chunks(abs, [-1, 2])
    [1, 2]
    """
    if scheduler is None:
        return contextlib.nullcontext()
    from .cluster import session as dask_session

    return dask_session(scheduler)


def map_tasks(fn: Callable[[Any], Any], tasks: Iterable[Any], scheduler: Any = None, *,
              label: str, describe: Callable[[Any], str] | None = None,
              progress: bool | None = None) -> list[Any]:
    """:func:`map_chunks` over a list of tasks with a progress bar fed as each finishes.

    For sweeps with few, long tasks (a layout study, a network search): the results come
    back as a list in the order of ``tasks`` on every scheduler, and the bar (stderr,
    :class:`halfcar_isd._base.progress.Progress`; ``progress=False`` silences it) advances on
    arrival, in this process and on Dask alike.

    Examples
    --------
    >>> map_tasks(abs, [-1, 2, -3], label="abs", progress=False)
    [1, 2, 3]
    """
    tasks = list(tasks)
    out: list[Any] = [None] * len(tasks)
    bar = Progress(label, progress)
    done = 0

    def arrived(i, result):
        nonlocal done
        out[i] = result
        done += 1
        bar(done, len(tasks))

    map_chunks(fn, tasks, scheduler, label=label, describe=describe, on_result=arrived,
               total=len(tasks), progress=progress)
    return out
