"""Shared test utilities."""

from fractions import Fraction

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


def fraction_det(rows):
    """Exact determinant of a square matrix of Fractions (Gaussian elimination; the test
    side's own, not ``halfcar_isd._base.exact.det``, which it checks)."""
    a = [list(r) for r in rows]
    n, det = len(a), Fraction(1)
    for c in range(n):
        piv = next((i for i in range(c, n) if a[i][c] != 0), None)
        if piv is None:
            return Fraction(0)
        if piv != c:
            a[c], a[piv], det = a[piv], a[c], -det
        det *= a[c][c]
        for i in range(c + 1, n):
            f = a[i][c] / a[c][c]
            if f:
                a[i] = [x - f * y for x, y in zip(a[i], a[c], strict=True)]
    return det


def poly_through_integers(values):
    """Coefficients (lowest power first, ``len(values)`` of them, not trimmed) of the
    polynomial taking ``values[k]`` at ``s = k``: Newton divided differences, exact."""
    n = len(values)
    coef = [Fraction(v) for v in values]
    for j in range(1, n):
        for i in range(n - 1, j - 1, -1):
            coef[i] = (coef[i] - coef[i - 1]) / j
    out, basis = [Fraction(0)] * n, [Fraction(1)]
    for j in range(n):
        for k, b in enumerate(basis):
            out[k] += coef[j] * b
        basis = [Fraction(0)] + basis                   # basis * (s - j)
        for k in range(len(basis) - 1):
            basis[k] -= j * basis[k + 1]
    return out
