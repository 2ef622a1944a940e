r"""The peak engine: exact peaks of :math:`|H(i\omega)|` over a frequency interval, batched.

:func:`peaks_mck` (vehicle models: any grid of M, C, K, in chunks of bounded memory)
and :func:`peaks_ss` (a python-control state-space system) find
:math:`\max_{\omega_{min} \le \omega \le \omega_{max}} |H(i\omega)|` of one channel
exactly (not on a frequency grid); :func:`~halfcar_isd.frf_peak` and
:func:`~halfcar_isd.response_map` are built on them. The results and their notes
(undamped modes, barely damped and unresolvable resonances) accumulate in a
:class:`Peaks`; :func:`warn_undamped`, :func:`warn_light` and :func:`warn_unresolved`
turn the notes into warnings.

Each batch of first-order channels :math:`C (sI - A)^{-1} B + D + sE` is diagonalised,
:math:`A = V \operatorname{diag}(p) V^{-1}`, and searched from its poles and residues
(:mod:`halfcar_isd.analysis.peakmodal`: the equations are there). :func:`classify`
gives the rounding level of every pole and residue,

.. math:: \delta_i = 10\,n\,\epsilon \|A\|_F \kappa_i, \qquad
          \kappa_i = \|v_i\|\,\|u_i\| ,

and from it the undamped poles (:math:`|\mathrm{Re}\,p_i| \le \delta_i <
|\mathrm{Im}\,p_i|`), the zero poles (a free drift) and the residues that are rounding
noise. A mode with (numerically) zero damping inside the interval whose residue is not
zero gives an infinite peak and a note naming the mode.

Poles closer than their rounding levels are merged into one repeated pole carrying
the summed residue (:func:`_merge_repeated`); what that changes in the modal curve,

.. math:: \Bigl|\sum_{i \ne l} \frac{r_i\,(p_i - p_l)}{(i\omega - p_i)(i\omega - p_l)}
          \Bigr| \le \sum_{i \ne l} \frac{|r_i|\,|p_i - p_l|}{d_i\,d_l}

(:math:`p_l` the cluster's first pole, :math:`d_i` the distance of :math:`p_i` from the
interval on the imaginary axis; :func:`_merge_moved`), is counted with the residues
dropped as noise: where either can move the curve by more than ``PEAK_DROPPED_RTOL``
of the modal peak, the point is searched by direct solves.

A channel whose residues all cancel to rounding on repeated poles (an exactly
decoupled channel of a symmetric car: the front road seen at the rear wheel) is
checked for noise on the modal samples (:func:`rounding_noise`, the direct search's own
test) and gets a zero peak without direct solves.

Points whose eigenvector matrix is ill-conditioned (condition number above
:data:`~halfcar_isd._base.tolerances.PEAK_COND_MAX`: near-defective, repeated
eigenvalues), whose mass matrix is singular (a massless internal strut node), whose
modal values may have lost digits, or that carry an undamped pole are handled one by one
by the direct-solve path (:mod:`halfcar_isd.analysis.peakdirect`), with evaluators from
the exact M, C, K where there are any (:mod:`halfcar_isd.analysis.peakexact`).
"""

from __future__ import annotations

import math
import numbers
import warnings

import numpy as np

from .._base.linalg import abs2, balance, batch_rows, eig_conditions
from .._base.tolerances import (
    EPS,
    FIRST_ORDER_DOUBT_RTOL,
    MERGE_KAPPA_MAX,
    MODAL_FAR_RTOL,
    MODAL_VALUE_RTOL,
    PEAK_COND_MAX,
    PEAK_DROPPED_RTOL,
    POLE_SPAN_LEVELS,
    POLE_SPAN_RTOL,
    STATIC_AGREE_RTOL,
    TERMS_NOISE_RTOL,
    TINY,
)
from ..vehicles.firstorder import first_order
from ..vehicles.mck import MCK
from .peakdirect import RESOLVE_ULPS, direct_h, peak_direct, refined_values, undamped_verdict
from .peakexact import mck_exact
from .peakmodal import dominant, samples, search_modal

#: default number of grid points per chunk (bounded memory)
CHUNK = 2048


# ------------------------------------------------------------------------------- helpers ---
def as_mck(model, where, message=None):
    """The direct M, C, K model of a vehicle model (or an MCK itself)."""
    if isinstance(model, MCK):
        return model
    if hasattr(model, "matrices"):
        return model.matrices()
    message = message or f"{where}() needs a HalfCar, QuarterCar or MCK model"
    raise TypeError(f"{message}; got {type(model).__name__}")


