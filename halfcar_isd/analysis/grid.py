"""The grids of two-parameter maps: checked axes and the memory a map may take.

Shared by the FRF-peak maps (:mod:`halfcar_isd.analysis.sweep`) and the exact RMS maps
(:mod:`halfcar_isd.analysis.rmsmap`).
"""

from __future__ import annotations

import numpy as np

from .._base.validate import check_memory

__all__ = ["FRF_BYTES", "RMS_BYTES", "check_axis", "grid_axes", "map_budget", "working_memory"]


def check_axis(spec, which):
    if not (isinstance(spec, (tuple, list)) and len(spec) == 2 and isinstance(spec[0], str)):
        raise TypeError(f"{which} must be a (name, values) pair, e.g. ('k1', np.linspace(20e3, "
                        f"100e3, 41)); got {spec!r}")
    name, values = spec
    v = np.asarray(values)
    if v.dtype.kind not in "iuf":
        raise TypeError(f"{which} values for {name!r} must be real numbers (not bool or "
                        f"str); got {values!r}")
    v = np.asarray(v, dtype=float)
    if v.ndim != 1:
        raise ValueError(f"{which} values for {name!r} must be a 1-D array; got shape {v.shape}")
    if v.size == 0:
        raise ValueError(f"{which} grid for {name!r} is empty")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{which} grid for {name!r} must be finite; got "
                         f"{np.array2string(v, threshold=6)}")
    return name, v


def grid_axes(x, y, fixed):
    """Checked ``(fixed, x_name, x_values, y_name, y_values)`` of a two-parameter map."""
    fixed = {} if fixed is None else dict(fixed)
    xn, xv = check_axis(x, "x")
    yn, yv = check_axis(y, "y")
    if xn == yn:
        raise ValueError(f"x and y sweep the same parameter {xn!r}")
    clash = sorted({xn, yn} & set(fixed))
    if clash:
        raise ValueError(f"{', '.join(map(repr, clash))} is swept and also in fixed")
    return fixed, xn, xv, yn, yv


#: Working memory of the batched peak search, bytes per point of a block of a model with
#: ``n`` coordinates: ``a + b n^2`` (measured peaks: 14.8 kB at n = 3, 43 kB at n = 6,
#: 106 kB at n = 11).
FRF_BYTES = (8192, 1200)


#: The same for the batched exact RMS, W_k states included (measured with W_k: 21.7 kB
#: at n = 3, 43 kB at n = 6, 161 kB for a full car on a two-track road, n = 11).
RMS_BYTES = (16384, 1600)


def working_memory(points, n, per):
    """Estimated working memory (bytes) of a batch of ``points`` models of ``n`` dofs."""
    return points * (per[0] + per[1] * n * n)


def map_budget(what, shape, n, chunk, max_memory, result_bytes, per, rows=True):
    r"""Refuse a map whose arrays exceed the budget (before anything is allocated).

    ``result_bytes`` per grid point (result arrays and their copies), plus the working
    memory of one block of an ``n``-coordinate model: whole rows of about ``chunk``
    points (``rows=True``, :func:`response_map`) or ``chunk`` points. Over the budget,
    the message gives the largest square grid that fits with the same ``chunk``
    (:func:`halfcar_isd._base.validate.check_memory`).
    """
    def block(nx, ny):
        if rows:
            return min(max(1, chunk // nx), ny) * nx
        return min(chunk, nx * ny)

    def need(nx, ny):
        return nx * ny * result_bytes + working_memory(block(nx, ny), n, per)

    ny, nx = shape
    total = need(nx, ny)
    if total <= max_memory:
        return
    work = working_memory(block(nx, ny), n, per)
    detail = (f"grid {ny} x {nx} = {nx * ny:.4g} points x {result_bytes} bytes of results "
              f"= {nx * ny * result_bytes / 2**30:.3g} GiB")
    if n:
        size = f"{work / 2**30:.3g} GiB" if work >= 2**30 else f"{work / 2**20:.3g} MiB"
        detail += (f", plus {size} for one block of {block(nx, ny)} points of a "
                   f"{n}-coordinate model")
    lo, hi = 0, int(np.sqrt(max_memory / result_bytes)) + 1   # largest side that fits
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (mid, hi) if need(mid, mid) <= max_memory else (lo, mid)
    while lo > 0 and need(lo, lo) > max_memory:                # need() is not monotone
        lo -= 1
    if lo >= 2:
        advice = (f"at most {lo * lo} grid points fit as a square (e.g. {lo} x {lo}, "
                  f"chunk={chunk}); use fewer grid values, or raise max_memory")
    else:
        advice = (f"one block of {block(nx, ny)} points alone needs {work / 2**30:.3g} GiB: "
                  f"use a smaller chunk (at most {int(max_memory / 2 // working_memory(1, n, per))}"
                  " points), or raise max_memory")
    check_memory(what, total, max_memory, detail, advice)
