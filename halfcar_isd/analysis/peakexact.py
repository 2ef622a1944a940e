r"""Accurate evaluators of an FRF from the exact second-order matrices M, C, K.

The first-order matrix :math:`A` built from :math:`M^{-1}K` carries a fake damping of
order :math:`\epsilon\|M^{-1}K\|/\omega`; next to a barely damped mode the peak engine
(:mod:`halfcar_isd.analysis.peaks`) therefore re-evaluates from

.. math:: Z(\omega) = K - \omega^2 M + i\omega C, \qquad
          H = (c_d + i\omega c_v - \omega^2 c_a)\,Z^{-1}(b_k + i\omega b_c) + d_d + i\omega d_v .

- :class:`ZSolver` solves :math:`Z(\omega) x = b` at many frequencies, refined with
  extended-precision residuals (dense batches; band or sparse LU after a reverse
  Cuthill-McKee ordering for large sparse models such as long series chains);
- :func:`exact_refined_solve` refines with residuals in exact dyadic (integer)
  arithmetic, which converges to double precision wherever ``cond(Z) eps < 1``;
  :func:`exact_solve` solves in exact rational arithmetic (small models);
- :func:`mck_exact` bundles them into the evaluator ``h(w)`` of one grid point, with
  its static value (the exact limit of a singular :math:`K`:
  :func:`~halfcar_isd.analysis.lowfreq.static_limit`), its rounding scale
  (``h.terms``) and the exact undamped-mode structure
  (:func:`~halfcar_isd.analysis.exactmodes.undamped_modes`).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from .._base.tolerances import EXACT_STEP_RTOL, FLOOR, MCK_RANK_RTOL, STATIC_NULL_RTOL
from .exactmodes import undamped_modes
from .lowfreq import static_limit


def _solve_rows(Z, rhs, singular=None):
    """Batched ``Z x = rhs``; rows whose ``Z`` is exactly singular (or flagged in
    ``singular``) get ``x = 0`` and are returned flagged (a frequency exactly on a pole)."""
    hit = np.zeros(len(Z), bool) if singular is None else singular.copy()
    if not hit.any():
        try:
            return np.linalg.solve(Z, rhs[..., None])[..., 0], hit
        except np.linalg.LinAlgError:
            pass
    x = np.zeros(rhs.shape, complex)
    for k in np.flatnonzero(~hit):
        try:
            x[k] = np.linalg.solve(Z[k], rhs[k])
        except np.linalg.LinAlgError:
            hit[k] = True
    return x, hit


#: dynamic stiffness matrices of at least this order whose pattern is sparse are solved
#: as band matrices (a strut of hundreds of series cells is one, after reordering) or by
#: sparse LU; smaller ones as batches of dense matrices
_SPARSE_MIN = 48


#: complex entries per batch of frequencies (bounded memory)
_BATCH = 1 << 18


class ZSolver:
    r"""Solves :math:`Z(\omega) x = b_k + i\omega b_c`, :math:`Z = K - \omega^2 M + i\omega C`,
    at many frequencies ``w > 0``, each refined twice with extended-precision residuals.

    Returns ``(x, hit)``: ``x`` in ``clongdouble`` (one row per frequency) and ``hit``,
    true where ``Z`` is exactly singular (a frequency exactly on a pole; ``x`` is 0
    there). Small or dense models are solved as batches of dense matrices. Large ones
    with a sparse pattern are reordered (reverse Cuthill-McKee) and, when that gives a
    narrow band (a chain of series elements: bandwidth 2), solved by banded LU with
    partial pivoting, otherwise by sparse LU; the factorization of each frequency is
    reused by its refinement, so the cost per frequency grows with the number of
    non-zeros, not as ``n**3``.
    """

    def __init__(self, M, C, K, bk, bc):
        n = K.shape[0]
        self.n = n
        pattern = (K != 0) | (M != 0) | (C != 0)
        self.mode = "dense"
        if (n >= _SPARSE_MIN and np.count_nonzero(pattern) <= n * n // 8
                and np.all(pattern.any(axis=1))):
            import scipy.sparse as sp
            from scipy.sparse.csgraph import reverse_cuthill_mckee

            sym = sp.csr_matrix((pattern | pattern.T).astype(np.int8))
            perm = np.asarray(reverse_cuthill_mckee(sym, symmetric_mode=True), np.intp)
            M, C, K = (X[np.ix_(perm, perm)] for X in (M, C, K))
            bk, bc, pattern = bk[perm], bc[perm], pattern[np.ix_(perm, perm)]
            self.unperm = np.argsort(perm)
            r, c = np.nonzero(pattern)                        # row-major: CSR order
            self.cols, self.starts = c, np.searchsorted(r, np.arange(n))
            self.data = [X[r, c] for X in (K, M, C)]
            self.datal = [d.astype(np.longdouble) for d in self.data]
            self.kl, self.ku = int(np.max(r - c)), int(np.max(c - r))
            if max(self.kl, self.ku) <= n // 8:
                self.mode = "band"
                self.band_at = (self.kl + self.ku + r - c, c)     # LAPACK gbtrf layout
            else:
                self.mode = "sparse"
                order = np.lexsort((r, c))                    # column-major: CSC order
                self.csc_order, self.csc_rows = order, r[order]
                self.csc_ptr = np.concatenate([[0], np.cumsum(np.bincount(c, minlength=n))])
        else:
            self.M, self.C, self.K = M, C, K
            self.Ml, self.Cl, self.Kl = (X.astype(np.longdouble) for X in (M, C, K))
        self.bk, self.bc = bk, bc
        self.bkl, self.bcl = bk.astype(np.longdouble), bc.astype(np.longdouble)

    def __call__(self, w, rounds=2):
        per = self.n * self.n if self.mode == "dense" else 4 * self.data[0].size + self.n
        step = max(1, _BATCH // max(per, 1))
        parts = [self._batch(w[i:i + step], rounds) for i in range(0, w.size, step)]
        x = np.concatenate([p[0] for p in parts])
        hit = np.concatenate([p[1] for p in parts])
        if self.mode != "dense":
            x = x[:, self.unperm]
        return x, hit

    def _batch(self, w, rounds):
        wl = w.astype(np.longdouble)[:, None]
        rhs = self.bk + 1j * w[:, None] * self.bc
        rl = self.bkl + 1j * wl * self.bcl
        with np.errstate(all="ignore"):
            if self.mode == "dense":
                wc = w[:, None, None]
                Z = self.K - wc**2 * self.M + 1j * wc * self.C
                x, hit = _solve_rows(Z, rhs)
                x = x.astype(np.clongdouble)
                for _ in range(rounds):
                    Zx = x @ self.Kl.T - wl**2 * (x @ self.Ml.T) + 1j * wl * (x @ self.Cl.T)
                    x = x + _solve_rows(Z, (rl - Zx).astype(complex), hit)[0]
                return x, hit
            Kd, Md, Cd = self.data
            Kl, Ml, Cl = self.datal
            zd = Kd - w[:, None] ** 2 * Md + 1j * w[:, None] * Cd
            zl = Kl - wl**2 * Ml + 1j * wl * Cl
            solve, hit = self._factors(w, zd)
            x = np.zeros(rhs.shape, np.clongdouble)
            for k in np.flatnonzero(~hit):
                x[k] = solve[k](rhs[k])
            for _ in range(rounds):
                resid = (rl - np.add.reduceat(zl * x[:, self.cols], self.starts, axis=1))
                resid = resid.astype(complex)
                for k in np.flatnonzero(~hit):
                    x[k] = x[k] + solve[k](resid[k])
        return x, hit

    def _factors(self, w, zd):
        """One solver per frequency (None where Z is exactly singular) and the hit mask."""
        n = self.n
        hit = np.zeros(w.size, bool)
        solve = [None] * w.size
        if self.mode == "band":
            from scipy.linalg.lapack import zgbtrf, zgbtrs

            kl, ku = self.kl, self.ku
            ab = np.zeros((w.size, 2 * kl + ku + 1, n), complex)
            ab[:, self.band_at[0], self.band_at[1]] = zd
            for k in range(w.size):
                lu, piv, info = zgbtrf(ab[k], kl, ku)
                if info != 0:                      # info > 0: U exactly singular
                    hit[k] = True
                    continue

                def one(b, lu=lu, piv=piv):
                    return zgbtrs(lu, kl, ku, b, piv)[0]

                solve[k] = one
            return solve, hit
        import scipy.sparse as sp
        from scipy.sparse.linalg import splu

        for k in range(w.size):
            Z = sp.csc_matrix((zd[k, self.csc_order], self.csc_rows, self.csc_ptr),
                              shape=(n, n))
            try:
                solve[k] = splu(Z).solve
            except RuntimeError:                   # exactly singular
                hit[k] = True
        return solve, hit


def _held_coordinates(M, C, K, bk, bc):
    r"""Coordinates to keep so that :math:`Z(s)` is regular, or ``None`` (keep all).

    An *empty direction* :math:`v` has no mass, damping or stiffness
    (:math:`Mv = Cv = Kv = 0`; the matrices are positive semi-definite, so it is found
    by restricting to the null space of each in turn) and no force: an open branch of
    a grid point, e.g. ``Spring(0) + Spring(0)`` (one empty coordinate), or a spring
    between two nodes that zero inertances leave floating (``Inerter(0) + Spring(k) +
    Inerter(0)``: the pair moves together freely). It is decoupled and undetermined;
    :mod:`~halfcar_isd.vehicles.firstorder` condenses it to zero (pseudo-inverse),
    and here one coordinate per empty direction is held at zero (those with the
    largest components, by pivoted QR of the directions), which keeps the remaining
    entries exact and the outputs, which do not see such a direction, the same.
    With a force along an empty direction (no solution) nothing is removed.
    """
    n = len(M)
    U = np.eye(n)
    for X in (M, C, K):
        if U.shape[1] == 0:
            return None
        lam, W = np.linalg.eigh(U.T @ X @ U)
        U = U @ W[:, np.abs(lam) <= MCK_RANK_RTOL * max(float(np.abs(X).max(initial=0.0)),
                                                         FLOOR)]
    e = U.shape[1]
    if e == 0:
        return None
    for f in (bk, bc):
        if np.linalg.norm(U.T @ f) > MCK_RANK_RTOL * max(float(np.linalg.norm(f)), FLOOR):
            return None
    pinned = scipy.linalg.qr(U.T, pivoting=True)[2][:e]
    return np.setdiff1d(np.arange(n), pinned)


def mck_exact(m, i):
    r"""Factory of accurate ``h(w)`` for point ``i`` of a single-channel MCK batch.

    For ``w > 0``: solves of :math:`Z(\omega) = K - \omega^2 M + i\omega C` (exact
    entries, unlike a first-order matrix built from :math:`M^{-1}K`, whose rounding
    is a fake damping of order :math:`\epsilon\|M^{-1}K\|/\omega`), refined with
    extended-precision residuals. ``w = 0``: the exact limit of the deflated structure
    (:func:`~halfcar_isd.analysis.lowfreq.static_limit`) when :math:`K` is singular,
    otherwise a refined solve of :math:`K`, or the first-order evaluator's static value.

    Returns ``factory(h_first_order)``, which gives the evaluator ``h`` (with ``h.terms``,
    ``h.singular_k``, ``h.undamped`` and ``h.accurate``); ``h_first_order`` is the
    first-order evaluator of the same point (:func:`~halfcar_isd.analysis.peakdirect.direct_h`),
    whose static value is used where neither of the above has one.
    """
    M, C, K = (np.asarray(getattr(m, f)[i], float) for f in ("M", "C", "K"))
    bk, bc = m.Bk[i][:, 0], m.Bc[i][:, 0]
    cd, cv, ca = m.Cd[i][0], m.Cv[i][0], m.Ca[i][0]
    keep = _held_coordinates(M, C, K, bk, bc)
    if keep is not None:
        M, C, K = (X[np.ix_(keep, keep)] for X in (M, C, K))
        bk, bc, cd, cv, ca = (v[keep] for v in (bk, bc, cd, cv, ca))
    dd, dv = m.Dd[i][0, 0], m.Dv[i][0, 0]
    limit = []

    doubt = []

    def static(h_first_order):
        """h(0): the exact limit of the deflated structure when K is singular, a refined
        solve of K x = b_k when it is regular (the first-order matrix's static solve or
        its small-frequency ladder lost 6e-12 of a creeping strut's static compliance)."""
        if not limit:
            v = None if not singular_k else static_limit(M, C, K, bk, bc, cd, cv, ca, dd,
                                                         doubt=doubt)
            if v is None and not singular_k:
                v = _refined_static(K, bk, cd, dd)
            limit.append(h_first_order(np.zeros(1))[0] if v is None else v)
        return limit[0]

    solve = ZSolver(M, C, K, bk, bc)

    def factory(h_first_order):
        def h(w):
            w = np.asarray(w, float).reshape(-1)
            res = np.empty(w.shape, complex)
            zero = w == 0.0
            if zero.any():
                res[zero] = static(h_first_order)
            nz = np.flatnonzero(~zero)
            if nz.size:
                wn = w[nz]
                x, hit = solve(wn)
                rows = (cd + 1j * wn[:, None] * cv - wn[:, None] ** 2 * ca).astype(np.clongdouble)
                with np.errstate(all="ignore"):
                    val = np.einsum("ki,ki->k", rows, x).astype(complex) + dd + 1j * wn * dv
                res[nz] = np.where(hit, np.inf, val)
                if not hit[-1]:
                    last[0] = float(np.linalg.norm(rows[-1].astype(complex))
                                    * np.linalg.norm(x[-1].astype(complex)))
            return res

        last = [np.inf]

        def terms(w):
            h(np.array([float(w)]))
            return last[0]

        h.terms = terms
        def static_doubt():
            """Whether h(0) rests on a divergent coefficient taken as zero (see
            :func:`~halfcar_isd.analysis.lowfreq.static_limit`'s ``doubt``)."""
            static(h_first_order)
            return any(doubt)

        h.static_doubt = static_doubt
        h.singular_k = singular_k
        h.undamped = undamped
        h.accurate = accurate
        return h

    exact_modes = []

    def undamped():
        """The exact undamped-mode structure of this channel (cached; None: undecided)."""
        if not exact_modes:
            exact_modes.append(undamped_modes(M, C, K, bk, bc, cd, cv, ca))
        return exact_modes[0]

    def accurate(w):
        """h(w), w > 0, from a solve refined with exact rational residuals (None when it
        does not converge to double precision)."""
        x = exact_refined_solve(M, C, K, bk, bc, float(w))
        if x is None:
            x = _exact_solve(M, C, K, bk, bc, float(w))   # cond(Z) eps >= 1: small only
        if x is None:
            return None
        wl = np.longdouble(w)
        row = (cd.astype(np.longdouble) + 1j * wl * cv - wl**2 * ca).astype(np.clongdouble)
        return complex(row @ x) + dd + 1j * w * dv

    lam = np.abs(np.linalg.eigvalsh(K)) if K.size else np.zeros(0)
    singular_k = bool(lam.size and np.any(lam <= STATIC_NULL_RTOL * max(lam.max(), FLOOR)))
    return factory


def _dyadic(values):
    """Exact ``(integers, e)`` with ``values = integers / 2**e`` (floats are dyadic)."""
    pairs = [float(v).as_integer_ratio() for v in values]
    e = max(d.bit_length() - 1 for _, d in pairs)
    return [n << (e - (d.bit_length() - 1)) for n, d in pairs], e


def exact_refined_solve(M, C, K, bk, bc, w, rounds=60, max_dofs=48):
    """``Z(w) x = b_k + i w b_c`` by iterative refinement with residuals in exact
    (integer, dyadic) arithmetic: the entries of ``Z(w) = K - w^2 M + i w C`` and ``x``
    are exact binary fractions, so the residual is exact and is rounded once. This
    converges to double precision wherever ``cond(Z) eps < 1``, unlike residuals in
    extended precision, which stall at ``cond(Z) * 1e-19`` (1e-5 next to a resonance of
    damping ratio 1e-13). Returns the solution (``clongdouble``) or ``None``."""
    n = M.shape[0]
    if n > max_dofs:
        return None
    Z = K - w * w * M + 1j * w * C
    rhs = bk + 1j * w * bc
    try:
        x = np.linalg.solve(Z, rhs)
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(x)):
        return None
    # Z and b scaled to integers by one power of two: K - w^2 M, w C, b_k, w b_c
    wn, wd = float(w).as_integer_ratio()
    ew = wd.bit_length() - 1
    Kn, ek = _dyadic(K.ravel())
    Mn, em = _dyadic(M.ravel())
    Cn, ec = _dyadic(C.ravel())
    bkn, ebk = _dyadic(bk)
    bcn, ebc = _dyadic(bc)
    E = max(ek, em + 2 * ew, ec + ew, ebk, ebc + ew)
    Ar = np.array([(k << (E - ek)) - ((wn * wn * m) << (E - em - 2 * ew))
                   for k, m in zip(Kn, Mn, strict=True)], dtype=object).reshape(n, n)
    Ai = np.array([(wn * c) << (E - ec - ew) for c in Cn], dtype=object).reshape(n, n)
    Br = np.array([b << (E - ebk) for b in bkn], dtype=object)
    Bi = np.array([(wn * b) << (E - ebc - ew) for b in bcn], dtype=object)
    den = 1 << E                       # Z = (Ar + i Ai) / 2^E, b = (Br + i Bi) / 2^E
    Xr, ex = _dyadic(x.real)
    Xi, exi = _dyadic(x.imag)
    ex_ = max(ex, exi)
    Xr = np.array([v << (ex_ - ex) for v in Xr], dtype=object)
    Xi = np.array([v << (ex_ - exi) for v in Xi], dtype=object)
    ex = ex_
    scale = float(np.max(np.abs(x))) or 1.0
    prev = math.inf
    for _ in range(rounds):
        # exact residual (b - Z x) * 2^(E + ex), rounded once to doubles
        Rr = (Br << ex) - (Ar.dot(Xr) - Ai.dot(Xi))
        Ri = (Bi << ex) - (Ar.dot(Xi) + Ai.dot(Xr))
        d = den << ex
        res = np.array([complex(int(a) / d, int(b) / d) for a, b in zip(Rr, Ri, strict=True)])
        dx = np.linalg.solve(Z, res)
        if not np.all(np.isfinite(dx)):
            return None
        step = float(np.max(np.abs(dx)))
        if step == 0.0:
            break
        if step > 0.9 * prev:
            return None                 # cond(Z) eps >= 1: the corrections do not contract
        prev = step
        Dr, er = _dyadic(dx.real)
        Di, ei = _dyadic(dx.imag)
        new = max(ex, er, ei)
        Xr = np.array([(a << (new - ex)) + (b << (new - er)) for a, b in zip(Xr, Dr, strict=True)],
                      dtype=object)
        Xi = np.array([(a << (new - ex)) + (b << (new - ei)) for a, b in zip(Xi, Di, strict=True)],
                      dtype=object)
        ex = new
        if step <= EXACT_STEP_RTOL * scale:
            break
    else:
        return None
    d = 1 << ex
    hi = np.array([complex(int(a) / d, int(b) / d) for a, b in zip(Xr, Xi, strict=True)])
    lo = np.array([complex((int(a) - _exact_int(v.real, ex)) / d,
                           (int(b) - _exact_int(v.imag, ex)) / d)
                   for a, b, v in zip(Xr, Xi, hi, strict=True)])
    return hi.astype(np.clongdouble) + lo.astype(np.clongdouble)


