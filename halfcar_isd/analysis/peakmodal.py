r"""The modal peak search: exact maxima of :math:`|H(i\omega)|` from poles and residues.

Part of the peak engine (:mod:`halfcar_isd.analysis.peaks` drives it). With the state
matrices diagonalised, :math:`A = V \operatorname{diag}(p) V^{-1}`, a SISO channel is

.. math::
    H(i\omega) = D + i\omega E + \sum_i \frac{r_i}{i\omega - p_i}, \qquad
    r_i = (C V)_i\,(V^{-1} B)_i ,

where :math:`E` is the road-velocity feedthrough of a damped tire (zero otherwise).
:math:`g(\omega) = |H|^2` and its derivatives are then analytic,

.. math::
    g' = 2\,\mathrm{Re}(\bar H H'), \quad g'' = 2\,(|H'|^2 + \mathrm{Re}(\bar H H'')),
    \quad H' = iE - i\sum_i \frac{r_i}{(i\omega - p_i)^2}, \quad
    H'' = -2\sum_i \frac{r_i}{(i\omega - p_i)^3} .

The poles tell where to look: :func:`samples` puts a coarse uniform grid, a geometric
grid and a cluster of points around every :math:`|\mathrm{Im}\,p_i|` spaced on the
resonance half-width :math:`|\mathrm{Re}\,p_i|` (so a mode with damping ratio 0.001 is
resolved as well as one with 0.3); :func:`candidates` picks the best local maxima,
bracketed by their neighbours, and :func:`search_modal` refines them by a safeguarded
Newton/bisection iteration on :math:`g' = 0`. Both ends of the interval are candidates
(``omega = 0`` is the static compliance). Everything is vectorised over grid points
(rows).
"""

from __future__ import annotations

import numpy as np

from .._base.tolerances import EPS, FLOOR, NEWTON_STEP_RTOL, SAMPLE_MERGE_RTOL, TINY

#: coarse uniform samples of [omega_min, omega_max]
_N_COARSE = 20
#: geometric samples of [omega_min, omega_max]
_N_LOG = 28
#: offsets of the samples around each pole, in units of its half-width |Re p|
_OFFSETS = np.array([0.0, 0.35, 0.8, 1.6, 3.5, 8.0, 20.0])
_OFFSETS = np.concatenate([-_OFFSETS[:0:-1], _OFFSETS])
#: number of local maxima of the samples refined per point
_N_CAND = 3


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


def samples(p, wmin, wmax, width, level=None):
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
    lo = np.clip(1e-3 * np.where(np.isfinite(slow), slow, wmax), max(wmin, FLOOR * wmax),
                 wmax)
    lo = np.maximum(lo, wmin) if wmin > 0 else np.maximum(lo, wmax * FLOOR)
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
    return _distinct(S, wmin)


def _distinct(S, wmin):
    r"""The distinct frequencies of sorted samples ``S`` (N, K), in order, padded per row
    to the longest row with its last one.

    Samples within ``SAMPLE_MERGE_RTOL`` of the next one are one frequency, the largest
    of the run (so that ``wmax`` itself survives the rounding of the grids), except the
    first run, which is ``wmin`` itself (an end of the interval is reported as that end,
    not one ulp inside it): brackets then span distinct frequencies. The grids and
    clusters overlap (clusters clipped to an end of the interval, the identical clusters
    of a repeated pole: every pole of a symmetric half car is double), so a third to a
    half of the samples repeat another; the sums are evaluated once per distinct
    frequency. The padding repeats the row's last frequency (``wmax``); :func:`candidates`
    relies on this form (distinct in order, then the padding).
    """
    last = np.empty(S.shape, bool)                 # the last (largest) sample of its run
    last[:, -1] = True
    np.greater(S[:, 1:], S[:, :-1] * (1 + SAMPLE_MERGE_RTOL), out=last[:, :-1])
    count = last.sum(axis=1)
    m = int(count.max(initial=1))
    # the runs' last samples first, in order (a second sort: cheaper than a compaction)
    D = np.sort(np.where(last, S, np.inf), axis=1)[:, :m]
    D[:, 0] = wmin
    return np.where(np.arange(m) < count[:, None], D,
                    np.take_along_axis(D, count[:, None] - 1, axis=1))


