"""Where chunks of a sweep are computed: in this process (default) or elsewhere.

Every batched sweep (response maps, RMS maps, optimiser populations, layout studies,
network searches) splits its work into independent chunks and calls
:func:`map_chunks`. With ``scheduler=None`` the chunks are computed here, in order, one
at a time (memory bounded by one chunk). Other schedulers (Dask) are added in
:mod:`halfcar_isd.distributed`; the contract is the same: ``fn`` is a picklable
top-level function, each chunk a picklable description (never a built
``StateSpace``), and the results come back in the order of ``chunks``.
"""

from __future__ import annotations

__all__ = ["map_chunks"]


def map_chunks(fn, chunks, scheduler=None, *, label=None, describe=None):
    """Apply ``fn`` to every chunk and return the results in order.

    Parameters
    ----------
    fn : callable
        ``fn(chunk) -> result``; a module-level function (picklable).
    chunks : iterable
        Picklable chunk descriptions.
    scheduler : None
        ``None`` computes in this process. Other values are handled by
        :mod:`halfcar_isd.distributed` once it is available.
    label : str, optional
        What is being computed (for progress and error messages).
    describe : callable, optional
        ``describe(chunk) -> str`` naming a chunk's parameters in error messages.

    Returns
    -------
    list
        ``[fn(c) for c in chunks]``.
    """
    if scheduler is None:
        return [fn(c) for c in chunks]
    raise ValueError(f"scheduler {scheduler!r} is not supported here; use scheduler=None "
                     "(in-process)")
