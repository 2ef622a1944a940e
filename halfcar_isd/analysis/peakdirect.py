r"""The direct-solve path of the peak engine: one point at a time, by refined solves.

Points whose eigenvector matrix is ill-conditioned (near-defective, repeated
eigenvalues), whose modal values may have lost digits, or that carry an undamped or
barely damped pole are decided here (:mod:`halfcar_isd.analysis.peaks` sends them):

- :func:`direct_h` evaluates :math:`h(\omega) = C (i\omega I - A)^{-1} B + d + i\omega e`
  by solves whose residuals are computed in ``numpy.longdouble`` (its static value
  from a refined solve of :math:`A`, or from a ladder of small frequencies where
  :math:`A` is singular); :func:`refined_values` is its batched counterpart;
- :func:`undamped_verdict` decides what a pole whose damping is within its rounding
  level of 0 does (an infinite peak, a hidden mode, a barely damped resonance, or one
  narrower than doubles resolve: :data:`RESOLVE_ULPS`);
- :func:`peak_direct` searches one point: samples around the poles (:func:`samples
  <halfcar_isd.analysis.peakmodal.samples>`), each distinct frequency solved once, and
  a derivative-free zoom that stops where the maximum is flat to rounding (its
  parabola through three samples exceeds the best by at most ``4 eps``).

With a vehicle model the evaluator ``h`` comes from the exact second-order matrices
(:mod:`halfcar_isd.analysis.peakexact`), which also give it exact-arithmetic answers
(``h.undamped``, ``h.accurate``) that the verdicts use.
"""

from __future__ import annotations

import math

import numpy as np

from .._base.linalg import eig_conditions
from .._base.tolerances import (
    EPS,
    HALF_POWER_RTOL,
    HIDDEN_BAND_RTOL,
    PEAK_COND_MAX,
    POLE_SPAN_LEVELS,
    POLE_SPAN_RTOL,
    STATIC_COND_MAX,
    TERMS_NOISE_RTOL,
    TINY,
)
from .peakmodal import candidates, dominant, samples


def refined_values(A, B, C, d, e, w, rounds=2):
    """``C (i w I - A)^{-1} B + d + i w e`` per row (one ``w > 0`` each), refined solves.

    The batched counterpart of :func:`direct_h` (same extended-precision residuals).
    """
    n = A.shape[-1]
    Mw = 1j * w[:, None, None] * np.eye(n) - A
    with np.errstate(all="ignore"):
        x = solve_each(Mw, B.astype(complex))
        hit = ~np.all(np.isfinite(x), axis=1)          # exactly on a pole
        xl = x.astype(np.clongdouble)
        Al, Bl = A.astype(np.longdouble), B.astype(np.longdouble)
        wl = w.astype(np.longdouble)[:, None]
        for _ in range(rounds):
            resid = Bl - (1j * wl * xl - np.einsum("kij,kj->ki", Al, xl))
            xl = xl + solve_each(Mw, resid.astype(complex))
        val = (np.einsum("ki,ki->k", C.astype(np.longdouble), xl).astype(complex) + d
               + 1j * w * e)
        return np.where(hit, np.inf, val)


def solve_each(Mw, rhs):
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