def candidates(S, G):
    """Largest local maxima of ``G`` along axis 1: indices and their neighbours (-1: none).

    ``S`` is in the form :func:`samples` returns (per row distinct frequencies in
    order, then a padding that repeats the last one), ``G`` the values on it; the
    neighbours of a sample are the previous and the next distinct one (the last one's
    next is the last column, a copy of it).
    """
    N, K = S.shape
    new = np.ones((N, K), bool)
    np.greater(S[:, 1:], S[:, :-1], out=new[:, 1:])
    last = (new.sum(axis=1) - 1)[:, None]         # the last distinct sample
    gp = np.empty_like(G)
    gp[:, 0], gp[:, 1:] = G[:, 0], G[:, :-1]
    gn = np.empty_like(G)
    gn[:, :-1], gn[:, -1] = G[:, 1:], G[:, -1]
    np.put_along_axis(gn, last, G[:, -1:], axis=1)
    val = np.where(new & (G >= gp) & (G >= gn), G, -np.inf)
    k = min(_N_CAND, G.shape[1])
    idx = np.argpartition(-val, k - 1, axis=1)[:, :k]
    ok = np.isfinite(np.take_along_axis(val, idx, axis=1))
    lo = np.maximum(np.minimum(idx, last) - 1, 0)
    hi = np.where(idx < last, idx + 1, K - 1)
    return np.where(ok, idx, -1), lo, hi


def _refine_modal(p, r, d, e, lo, hi, w0, iters=80):
    """Safeguarded Newton/bisection on g'(w) = 0 in [lo, hi]; vectorised over rows."""
    def gprime(w, rows=slice(None)):
        """g' and g'' at ``w`` (rows,) or (rows, k)."""
        one = w.ndim == 1
        H, H1, H2 = _modal_eval(p[rows], r[rows], d[rows], e[rows],
                                w[:, None] if one else w, order=2)
        if one:
            H, H1, H2 = H[:, 0], H1[:, 0], H2[:, 0]
        g1 = 2.0 * (np.conj(H) * H1).real
        g2 = 2.0 * (np.abs(H1) ** 2 + (np.conj(H) * H2).real)
        # a real channel has an even |H(iw)|^2: g'(0) = 0 exactly (its computed value is
        # rounding of the conjugate residues, which moved a static maximum to w = 4e-16);
        # the sign of g' just above 0 is that of g''(0)
        g1 = np.where(w == 0.0, np.sign(g2) * TINY, g1)
        return g1, g2

    g1_lo, g1_hi, g1_0 = gprime(np.stack([lo, hi, w0], axis=1))[0].T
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
        # a converged step is taken where it lands: at the maximum g' > 0 by rounding
        # makes w the new lower end, on which wn = w is no interior point (it was
        # refused, and a bisection threw the iterate to the middle of the bracket,
        # from where it crept back linearly: up to 80 more evaluations)
        done = (g2 < 0) & (np.abs(wn - wa) <= NEWTON_STEP_RTOL * np.abs(wa) + TINY)
        ok |= done & (wn >= la) & (wn <= ha)
        w[a] = np.where(ok, wn, np.where(done, wa, 0.5 * (la + ha)))
        lo[a], hi[a] = la, ha
        narrow = (ha - la) <= 4 * EPS * np.abs(wa) + TINY
        active[a] = ~(done | narrow)
    return w  # rows without a +/- bracket return w0 (the caller compares values)


def _nonzero_terms(p, r):
    """The poles and residues of the terms with ``r != 0``, padded per row with zero
    terms (on a pole moved to the negative real axis) to the longest row."""
    nz = r != 0
    m = max(int(nz.sum(axis=1).max(initial=0)), 1)
    if m == r.shape[1]:
        return p, r
    order = np.argsort(~nz, axis=1, kind="stable")[:, :m]
    p, r = np.take_along_axis(p, order, axis=1), np.take_along_axis(r, order, axis=1)
    return np.where(r == 0, -np.abs(p) - 1.0, p), r


def search_modal(p, r, d, e, wmin, wmax, width, level=None):
    """Exact peak of |H| on [wmin, wmax] from modal data; rows are grid points.

    The samples are placed from every pole; the sums then run over the terms with a
    nonzero residue only (a merged repeated pole's partners, undamped poles and noise
    residues are exact zeros: half of the paper car's twelve terms).
    """
    S = samples(p, wmin, wmax, width, level)
    p, r = _nonzero_terms(p, r)
    with np.errstate(all="ignore"):
        H, _, _ = _modal_eval(p, r, d, e, S)
    G = np.abs(H) ** 2
    G = np.where(np.isfinite(G), G, -np.inf)
    idx, ilo, ihi = candidates(S, G)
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


def dominant(vec, labels):
    if labels is None:
        return None
    n = len(labels)
    return labels[int(np.argmax(np.abs(vec[-n:])))] if n else None
