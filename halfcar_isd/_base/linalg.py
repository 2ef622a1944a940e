"""Linear-algebra helpers shared by the networks and the analyses."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["abs2", "balance", "batch_rows", "eig_conditions"]


def balance(A):
    r"""Diagonal similarity :math:`S^{-1} A S` (powers of 2: exact) balancing rows and columns.

    The block interconnection of a stiff layout gives state matrices whose entries span
    20 orders of magnitude (``1e10`` next to ``1e-4``); the eigensolver balances them
    internally, but the rounding levels of the poles and residues (the peak engine's
    classification) and the refined solves would follow :math:`\|A\|` of the unbalanced
    matrix, which is many orders of magnitude too pessimistic (every pole of a stiff series inerter
    layout then looks like rounding noise). The transfer function is unchanged
    exactly: :math:`C S\,(sI - S^{-1}AS)^{-1} S^{-1}B`.

    Osborne's iteration with integer exponents (``numpy.ldexp``: exact, no overflow of
    the scale factors): LAPACK's balancing (``scipy.linalg.matrix_balance``) returned
    invalid scale factors ("invalid value encountered in cast") for the 124-state
    interconnection of a 200-element strut, whose entries span 1e-44 to 2e45, and the
    peak then came out as 0 or as the static value instead of 1.3e-3 at 7.07 rad/s.
    """
    B = np.array(A, dtype=float)
    n = B.shape[0]
    e = np.zeros(n, dtype=int)
    off = ~np.eye(n, dtype=bool)
    for _ in range(200):
        changed = False
        for i in range(n):
            c = float(np.abs(B[off[:, i], i]).sum())
            r = float(np.abs(B[i, off[i]]).sum())
            if not (c > 0 and r > 0 and np.isfinite(c) and np.isfinite(r)):
                continue
            f = int(np.round(0.5 * (math.log2(r) - math.log2(c))))
            if f:
                B[:, i] = np.ldexp(B[:, i], f)
                B[i, :] = np.ldexp(B[i, :], -f)
                e[i] += f
                changed = True
        if not changed:
            break
    return B, np.ldexp(1.0, e)


def abs2(z):
    """``|z|^2`` of a complex array, elementwise (without the complex products and
    conjugate copies of ``np.linalg.norm``)."""
    return z.real ** 2 + z.imag ** 2


def eig_conditions(V, Vi):
    r"""Condition numbers :math:`\kappa_i = \|v_i\|\,\|u_i\|` of the eigenvalues and
    :math:`\|V\|_F \|V^{-1}\|_F` of the eigenvector matrix, from the eigenvectors ``V``
    (columns) and their inverse ``Vi`` (rows :math:`u_i^H`, so that :math:`u_i^H v_i = 1`),
    batched over leading axes: ``(kap (..., n), cond (...))``."""
    v2 = abs2(V).sum(axis=-2)
    u2 = abs2(Vi).sum(axis=-1)
    return np.sqrt(v2 * u2), np.sqrt(v2.sum(axis=-1) * u2.sum(axis=-1))


def batch_rows(idx, n):
    """A function taking the rows ``idx`` (an index array) of a batch of ``n``: the batch
    itself, not a copy, where ``idx`` covers all of it (the usual case)."""
    if idx.size == n:
        return lambda x: x
    return lambda x: x[idx]