def direct_h(A, B, C, d, e, rounds=2):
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
                sol = solve_each(Mw, np.broadcast_to(B, (wn.size, n)).astype(complex))
                hit = ~np.all(np.isfinite(sol), axis=1)     # exactly on a pole
                xl = sol.astype(np.clongdouble)
                wl = wn.astype(np.longdouble)[:, None]
                for _ in range(rounds):
                    resid = Bl - (1j * wl * xl - xl @ Al.T)
                    xl = xl + solve_each(Mw, resid.astype(complex))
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
        if np.linalg.cond(A) < STATIC_COND_MAX:
            x = np.linalg.solve(-A, B).astype(np.longdouble)
            for _ in range(rounds):
                x = x + np.linalg.solve(-A, (Bl + Al @ x).astype(float))
            return complex(x @ Cl) + d
        lam, vec = np.linalg.eig(A)
        with np.errstate(all="ignore"):
            kap = np.linalg.cond(vec)
        # well-conditioned eigenvectors: poles are exact to ~eps ||A||; a defective zero
        # eigenvalue splits by ~sqrt(eps) ||A||
        scale = max(np.linalg.norm(A), TINY)
        zero_level = 1e3 * EPS * scale if kap < PEAK_COND_MAX else 10 * math.sqrt(EPS) * scale
        mags = np.abs(lam)
        slow = mags[mags > zero_level]
        w1 = 1e-4 * (slow.min() if slow.size else 1.0)
        ws = w1 * 10.0 ** -np.arange(0, 4)
        with np.errstate(all="ignore"):
            X = solve_each(1j * ws[:, None, None] * eye - A,
                            np.broadcast_to(B, (ws.size, n)).astype(complex))
            seen = np.abs(X @ C) > TERMS_NOISE_RTOL * np.linalg.norm(C) * np.linalg.norm(X, axis=1)
        if not seen.any():
            return d                          # the channel does not see the drift at all
        hs = np.abs(h(ws))
        if not np.all(np.isfinite(hs)) or hs[-1] > 3 * hs[0] + TINY:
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
            span = max(POLE_SPAN_LEVELS * delta, POLE_SPAN_RTOL * w0)
            lo, hi = max(wmin, w0 - span), min(wmax, w0 + 0.937 * span)
            gz, wz = _zoom(h, lo, hi, -np.inf, w0, rounds=12)
            if (np.isfinite(gz) and math.sqrt(gz) > 3.0 * g.max()
                    and not (terms is not None and math.sqrt(gz) <= TERMS_NOISE_RTOL * terms(wz))):
                return True, math.sqrt(gz), wz         # a barely damped resonance
            return True, -np.inf, w0                   # hidden: |h| is smooth there
        w1 = w0 + dist[0] if w0 + dist[0] <= wmax else w0 - dist[0]
        if terms is not None and abs(h(np.array([w1]))[0]) <= TERMS_NOISE_RTOL * terms(w1):
            # rounding level of its own terms beside the pole: an exactly decoupled
            # channel whose noise grows towards the pole, not a resonance
            return True, -np.inf, w0
    span = max(POLE_SPAN_LEVELS * delta, POLE_SPAN_RTOL * w0)
    # an asymmetric bracket: no sample falls exactly on the computed pole
    lo, hi = max(wmin, w0 - span), min(wmax, w0 + 0.937 * span)
    g, w = _zoom(h, lo, hi, -np.inf, w0, rounds=40)
    if not np.isfinite(g):
        return False, np.inf, w0
    probe = w + np.array([-1.0, 1.0]) * max(HALF_POWER_RTOL * w, 1e3 * EPS * w)
    gp = np.abs(h(probe)) ** 2
    # half-power points closer than 1e-12 of the frequency: not a resolvable damping
    finite = bool(np.all(gp >= 0.5 * g))
    return finite, math.sqrt(g), w


def undamped_verdict(h, w0, delta, wmin, wmax, poles=None):
    r"""What a pole at ``w0`` whose damping is within its rounding ``delta`` of 0 does.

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

    The neighbourhood is :math:`|s - i\omega_0| \le \sigma`, :math:`\sigma =
    \max(10^3\delta, 10^{-9}\omega_0)` (``POLE_SPAN_LEVELS``, ``POLE_SPAN_RTOL``), with
    :math:`\delta = 10\,n\,\epsilon\|A\|_F\kappa` the pole's rounding level from its
    condition number: every computed pole there (``poles``, the point's eigenvalues, in
    the upper half-plane) stands for an exact one within :math:`\delta` of it. When
    they outnumber the exact undamped eigenvalues there (counted with multiplicity,
    :meth:`~halfcar_isd.analysis.exactmodes.UndampedModes.multiplicity`), a mode damped
    in exact arithmetic shares the frequency with the undamped ones: if the channel
    sees none of those, it is not ``'hidden'``; the damped mode's resonance decides, as
    for a damped mode alone (both wheel hops of a car at :math:`\sqrt{k_t/m_u}`: the
    rear one undamped and unseen from the front road, the front one damped through a
    strut damper, :math:`\zeta \approx 1.5 \cdot 10^{-10}`, below the rounding level
    of its pole).
    """
    exact = getattr(h, "undamped", None)
    U = exact() if exact is not None else None
    span = max(POLE_SPAN_LEVELS * delta, POLE_SPAN_RTOL * w0)
    near = (max(w0 - span, 0.0), w0 + span)
    n_und = U.all(*near) if U is not None else 0
    n_seen = U.seen(*near) if n_und else 0
    # a damped mode beside unseen undamped ones: more computed poles near i w0 than
    # exact undamped eigenvalues there
    mixed = False
    if n_und and not n_seen and poles is not None:
        pa = np.asarray(poles)
        n_near = np.count_nonzero((np.abs(pa - 1j * w0) <= span) & (pa.imag > 0))
        mixed = bool(n_near > U.multiplicity(*near))
    damped = U is not None and (not n_und or mixed)  # a mode damped in exact arithmetic
    if U is not None and n_und and not n_seen and not mixed:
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
    return _resolve_narrow(h, w)


#: a barely damped resonance is resolved when its half-power half-width spans at least
#: this many doubles (the maximum over representable frequencies is then within
#: (1/(2 * 512))^2 / 2 = 5e-7 of the supremum, the documented accuracy of a peak)
RESOLVE_ULPS = 512