def check_omega_range(omega_min, omega_max):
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


class Peaks:
    """Accumulates peak results and the notes (undamped modes, unsupported body)."""

    def __init__(self, N):
        self.peak = np.empty(N)
        self.omega = np.empty(N)
        self.undamped = []          # (flat index, omega, dominant label or None)
        self.light = []             # barely damped resonances (same fields)
        self.unresolved = []        # barely damped, narrower than doubles resolve (NaN)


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


def classify(A, B, C, p, V, Vi, kap, wmin, wmax, zero_terms=True):
    r"""Residues and the pole classes of a batch of diagonalised channels.

    The rounding level of eigenvalue :math:`p_i` is :math:`\delta_i = 10\,n\,\epsilon
    \|A\|_F \kappa_i` with :math:`\kappa_i = \|v_i\|\,\|u_i\|` its condition number (right
    and left eigenvectors); that of a residue :math:`10\,n\,\epsilon\,\kappa_i \|C\| \|B\|`.
    A pole is *undamped* when :math:`|\mathrm{Re}\,p_i| \le \delta_i < |\mathrm{Im}\,p_i|`
    (zero within rounding, oscillating), a *zero pole* when :math:`|p_i| \le \delta_i`
    (a free drift); its residue is *visible* when it exceeds 1000 times its rounding
    level. Every undamped pole inside the interval goes to the direct-solve verdict,
    whatever its residue: a term :math:`r_i/(i\omega - p_i)` can reach
    :math:`|r_i|/|\mathrm{Re}\,p_i|` at :math:`\omega = |\mathrm{Im}\,p_i|`, and with
    :math:`|\mathrm{Re}\,p_i|` known only to within :math:`\delta_i` of 0 no residue
    bound, not even :math:`|r_i| \le 10\,n\,\epsilon\,\kappa_i\|C\|\|B\|`, bounds that
    (a 0.01 rad/s mode behind a 10 N/m spring, damping ratio ~5e-12: residue 9.4e-6,
    4e-5 of its rounding level 0.24, and a peak of 1.9e8 against 4.8e5 elsewhere).
    Invisible residues are set to 0 (an unobservable drift, a mode hidden by
    symmetry: noise that would otherwise make a spurious peak next to an undamped pole).
    A slow real pole is neither: it is a creep, with a finite response.

    The last result is, per point, the largest effect of a residue dropped as noise
    plus the bound of what merging repeated poles changed (:func:`_merge_moved`), both
    over the interval: where it exceeds ``PEAK_DROPPED_RTOL`` of the modal peak, the
    modal curve is not the FRF to that accuracy. A dropped term reaches
    :math:`(|r_i| + \text{noise})/|\mathrm{Re}\,p_i|`; that of a zero pole, or of an
    undamped one outside the interval, whose place is known only to within
    :math:`\delta_i`, reaches that over :math:`d_i - \delta_i`, :math:`d_i` its least
    distance from :math:`i[\omega_{min}, \omega_{max}]`: unbounded from :math:`\omega = 0`
    (a body floating on a damper creeps on zero poles whose terms carry the
    transmissibility to its static limit). Only with ``zero_terms``: the direct search
    decides a zero pole's effect from the second-order model's exact static structure; a
    state-space model has none, and there a zero pole with a residue below its rounding
    level (a rounding-level eigenvalue of a block interconnection, 3.9e-14, seen with a
    residue of 3.8e-15) is noise, as before.
    """
    ns = p.shape[1]
    delta = rounding_levels(A, kap)
    vb, cv = _modal_factors(V, Vi, B, C)
    r = cv * vb
    rnoise = 10 * ns * EPS * kap * np.sqrt((C * C).sum(axis=1) * (B * B).sum(axis=1))[:, None]
    r_single = r
    r, rnoise, absorbed, lead = _merge_repeated(p, r, rnoise, delta, kap)
    visible = np.abs(r) > 10 * rnoise
    zero = np.abs(p) <= delta
    osc = (np.abs(p.real) <= delta) & ~zero
    # an undamped pole is re-checked by direct solves (_resonance: does |h| grow towards
    # it?), whatever its residue: a residue even below its (safe, 10 n eps) rounding level
    # is unbounded in effect over an unknown |Re p| <= delta (a body mode seen through a
    # stiff tire has a residue ~1e-7 of |C||B|; a 0.01 rad/s mode behind a 10 N/m spring
    # one of 4e-5 of its rounding level, and a peak of 1.9e8); the direct verdict tells a
    # hidden mode (|h| smooth towards it) from a resonance
    inside = (np.abs(p.imag) >= wmin) & (np.abs(p.imag) <= wmax)
    undamped = osc & inside
    static = zero & visible & (wmin == 0.0)
    # what a dropped residue can still do: up to (|r| + its noise)/|Re p| near w = |Im p|;
    # the partners of a merged repeated pole drop no residue: theirs (and their rounding
    # levels) are carried by the cluster's first pole, whose own test covers them; but
    # moving them onto that pole changes the curve (_merge_moved), which is counted too
    # a zero pole (|p| <= delta) or an undamped one outside the interval is only known to
    # within delta of where it is: its dropped term reaches (|r| + noise) over its least
    # distance from the interval less delta, unbounded where the interval comes within
    # delta (a body floating on a damper: creep poles at 4e-5 rad/s with a rounding level
    # of 1e-2, whose terms lift the transmissibility from 0.9965 to 1 as w -> 0)
    near = _interval_distance(p, wmin, wmax) - delta
    with np.errstate(all="ignore"):
        lost = np.where(visible | (osc & inside) | absorbed | (zero & ~zero_terms), 0.0,
                        (np.abs(r) + rnoise) / np.maximum(
                            np.where(zero | osc, near, np.abs(p.real)), TINY))
    lost = lost.max(axis=1, initial=0.0)
    if lead is not None:
        lost = lost + _merge_moved(p, r_single, lead, absorbed, zero | (osc & inside),
                                   wmin, wmax)
    r = np.where(visible, r, 0.0)      # below its rounding level a residue is noise
    width = np.maximum(np.abs(p.real), delta)
    return r, undamped, static, width, delta, lost


