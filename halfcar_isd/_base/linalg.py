"""Linear-algebra helpers shared by the networks and the analyses."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["balance"]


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