def _resolve_narrow(h, w):
    r"""A resonance damped in exact arithmetic whose half-power points are closer than
    1e-12 of its frequency: ``('peak', value, omega)`` where doubles resolve it,
    otherwise ``('unresolved', nan, omega)``.

    Near an isolated pole :math:`1/|H|^2` is a parabola in :math:`\omega`; it is fitted to
    values from solves with exact rational residuals (``h.accurate``: the
    extended-precision ones are off by ~cond(Z) 1e-19, 30x at damping ratio 1e-14),
    on a bracket grown from one spacing of ``omega`` until it spans the half-power
    band. The half-width :math:`\sqrt{c/a}` must span :data:`RESOLVE_ULPS` spacings; the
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
    if not half >= RESOLVE_ULPS * u:
        return "unresolved", np.nan, wc
    best_v, best_w = -1.0, wc
    for x in (np.nextafter(wc, 0.0), wc, np.nextafter(wc, np.inf)):
        v = accurate(float(x))
        if v is not None and np.isfinite(v) and abs(v) > best_v:
            best_v, best_w = abs(v), float(x)
    if best_v <= 0:
        return "unresolved", np.nan, wc
    return "peak", best_v, best_w


def peak_direct(A, B, C, d, e, p, V, wmin, wmax, out, flat, labels, h=None):
    """One point whose eigenvectors are ill-conditioned: direct solves of (jw I - A)."""
    scale = max(np.linalg.norm(A), TINY)
    if h is None:
        h = direct_h(A, B, C, d, e)

    delta = 1e3 * EPS * scale
    # a zero eigenvalue is computed within ~eps ||A|| kappa_i of 0 (kappa_i: its condition
    # number); a defective one (a Jordan block, ill-conditioned eigenvectors) splits by
    # ~sqrt(eps) ||A||, which bounds the level. A well-conditioned slow pole (a strut node
    # creeping at 1e-4 rad/s next to a 1e5 tire) is not a zero pole: taken for one, the
    # FRF below 1e-4 of the next pole was replaced by its static value (0.05 instead of
    # 0.00497 at omega_min = 1e-3 for F_s -> zs of a symmetric half car)
    zero_level = np.minimum(10 * math.sqrt(EPS) * scale,
                            np.maximum(delta, 10 * p.size * EPS * scale * _eig_kappa(V)))
    verdicts = _undamped_poles(h, p, V, zero_level, delta, wmin, wmax, out, flat, labels)
    if verdicts is None:
        return
    hidden, light = verdicts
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
    if np.isfinite(h0) and floor > wmin and _diverges_to_floor(h, h0, floor):
        h0 = complex(np.inf)
    if not np.isfinite(h0):
        # an infinite limit (a free drift excited): |h| grows like 1/w or 1/w^2 below
        # the floor, it does not stay at its limit; positive frequencies are solved
        floor = 0.0

    def h(w):
        w = np.asarray(w, float)
        out_ = h_raw(np.maximum(w, floor))
        return np.where((w < floor) | (w == 0.0), h0, out_)

    level = np.where(np.abs(p) <= zero_level, zero_level, delta)
    S = samples(p[None], wmin, wmax, width[None], level[None])[0]
    # repeated poles give repeated samples (merged by samples): each frequency solved once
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
        if band.size and np.any(np.abs(w - band) <= HIDDEN_BAND_RTOL * band):
            return True
        return terms is not None and w > 0 and g <= (TERMS_NOISE_RTOL * terms(w)) ** 2

    if band.size:
        G = np.where(np.any(np.abs(S[:, None] - band) <= HIDDEN_BAND_RTOL * band,
                            axis=1), 0.0, G)

    idx, ilo, ihi = (a[0] for a in candidates(S[None], G[None]))
    best_g, best_w = -np.inf, wmin
    found = []                          # the refined candidates (g, w)
    for k, klo, khi in zip(idx, ilo, ihi, strict=True):
        if k < 0:
            continue
        gv, wv = _zoom_peak(h, S[klo], S[khi], G[k], S[k])
        if np.isfinite(gv) and noise(gv, wv):
            gv, wv = (G[k], S[k]) if not noise(G[k], S[k]) else (0.0, wv)
        found.append((gv, wv))
        if gv > best_g:
            best_g, best_w = gv, wv
    if best_g > 0 and noise(best_g, best_w):
        best_g = 0.0
    peak = math.sqrt(max(best_g, 0.0))
    if any(abs(best_w - w_res) <= POLE_SPAN_RTOL * w_res for _, w_res, _ in light):
        peak = 0.0          # the same resonance, whose accurate value is in ``light``
    accurate = getattr(h_raw, "accurate", None)
    if accurate is not None and best_w > 0 and peak > 0:
        # the value at the chosen frequency from solves with exact residuals: next to a
        # (nearly) undamped mode the extended-precision ones can be off by far more than
        # the peak (6.7e-5 where exact arithmetic gives 2.0e-5)
        v = accurate(best_w)
        if v is not None and np.isfinite(v):
            if abs(v) < 0.5 * peak:
                # not attained at all: the solves there amplified rounding (along a free
                # drift near w = 0: 1e65 where the FRF is 0.5, hiding 0.501 at
                # omega_max); every candidate is valued by the exact-residual solves
                peak, best_w = _best_accurate(accurate, found, abs(v), best_w)
            else:
                peak = abs(v)
    for g_res, w_res, name in light:
        if g_res > peak:
            peak, best_w = g_res, w_res
            out.light.append((flat, w_res, name))
    out.peak[flat], out.omega[flat] = peak, best_w


def _diverges_to_floor(h, h0, floor):
    """A finite static limit ``h0`` that rests on a divergent coefficient taken as zero
    (``h.static_doubt``: below its error bound, not decidable exactly, a stiffness
    singular to rounding only), refuted by solves: below the ``floor`` only zero poles
    are left, exact zeros of the deflated structure, so ``|h|`` growing towards the floor
    (about 10x per decade for a 1/s term, 100x for 1/s^2; a finite limit stays flat
    there), above the rounding of its own terms (noise along a free drift grows like
    1/w too), is that divergence (a 1/s pitch rate of 1.04e-4 against a bound of
    1.35e-4 gave 2.32 "at" the floor)."""
    doubt = getattr(h, "static_doubt", None)
    if doubt is None or not doubt():
        return False
    g_floor, g_decade = np.abs(h(np.array([floor, 10 * floor])))
    terms = getattr(h, "terms", None)
    seen = terms is not None and g_floor > 1e3 * TERMS_NOISE_RTOL * terms(floor)
    return bool(seen and g_floor > 1e3 * abs(h0) and g_floor >= 5 * g_decade)


def _best_accurate(accurate, found, v0, w0):
    """The largest of the candidates ``found`` ``(g, w)`` valued by ``accurate`` (solves
    with exact residuals), starting from ``(v0, w0)``: ``(peak, omega)``."""
    peak, omega = v0, w0
    for _, w in found:
        v = accurate(w) if w > 0 else None
        if v is not None and np.isfinite(v) and abs(v) > peak:
            peak, omega = abs(v), w
    return peak, omega


def _undamped_poles(h, p, V, zero_level, delta, wmin, wmax, out, flat, labels):
    """Verdicts on the undamped poles of one point (:func:`undamped_verdict`), conjugates
    and repeated poles once: ``None`` when one decides the point (an infinite or
    unresolvable peak, stored in ``out``), otherwise ``(hidden, light)``: the
    frequencies of the undamped modes the channel does not see and the barely damped
    resonances ``(peak**2, omega, dominant DOF)``.
    """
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
                and not any(abs(wk - x) <= max(POLE_SPAN_LEVELS * delta, POLE_SPAN_RTOL * wk)
                            for x in done)):
            done.append(wk)
            kind, g_res, w_res = undamped_verdict(h, wk, delta, wmin, wmax, poles=p)
            if kind in ("inf", "unresolved"):
                out.peak[flat] = np.inf if kind == "inf" else np.nan
                out.omega[flat] = w_res if kind == "inf" else np.nan
                (out.undamped if kind == "inf" else out.unresolved).append(
                    (flat, w_res, dominant(vk, labels)))
                return None
            if kind in ("hidden", "none"):
                hidden.append(wk)
            elif kind == "peak":
                light.append((g_res, w_res, dominant(vk, labels)))
    return hidden, light


def _eig_kappa(V):
    """Condition numbers ``||v_i|| ||u_i||`` of the eigenvalues (``inf`` where ``V`` is
    singular to working precision)."""
    with np.errstate(all="ignore"):
        try:
            Vi = np.linalg.inv(V)
        except np.linalg.LinAlgError:
            return np.full(V.shape[-1], np.inf)
        kap, _ = eig_conditions(V, Vi)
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
        if hi - lo <= 4 * EPS * abs(w[k]) + TINY:
            break
    return best_g, best_w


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
            flat = g[k] - min(glo, ghi) <= 16 * EPS * g[k]
        if flat or hi - lo <= 4 * EPS * abs(w[k]) + TINY:
            break
        wi = np.linspace(lo, hi, m)[1:-1]
        with np.errstate(all="ignore"):
            gi = np.abs(h(wi)) ** 2
        w = np.concatenate([[lo], wi, [hi]])
        g = np.concatenate([[glo], np.where(np.isnan(gi), -np.inf, gi), [ghi]])
    return best_g, best_w