def _modal_factors(V, Vi, B, C):
    """``V^-1 B`` and ``C V`` of a batch of SISO channels (N, n) each: the residues are
    their product."""
    return ((Vi @ B[:, :, None].astype(complex))[..., 0],
            (C[:, None, :].astype(complex) @ V)[:, 0])


def rounding_levels(A, kap):
    r"""The eigenvalues' rounding levels :math:`\delta_i = 10\,n\,\epsilon\,\|A\|_F
    \kappa_i` of a batch of state matrices ``A`` (N, n, n), ``kap`` (N, n) their
    condition numbers: (N, n)."""
    return 10 * A.shape[-1] * EPS * np.linalg.norm(A, axis=(-2, -1))[:, None] * kap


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
    boolean mask): nothing of theirs is dropped. ``lead`` (the index of each pole's
    cluster lead, ``None`` without clusters) is returned last, for
    :func:`_merge_moved`, which bounds what moving the partners onto it changes.

    Only eigenvalues with well-conditioned eigenvectors (condition number ``kap`` below
    1e5) are merged: a *defective* eigenvalue (a Jordan block, e.g. the rigid-body drift
    of an undamped, unsupported body, :math:`1/s^2`) splits into poles with nearly
    parallel eigenvectors whose residues sum to the :math:`1/s` coefficient only; kept
    apart, their large residues still tell that the channel sees the drift.
    """
    lead = repeated_clusters(p, delta, kap, leads=True)
    if lead is None:                               # no pole is close to another one
        return r, rnoise, np.zeros(p.shape, bool), None
    rsum = _onto_leads(r.real, lead) + 1j * _onto_leads(r.imag, lead)
    nsum = _onto_leads(rnoise + EPS * np.abs(r), lead)
    first = lead == np.arange(p.shape[1])           # each cluster's first pole
    return np.where(first, rsum, 0.0), np.where(first, nsum, rnoise), ~first, lead


def _merge_moved(p, r, lead, absorbed, skip, wmin, wmax):
    r"""What merging repeated poles changed in the modal curve, at most, over the interval.

    A cluster's terms :math:`\sum_{i} r_i/(i\omega - p_i)` (single residues ``r``) become
    :math:`(\sum_i r_i)/(i\omega - p_l)` on its first pole :math:`p_l` (``lead``); the
    difference is

    .. math:: \sum_{i \ne l} \frac{r_i\,(p_i - p_l)}{(i\omega - p_i)(i\omega - p_l)},
              \qquad |\cdot| \le \sum_{i \ne l}
              \frac{|r_i|\,|p_i - p_l|}{d_i\,d_l}, \quad
              d_i = \min_{\omega_{min} \le \omega \le \omega_{max}} |i\omega - p_i|
              = |i\,\mathrm{clip}(\mathrm{Im}\,p_i) - p_i| .

    For an exactly repeated pole the merged form is the FRF (its split is rounding), for
    poles that are merely closer than their (safe) rounding levels the single terms
    are: struts of equal parameters on unequal wheels have internal creep poles
    1.1e-9 apart (their rounding level 9.7e-10) with residues of 9e-3 that cancel to
    1.7e-10, and the merge moved the curve of a 7e-10 channel by its full value. The
    modal data cannot tell which case holds, so this bound, per point (N,), is counted
    with the dropped residues: above the tolerance the point is searched directly;
    below it the two forms are one curve to that accuracy, and which case holds does
    not matter. It is the change of the computed sum (the computed split
    :math:`|p_i - p_l|`), not a bound of the exact poles' split: adding their rounding
    levels would charge every exactly repeated pole (the paper car's: 2e-9 to 3e-9 of
    the peak, against 4e-12 for the computed split) with an error its merged form does
    not have.
    Clusters on zero poles or on (numerically) undamped poles inside the interval
    (``skip``, at the pole or at its cluster's first pole) are left out, as their
    dropped residues are: :math:`d_i` is there at the rounding level of the pole, and
    the limit at ``w = 0`` or the verdict on the undamped pole is the direct solves'.
    """
    lp = np.take_along_axis(p, lead, axis=1)
    use = absorbed & ~np.take_along_axis(skip, lead, axis=1) & ~skip
    with np.errstate(all="ignore"):
        moved = np.abs(r) * np.abs(p - lp) / (_interval_distance(p, wmin, wmax)
                                                * _interval_distance(lp, wmin, wmax))
    return np.where(use, moved, 0.0).sum(axis=1)


def _interval_distance(z, wmin, wmax):
    r"""Least :math:`|i\omega - z|` over :math:`\omega_{min} \le \omega \le
    \omega_{max}`: :math:`|i\,\mathrm{clip}(\mathrm{Im}\,z) - z|`, elementwise."""
    return np.abs(1j * np.clip(z.imag, wmin, wmax) - z)


def _onto_leads(x, lead):
    """Real ``x`` (N, n) summed onto each pole's cluster lead ``lead`` (N, n): (N, n),
    zero where a pole leads no cluster."""
    N, n = x.shape
    at = (np.arange(N)[:, None] * n + lead).ravel()
    return np.bincount(at, x.ravel(), minlength=N * n).reshape(N, n)


def repeated_clusters(p, delta, kap, leads=False):
    r"""Clusters of poles closer than their rounding levels (one repeated pole each).

    Poles :math:`p_i, p_j` with :math:`|p_i - p_j| \le \delta_i + \delta_j` (``delta``:
    their rounding levels) and well-conditioned eigenvectors (condition numbers ``kap``
    below ``MERGE_KAPPA_MAX``; a defective eigenvalue
    is no repeated one) are one pole; chains of close poles are one cluster, led by its
    first pole. Returns ``member`` (N, n, n), ``member[k, i, j]`` when pole ``i`` of row
    ``k`` is in the cluster led by pole ``j`` (column ``j`` is empty unless ``j`` leads),
    or with ``leads`` the index of each pole's cluster lead (N, n); ``None`` when no pole
    of any row is close to another one.
    """
    N, ns = p.shape
    if ns < 2:
        return None
    good = kap < MERGE_KAPPA_MAX
    close = ((np.abs(p[:, :, None] - p[:, None, :]) <= delta[:, :, None] + delta[:, None, :])
             & good[:, :, None] & good[:, None, :]) | np.eye(ns, dtype=bool)
    if np.count_nonzero(close) == N * ns:
        return None
    rep = np.argmax(close, axis=2)                 # first close pole (itself at the latest)
    for _ in range(3):                             # chains of close poles: one cluster
        rep = np.take_along_axis(rep, rep, axis=1)
    return rep if leads else rep[:, :, None] == np.arange(ns)


def peaks_state(A, B, C, D, E, wmin, wmax, out, flat, labels=None, exact=None):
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
        h1 = direct_h(A[j], B[j], C[j], d[j], e[j])
        return h1 if exact is None else exact(j, h1)

    def search(kj, h):
        """Point ``kj`` searched by direct solves with the evaluator ``h``: its peak, omega."""
        peak_direct(A[kj], B[kj], C[kj], d[kj], e[kj], p[kj], V[kj], wmin, wmax, out,
                    int(flat[kj]), labels, h=h)
        return out.peak[flat[kj]], out.omega[flat[kj]]

    N, ns = A.shape[0], A.shape[-1]
    d, e = D.astype(complex), E.astype(complex)
    if ns == 0:
        ends = np.abs(d[:, None] + 1j * np.array([wmin, wmax]) * e[:, None])
        j = np.argmax(ends, axis=1)
        out.peak[flat], out.omega[flat] = ends[np.arange(N), j], np.where(j, wmax, wmin)
        return
    p, V, Vi = _eig_batch(A)
    with np.errstate(all="ignore"):
        kap, cond = eig_conditions(V, Vi)
    ok = np.isfinite(cond) & (cond < PEAK_COND_MAX)
    if ok.any():
        k = np.flatnonzero(ok)
        sub = batch_rows(k, N)
        dk, ek = sub(d), sub(e)
        r, und, static, width, delta, lost = classify(
            *(sub(x) for x in (A, B, C, p, V, Vi, kap)), wmin, wmax,
            zero_terms=exact is not None)
        r0 = np.where(und, 0.0, r)
        # a term with a zero residue is no term: move its pole out of the way, so that
        # 0/0 cannot arise exactly on it (a free drift at w = 0)
        pe = np.where(r0 == 0, -np.abs(sub(p)) - 1.0, sub(p))
        pk, wk = search_modal(pe, r0, dk, ek, wmin, wmax, width, delta)
        # a residue dropped as rounding noise next to a slow pole still moves the curve
        # by up to |r|/|Re p| (a near-cancelling pole-zero pair at 0.0056 rad/s: 3e-5 of
        # the transmissibility near w = 0, where the modal curve then peaks wrongly):
        # where that can exceed the tolerance, the modal curve is not the FRF; those
        # points are searched by direct solves, whose result the modal re-checks below
        # leave alone
        searched = lost > PEAK_DROPPED_RTOL * pk
        # no residue above its rounding level (an exactly decoupled channel: the front
        # road seen at the rear wheel of a symmetric car): where the channel is provably
        # rounding noise on every sample, its peak is 0, as the direct search finds
        quiet = np.flatnonzero(searched & (r0 == 0).all(axis=1) & (dk == 0) & (ek == 0)
                               & ~und.any(axis=1) & ~static.any(axis=1))
        # rounding noise on every sample, w = 0 too
        silent = _silent(quiet, k, p, V, Vi, B, C, kap, width, delta, wmin, wmax)
        pk[silent] = 0.0
        searched[silent] = False
        for j in np.flatnonzero(searched):
            pk[j], wk[j] = search(k[j], direct(k[j]))
        # points whose modal value may have lost digits: re-evaluate by refined solves
        bad = np.flatnonzero(_inaccurate(pe, r0, dk, ek, wk, delta) & (wk > 0)
                             & ~searched)
        if bad.size:
            kb = k[bad]
            refined = np.abs(refined_values(A[kb], B[kb], C[kb], d[kb], e[kb], wk[bad]))
            if exact is not None:
                # the first-order matrix carries a fake damping of order eps ||A||: where
                # that shows, re-evaluate from M, C, K (few points, one by one)
                doubt = np.flatnonzero(~(np.abs(refined - pk[bad])
                                         <= FIRST_ORDER_DOUBT_RTOL * refined))
                for t in doubt:
                    refined[t] = abs(direct(kb[t])(np.array([wk[bad][t]]))[0])
            # a refined value far from the modal one: the modal location is not to be
            # trusted either; solve that point directly
            far = ~(np.abs(refined - pk[bad]) <= MODAL_FAR_RTOL * np.abs(refined))
            pk[bad] = refined
            for j in bad[far]:
                pk[j], wk[j] = search(k[j], direct(k[j]))
        if exact is not None:
            # a peak at w = 0 from the modal sum: the static value of the second-order
            # model (a refined solve of K, or the exact limit of a singular K's deflated
            # structure) decides; where they differ the point is searched directly. An
            # infinite limit never "agrees" with a finite modal value (inf <= rtol * inf
            # would hold): the direct search refuses it with its own note
            for j in np.flatnonzero((wk == 0.0) & ~und.any(axis=1) & ~static.any(axis=1)
                                    & ~searched & ~silent):
                kj = k[j]
                h = direct(kj)
                v = abs(h(np.zeros(1))[0])
                if not (np.isfinite(v) and abs(v - pk[j]) <= STATIC_AGREE_RTOL * v):
                    pk[j], wk[j] = search(kj, h)
                else:
                    pk[j] = v       # the accurate value where the modal sum lost digits
        for j in np.flatnonzero(und.any(axis=1) | static.any(axis=1)):
            kj = k[j]
            h = direct(kj)
            if static[j].any():
                if np.isfinite(h(np.zeros(1))[0]):      # the drift is not seen after all
                    pk[j], wk[j] = search(kj, h)
                    continue
                pk[j], wk[j] = np.inf, 0.0
                out.undamped.append((int(flat[kj]), 0.0, "static"))
                continue
            pk[j], wk[j] = _decide_undamped(h, p[kj], V[kj], und[j], delta[j], wmin, wmax,
                                            labels, out, int(flat[kj]), pk[j], wk[j])
        out.peak[flat[k]], out.omega[flat[k]] = pk, wk
    for j in np.flatnonzero(~ok):
        search(j, direct(j))


def _silent(quiet, k, p, V, Vi, B, C, kap, width, delta, wmin, wmax):
    """Mask over the rows ``k`` of the batch: the candidates ``quiet`` (positions in
    ``k``; ``width``, ``delta`` are over ``k``) whose channel :func:`_noise_bound` or,
    where it does not decide, :func:`rounding_noise` proves rounding noise."""
    silent = np.zeros(len(k), bool)
    if quiet.size:
        kq = k[quiet]
        # the frequency-free bound first; the rows it leaves open get the sampled test
        noise = _noise_bound(p[kq], V[kq], Vi[kq], B[kq], C[kq], wmin, wmax,
                             delta[quiet], kap[kq])
        rest = np.flatnonzero(~noise)
        if rest.size:
            kr, qr = kq[rest], quiet[rest]
            noise[rest] = rounding_noise(p[kr], V[kr], Vi[kr], B[kr], C[kr],
                                         samples(p[kr], wmin, wmax, width[qr], delta[qr]))
        silent[quiet[noise]] = True
    return silent


def rounding_noise(p, V, Vi, B, C, S):
    r"""Rows whose channel is rounding noise at every frequency of ``S`` (N, K): bool (N,).

    The direct search's own test of noise, applied to the modal values: at each
    frequency the state response :math:`x = (i\omega I - A)^{-1}B = V\,
    \mathrm{diag}(i\omega - p)^{-1} V^{-1}B` and the channel :math:`h = Cx = \sum_i
    r_i/(i\omega - p_i)` (the unmerged residues, as computed), with its evaluation error
    :math:`10\,n\,\epsilon \sum_i |r_i|/|i\omega - p_i|` added; where
    :math:`|h|` plus that error stays below
    ``TERMS_NOISE_RTOL`` :math:`\|C\|\,\|x\|`, the
    value is rounding of the terms summed into it (an exactly decoupled channel: the
    front road seen at the rear wheel of a symmetric car, where a merged repeated pole's
    residues cancel to rounding), and the direct search reports a zero peak.
    (:func:`_silent` tries the frequency-free :func:`_noise_bound` first.)
    """
    n = p.shape[1]
    with np.errstate(all="ignore"):
        q = np.empty(S.shape + (n,), complex)                         # (N, K, n)
        q.real = -p.real[:, None, :]
        q.imag = S[:, :, None] - p.imag[:, None, :]
        np.reciprocal(q, out=q)                                        # 1/(iw - p)
        vb, cv = _modal_factors(V, Vi, B, C)
        r = cv * vb
        h = np.abs((q @ r[:, :, None])[..., 0])
        aq2 = abs2(q)
        err = 10 * n * EPS * ((np.sqrt(aq2) @ np.abs(r)[:, :, None])[..., 0])
        cnorm = np.linalg.norm(C, axis=1)[:, None]
        # first with a lower bound of |x| = |V y| >= |y| / |V^-1|_F, y = V^-1 x =
        # q vb, |y|^2 = |q|^2 |vb|^2 (a real product over the samples): where it
        # decides, the exact |x| decides the same; the rows it leaves open get the exact
        # |x| (a product with V per sample)
        low = np.sqrt((aq2 @ abs2(vb)[:, :, None])[..., 0]) / (
            np.sqrt(abs2(Vi).sum(axis=(1, 2)))[:, None] * (1 + 4 * n * EPS))
        noise = np.all(h + err <= TERMS_NOISE_RTOL * cnorm * low, axis=1)
        rest = np.flatnonzero(~noise)
        if rest.size:
            y = q[rest] * vb[rest, None, :]                            # V^-1 x
            x = np.sqrt(abs2(y @ np.swapaxes(V[rest], 1, 2)).sum(axis=2))
            noise[rest] = np.all(h[rest] + err[rest] <= TERMS_NOISE_RTOL * cnorm[rest] * x,
                                 axis=1)
        return noise


def _noise_bound(p, V, Vi, B, C, wmin, wmax, delta, kap):
    r"""Rows that are rounding noise in the sense of :func:`rounding_noise` at *every*
    frequency of ``[wmin, wmax]``, by a bound that needs no frequency: bool (N,).

    With each pole's cluster lead :math:`l(i)` (:func:`repeated_clusters`), the residues
    :math:`R_l` summed onto the leads, :math:`q_i = 1/(i\omega - p_i)` and
    :math:`q_i - q_l = (p_i - p_l)\,q_i\,q_l`, the channel and its evaluation error obey

    .. math:: |h| + 11\,n\,\epsilon \sum_i |r_i||q_i| \le \sum_i a_i |q_i|, \qquad
              a_i = [i = l(i)]\,|R_i| + \frac{|r_i|\,|p_i - p_l|}{d_l}
              + 11\,n\,\epsilon\,|r_i|,

    :math:`d_l` the least :math:`|i\omega - p_l|` on the interval; the state response
    :math:`|x| \ge |y| / \|V^{-1}\|_F` with :math:`y_i = q_i (V^{-1}B)_i`, and by
    Cauchy-Schwarz :math:`\sum_i a_i |q_i| \le \|a / |V^{-1}B|\|\,|y|`. So where
    :math:`\|a / |V^{-1}B|\| \le` ``TERMS_NOISE_RTOL`` :math:`\|C\| / \|V^{-1}\|_F` (with a
    margin for the rounding of these sums), :math:`|h|` plus its error stays below
    ``TERMS_NOISE_RTOL`` :math:`\|C\|\,|x|` at every frequency: the test of
    :func:`rounding_noise` passes on any samples. For an exactly decoupled channel (large
    residues of a repeated pole that cancel) the :math:`a_i` are at the rounding level,
    where :math:`\sum_i |r_i||q_i|` is not. Rows it does not decide are False.
    """
    N, n = p.shape
    vb, cv = _modal_factors(V, Vi, B, C)
    r = cv * vb
    lead = repeated_clusters(p, delta, kap, leads=True)
    if lead is None:
        lead = np.broadcast_to(np.arange(n), (N, n))
    R = np.abs(_onto_leads(r.real, lead) + 1j * _onto_leads(r.imag, lead))
    pl = np.take_along_axis(p, lead, axis=1)
    dl = _interval_distance(pl, wmin, wmax)
    ar = np.abs(r)
    with np.errstate(all="ignore"):
        a = (np.where(lead == np.arange(n), R, 0.0) + ar * np.abs(p - pl) / dl
             + 11 * n * EPS * ar)
        ratio = np.sqrt((np.where(a == 0, 0.0, a / np.abs(vb)) ** 2).sum(axis=1))
        limit = TERMS_NOISE_RTOL * np.sqrt((C * C).sum(axis=1)) / (
            np.sqrt(abs2(Vi).sum(axis=(1, 2))) * (1 + 4 * n * EPS))
        return (1 + 4 * n * EPS) * ratio <= limit


def _decide_undamped(h, p, V, und, delta, wmin, wmax, labels, out, f, peak, omega):
    """The undamped poles ``und`` of one point (poles ``p``, eigenvectors ``V``, rounding
    levels ``delta``) in order of frequency, conjugates and repeated poles once
    (:func:`~halfcar_isd.analysis.peakdirect.undamped_verdict`): an infinite or
    unresolvable one decides the point, a barely damped resonance above ``peak``
    replaces it. Returns the point's ``(peak, omega)``; notes go to ``out`` as point ``f``.
    """
    done = []                   # conjugates and repeated poles: one verdict
    for i in np.flatnonzero(und)[np.argsort(np.abs(p[und].imag))]:
        w0 = abs(p[i].imag)
        if any(abs(w0 - x) <= max(POLE_SPAN_LEVELS * delta[i], POLE_SPAN_RTOL * w0)
               for x in done):
            continue
        done.append(w0)
        kind, g_res, w_res = undamped_verdict(h, w0, delta[i], wmin, wmax, poles=p)
        name = dominant(V[:, i], labels)
        if kind in ("inf", "unresolved"):
            # a refused point has no peak frequency (the warning names the mode)
            peak, omega = (np.inf, w_res) if kind == "inf" else (np.nan, np.nan)
            (out.undamped if kind == "inf" else out.unresolved).append((f, w_res, name))
            break
        if kind == "peak" and g_res > peak:    # a barely damped resonance
            peak, omega = g_res, w_res
            out.light.append((f, w_res, name))
    return peak, omega


def _inaccurate(p, r, d, e, w, delta, rtol=MODAL_VALUE_RTOL):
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
        bound = (p.shape[1] * EPS * (np.abs(d) + np.abs(w * e) + terms.sum(axis=1))
                 + np.sum(terms * delta / (10 * p.shape[1]) / q, axis=1))
        return ~(bound <= rtol * H)


def _flat_points(mck):
    """Number of grid points and a function taking flat index arrays (views, no copies)."""
    if mck.shape == ():
        from dataclasses import replace

        one = replace(mck, **{f: getattr(mck, f)[None] for f in MCK._FIELDS})
        return 1, lambda sel: one
    return mck.size, mck.take


def peaks_mck(mck, ii, oo, wmin, wmax, chunk=CHUNK, progress=None, out=None, offset=0,
               total=None):
    """Batched exact peaks of channel (oo, ii) over the grid of ``mck``, in chunks.

    Each chunk is taken from the (broadcast) grid arrays by index, so the memory is
    bounded by the chunk size, not by the grid size. ``out``/``offset`` let a caller
    stream several grids (row blocks of a map) into one result.
    """
    N, take = _flat_points(mck)
    out = Peaks(N) if out is None else out
    total = N if total is None else total
    channel = (mck.inputs[ii], mck.outputs[oo])
    for start in range(0, N, chunk):
        sel = np.arange(start, min(start + chunk, N))
        sub = take(sel).select(*channel)
        for g in first_order(sub):
            labels = sub.dofs if g.regular else None

            def exact(j, h1, g=g, sub=sub):
                return mck_exact(sub, int(g.index[j]))(h1)

            peaks_state(g.A, g.B[..., 0], g.C[..., 0, :], g.D[..., 0, 0], g.E[..., 0, 0],
                         wmin, wmax, out, offset + sel[g.index], labels, exact=exact)
        if progress is not None:
            progress(offset + min(start + chunk, N), total)
    return out


def peaks_ss(sys, ii, oo, wmin, wmax):
    """Exact peak of one channel of a python-control StateSpace."""
    A, B, C, D = (np.asarray(x, float) for x in (sys.A, sys.B, sys.C, sys.D))
    out = Peaks(1)
    n = A.shape[0]
    labels = tuple(sys.state_labels)
    b, c = B[:, ii], C[oo, :]
    if n:
        A, s = balance(A)
        b, c = b / s, c * s
    peaks_state(A[None], b[None], c[None], D[None, oo, ii], np.zeros(1),
                 wmin, wmax, out, np.zeros(1, int), labels if n else None)
    return out


def _barely_damped_head(notes, where, describe, wfmt):
    """The common start of the barely-damped warnings, and their '(N grid points)' tail."""
    flat, w, dof = notes[0]
    at = f" at {describe(flat)}" if describe is not None else ""
    npts = len({f for f, _, _ in notes})          # a point can carry several notes
    more = f" ({npts} grid points in all)" if npts > 1 else ""
    name = f", dominant DOF {dof!r}" if dof is not None else ""
    return (f"{where}: barely damped mode at {w:{wfmt}} rad/s "
            f"({w / (2 * np.pi):.4g} Hz{name}){at}"), more


def warn_light(notes, input, output, where, describe=None, stacklevel=3):
    """Warn about resonances whose damping is below what eigenvalues resolve."""
    if not notes:
        return
    head, more = _barely_damped_head(notes, where, describe, ".6g")
    warnings.warn(
        f"{head}: its damping is below the rounding level of the eigenvalues; the peak of "
        f"|{output}/{input}| is finite (from refined direct solves) but its relative "
        f"accuracy may be far worse than 1e-6{more}", RuntimeWarning, stacklevel=stacklevel)


def warn_unresolved(notes, input, output, where, describe=None, stacklevel=3):
    """Warn about resonances damped in exact arithmetic but too narrow for doubles (NaN)."""
    if not notes:
        return
    head, more = _barely_damped_head(notes, where, describe, ".17g")
    warnings.warn(
        f"{head}, not resolvable: it is damped in exact arithmetic (no undamped mode), but "
        f"its resonance is narrower than {RESOLVE_ULPS} spacings of double-precision "
        f"frequencies (or its solves do not converge), so the peak of |{output}/{input}| "
        f"is not resolvable; it is returned as NaN{more}", RuntimeWarning,
        stacklevel=stacklevel)


def warn_undamped(notes, input, output, wmin, wmax, where, describe=None, stacklevel=3):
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
