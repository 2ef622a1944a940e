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
linearisation, :math:`|H|` from refined direct solves of :math:`Z(\omega)` (band or
sparse LU for large sparse models), each distinct frequency once, and a derivative-free
zoom that stops where the maximum is flat to rounding.
"""

from __future__ import annotations

import math
import numbers
import warnings

import numpy as np

from .._base.linalg import balance
from ..vehicles.firstorder import first_order
from ..vehicles.mck import MCK
from .exactmodes import undamped_modes
from .lowfreq import TOL as LOW_TOL
from .lowfreq import static_limit

__all__ = ["Admittance", "admittance_matrix", "frf_peak"]

#: coarse uniform samples of [omega_min, omega_max]
_N_COARSE = 20
#: geometric samples of [omega_min, omega_max]
_N_LOG = 28
#: offsets of the samples around each pole, in units of its half-width |Re p|
_OFFSETS = np.array([0.0, 0.35, 0.8, 1.6, 3.5, 8.0, 20.0])
_OFFSETS = np.concatenate([-_OFFSETS[:0:-1], _OFFSETS])
#: number of local maxima of the samples refined per point
_N_CAND = 3
#: samples closer than this (relative) are merged into one
_MERGE = 1e-11
#: eigenvector condition number above which a point is solved directly
_COND_MAX = 1e8
_DROPPED_RTOL = 1e-9  # a dropped residue's largest effect |r|/|Re p| beyond this: direct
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
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real):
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
    if np.iscomplexobj(w) or w.dtype.kind not in "iuf":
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
    bad = ~np.all(np.isfinite(Zi), axis=(-1, -2))
    if np.any(bad):
        where = np.unique(np.broadcast_to(w, bad.shape)[bad])
        raise ValueError(
            f"Z(w) = -w^2 M + i w C + K is not representable in floating point at omega = "
            f"{np.array2string(where, threshold=4)} rad/s (w^2 M overflows); use smaller "
            "frequencies")
    return Admittance(Zi, mck.dofs, w)


# ------------------------------------------------------------------------- peak machinery ---
_EPS = np.finfo(float).eps
_TINY = np.finfo(float).tiny


def _modal_eval(p, r, d, e, w, order=0):
    """H and (optionally) its first two w-derivatives at w (N, k), modal form."""
    jw = 1j * w
    q = jw[:, :, None] - p[:, None, :]
    np.reciprocal(q, out=q)
    rv = r[:, :, None]                  # sums over poles as batched matrix products
    H = d[:, None] + jw * e[:, None] + (q @ rv)[..., 0]
    if not order:
        return H, None, None
    t = q * q
    H1 = 1j * e[:, None] - 1j * (t @ rv)[..., 0]
    H2 = None
    if order > 1:
        t *= q
        H2 = -2.0 * (t @ rv)[..., 0]
    return H, H1, H2


def _samples(p, wmin, wmax, width, level=None):
    """Sample frequencies per point (N, k), sorted.

    A uniform grid and a geometric grid of ``[wmin, wmax]`` (the geometric one from
    1e-3 of the slowest pole, so that every decade that holds a pole is sampled at any
    ``wmax``), plus a cluster around :math:`|\\mathrm{Im}\\,p|` of each pole of the upper
    half plane, spaced on its half-width ``width`` (:math:`|\\mathrm{Re}\\,p|`, at least the
    eigenvalue's rounding level), so that a damping ratio of 1e-6 is resolved as well as
    one of 0.3. ``level`` is the poles' rounding level (default ``width``): a pole within
    it of 0 is a zero pole (a free drift), which sets no frequency scale; a real pole
    (``|p| = width``) is not one.
    """
    N, ns = p.shape
    level = width if level is None else level
    lin = np.linspace(wmin, wmax, _N_COARSE)
    # zero poles (at their rounding level: a free drift) set no frequency scale
    mag = np.where(np.abs(p) > 1.01 * level, np.abs(p), np.inf)
    slow = np.min(mag, axis=1, initial=np.inf) if ns else np.full(N, np.inf)
    lo = np.clip(1e-3 * np.where(np.isfinite(slow), slow, wmax), max(wmin, 1e-300 * wmax),
                 wmax)
    lo = np.maximum(lo, wmin) if wmin > 0 else np.maximum(lo, wmax * 1e-300)
    t = np.linspace(0.0, 1.0, _N_LOG)
    geo = np.exp(np.log(lo)[:, None] + t * np.log(wmax / lo)[:, None])
    parts = [np.broadcast_to(lin, (N, lin.size)), geo]
    if ns:
        h = ns - ns // 2
        order = np.argsort(-p.imag, axis=1)[:, :h]
        top = np.take_along_axis(p, order, axis=1)
        sig = np.take_along_axis(width, order, axis=1)
        lev = np.take_along_axis(level, order, axis=1)
        cl = np.abs(top.imag)[:, :, None] + sig[:, :, None] * _OFFSETS
        # no cluster at the rounding level around a zero pole: there the FRF is only
        # known through its limit at w = 0
        cl = np.where((np.abs(top) > 1.01 * lev)[:, :, None], cl, wmax)
        parts.append(cl.reshape(N, -1))
    S = np.sort(np.clip(np.concatenate(parts, axis=1), wmin, wmax), axis=1)
    # samples within 1e-11 of each other become one value (the largest of the run, so
    # that wmax itself survives the rounding of the grids): brackets then span distinct
    # frequencies and equal samples have equal magnitudes
    K = S.shape[1]
    new = np.ones(S.shape, bool)
    new[:, 1:] = S[:, 1:] > S[:, :-1] * (1 + _MERGE)
    J = np.where(new, np.arange(K), K)
    nxt = np.minimum.accumulate(J[:, ::-1], axis=1)[:, ::-1]
    last = np.concatenate([nxt[:, 1:], np.full((S.shape[0], 1), K)], axis=1) - 1
    S = np.take_along_axis(S, last, axis=1)
    # ... except the first run, which is wmin itself (an end of the interval is reported
    # as that end, not one ulp inside it)
    S[S == S[:, :1]] = wmin
    return S


def _neighbours(S):
    """Indices of the previous smaller and next larger sample (S sorted along axis 1).

    Equal samples (merged by :func:`_samples`: repeated poles, a symmetric half car has
    every pole twice) are one sample; brackets span distinct frequencies.
    """
    N, K = S.shape
    ar = np.arange(K)
    new = np.ones((N, K), bool)
    new[:, 1:] = S[:, 1:] > S[:, :-1]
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


def _refine_modal(p, r, d, e, lo, hi, w0, iters=80):
    """Safeguarded Newton/bisection on g'(w) = 0 in [lo, hi]; vectorised over rows."""
    def gprime(w, rows=slice(None)):
        H, H1, H2 = _modal_eval(p[rows], r[rows], d[rows], e[rows], w[:, None], order=2)
        H, H1, H2 = H[:, 0], H1[:, 0], H2[:, 0]
        g1 = 2.0 * (np.conj(H) * H1).real
        g2 = 2.0 * (np.abs(H1) ** 2 + (np.conj(H) * H2).real)
        # a real channel has an even |H(iw)|^2: g'(0) = 0 exactly (its computed value is
        # rounding of the conjugate residues, which moved a static maximum to w = 4e-16);
        # the sign of g' just above 0 is that of g''(0)
        g1 = np.where(w == 0.0, np.sign(g2) * _TINY, g1)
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
        g1, g2 = gprime(wa, a)
        pos = g1 > 0
        la = np.where(pos, wa, la)
        ha = np.where(pos, ha, wa)
        with np.errstate(all="ignore"):
            wn = wa - g1 / g2
        ok = (g2 < 0) & (wn > la) & (wn < ha)
        done = ok & (np.abs(wn - wa) <= 1e-13 * np.abs(wa) + _TINY)
        w[a] = np.where(ok, wn, 0.5 * (la + ha))
        lo[a], hi[a] = la, ha
        narrow = (ha - la) <= 4 * _EPS * np.abs(wa) + _TINY
        active[a] = ~(done | narrow)
    return w  # rows without a +/- bracket return w0 (the caller compares values)


def _search_modal(p, r, d, e, wmin, wmax, width, level=None):
    """Exact peak of |H| on [wmin, wmax] from modal data; rows are grid points."""
    S = _samples(p, wmin, wmax, width, level)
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


class _Peaks:
    """Accumulates peak results and the notes (undamped modes, unsupported body)."""

    def __init__(self, N):
        self.peak = np.empty(N)
        self.omega = np.empty(N)
        self.undamped = []          # (flat index, omega, dominant label or None)
        self.light = []             # barely damped resonances (same fields)
        self.unresolved = []        # barely damped, narrower than doubles resolve (NaN)


def _dominant(vec, labels):
    if labels is None:
        return None
    n = len(labels)
    return labels[int(np.argmax(np.abs(vec[-n:])))] if n else None


def _eig_batch(A):
    """Eigenvalues, eigenvectors and the inverse eigenvector matrix (nan where singular)."""
    p, V = np.linalg.eig(A)
    try:
        Vi = np.linalg.inv(V)
    except np.linalg.LinAlgError:
        Vi = np.full_like(V, np.nan)
        for k in range(len(V)):
            try:
                Vi[k] = np.linalg.inv(V[k])
            except np.linalg.LinAlgError:
                pass
    return p, V, Vi


def _classify(A, B, C, p, V, Vi, wmin, wmax):
    r"""Residues and the pole classes of a batch of diagonalised channels.

    The rounding level of eigenvalue :math:`p_i` is :math:`\delta_i = 10\,n\,\epsilon
    \|A\|_F \kappa_i` with :math:`\kappa_i = \|v_i\|\,\|u_i\|` its condition number (right
    and left eigenvectors); that of a residue :math:`10\,n\,\epsilon\,\kappa_i \|C\| \|B\|`.
    A pole is *undamped* when :math:`|\mathrm{Re}\,p_i| \le \delta_i < |\mathrm{Im}\,p_i|`
    (zero within rounding, oscillating), a *zero pole* when :math:`|p_i| \le \delta_i`
    (a free drift); its residue is *visible* when it exceeds 1000 times its rounding
    level. Invisible residues are set to 0 (an unobservable drift, a mode hidden by
    symmetry: noise that would otherwise make a spurious peak next to an undamped pole).
    A slow real pole is neither: it is a creep, with a finite response.
    """
    ns = p.shape[1]
    kap = np.linalg.norm(V, axis=1) * np.linalg.norm(Vi, axis=2)
    Anorm = np.linalg.norm(A, axis=(1, 2))
    delta = 10 * ns * _EPS * Anorm[:, None] * kap
    r = np.einsum("kj,kji->ki", C, V) * np.einsum("kij,kj->ki", Vi, B)
    rnoise = 10 * ns * _EPS * kap * (np.linalg.norm(C, axis=1) * np.linalg.norm(B, axis=1))[:, None]
    r, rnoise, absorbed = _merge_repeated(p, r, rnoise, delta, kap)
    visible = np.abs(r) > 10 * rnoise
    zero = np.abs(p) <= delta
    osc = (np.abs(p.real) <= delta) & ~zero
    # an undamped pole is re-checked by direct solves (_resonance: does |h| grow towards
    # it?), so one whose residue is merely above its (safe, 10 n eps) rounding level goes
    # there: a body mode seen through a stiff tire has a residue ~1e-7 of |C||B|
    undamped = (osc & (np.abs(r) > rnoise) & (np.abs(p.imag) >= wmin)
                & (np.abs(p.imag) <= wmax))
    static = zero & visible & (wmin == 0.0)
    # what a dropped residue can still do: up to (|r| + its noise)/|Re p| near w = |Im p|;
    # the partners of a merged repeated pole drop nothing: their residues (and rounding
    # levels) are carried by the cluster's first pole, whose own test covers them
    with np.errstate(all="ignore"):
        lost = np.where(visible | zero | osc | absorbed, 0.0,
                        (np.abs(r) + rnoise) / np.maximum(np.abs(p.real), _TINY))
    r = np.where(visible, r, 0.0)      # below its rounding level a residue is noise
    width = np.maximum(np.abs(p.real), delta)
    return r, undamped, static, width, delta, lost.max(axis=1, initial=0.0)


def _merge_repeated(p, r, rnoise, delta, kap):
    r"""Poles closer than their rounding levels are one (repeated) pole: sum their residues.

    Within :math:`|p_i - p_j| \le \delta_i + \delta_j` the eigensolver cannot separate two
    eigenvalues, and for a repeated (semi-simple) eigenvalue only the sum of the residues
    over its eigenspace is defined: the individual ones depend on an arbitrary choice of
    basis. An exactly decoupled channel of a symmetric car (``js = ms lf lr``: the front
    road seen at the rear wheel) has two large residues of opposite sign on such a pair;
    kept apart, their rounding-level separation leaves a term
    :math:`r\,(p_1 - p_2)/(i\omega - p)^2` that grows without bound towards an undamped
    pole. The first pole of each cluster carries the sum (and the summed rounding level
    of its terms), the others get a zero residue and are returned as ``absorbed`` (a
    boolean mask): nothing of theirs is dropped.

    Only eigenvalues with well-conditioned eigenvectors (condition number ``kap`` below
    1e5) are merged: a *defective* eigenvalue (a Jordan block, e.g. the rigid-body drift
    of an undamped, unsupported body, :math:`1/s^2`) splits into poles with nearly
    parallel eigenvectors whose residues sum to the :math:`1/s` coefficient only; kept
    apart, their large residues still tell that the channel sees the drift.
    """
    N, ns = p.shape
    none = np.zeros(p.shape, bool)
    if ns < 2:
        return r, rnoise, none
    good = kap < 1e5
    close = ((np.abs(p[:, :, None] - p[:, None, :]) <= delta[:, :, None] + delta[:, None, :])
             & good[:, :, None] & good[:, None, :]) | np.eye(ns, dtype=bool)
    if np.count_nonzero(close) == N * ns:          # no pole is close to another one
        return r, rnoise, none
    rep = np.argmax(close, axis=2)                 # first close pole (itself at the latest)
    for _ in range(3):                             # chains of close poles: one cluster
        rep = np.take_along_axis(rep, rep, axis=1)
    member = rep[:, :, None] == np.arange(ns)      # member[k, i, j]: pole i in cluster j
    rsum = np.einsum("kij,ki->kj", member, r)
    nsum = np.einsum("kij,ki->kj", member, rnoise + _EPS * np.abs(r))
    lead = rep == np.arange(ns)
    return np.where(lead, rsum, 0.0), np.where(lead, nsum, rnoise), ~lead


def _peaks_state(A, B, C, D, E, wmin, wmax, out, flat, labels=None, exact=None):
    """Exact peaks of SISO channels; every infinite peak leaves a note (see below)."""
    noted = len(out.undamped)
    _peaks_state_raw(A, B, C, D, E, wmin, wmax, out, flat, labels, exact)
    have = {f for f, _, _ in out.undamped[noted:]} | {f for f, _, _ in out.unresolved}
    flat = np.asarray(flat).reshape(-1)
    for f in flat[~np.isfinite(out.peak[flat])]:
        f = int(f)
        if f not in have:
            # a solve that was exactly singular on an undamped pole: never a silent inf
            out.undamped.append((f, float(out.omega[f]), None))


def _peaks_state_raw(A, B, C, D, E, wmin, wmax, out, flat, labels=None, exact=None):
    """Exact peaks of SISO channels ``C (sI - A)^{-1} B + D + s E`` (batched, N points).

    ``flat`` are the result positions in ``out``; ``labels`` name the position states
    (the last ``len(labels)`` states) for the notes, or ``None``. ``exact(j)``, when
    given, returns an accurate ``h(w)`` for point ``j`` from the second-order model
    (exact entries of M, C, K), used wherever the modal values are re-checked.
    """
    def direct(j):
        h1 = _direct_h(A[j], B[j], C[j], d[j], e[j])
        return h1 if exact is None else exact(j, h1)

    N, ns = A.shape[0], A.shape[-1]
    d, e = D.astype(complex), E.astype(complex)
    if ns == 0:
        ends = np.abs(d[:, None] + 1j * np.array([wmin, wmax]) * e[:, None])
        j = np.argmax(ends, axis=1)
        out.peak[flat], out.omega[flat] = ends[np.arange(N), j], np.where(j, wmax, wmin)
        return
    p, V, Vi = _eig_batch(A)
    with np.errstate(all="ignore"):
        cond = np.linalg.norm(V, axis=(1, 2)) * np.linalg.norm(Vi, axis=(1, 2))
    ok = np.isfinite(cond) & (cond < _COND_MAX)
    if ok.any():
        k = np.flatnonzero(ok)
        r, und, static, width, delta, lost = _classify(A[k], B[k], C[k], p[k], V[k], Vi[k],
                                                       wmin, wmax)
        r0 = np.where(und, 0.0, r)
        # a term with a zero residue is no term: move its pole out of the way, so that
        # 0/0 cannot arise exactly on it (a free drift at w = 0)
        pe = np.where(r0 == 0, -np.abs(p[k]) - 1.0, p[k])
        pk, wk = _search_modal(pe, r0, d[k], e[k], wmin, wmax, width, delta)
        # a residue dropped as rounding noise next to a slow pole still moves the curve
        # by up to |r|/|Re p| (a near-cancelling pole-zero pair at 0.0056 rad/s: 3e-5 of
        # the transmissibility near w = 0, where the modal curve then peaks wrongly):
        # where that can exceed the tolerance, the modal curve is not the FRF; those
        # points are searched by direct solves, whose result the modal re-checks below
        # leave alone
        searched = lost > _DROPPED_RTOL * pk
        for j in np.flatnonzero(searched):
            kj = k[j]
            _peak_direct(A[kj], B[kj], C[kj], d[kj], e[kj], p[kj], V[kj], wmin, wmax, out,
                         int(flat[kj]), labels, h=direct(kj))
            pk[j], wk[j] = out.peak[flat[kj]], out.omega[flat[kj]]
        # points whose modal value may have lost digits: re-evaluate by refined solves
        bad = np.flatnonzero(_inaccurate(pe, r0, d[k], e[k], wk, delta) & (wk > 0)
                             & ~searched)
        if bad.size:
            kb = k[bad]
            refined = np.abs(_refined_values(A[kb], B[kb], C[kb], d[kb], e[kb], wk[bad]))
            if exact is not None:
                # the first-order matrix carries a fake damping of order eps ||A||: where
                # that shows, re-evaluate from M, C, K (few points, one by one)
                doubt = np.flatnonzero(~(np.abs(refined - pk[bad]) <= 1e-7 * refined))
                for t in doubt:
                    refined[t] = abs(direct(kb[t])(np.array([wk[bad][t]]))[0])
            # a refined value far from the modal one: the modal location is not to be
            # trusted either; solve that point directly
            far = ~(np.abs(refined - pk[bad]) <= 1e-3 * np.abs(refined))
            pk[bad] = refined
            for j in bad[far]:
                kj = k[j]
                _peak_direct(A[kj], B[kj], C[kj], d[kj], e[kj], p[kj], V[kj], wmin, wmax, out,
                             int(flat[kj]), labels, h=direct(kj))
                pk[j], wk[j] = out.peak[flat[kj]], out.omega[flat[kj]]
        if exact is not None:
            # a peak at w = 0 from the modal sum: the static value of the second-order
            # model (a refined solve of K, or the exact limit of a singular K's deflated
            # structure) decides; where they differ the point is searched directly
            for j in np.flatnonzero((wk == 0.0) & ~und.any(axis=1) & ~static.any(axis=1)
                                    & ~searched):
                kj = k[j]
                h = direct(kj)
                v = abs(h(np.zeros(1))[0])
                if not abs(v - pk[j]) <= 1e-9 * v:
                    _peak_direct(A[kj], B[kj], C[kj], d[kj], e[kj], p[kj], V[kj], wmin, wmax,
                                 out, int(flat[kj]), labels, h=h)
                    pk[j], wk[j] = out.peak[flat[kj]], out.omega[flat[kj]]
                else:
                    pk[j] = v       # the accurate value where the modal sum lost digits
        for j in np.flatnonzero(und.any(axis=1) | static.any(axis=1)):
            kj = k[j]
            h = direct(kj)
            if static[j].any():
                if np.isfinite(h(np.zeros(1))[0]):      # the drift is not seen after all
                    _peak_direct(A[kj], B[kj], C[kj], d[kj], e[kj], p[kj], V[kj], wmin, wmax,
                                 out, int(flat[kj]), labels, h=h)
                    pk[j], wk[j] = out.peak[flat[kj]], out.omega[flat[kj]]
                    continue
                pk[j], wk[j] = np.inf, 0.0
                out.undamped.append((int(flat[kj]), 0.0, "static"))
                continue
            done = []                   # conjugates and repeated poles: one verdict
            for i in np.flatnonzero(und[j])[np.argsort(np.abs(p[kj, und[j]].imag))]:
                w0 = abs(p[kj, i].imag)
                if any(abs(w0 - x) <= max(1e3 * delta[j, i], 1e-9 * w0) for x in done):
                    continue
                done.append(w0)
                kind, g_res, w_res = _undamped_verdict(h, w0, delta[j, i], wmin, wmax)
                name = _dominant(V[kj, :, i], labels)
                if kind in ("inf", "unresolved"):
                    # a refused point has no peak frequency (the warning names the mode)
                    pk[j], wk[j] = (np.inf, w_res) if kind == "inf" else (np.nan, np.nan)
                    (out.undamped if kind == "inf" else out.unresolved).append(
                        (int(flat[kj]), w_res, name))
                    break
                if kind == "peak" and g_res > pk[j]:    # a barely damped resonance
                    pk[j], wk[j] = g_res, w_res
                    out.light.append((int(flat[kj]), w_res, name))
        out.peak[flat[k]], out.omega[flat[k]] = pk, wk
    for j in np.flatnonzero(~ok):
        _peak_direct(A[j], B[j], C[j], d[j], e[j], p[j], V[j], wmin, wmax, out, int(flat[j]),
                     labels, h=direct(j))


def _inaccurate(p, r, d, e, w, delta, rtol=1e-9):
    r"""Rows whose modal value at ``w`` may be off by more than ``rtol`` (relative).

    Two error sources: cancellation in the modal sum (``eps`` times the sum of the term
    magnitudes, e.g. far above the last pole of a strictly proper channel) and the
    rounding level ``delta`` of the poles, amplified by :math:`|i\omega - p_i|^{-1}` near a
    lightly damped resonance whose pole sits on a large state matrix.
    """
    jw = 1j * w[:, None]
    with np.errstate(all="ignore"):
        q = np.abs(jw - p)
        terms = np.abs(r) / q
        H = np.abs(d + 1j * w * e + np.sum(r / (jw - p), axis=1))
        # delta is a safe (10 n) bound of the pole rounding; its typical size is eps
        # ||A|| kappa, which is what the value error follows
        bound = (p.shape[1] * _EPS * (np.abs(d) + np.abs(w * e) + terms.sum(axis=1))
                 + np.sum(terms * delta / (10 * p.shape[1]) / q, axis=1))
        return ~(bound <= rtol * H)


def _refined_values(A, B, C, d, e, w, rounds=2):
    """``C (i w I - A)^{-1} B + d + i w e`` per row (one ``w > 0`` each), refined solves.

    The batched counterpart of :func:`_direct_h` (same extended-precision residuals).
    """
    n = A.shape[-1]
    Mw = 1j * w[:, None, None] * np.eye(n) - A
    with np.errstate(all="ignore"):
        x = _solve_each(Mw, B.astype(complex))
        hit = ~np.all(np.isfinite(x), axis=1)          # exactly on a pole
        xl = x.astype(np.clongdouble)
        Al, Bl = A.astype(np.longdouble), B.astype(np.longdouble)
        wl = w.astype(np.longdouble)[:, None]
        for _ in range(rounds):
            resid = Bl - (1j * wl * xl - np.einsum("kij,kj->ki", Al, xl))
            xl = xl + _solve_each(Mw, resid.astype(complex))
        val = (np.einsum("ki,ki->k", C.astype(np.longdouble), xl).astype(complex) + d
               + 1j * w * e)
        return np.where(hit, np.inf, val)


def _solve_each(Mw, rhs):
    """Batched ``Mw x = rhs`` (rows); a singular matrix gives a row of inf, not an error."""
    try:
        return np.linalg.solve(Mw, rhs[..., None])[..., 0]
    except np.linalg.LinAlgError:
        out = np.empty(rhs.shape, complex)
        for k in range(len(Mw)):
            try:
                out[k] = np.linalg.solve(Mw[k], rhs[k])
            except np.linalg.LinAlgError:
                out[k] = np.inf
        return out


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


def _direct_h(A, B, C, d, e, rounds=2):
    r"""``h(w) = C (i w I - A)^{-1} B + d + i w e`` by solves refined in extended precision.

    Each refinement round computes the residual :math:`B - (i\omega I - A)x` with
    ``numpy.longdouble`` arithmetic (64-bit mantissa on x86) and corrects ``x`` with a
    double-precision solve, so the result is accurate well beyond the ``eps * cond``
    of a plain solve next to a lightly damped pole on a stiff system.
    """
    n = A.shape[0]
    eye = np.eye(n)
    Al = A.astype(np.longdouble)
    Bl = B.astype(np.longdouble)
    Cl = C.astype(np.longdouble)
    last_terms = [np.inf]

    def h(w):
        w = np.asarray(w, float).reshape(-1)
        res = np.empty(w.shape, complex)
        nz = w != 0.0
        if nz.any():
            wn = w[nz]
            Mw = 1j * wn[:, None, None] * eye - A
            with np.errstate(all="ignore"):
                sol = _solve_each(Mw, np.broadcast_to(B, (wn.size, n)).astype(complex))
                hit = ~np.all(np.isfinite(sol), axis=1)     # exactly on a pole
                xl = sol.astype(np.clongdouble)
                wl = wn.astype(np.longdouble)[:, None]
                for _ in range(rounds):
                    resid = Bl - (1j * wl * xl - xl @ Al.T)
                    xl = xl + _solve_each(Mw, resid.astype(complex))
                val = (xl @ Cl).astype(complex) + d + 1j * wn * e
                res[nz] = np.where(hit, np.inf, val)
                last_terms[:] = [float(np.linalg.norm(C) * np.linalg.norm(xl[-1].astype(complex)))]
        if not nz.all():
            res[~nz] = static()
        return res

    def static():
        """h(0): a refined solve when A is safely invertible; otherwise (a free drift,
        A singular) the limit w -> 0 from a ladder of small frequencies below every
        resolvable pole: finite when it settles, inf when it keeps growing."""
        if np.linalg.cond(A) < 1e12:
            x = np.linalg.solve(-A, B).astype(np.longdouble)
            for _ in range(rounds):
                x = x + np.linalg.solve(-A, (Bl + Al @ x).astype(float))
            return complex(x @ Cl) + d
        lam, vec = np.linalg.eig(A)
        with np.errstate(all="ignore"):
            kap = np.linalg.cond(vec)
        # well-conditioned eigenvectors: poles are exact to ~eps ||A||; a defective zero
        # eigenvalue splits by ~sqrt(eps) ||A||
        scale = max(np.linalg.norm(A), _TINY)
        zero_level = 1e3 * _EPS * scale if kap < _COND_MAX else 10 * math.sqrt(_EPS) * scale
        mags = np.abs(lam)
        slow = mags[mags > zero_level]
        w1 = 1e-4 * (slow.min() if slow.size else 1.0)
        ws = w1 * 10.0 ** -np.arange(0, 4)
        with np.errstate(all="ignore"):
            X = _solve_each(1j * ws[:, None, None] * eye - A,
                            np.broadcast_to(B, (ws.size, n)).astype(complex))
            seen = np.abs(X @ C) > 1e-10 * np.linalg.norm(C) * np.linalg.norm(X, axis=1)
        if not seen.any():
            return d                          # the channel does not see the drift at all
        hs = np.abs(h(ws))
        if not np.all(np.isfinite(hs)) or hs[-1] > 3 * hs[0] + _TINY:
            return np.inf                     # grows as w -> 0: the drift is excited
        return h(ws[-1:])[0]

    def terms(w):
        """Size of the terms summed into h(w) (its rounding scale)."""
        h(np.array([float(w)]))
        return last_terms[0]

    h.terms = terms
    return h


def _resonance(h, w0, delta, wmin, wmax):
    """Is the pole near ``w0`` (rounding level ``delta``) undamped, barely damped, hidden?

    1. A ladder of distances ``w0 * 10**-k`` (k = 3..9) from the computed pole: if
       :math:`|h|` does not grow approaching it, the mode is hidden (no resonance in
       this channel; rounding makes the pole look visible) and nothing is added.
    2. Otherwise the maximum of :math:`|h|^2` near ``w0`` is located by :func:`_zoom`
       with refined solves; a damped resonance then has a half-power half-width of at
       least ~1e-13 of its frequency, an undamped one keeps growing down to the last
       bits of ``omega``.

    Returns
    -------
    finite : bool
    peak, omega : float
        The resonance's peak magnitude and frequency (``-inf`` when there is none).
    """
    dist = w0 * 10.0 ** -np.arange(3, 10)
    sides = []
    for sgn in (-1.0, 1.0):
        w = w0 + sgn * dist
        if np.all((w >= wmin) & (w <= wmax)):
            sides.append(np.abs(h(w)))
    if sides:
        g = np.max(sides, axis=0)
        terms = getattr(h, "terms", None)
        if np.all(np.isfinite(g)) and g[-1] <= 3.0 * g[0]:
            # smooth down to 1e-9 of the frequency: hidden, unless a resonance narrower
            # than the pole's own rounding sits there (a mode damped only through a weak
            # coupling, zeta ~ 1e-13); only a zoom with refined solves can tell
            span = max(1e3 * delta, 1e-9 * w0)
            lo, hi = max(wmin, w0 - span), min(wmax, w0 + 0.937 * span)
            gz, wz = _zoom(h, lo, hi, -np.inf, w0, rounds=12)
            if (np.isfinite(gz) and math.sqrt(gz) > 3.0 * g.max()
                    and not (terms is not None and math.sqrt(gz) <= 1e-10 * terms(wz))):
                return True, math.sqrt(gz), wz         # a barely damped resonance
            return True, -np.inf, w0                   # hidden: |h| is smooth there
        w1 = w0 + dist[0] if w0 + dist[0] <= wmax else w0 - dist[0]
        if terms is not None and abs(h(np.array([w1]))[0]) <= 1e-10 * terms(w1):
            # rounding level of its own terms beside the pole: an exactly decoupled
            # channel whose noise grows towards the pole, not a resonance
            return True, -np.inf, w0
    span = max(1e3 * delta, 1e-9 * w0)
    # an asymmetric bracket: no sample falls exactly on the computed pole
    lo, hi = max(wmin, w0 - span), min(wmax, w0 + 0.937 * span)
    g, w = _zoom(h, lo, hi, -np.inf, w0, rounds=40)
    if not np.isfinite(g):
        return False, np.inf, w0
    probe = w + np.array([-1.0, 1.0]) * max(1e-12 * w, 1e3 * _EPS * w)
    gp = np.abs(h(probe)) ** 2
    # half-power points closer than 1e-12 of the frequency: not a resolvable damping
    finite = bool(np.all(gp >= 0.5 * g))
    return finite, math.sqrt(g), w


def _undamped_verdict(h, w0, delta, wmin, wmax):
    """What a pole at ``w0`` whose damping is within its rounding ``delta`` of 0 does.

    Returns ``(kind, peak, omega)``: ``'inf'`` (an undamped mode the channel sees),
    ``'hidden'`` (an undamped mode it does not see), ``'peak'`` (a barely damped
    resonance, its finite peak), ``'none'`` (nothing to add) or ``'unresolved'`` (damped,
    but narrower than double precision resolves).

    With the exact second-order model (``h.undamped``, :mod:`halfcar_isd.analysis.exactmodes`)
    "undamped" is decided in exact rational arithmetic: ``inf`` only for a mode undamped
    in exact arithmetic and seen by the channel both exactly and beyond the rounding of
    its terms (:func:`_resonance`'s growth test); a mode damped in exact arithmetic is a
    finite peak, resolved or refused (damping ratio 7e-13, a stiff ``k1`` of the paper's
    strut: 1.88e6 m/N, not an undamped mode). Without it (a state-space model, more than
    48 coordinates) the half-power test of :func:`_resonance` decides, as before.
    """
    exact = getattr(h, "undamped", None)
    U = exact() if exact is not None else None
    span = max(1e3 * delta, 1e-9 * w0)
    near = (max(w0 - span, 0.0), w0 + span)
    damped = U is not None and not U.all(*near)    # damped in exact arithmetic
    if U is not None and not damped and not U.seen(*near):
        return "hidden", -np.inf, w0                # undamped, and not seen exactly
    finite, g, w = _resonance(h, w0, delta, wmin, wmax)
    if finite and g > -np.inf:
        if not damped and U is not None:
            return "inf", np.inf, w0                # undamped and seen: no finite peak
        # its value from solves with exact residuals where they converge (the extended-
        # precision ones are off by ~cond(Z) 1e-19 on the resonance)
        accurate = getattr(h, "accurate", None)
        val = accurate(w) if accurate is not None else None
        return "peak", (abs(val) if val is not None and np.isfinite(val) else g), w
    if finite:
        # smooth next to it: not seen beyond the rounding of its own terms (an exactly
        # undamped mode seen only through a rounding-level coupling of a nominally
        # decoupled channel, js = ms lf lr with rounded entries, is such a case)
        return "none", g, w
    if not damped:
        return "inf", np.inf, w0
    return _resolve_narrow(h, g, w)


#: a barely damped resonance is resolved when its half-power half-width spans at least
#: this many doubles (the maximum over representable frequencies is then within
#: (1/(2 * 512))^2 / 2 = 5e-7 of the supremum, the documented accuracy of a peak)
_RESOLVE_ULPS = 512


def _resolve_narrow(h, peak, w):
    r"""A resonance damped in exact arithmetic whose half-power points are closer than
    1e-12 of its frequency: ``('peak', value, omega)`` where doubles resolve it,
    otherwise ``('unresolved', nan, omega)``.

    Near an isolated pole :math:`1/|H|^2` is a parabola in :math:`\omega`; it is fitted to
    values from solves with exact rational residuals (``h.accurate``: the
    extended-precision ones are off by ~cond(Z) 1e-19, 30x at damping ratio 1e-14),
    on a bracket grown from one spacing of ``omega`` until it spans the half-power
    band. The half-width :math:`\sqrt{c/a}` must span :data:`_RESOLVE_ULPS` spacings; the
    value is the best exact-residual value at the doubles next to the fitted maximum.
    """
    accurate = getattr(h, "accurate", None)
    if accurate is None or not (w > 0 and np.isfinite(w)):
        return "unresolved", np.nan, w

    def q(x):
        v = accurate(float(x))
        return 1.0 / abs(v) ** 2 if v is not None and np.isfinite(v) and v != 0 else None

    u = float(np.spacing(w))
    q0 = q(w)
    if q0 is None:
        return "unresolved", np.nan, w
    wc, s = w, u
    for _ in range(3):                  # re-centre on the fitted maximum
        while True:
            ql, qr = q(wc - s), q(wc + s)
            if ql is None or qr is None:
                return "unresolved", np.nan, w
            if min(ql, qr) >= 2.0 * q0 or s > 1e-3 * w:
                break
            s *= 2.0
        a = (ql + qr - 2.0 * q0) / (2.0 * s * s)
        if not a > 0:
            return "unresolved", np.nan, w
        shift = (ql - qr) / (4.0 * a * s)
        wc = float(wc + np.clip(shift, -s, s))
        q0 = q(wc)
        if q0 is None:
            return "unresolved", np.nan, w
        s = max(u, 0.5 * s)
    half = math.sqrt(max(q0, 0.0) / a)     # q0: the minimum of the fitted parabola
    if not half >= _RESOLVE_ULPS * u:
        return "unresolved", np.nan, wc
    best_v, best_w = -1.0, wc
    for x in (np.nextafter(wc, 0.0), wc, np.nextafter(wc, np.inf)):
        v = accurate(float(x))
        if v is not None and np.isfinite(v) and abs(v) > best_v:
            best_v, best_w = abs(v), float(x)
    if best_v <= 0:
        return "unresolved", np.nan, wc
    return "peak", best_v, best_w


def _peak_direct(A, B, C, d, e, p, V, wmin, wmax, out, flat, labels, h=None):
    """One point whose eigenvectors are ill-conditioned: direct solves of (jw I - A)."""
    scale = max(np.linalg.norm(A), _TINY)
    if h is None:
        h = _direct_h(A, B, C, d, e)

    delta = 1e3 * _EPS * scale
    # a zero eigenvalue is computed within ~eps ||A|| kappa_i of 0 (kappa_i: its condition
    # number); a defective one (a Jordan block, ill-conditioned eigenvectors) splits by
    # ~sqrt(eps) ||A||, which bounds the level. A well-conditioned slow pole (a strut node
    # creeping at 1e-4 rad/s next to a 1e5 tire) is not a zero pole: taken for one, the
    # FRF below 1e-4 of the next pole was replaced by its static value (0.05 instead of
    # 0.00497 at omega_min = 1e-3 for F_s -> zs of a symmetric half car)
    zero_level = np.minimum(10 * math.sqrt(_EPS) * scale,
                            np.maximum(delta, 10 * p.size * _EPS * scale * _eig_kappa(V)))
    # a singular K (exactly: the model's deflated structure) makes such a split pair a
    # drift, not an oscillation: its effect is the exact w -> 0 limit of h
    drift = getattr(h, "singular_k", False)
    hidden = []         # undamped poles this channel does not see (rounding noise there)
    light = []          # barely damped resonances resolved by refined solves
    done = []           # frequencies already decided (conjugates, repeated poles)
    for lk, vk, zl in zip(p, V.T, zero_level, strict=True):
        wk = abs(lk.imag)
        if drift and abs(lk) <= zl:
            continue
        if (abs(lk.real) <= delta and wk > delta and wmin <= wk <= wmax
                and not any(abs(wk - x) <= max(1e3 * delta, 1e-9 * wk) for x in done)):
            done.append(wk)
            kind, g_res, w_res = _undamped_verdict(h, wk, delta, wmin, wmax)
            if kind in ("inf", "unresolved"):
                out.peak[flat] = np.inf if kind == "inf" else np.nan
                out.omega[flat] = w_res if kind == "inf" else np.nan
                (out.undamped if kind == "inf" else out.unresolved).append(
                    (flat, w_res, _dominant(vk, labels)))
                return
            if kind in ("hidden", "none"):
                hidden.append(wk)
            elif kind == "peak":
                light.append((g_res, w_res, _dominant(vk, labels)))
    width = np.where(np.abs(p) <= zero_level, zero_level, np.maximum(np.abs(p.real), delta))
    # far below every resolvable pole the FRF is its w -> 0 limit (to ~1e-8); solves
    # there only amplify rounding along free drifts
    slow = np.abs(p)[np.abs(p) > zero_level]
    floor = 1e-4 * slow.min() if slow.size else 0.0
    # ... only where there is a free drift: no zero pole (or, with the exact model, a
    # regular K, whose first-order matrix has no zero eigenvalue) means no floor
    free = h.singular_k if hasattr(h, "singular_k") else np.any(np.abs(p) <= zero_level)
    if not free:
        floor = 0.0
    h0 = h(np.zeros(1))[0]
    h_raw = h
    if not np.isfinite(h0):
        # an infinite limit (a free drift excited): |h| grows like 1/w or 1/w^2 below
        # the floor, it does not stay at its limit; positive frequencies are solved
        floor = 0.0

    def h(w):
        w = np.asarray(w, float)
        out_ = h_raw(np.maximum(w, floor))
        return np.where(w < floor, h0, out_)

    level = np.where(np.abs(p) <= zero_level, zero_level, delta)
    S = _samples(p[None], wmin, wmax, width[None], level[None])[0]
    # repeated poles give repeated samples (merged by _samples): each frequency solved once
    Su, at = np.unique(S, return_inverse=True)
    with np.errstate(all="ignore"):
        G = (np.abs(h(Su)) ** 2)[at]
    if wmin == 0.0 and not np.isfinite(G[0]):
        out.peak[flat], out.omega[flat] = np.inf, 0.0
        out.undamped.append((flat, 0.0, "static"))
        return
    G = np.where(np.isfinite(G), G, -np.inf)
    terms = getattr(h_raw, "terms", None)

    band = np.array(hidden)

    def noise(g, w):
        """|h| at the rounding level of its own terms, or next to an undamped pole the
        channel does not see: an exactly decoupled channel (the body force seen in pitch
        of a symmetric car), whose noise grows towards the pole."""
        if band.size and np.any(np.abs(w - band) <= 1e-7 * band):
            return True
        return terms is not None and w > 0 and g <= (1e-10 * terms(w)) ** 2

    if band.size:
        G = np.where(np.any(np.abs(S[:, None] - band) <= 1e-7 * band, axis=1), 0.0, G)

    idx, ilo, ihi = (a[0] for a in _candidates(S[None], G[None]))
    best_g, best_w = -np.inf, wmin
    for k, klo, khi in zip(idx, ilo, ihi, strict=True):
        if k < 0:
            continue
        gv, wv = _zoom_peak(h, S[klo], S[khi], G[k], S[k])
        if np.isfinite(gv) and noise(gv, wv):
            gv, wv = (G[k], S[k]) if not noise(G[k], S[k]) else (0.0, wv)
        if gv > best_g:
            best_g, best_w = gv, wv
    if best_g > 0 and noise(best_g, best_w):
        best_g = 0.0
    peak = math.sqrt(max(best_g, 0.0))
    if any(abs(best_w - w_res) <= 1e-9 * w_res for _, w_res, _ in light):
        peak = 0.0          # the same resonance, whose accurate value is in ``light``
    accurate = getattr(h_raw, "accurate", None)
    if accurate is not None and best_w > 0 and peak > 0:
        # the value at the chosen frequency from solves with exact residuals: next to a
        # (nearly) undamped mode the extended-precision ones can be off by far more than
        # the peak (6.7e-5 where exact arithmetic gives 2.0e-5)
        v = accurate(best_w)
        if v is not None and np.isfinite(v):
            peak = abs(v)
    for g_res, w_res, name in light:
        if g_res > peak:
            peak, best_w = g_res, w_res
            out.light.append((flat, w_res, name))
    out.peak[flat], out.omega[flat] = peak, best_w


def _eig_kappa(V):
    """Condition numbers ``||v_i|| ||u_i||`` of the eigenvalues (``inf`` where ``V`` is
    singular to working precision)."""
    with np.errstate(all="ignore"):
        try:
            Vi = np.linalg.inv(V)
        except np.linalg.LinAlgError:
            return np.full(V.shape[-1], np.inf)
        kap = np.linalg.norm(V, axis=0) * np.linalg.norm(Vi, axis=1)
    return np.where(np.isfinite(kap), kap, np.inf)


def _zoom(h, lo, hi, g0, w0, n=41, rounds=14):
    """Maximum of |h|^2 in [lo, hi] by repeated uniform refinement (no derivatives).

    Each round samples ``n`` points and keeps the neighbours of the best one, shrinking
    the bracket by ``(n - 1)/2`` per round (1e-16 of its width after 14 rounds).
    """
    best_g, best_w = g0, w0
    for _ in range(rounds):
        if not hi > lo:
            break
        w = np.linspace(lo, hi, n)
        with np.errstate(all="ignore"):
            g = np.abs(h(w)) ** 2
        g = np.where(np.isnan(g), -np.inf, g)          # inf: a sample exactly on a pole
        k = int(np.argmax(g))
        if g[k] > best_g:
            best_g, best_w = g[k], w[k]
        lo, hi = w[max(k - 1, 0)], w[min(k + 1, n - 1)]
        if hi - lo <= 4 * _EPS * abs(w[k]) + _TINY:
            break
    return best_g, best_w


#: dynamic stiffness matrices of at least this order whose pattern is sparse are solved
#: as band matrices (a strut of hundreds of series cells is one, after reordering) or by
#: sparse LU; smaller ones as batches of dense matrices
_SPARSE_MIN = 48
#: complex entries per batch of frequencies (bounded memory)
_BATCH = 1 << 18


class _ZSolver:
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


def _zoom_peak(h, lo, hi, g0, w0, n=41, m=9, rounds=30):
    """Maximum of |h|^2 in [lo, hi] (a bracketed local maximum), derivative-free.

    A first round of ``n`` uniform samples, as :func:`_zoom`; then rounds of ``m``
    samples (``m - 2`` new ones) across the two spacings around the best sample,
    shrinking the bracket by ``(m - 1)/2`` per round, until it is ``4 eps`` of the
    frequency wide or *flat*: when the best sample exceeds its neighbours by at most
    ``16 eps`` of its value, the parabola through the three exceeds it by at most
    ``4 eps`` (relative, in ``|h|^2``), and further rounds only follow the rounding.
    """
    best_g, best_w = g0, w0
    if not hi > lo:
        return best_g, best_w
    w = np.linspace(lo, hi, n)
    with np.errstate(all="ignore"):
        g = np.abs(h(w)) ** 2
    g = np.where(np.isnan(g), -np.inf, g)          # inf: a sample exactly on a pole
    for _ in range(rounds + 1):
        k = int(np.argmax(g))
        if g[k] > best_g:
            best_g, best_w = g[k], w[k]
        klo, khi = max(k - 1, 0), min(k + 1, w.size - 1)
        lo, hi, glo, ghi = w[klo], w[khi], g[klo], g[khi]
        with np.errstate(invalid="ignore"):
            flat = g[k] - min(glo, ghi) <= 16 * _EPS * g[k]
        if flat or hi - lo <= 4 * _EPS * abs(w[k]) + _TINY:
            break
        wi = np.linspace(lo, hi, m)[1:-1]
        with np.errstate(all="ignore"):
            gi = np.abs(h(wi)) ** 2
        w = np.concatenate([[lo], wi, [hi]])
        g = np.concatenate([[glo], np.where(np.isnan(gi), -np.inf, gi), [ghi]])
    return best_g, best_w


def _mck_exact(m, i):
    r"""Factory of accurate ``h(w)`` for point ``i`` of a single-channel MCK batch.

    For ``w > 0``: solves of :math:`Z(\omega) = K - \omega^2 M + i\omega C` (exact
    entries, unlike a first-order matrix built from :math:`M^{-1}K`, whose rounding
    is a fake damping of order :math:`\epsilon\|M^{-1}K\|/\omega`), refined with
    extended-precision residuals. ``w = 0``: the exact limit of the deflated structure
    (:func:`~halfcar_isd.analysis.lowfreq.static_limit`) when :math:`K` is singular, otherwise the
    first-order evaluator's refined static solve.
    """
    M, C, K = (np.asarray(getattr(m, f)[i], float) for f in ("M", "C", "K"))
    bk, bc = m.Bk[i][:, 0], m.Bc[i][:, 0]
    cd, cv, ca = m.Cd[i][0], m.Cv[i][0], m.Ca[i][0]
    # an empty coordinate (an open branch of this grid point, e.g. Spring(0) + Spring(0):
    # no mass, damping, stiffness or force) is decoupled and undetermined; first_order
    # condenses it to zero (pseudo-inverse), the solves leave it out (Z would be singular)
    empty = ~(np.any(M != 0, axis=1) | np.any(C != 0, axis=1) | np.any(K != 0, axis=1)
              | (bk != 0) | (bc != 0))
    if empty.any():
        keep = np.flatnonzero(~empty)
        M, C, K = (X[np.ix_(keep, keep)] for X in (M, C, K))
        bk, bc, cd, cv, ca = (v[keep] for v in (bk, bc, cd, cv, ca))
    dd, dv = m.Dd[i][0, 0], m.Dv[i][0, 0]
    limit = []

    def static(h_first_order):
        """h(0): the exact limit of the deflated structure when K is singular, a refined
        solve of K x = b_k when it is regular (the first-order matrix's static solve or
        its small-frequency ladder lost 6e-12 of a creeping strut's static compliance)."""
        if not limit:
            v = None if not singular_k else static_limit(M, C, K, bk, bc, cd, cv, ca, dd, dv)
            if v is None and not singular_k:
                v = _refined_static(K, bk, cd, dd)
            limit.append(h_first_order(np.zeros(1))[0] if v is None else v)
        return limit[0]

    solve = _ZSolver(M, C, K, bk, bc)

    def factory(j, h_first_order):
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
        x = _exact_refined_solve(M, C, K, bk, bc, float(w))
        if x is None:
            x = _exact_solve(M, C, K, bk, bc, float(w))   # cond(Z) eps >= 1: small only
        if x is None:
            return None
        wl = np.longdouble(w)
        row = (cd.astype(np.longdouble) + 1j * wl * cv - wl**2 * ca).astype(np.clongdouble)
        return complex(row @ x) + dd + 1j * w * dv

    lam = np.abs(np.linalg.eigvalsh(K)) if K.size else np.zeros(0)
    singular_k = bool(lam.size and np.any(lam <= LOW_TOL * max(lam.max(), 1e-300)))
    return factory


def _dyadic(values):
    """Exact ``(integers, e)`` with ``values = integers / 2**e`` (floats are dyadic)."""
    pairs = [float(v).as_integer_ratio() for v in values]
    e = max(d.bit_length() - 1 for _, d in pairs)
    return [n << (e - (d.bit_length() - 1)) for n, d in pairs], e


def _exact_refined_solve(M, C, K, bk, bc, w, rounds=60, max_dofs=48):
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
        if step <= 1e-17 * scale:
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


def _flat_points(mck):
    """Number of grid points and a function taking flat index arrays (views, no copies)."""
    if mck.shape == ():
        from dataclasses import replace

        one = replace(mck, **{f: getattr(mck, f)[None] for f in MCK._FIELDS})
        return 1, lambda sel: one
    return mck.size, mck.take


def _peaks_mck(mck, ii, oo, wmin, wmax, chunk=CHUNK, progress=None, out=None, offset=0,
               total=None):
    """Batched exact peaks of channel (oo, ii) over the grid of ``mck``, in chunks.

    Each chunk is taken from the (broadcast) grid arrays by index, so the memory is
    bounded by the chunk size, not by the grid size. ``out``/``offset`` let a caller
    stream several grids (row blocks of a map) into one result.
    """
    N, take = _flat_points(mck)
    out = _Peaks(N) if out is None else out
    total = N if total is None else total
    channel = (mck.inputs[ii], mck.outputs[oo])
    for start in range(0, N, chunk):
        sel = np.arange(start, min(start + chunk, N))
        sub = take(sel).select(*channel)
        for g in first_order(sub):
            labels = sub.dofs if g.regular else None

            def exact(j, h1, g=g, sub=sub):
                return _mck_exact(sub, int(g.index[j]))(j, h1)

            _peaks_state(g.A, g.B[..., 0], g.C[..., 0, :], g.D[..., 0, 0], g.E[..., 0, 0],
                         wmin, wmax, out, offset + sel[g.index], labels, exact=exact)
        if progress is not None:
            progress(offset + min(start + chunk, N), total)
    return out


def _peaks_ss(sys, ii, oo, wmin, wmax):
    """Exact peak of one channel of a python-control StateSpace."""
    A, B, C, D = (np.asarray(x, float) for x in (sys.A, sys.B, sys.C, sys.D))
    out = _Peaks(1)
    n = A.shape[0]
    labels = tuple(sys.state_labels)
    b, c = B[:, ii], C[oo, :]
    if n:
        A, s = balance(A)
        b, c = b / s, c * s
    _peaks_state(A[None], b[None], c[None], D[None, oo, ii], np.zeros(1),
                 wmin, wmax, out, np.zeros(1, int), labels if n else None)
    return out


#: relative accuracy of state matrices from ``control.interconnect`` (finite-difference
#: linearisation: ``docs/robustness.rst``), the error level :func:`_warn_sensitive` assumes
SS_ENTRY_ERROR = 1e-11


def _peak_sensitivity(A, b, c, d, w):
    r"""Relative change of :math:`|H(i\omega)|` for relative entry errors of 1 in A, B, C.

    First-order componentwise bound: with :math:`x = (i\omega I - A)^{-1}b`,
    :math:`y^T = c\,(i\omega I - A)^{-1}`, a perturbation :math:`|\delta A| \le
    \epsilon |A|` (likewise for ``b``, ``c``) moves :math:`H` by at most
    :math:`\epsilon\,(|y|^T|A||x| + |y|^T|b| + |c||x|)`. At the peak frequency this is
    also the first-order change of the peak itself (the maximum is stationary).
    Invariant under diagonal scaling of the states. ``nan`` where the solve is singular.
    """
    n = A.shape[0]
    Z = 1j * w * np.eye(n) - A
    try:
        x = np.linalg.solve(Z, b.astype(complex))
        y = np.linalg.solve(Z.T, c.astype(complex))
    except np.linalg.LinAlgError:
        return math.nan
    H = abs(c @ x + d)
    if not H > 0:
        return math.nan
    ay, ax = np.abs(y), np.abs(x)
    return float((ay @ np.abs(A) @ ax + ay @ np.abs(b) + np.abs(c) @ ax) / H)


def _warn_sensitive(sys, ii, oo, peak, omega, input, output, stacklevel=3):
    """Warn when entry errors of the size of ``interconnect``'s linearisation move the peak
    by more than 1e-6 (a barely damped resonance of a stiff layout's ``system()``)."""
    if not (np.isfinite(peak) and peak > 0 and sys.nstates):
        return
    A = np.asarray(sys.A, float)
    b, c = np.asarray(sys.B, float)[:, ii], np.asarray(sys.C, float)[oo, :]
    with np.errstate(all="ignore"):
        est = SS_ENTRY_ERROR * _peak_sensitivity(A, b, c, float(np.asarray(sys.D)[oo, ii]),
                                                 omega)
    if np.isfinite(est) and est > 1e-6:
        warnings.warn(
            f"frf_peak: the peak of |{output}/{input}| at {omega:.6g} rad/s is sensitive to "
            f"the accuracy of the state matrices: relative entry errors of "
            f"{SS_ENTRY_ERROR:g} (those of control.interconnect, which model.system() "
            f"uses) change it by up to a relative {est:.2g}; frf_peak(model) on the vehicle "
            "model solves its exact M, C, K instead", RuntimeWarning, stacklevel=stacklevel)


def _barely_damped_head(notes, where, describe, wfmt):
    """The common start of the barely-damped warnings, and their '(N grid points)' tail."""
    flat, w, dof = notes[0]
    at = f" at {describe(flat)}" if describe is not None else ""
    npts = len({f for f, _, _ in notes})          # a point can carry several notes
    more = f" ({npts} grid points in all)" if npts > 1 else ""
    name = f", dominant DOF {dof!r}" if dof is not None else ""
    return (f"{where}: barely damped mode at {w:{wfmt}} rad/s "
            f"({w / (2 * np.pi):.4g} Hz{name}){at}"), more


def _warn_light(notes, input, output, where, describe=None, stacklevel=3):
    """Warn about resonances whose damping is below what eigenvalues resolve."""
    if not notes:
        return
    head, more = _barely_damped_head(notes, where, describe, ".6g")
    warnings.warn(
        f"{head}: its damping is below the rounding level of the eigenvalues; the peak of "
        f"|{output}/{input}| is finite (from refined direct solves) but its relative "
        f"accuracy may be far worse than 1e-6{more}", RuntimeWarning, stacklevel=stacklevel)


def _warn_unresolved(notes, input, output, where, describe=None, stacklevel=3):
    """Warn about resonances damped in exact arithmetic but too narrow for doubles (NaN)."""
    if not notes:
        return
    head, more = _barely_damped_head(notes, where, describe, ".17g")
    warnings.warn(
        f"{head}, not resolvable: it is damped in exact arithmetic (no undamped mode), but "
        f"its resonance is narrower than {_RESOLVE_ULPS} spacings of double-precision "
        f"frequencies (or its solves do not converge), so the peak of |{output}/{input}| "
        f"is not resolvable; it is returned as NaN{more}", RuntimeWarning,
        stacklevel=stacklevel)


def _warn_undamped(notes, input, output, wmin, wmax, where, describe=None, stacklevel=3):
    if not notes:
        return
    flat, w, dof = notes[0]
    at = f" at {describe(flat)}" if describe is not None else ""
    npts = len({f for f, _, _ in notes})          # a point can carry several notes
    more = f" ({npts} grid points in all)" if npts > 1 else ""
    if dof == "static":
        msg = (f"{where}: the static response |{output}/{input}| at 0 rad/s is infinite{at}: "
               "a free (zero-frequency) motion is excited, e.g. the body is not statically "
               f"supported by its struts{more}")
    else:
        name = f", dominant DOF {dof!r}" if dof is not None else ""
        msg = (f"{where}: undamped mode at {w:.6g} rad/s ({w / (2 * np.pi):.4g} Hz{name}){at} "
               f"inside [{wmin:g}, {wmax:g}] rad/s: the peak of |{output}/{input}| is "
               f"infinite{more}")
    warnings.warn(msg, RuntimeWarning, stacklevel=stacklevel)


def frf_peak(model, input="F_s", output="zs", omega_max=50.0, omega_min=0.0, *, Hz=False):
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
    Hz : bool
        Return the frequency of the peak in Hz instead of rad/s (the interval is given
        in rad/s either way, as ``omega`` in python-control).

    Returns
    -------
    peak : float or ndarray
        Peak magnitude in output units per input unit (e.g. m/N).
    omega_peak : float or ndarray
        Frequency of the peak, rad/s (Hz with ``Hz=True``).

    Examples
    --------
    >>> from halfcar_isd import paper_model
    >>> peak, w = frf_peak(paper_model(k1=22e3, c=1100.0, b=220.0), 'F_s', 'zs', 50.0)
    >>> round(peak * 1e6, 3), round(w, 3)              # um/N, rad/s
    (107.913, 5.255)
    """
    wmin, wmax = _check_omega_range(omega_min, omega_max)
    unit = 1 / (2 * np.pi) if Hz else 1.0          # rad/s -> Hz at the boundary only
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
        _warn_light(out.light, input, output, "frf_peak")
        _warn_unresolved(out.unresolved, input, output, "frf_peak")
        if not out.light:
            _warn_sensitive(model, ii, oo, float(out.peak[0]), float(out.omega[0]), input,
                            output)
        return float(out.peak[0]), float(out.omega[0]) * unit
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
    _warn_light(out.light, input, output, "frf_peak", describe)
    _warn_unresolved(out.unresolved, input, output, "frf_peak", describe)
    if shape == ():
        return float(out.peak[0]), float(out.omega[0]) * unit
    return out.peak.reshape(shape), out.omega.reshape(shape) * unit
