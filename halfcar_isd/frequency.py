r"""Frequency responses: the admittance matrix and exact FRF peaks.

The admittance (receptance) matrix of the paper (eq. 8-9) is the inverse of the
dynamic stiffness,

.. math:: Z(\omega) = -\omega^2 M + i\omega C + K, \qquad X = Z(\omega)^{-1} F_0 ,

and its entry ``[0, 0]`` is the body displacement per unit force on the body
(m/N), the quantity mapped in the paper's Fig. 2.

:func:`frf_peak` finds :math:`\max_{\omega_{min} \le \omega \le \omega_{max}} |H(i\omega)|`
of any input/output channel exactly (not on a frequency grid). With the state
matrices of eq. (10) diagonalised, :math:`A = V \operatorname{diag}(p) V^{-1}`,

.. math::
    H(i\omega) = D + i\omega E + \sum_i \frac{r_i}{i\omega - p_i}, \qquad
    r_i = (C V)_i\,(V^{-1} B)_i ,

where :math:`E` is the road-velocity feedthrough of a damped tire (zero
otherwise). :math:`g(\omega) = |H|^2` and its derivatives are then analytic,

.. math::
    g' = 2\,\mathrm{Re}(\bar H H'), \quad g'' = 2\,(|H'|^2 + \mathrm{Re}(\bar H H'')),
    \quad H' = iE - i\sum_i \frac{r_i}{(i\omega - p_i)^2}, \quad
    H'' = -2\sum_i \frac{r_i}{(i\omega - p_i)^3} .

The poles tell where to look: :math:`g` is sampled on a coarse uniform grid plus
a cluster of points around every :math:`|\mathrm{Im}\,p_i|` spaced on the
resonance half-width :math:`|\mathrm{Re}\,p_i|` (so a mode with damping ratio
0.001 is resolved as well as one with 0.3), and the best local maxima, bracketed
by their neighbours, are refined by a safeguarded Newton/bisection iteration on
:math:`g' = 0`. Both ends of the interval are candidates (``omega = 0`` is the
static compliance). A mode with (numerically) zero damping inside the interval
whose residue is not zero gives an infinite peak and a warning naming the mode.

Points whose eigenvector matrix is ill-conditioned (near-defective, repeated
eigenvalues) or whose mass matrix is singular (a massless internal strut node)
are handled one by one: poles from the generalized eigenproblem of the
linearisation, :math:`|H|` from direct solves of :math:`Z(\omega)`, and bounded
Brent refinement.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .mck import MCK

__all__ = ["Admittance", "admittance_matrix", "frf_peak"]

#: coarse uniform samples of [omega_min, omega_max]
_N_COARSE = 48
#: offsets of the samples around each pole, in units of its half-width |Re p|
_OFFSETS = np.array([0.0, 0.35, 0.8, 1.6, 3.5, 8.0, 20.0])
_OFFSETS = np.concatenate([-_OFFSETS[:0:-1], _OFFSETS])
#: extra samples next to omega_min, as fractions of the interval
_NEAR_MIN = np.array([1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2])
#: number of local maxima of the samples refined per point
_N_CAND = 3
#: eigenvector condition number above which a point is solved directly
_COND_MAX = 1e8
#: default number of grid points per chunk (bounded memory)
CHUNK = 2048


# ------------------------------------------------------------------------------- helpers ---
def _as_mck(model, where, message=None):
    """The direct M, C, K model of a vehicle model (or an MCK itself)."""
    if isinstance(model, MCK):
        return model
    if hasattr(model, "matrices"):
        return model.matrices()
    message = message or f"{where}() needs a HalfCar, QuarterCar or MCK model"
    raise TypeError(f"{message}; got {type(model).__name__}")


def _check_omega_range(omega_min, omega_max):
    for name, v in (("omega_min", omega_min), ("omega_max", omega_max)):
        if isinstance(v, (bool, np.bool_)) or not np.isscalar(v) or np.iscomplexobj(v):
            raise TypeError(f"{name} must be a real number in rad/s; got {v!r}")
        if not math.isfinite(float(v)):
            raise ValueError(f"{name} must be finite (rad/s); got {v!r}")
    omega_min, omega_max = float(omega_min), float(omega_max)
    if omega_max <= 0:
        raise ValueError(f"omega_max must be > 0 rad/s; got {omega_max:g}")
    if omega_min < 0:
        raise ValueError(f"omega_min must be >= 0 rad/s; got {omega_min:g}")
    if omega_min >= omega_max:
        raise ValueError(f"omega_min must be < omega_max; got omega_min={omega_min:g}, "
                         f"omega_max={omega_max:g} rad/s")
    return omega_min, omega_max


def _check_omega(omega):
    w = np.asarray(omega)
    if np.iscomplexobj(w) or w.dtype.kind not in "biuf":
        raise TypeError(f"omega must be real frequencies in rad/s; got {omega!r}")
    w = np.asarray(w, dtype=float)
    if w.ndim > 1:
        raise ValueError(f"omega must be a scalar or 1-D array (rad/s); got shape {w.shape}")
    w = w.reshape(-1)
    if w.size == 0:
        raise ValueError("omega must not be empty (rad/s)")
    if not np.all(np.isfinite(w)):
        raise ValueError(f"omega must be finite (rad/s); got {np.array2string(w, threshold=6)}")
    return w


def _signal(name, pool, kind):
    if not isinstance(name, str):
        raise TypeError(f"{kind} must be a signal name (str); got {name!r}")
    if name not in pool:
        raise ValueError(f"unknown {kind} {name!r}; available: {', '.join(pool)}")
    return pool.index(name)


def _flat(mck):
    """The model with its grid flattened to one axis (views where possible)."""
    N = mck.size
    fields = {f: getattr(mck, f).reshape((N,) + getattr(mck, f).shape[-2:])
              for f in MCK._FIELDS}
    from dataclasses import replace

    return replace(mck, **fields)


# ----------------------------------------------------------------------- admittance matrix ---
class Admittance(np.ndarray):
    """Admittance matrix :math:`Z(\\omega)^{-1}` with DOF labels (an ``ndarray``).

    Shape ``(*grid, len(omega), ndof, ndof)``. Index by position as usual, or by
    DOF names: ``Zi['zs', 'zs']`` is the body receptance over frequency.

    Attributes
    ----------
    dofs : tuple of str
        Labels of the last two axes.
    omega : ndarray
        Angular frequencies, rad/s.

    Examples
    --------
    >>> from halfcar_isd import paper_model
    >>> Zi = admittance_matrix(paper_model(), [0.0, 5.0])
    >>> Zi['zs', 'zs'].shape, Zi.index('zn_f1')
    ((2,), 4)
    """

    def __new__(cls, array, dofs, omega):
        obj = np.asarray(array).view(cls)
        obj.dofs = tuple(dofs)
        obj.omega = np.asarray(omega, dtype=float)
        return obj

    def __array_finalize__(self, obj):
        self.dofs = getattr(obj, "dofs", ())
        self.omega = getattr(obj, "omega", None)

    def _is_full(self):
        n = len(self.dofs)
        return self.ndim >= 2 and self.shape[-2:] == (n, n)

    def __getitem__(self, key):
        if (isinstance(key, tuple) and len(key) == 2
                and all(isinstance(k, str) for k in key)):
            i, j = (self.index(k) for k in key)
            return np.asarray(self)[..., i, j]
        out = super().__getitem__(key)
        if isinstance(out, Admittance) and not out._is_full():
            return out.view(np.ndarray)
        return out

    def index(self, dof):
        """Position of a DOF label."""
        if dof not in self.dofs:
            raise ValueError(f"unknown DOF {dof!r}; available: {', '.join(self.dofs)}")
        return self.dofs.index(dof)

    def __reduce__(self):  # pickling keeps the labels
        rec = super().__reduce__()
        return (rec[0], rec[1], (*rec[2], self.dofs, self.omega))

    def __setstate__(self, state):
        *base, self.dofs, self.omega = state
        super().__setstate__(tuple(base))


def admittance_matrix(model, omega):
    r"""Admittance matrix :math:`Z(\omega)^{-1}` of the paper (eq. 8-9).

    .. math:: Z(\omega) = -\omega^2 M + i\omega C + K, \qquad X = Z(\omega)^{-1} F_0

    Entry :math:`[j, k]` is the displacement amplitude of DOF ``j`` (m or rad) per
    unit generalized force on DOF ``k`` (N or N m), including the internal strut
    nodes (``zn_f1``, ... the paper's :math:`z_{bf}, z_{br}`).

    Parameters
    ----------
    model : HalfCar or QuarterCar or MCK
        Vehicle model; array-valued parameters give a grid of matrices.
    omega : float or array_like
        Angular frequencies, rad/s.

    Returns
    -------
    Admittance
        Complex array of shape ``(*grid, len(omega), ndof, ndof)`` with attributes
        ``dofs`` and ``omega``; ``Zi['zs', 'zs']`` selects an entry by DOF names.

    Examples
    --------
    >>> import numpy as np
    >>> from halfcar_isd import paper_model
    >>> Zi = admittance_matrix(paper_model(), np.linspace(0, 50, 6))
    >>> Zi.shape, Zi.dofs[:2]
    ((6, 6, 6), ('zs', 'theta'))
    >>> round(float(abs(Zi['zs', 'zs'][0])) * 1e6, 3)    # static compliance, um/N
    25.227
    """
    mck = _as_mck(model, "admittance_matrix")
    w = _check_omega(omega)
    with np.errstate(all="ignore"):
        Zi = mck.admittance(w)
    return Admittance(Zi, mck.dofs, w)


# ------------------------------------------------------------------------- peak machinery ---
def _modal_eval(p, r, d, e, w, order=0):
    """H and (optionally) its first two w-derivatives at w (N, k), modal form."""
    jw = 1j * w
    q = jw[:, :, None] - p[:, None, :]
    np.reciprocal(q, out=q)
    t = q * r[:, None, :]
    H = d[:, None] + jw * e[:, None] + t.sum(axis=2)
    if not order:
        return H, None, None
    t *= q
    H1 = 1j * e[:, None] - 1j * t.sum(axis=2)
    H2 = None
    if order > 1:
        t *= q
        H2 = -2.0 * t.sum(axis=2)
    return H, H1, H2


def _samples(p, wmin, wmax):
    """Sample frequencies per point (N, k), sorted: coarse grid plus pole clusters.

    Only the upper half of the poles by imaginary part get a cluster (the lower half
    are the conjugates, whose clusters would fall below 0); a few geometric samples
    next to ``wmin`` stand in for the clusters of real poles left out.
    """
    N, ns = p.shape
    h = ns - ns // 2
    top = np.take_along_axis(p, np.argsort(-p.imag, axis=1)[:, :h], axis=1)
    scale = np.maximum(np.abs(top), 1e-300)
    sig = np.maximum(np.abs(top.real), 1e-9 * scale)
    clusters = (np.abs(top.imag)[:, :, None] + sig[:, :, None] * _OFFSETS).reshape(N, -1)
    fixed = np.concatenate([np.linspace(wmin, wmax, _N_COARSE),
                            wmin + (wmax - wmin) * _NEAR_MIN])
    S = np.concatenate([np.broadcast_to(fixed, (N, fixed.size)), clusters], axis=1)
    return np.sort(np.clip(S, wmin, wmax), axis=1)


def _neighbours(S):
    """Indices of the previous smaller and next larger sample (S sorted along axis 1).

    Repeated poles (a symmetric half car has every eigenvalue twice) give repeated
    samples; brackets must span distinct frequencies.
    """
    N, K = S.shape
    ar = np.arange(K)
    new = np.ones((N, K), bool)
    span = S[:, -1:] - S[:, :1]
    new[:, 1:] = S[:, 1:] > S[:, :-1] + 1e-9 * np.maximum(span, 1e-300)
    first = np.maximum.accumulate(np.where(new, ar, 0), axis=1)     # start of each run
    J = np.where(new, ar, K)
    nxt = np.minimum.accumulate(J[:, ::-1], axis=1)[:, ::-1]
    nxt = np.concatenate([nxt[:, 1:], np.full((N, 1), K)], axis=1)
    return new, np.maximum(first - 1, 0), np.minimum(nxt, K - 1)


def _candidates(S, G):
    """Largest local maxima of G along axis 1: indices and their neighbours (-1: none)."""
    new, prv, nxt = _neighbours(S)
    gp = np.take_along_axis(G, prv, axis=1)
    gn = np.take_along_axis(G, nxt, axis=1)
    val = np.where(new & (G >= gp) & (G >= gn), G, -np.inf)
    k = min(_N_CAND, G.shape[1])
    idx = np.argpartition(-val, k - 1, axis=1)[:, :k]
    ok = np.isfinite(np.take_along_axis(val, idx, axis=1))
    lo = np.take_along_axis(prv, idx, axis=1)
    hi = np.take_along_axis(nxt, idx, axis=1)
    return np.where(ok, idx, -1), lo, hi


def _refine_modal(p, r, d, e, lo, hi, w0, iters=60):
    """Safeguarded Newton/bisection on g'(w) = 0 in [lo, hi]; vectorised over rows."""
    def gprime(w):
        H, H1, H2 = _modal_eval(p, r, d, e, w[:, None], order=2)
        H, H1, H2 = H[:, 0], H1[:, 0], H2[:, 0]
        g1 = 2.0 * (np.conj(H) * H1).real
        g2 = 2.0 * (np.abs(H1) ** 2 + (np.conj(H) * H2).real)
        return g1, g2

    g1_lo, _ = gprime(lo)
    g1_hi, _ = gprime(hi)
    g1_0, _ = gprime(w0)
    # keep the half bracket in which g' changes sign from + to -
    up = g1_0 > 0
    lo = np.where(up, w0, lo)
    hi = np.where(up, hi, w0)
    g1_lo = np.where(up, g1_0, g1_lo)
    g1_hi = np.where(up, g1_hi, g1_0)
    active = (g1_lo > 0) & (g1_hi < 0) & (hi > lo)
    w = np.where(active, 0.5 * (lo + hi), w0)
    lo, hi = lo.copy(), hi.copy()
    for _ in range(iters):
        a = np.flatnonzero(active)
        if a.size == 0:
            break
        wa, la, ha = w[a], lo[a], hi[a]
        H, H1, H2 = _modal_eval(p[a], r[a], d[a], e[a], wa[:, None], order=2)
        H, H1, H2 = H[:, 0], H1[:, 0], H2[:, 0]
        g1 = 2.0 * (np.conj(H) * H1).real
        g2 = 2.0 * (np.abs(H1) ** 2 + (np.conj(H) * H2).real)
        pos = g1 > 0
        la = np.where(pos, wa, la)
        ha = np.where(pos, ha, wa)
        with np.errstate(all="ignore"):
            wn = wa - g1 / g2
        ok = (g2 < 0) & (wn > la) & (wn < ha)
        done = ok & (np.abs(wn - wa) <= 1e-12 * np.maximum(np.abs(wa), 1.0))
        w[a] = np.where(ok, wn, 0.5 * (la + ha))
        lo[a], hi[a] = la, ha
        narrow = (ha - la) <= 4 * np.finfo(float).eps * np.maximum(np.abs(wa), 1.0)
        active[a] = ~(done | narrow)
    return w  # rows without a +/- bracket return w0 (the caller compares values)


def _undamped_mask(p, r, Anorm, wmin, wmax):
    """Poles (N, ns) on the imaginary axis, inside the interval, with a non-zero residue."""
    on_axis = np.abs(p.real) <= 1e-11 * Anorm[:, None]
    inside = (np.abs(p.imag) >= wmin) & (np.abs(p.imag) <= wmax)
    rscale = np.max(np.abs(r), axis=1, keepdims=True)
    visible = np.abs(r) > 1e-8 * rscale
    return on_axis & inside & visible, on_axis & ~visible


def _search_modal(p, r, d, e, wmin, wmax):
    """Exact peak of |H| on [wmin, wmax] from modal data; rows are grid points."""
    S = _samples(p, wmin, wmax)
    with np.errstate(all="ignore"):
        H, _, _ = _modal_eval(p, r, d, e, S)
    G = np.abs(H) ** 2
    G = np.where(np.isfinite(G), G, -np.inf)
    idx, ilo, ihi = _candidates(S, G)
    N, k = idx.shape
    rows = np.repeat(np.arange(N), k)
    kk = idx.reshape(-1)
    valid = kk >= 0
    kk = np.where(valid, kk, 0)
    w0 = S[rows, kk]
    lo = S[rows, ilo.reshape(-1)]
    hi = S[rows, ihi.reshape(-1)]
    pr, rr, dr, er = (np.repeat(a, k, axis=0) for a in (p, r, d, e))
    with np.errstate(all="ignore"):
        wr = _refine_modal(pr, rr, dr, er, lo, hi, w0)
        cand_w = np.stack([wr, w0], axis=1)                 # refined and sampled
        Hc, _, _ = _modal_eval(pr, rr, dr, er, cand_w)
    gc = np.abs(Hc) ** 2
    gc = np.where(np.isfinite(gc) & valid[:, None], gc, -np.inf)
    j = np.argmax(gc, axis=1)
    g_best = gc[np.arange(N * k), j].reshape(N, k)
    w_best = cand_w[np.arange(N * k), j].reshape(N, k)
    jj = np.argmax(g_best, axis=1)
    g = g_best[np.arange(N), jj]
    w = w_best[np.arange(N), jj]
    return np.sqrt(np.maximum(g, 0.0)), w


def _fallback_point(h, poles, wmin, wmax):
    """Peak of |h(w)| for one point from direct evaluations (h vectorised over w)."""
    from scipy.optimize import minimize_scalar

    poles = np.asarray(poles, complex).reshape(1, -1)
    if poles.size == 0:
        poles = np.zeros((1, 1), complex) - 1.0
    S = _samples(poles, wmin, wmax)[0]
    with np.errstate(all="ignore"):
        G = np.abs(h(S)) ** 2
    G = np.where(np.isfinite(G), G, -np.inf)
    idx, ilo, ihi = (a[0] for a in _candidates(S[None], G[None]))
    best_g, best_w = -np.inf, wmin
    for k, klo, khi in zip(idx, ilo, ihi, strict=True):
        if k < 0:
            continue
        lo, hi = S[klo], S[khi]
        cands = [(G[k], S[k])]
        if hi > lo:
            res = minimize_scalar(lambda w: -float(np.abs(h(np.array([w]))[0]) ** 2),
                                  bounds=(lo, hi), method="bounded",
                                  options={"xatol": 1e-12 * max(hi, 1.0), "maxiter": 500})
            cands.append((-res.fun, float(res.x)))
        for gv, wv in cands:
            if gv > best_g:
                best_g, best_w = gv, wv
    return math.sqrt(max(best_g, 0.0)), best_w


def _dominant(vec, labels):
    return labels[int(np.argmax(np.abs(vec)))] if len(labels) else "?"


class _Peaks:
    """Accumulates peak results and the undamped-mode notes of a batched search."""

    def __init__(self, N):
        self.peak = np.empty(N)
        self.omega = np.empty(N)
        self.undamped = []          # (flat index, omega, dominant label)


def _mck_point_fallback(m1, ii, oo, wmin, wmax, out, flat):
    """One grid point by direct Z solves (singular M or near-defective modes)."""
    import scipy.linalg

    n = m1.ndof
    M, C, K = m1.M[0], m1.C[0], m1.K[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
    E = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    lam, vec = scipy.linalg.eig(A, E)
    fin = np.isfinite(lam) & (np.abs(lam) < 1e12)
    lam, vec = lam[fin], vec[:n, fin]

    def h(w):
        w = np.asarray(w, float)
        jw = 1j * w[:, None, None]
        Z = -(w[:, None, None] ** 2) * M + jw * C + K
        rhs = (m1.Bk[0][:, ii] + jw[:, :, 0] * m1.Bc[0][:, ii])[..., None]
        X = np.linalg.solve(Z, rhs)[..., 0]
        row = m1.Cd[0][oo] + jw[:, :, 0] * m1.Cv[0][oo] - (w[:, None] ** 2) * m1.Ca[0][oo]
        return (np.sum(row * X, axis=-1) + m1.Dd[0][oo, ii]
                + 1j * w * m1.Dv[0][oo, ii])

    scale = max(np.abs(A).max(), 1.0)
    for lk, vk in zip(lam, vec.T, strict=True):
        wk = abs(lk.imag)
        if abs(lk.real) <= 1e-11 * scale and wmin <= wk <= wmax:
            # resonant if |h| grows like 1/delta^2 approaching the pole
            wa = np.array([wk * (1 + 1e-7) + 1e-9, wk * (1 + 1e-4) + 1e-6])
            with np.errstate(all="ignore"):
                try:
                    ga = np.abs(h(wa)) ** 2
                except np.linalg.LinAlgError:
                    ga = np.array([np.inf, 1.0])
            if not np.isfinite(ga[0]) or ga[0] > 1e4 * ga[1]:
                out.peak[flat], out.omega[flat] = np.inf, wk
                out.undamped.append((flat, wk, _dominant(vk, m1.dofs)))
                return
    out.peak[flat], out.omega[flat] = _fallback_point(h, lam, wmin, wmax)


def _channel_state(g, ii, oo):
    r"""State matrices of eq. (10) for one channel, batched over a flat grid.

    :meth:`MCK.state_matrices` of the channel, squeezed: ``A (N, 2n, 2n)``,
    ``B (N, 2n)``, ``C (N, 2n)``, ``D (N,)`` and the improper road-velocity
    feedthrough ``E (N,)`` that state form cannot hold.
    """
    sub = g.select(g.inputs[ii], g.outputs[oo])
    A, B, C, D, E = sub.state_matrices(warn=False, improper=True)
    return A, B[..., 0], C[..., 0, :], D[..., 0, 0], E[..., 0, 0]


def _peaks_mck(mck, ii, oo, wmin, wmax, chunk=CHUNK, progress=None):
    """Batched exact peaks of channel (oo, ii) over the flattened grid of ``mck``."""
    fl = _flat(mck)
    N = fl.size
    out = _Peaks(N)
    n = fl.ndof
    for start in range(0, N, chunk):
        sel = np.arange(start, min(start + chunk, N))
        sub = fl.take(sel)
        # M is symmetric positive semi-definite: singular <=> tiny smallest eigenvalue
        ev = np.linalg.eigvalsh(sub.M)
        good = ev[:, 0] > 1e-12 * np.maximum(ev[:, -1], 1e-300)
        slow = list(sel[~good])
        if good.any():
            g = sub.take(np.flatnonzero(good)) if not good.all() else sub
            gsel = sel[good]
            A, B, Cm, D, Ev = _channel_state(g, ii, oo)
            p, V = np.linalg.eig(A)
            try:
                Vi = np.linalg.inv(V)
                cond = np.linalg.norm(V, axis=(1, 2)) * np.linalg.norm(Vi, axis=(1, 2))
            except np.linalg.LinAlgError:
                Vi = np.zeros_like(V)
                cond = np.full(len(gsel), np.inf)
                for k in range(len(gsel)):
                    try:
                        Vi[k] = np.linalg.inv(V[k])
                        cond[k] = np.linalg.norm(V[k]) * np.linalg.norm(Vi[k])
                    except np.linalg.LinAlgError:
                        pass
            ok = np.isfinite(cond) & (cond < _COND_MAX)
            slow += list(gsel[~ok])
            if ok.any():
                p, V, Vi = p[ok], V[ok], Vi[ok]
                r = np.einsum("kj,kji->ki", Cm[ok], V) * np.einsum("kij,kj->ki", Vi, B[ok])
                d, e = D[ok].astype(complex), Ev[ok].astype(complex)
                Anorm = np.linalg.norm(A[ok], axis=(1, 2))
                und, hidden = _undamped_mask(p, r, Anorm, wmin, wmax)
                r = np.where(und | hidden, 0.0, r)          # searched without them
                pk, wk = _search_modal(p, r, d, e, wmin, wmax)
                idx = gsel[ok]
                bad = und.any(axis=1)
                for k in np.flatnonzero(bad):
                    i = int(np.flatnonzero(und[k])[np.argmin(np.abs(p[k, und[k]].imag))])
                    wk[k] = abs(p[k, i].imag)
                    out.undamped.append((int(idx[k]), wk[k], _dominant(V[k, n:, i], fl.dofs)))
                pk = np.where(bad, np.inf, pk)
                out.peak[idx], out.omega[idx] = pk, wk
        for flat in slow:
            _mck_point_fallback(fl.take([flat]), ii, oo, wmin, wmax, out, int(flat))
        if progress is not None:
            progress(min(start + chunk, N), N)
    return out


def _peaks_ss(sys, ii, oo, wmin, wmax):
    """Exact peak of one channel of a python-control StateSpace."""
    A, B, C, D = (np.asarray(x, float) for x in (sys.A, sys.B, sys.C, sys.D))
    out = _Peaks(1)
    labels = tuple(sys.state_labels)
    if A.shape[0] == 0:
        out.peak[0], out.omega[0] = abs(D[oo, ii]), wmin
        return out
    p, V = np.linalg.eig(A)
    try:
        Vi = np.linalg.inv(V)
        cond = np.linalg.norm(V) * np.linalg.norm(Vi)
    except np.linalg.LinAlgError:
        cond = np.inf
    if cond < _COND_MAX:
        r = ((C[oo] @ V) * (Vi @ B[:, ii]))[None]
        und, hidden = _undamped_mask(p[None], r, np.array([np.linalg.norm(A)]), wmin, wmax)
        if und.any():
            i = int(np.flatnonzero(und[0])[np.argmin(np.abs(p[und[0]].imag))])
            out.peak[0], out.omega[0] = np.inf, abs(p[i].imag)
            out.undamped.append((0, abs(p[i].imag), _dominant(V[:, i], labels)))
            return out
        r = np.where(hidden, 0.0, r)
        pk, wk = _search_modal(p[None], r, np.array([D[oo, ii]], complex),
                               np.zeros(1, complex), wmin, wmax)
        out.peak[0], out.omega[0] = pk[0], wk[0]
        return out

    def h(w):
        jw = 1j * np.asarray(w, float)
        X = np.linalg.solve(jw[:, None, None] * np.eye(len(A)) - A, B[:, ii])
        return X @ C[oo] + D[oo, ii]

    n = len(A)
    for lk, vk in zip(p, V.T, strict=True):
        wk = abs(lk.imag)
        if abs(lk.real) <= 1e-11 * max(np.abs(A).max(), 1.0) and wmin <= wk <= wmax:
            wa = np.array([wk * (1 + 1e-7) + 1e-9, wk * (1 + 1e-4) + 1e-6])
            with np.errstate(all="ignore"):
                ga = np.abs(h(wa)) ** 2
            if not np.isfinite(ga[0]) or ga[0] > 1e4 * ga[1]:
                out.peak[0], out.omega[0] = np.inf, wk
                out.undamped.append((0, wk, _dominant(vk, labels[:n])))
                return out
    out.peak[0], out.omega[0] = _fallback_point(h, p, wmin, wmax)
    return out


def _warn_undamped(notes, input, output, wmin, wmax, where, describe=None, stacklevel=3):
    if not notes:
        return
    flat, w, dof = notes[0]
    at = f" at {describe(flat)}" if describe is not None else ""
    more = f" ({len(notes)} grid points in all)" if len(notes) > 1 else ""
    warnings.warn(
        f"{where}: undamped mode at {w:.6g} rad/s ({w / (2 * np.pi):.4g} Hz, dominant DOF "
        f"{dof!r}){at} inside [{wmin:g}, {wmax:g}] rad/s: the peak of |{output}/{input}| is "
        f"infinite{more}", RuntimeWarning, stacklevel=stacklevel)


def frf_peak(model, input="F_s", output="zs", omega_max=50.0, omega_min=0.0):
    r"""Exact peak of an FRF magnitude over a frequency interval.

    .. math::
        \hat H = \max_{\omega_{min} \le \omega \le \omega_{max}} |H(i\omega)|,
        \qquad \hat\omega = \arg\max

    found from the poles and residues of the channel (see the module notes), not
    on a frequency grid: relative error well below 1e-6 also for damping ratios
    below 0.005, peaks at either end of the interval (``omega = 0`` is the static
    compliance :math:`[K^{-1}]`), and undamped modes inside the interval, which
    give ``inf`` with a :class:`RuntimeWarning` naming the mode.

    With the defaults (``F_s`` to ``zs``) this is the peak of
    :math:`|[Z(\omega)^{-1}]_{00}|` mapped in the paper's Fig. 2.

    Parameters
    ----------
    model : HalfCar or QuarterCar or MCK or control.StateSpace
        Vehicle model (array-valued parameters give arrays of peaks, one per grid
        point) or any python-control state-space system with named signals.
    input, output : str
        Signal names, e.g. ``'zr_f'``, ``'F_s'`` and ``'zs'``, ``'body_acc'``,
        ``'tire_f'``.
    omega_max : float
        Upper end of the interval, rad/s (> 0). Default 50.
    omega_min : float
        Lower end, rad/s (>= 0, < omega_max). Default 0.

    Returns
    -------
    peak : float or ndarray
        Peak magnitude in output units per input unit (e.g. m/N).
    omega_peak : float or ndarray
        Frequency of the peak, rad/s.

    Examples
    --------
    >>> from halfcar_isd import paper_model
    >>> peak, w = frf_peak(paper_model(k1=22e3, c=1100.0, b=220.0), 'F_s', 'zs', 50.0)
    >>> round(peak * 1e6, 3), round(w, 3)              # um/N, rad/s
    (107.913, 5.255)
    """
    wmin, wmax = _check_omega_range(omega_min, omega_max)
    try:
        import control as ct
    except ImportError:  # pragma: no cover - control is a dependency
        ct = None
    if ct is not None and isinstance(model, ct.LTI) and not isinstance(model, ct.StateSpace):
        model = ct.ss(model)
    if ct is not None and isinstance(model, ct.StateSpace):
        if not model.isctime():
            raise ValueError("frf_peak() needs a continuous-time system")
        ii = _signal(input, tuple(model.input_labels), "input")
        oo = _signal(output, tuple(model.output_labels), "output")
        out = _peaks_ss(model, ii, oo, wmin, wmax)
        _warn_undamped(out.undamped, input, output, wmin, wmax, "frf_peak")
        return float(out.peak[0]), float(out.omega[0])
    mck = _as_mck(model, "frf_peak")
    ii = _signal(input, mck.inputs, "input")
    oo = _signal(output, mck.outputs, "output")
    out = _peaks_mck(mck, ii, oo, wmin, wmax)
    shape = mck.shape
    describe = None
    if shape != ():
        def describe(flat):
            return f"grid index {np.unravel_index(flat, shape)}"
    _warn_undamped(out.undamped, input, output, wmin, wmax, "frf_peak", describe)
    if shape == ():
        return float(out.peak[0]), float(out.omega[0])
    return out.peak.reshape(shape), out.omega.reshape(shape)
