"""Shared test utilities."""

import numpy as np


def assert_frf_close(H, ref, rtol=1e-9):
    """Compare FRF arrays (..., nw, p, m) channel by channel.

    The tolerance of each channel is ``rtol`` times its own peak over frequency;
    channels that are identically zero in theory (a symmetric car's front wheel does
    not feel the rear road), recognised by a peak below 1e-8 of their output row's,
    are compared against ``rtol`` times the peak of that row.
    """
    H, ref = np.asarray(H), np.asarray(ref)
    assert H.shape == ref.shape
    chan = np.max(np.abs(ref), axis=-3, keepdims=True)
    row = np.max(chan, axis=-1, keepdims=True)
    scale = np.where(chan < 1e-8 * row, row, chan)
    err = np.abs(H - ref) / scale
    assert np.all(np.isfinite(err)), "non-finite FRF values"
    assert err.max() <= rtol, f"max scaled FRF error {err.max():.3g} > {rtol:g}"


def frf_ss(sys, omega):
    """FRF of a python-control system as (nw, p, m)."""
    import control as ct

    return np.moveaxis(ct.frequency_response(sys, np.asarray(omega)).complex, -1, 0)


def match_sets(got, ref):
    """Pair the entries of two equally long 1-d sets (e.g. eigenvalues, poles).

    Returns ``(got[i], ref[j])`` reordered so that ``got[k]`` is matched to ``ref[k]``:
    the assignment minimising the sum of ``|got - ref|`` (Hungarian algorithm). Sorting
    (``np.sort_complex``, ``lexsort``) is no substitute: two conjugate pairs whose real
    parts agree to rounding sort in an order decided by their last bits.
    """
    import scipy.optimize

    got = np.asarray(got).ravel()
    ref = np.asarray(ref).ravel()
    assert got.shape == ref.shape, f"{got.size} values against {ref.size}"
    cost = np.abs(got[:, None] - ref[None, :])
    assert np.all(np.isfinite(cost)), "non-finite values in a set"
    i, j = scipy.optimize.linear_sum_assignment(cost)
    return got[i], ref[j]


def assert_sets_close(got, ref, rtol=1e-9, atol=0.0):
    """``got`` and ``ref`` are the same multiset to ``rtol`` (each value relative to
    its matched reference value) plus ``atol``, whatever their order; see
    :func:`match_sets`."""
    a, b = match_sets(got, ref)
    np.testing.assert_allclose(a, b, rtol=rtol, atol=atol)