def _exact_solve(M, C, K, bk, bc, w, max_dofs=16):
    """``Z(w) x = b_k + i w b_c`` solved in exact rational arithmetic, rounded once (for
    small models where even exact residuals do not make the refinement contract)."""
    from fractions import Fraction as F

    n = M.shape[0]
    if n > max_dofs:
        return None
    wf = F(float(w))
    A = [[(F(float(K[i, j])) - wf * wf * F(float(M[i, j])), wf * F(float(C[i, j])))
          for j in range(n)] + [(F(float(bk[i])), wf * F(float(bc[i])))] for i in range(n)]

    def mul(a, b):
        return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])

    def div(a, b):
        d = b[0] * b[0] + b[1] * b[1]
        return ((a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d)

    for c in range(n):
        piv = next((i for i in range(c, n) if A[i][c] != (0, 0)), None)
        if piv is None:
            return None                                   # exactly singular
        A[c], A[piv] = A[piv], A[c]
        for i in range(c + 1, n):
            if A[i][c] != (0, 0):
                f = div(A[i][c], A[c][c])
                A[i] = [(a[0] - mul(f, b)[0], a[1] - mul(f, b)[1])
                        for a, b in zip(A[i], A[c], strict=True)]
    x = [None] * n
    for i in reversed(range(n)):
        acc = A[i][n]
        for j in range(i + 1, n):
            t = mul(A[i][j], x[j])
            acc = (acc[0] - t[0], acc[1] - t[1])
        x[i] = div(acc, A[i][i])
    hi = np.array([complex(float(a), float(b)) for a, b in x])
    lo = np.array([complex(float(a - F(v.real)), float(b - F(v.imag)))
                   for (a, b), v in zip(x, hi, strict=True)])
    return hi.astype(np.clongdouble) + lo.astype(np.clongdouble)


def _exact_int(v, e):
    """``v * 2**e`` as an integer (``v`` a double representable at that scale)."""
    n, d = float(v).as_integer_ratio()
    return (n << e) // d


def _refined_static(K, bk, cd, dd, rounds=3):
    """``cd K^-1 bk + dd`` by a solve refined with extended-precision residuals (``None``
    where K is singular to working precision)."""
    try:
        x = np.linalg.solve(K, bk).astype(np.longdouble)
        bl, Kl = bk.astype(np.longdouble), K.astype(np.longdouble)
        for _ in range(rounds):
            x = x + np.linalg.solve(K, (bl - Kl @ x).astype(float))
    except np.linalg.LinAlgError:
        return None
    val = complex(cd.astype(np.longdouble) @ x) + dd
    return val if np.isfinite(val) else None
