r"""Low-frequency behaviour of the road channels, and which RMS values are finite.

Taylor coefficients
    :math:`H_f(s) + H_r(s) e^{-s\tau} = \sum_k c_k s^k` at :math:`s = 0`
    (:func:`low_frequency`): :math:`H(s) = D - \sum_{m \ge 0} C A^{-(m+1)} B s^m + sE`
    per channel, times the series of the delay. Each coefficient is classified zero,
    non-zero or undecidable against the effect that rounding the system's data has on
    it (measured by a perturbation) and against the solver's remaining error
    (:func:`solve_refined`); a vehicle model's DC gains come from its direct
    :math:`M, C, K` model where the state space cannot decide them
    (:func:`direct_static`).

Outputs with infinite RMS (:func:`finite_outputs`)
    On an ISO road :math:`G \propto f^{-w}`: an output whose first non-zero Taylor
    coefficient at :math:`s = 0` is :math:`c_k` has a finite RMS only if
    :math:`2k + 1 > w`. Displacements with a nonzero DC gain (``zs``, ``zu_f``,
    ``zu_r``) need :math:`w < 1`; the pitch angle ``theta`` (DC gains :math:`\pm 1/L`
    that cancel: it sees the road difference :math:`z(x) - z(x - L)`) needs
    :math:`w < 3`. At high frequency a direct feedthrough (the tire load :math:`k_t
    z_r`) needs :math:`w > 1` and the road-velocity term of a damped tire :math:`w > 3`.
    Such outputs are reported as ``inf``, also for a band that starts at 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._base.tolerances import (
    DIRECT_DC_RATIO,
    EPS,
    EPS_LONGDOUBLE,
    RMS_GRAY_NOISE,
    RMS_GRAY_RESIDUE,
    RMS_PROBE_DELTA,
    RMS_ZERO_NOISE,
    RMS_ZERO_RESIDUE,
)
from ..roads import ISORoad
from .stochastic_twotrack import ChannelRoad


@dataclass(frozen=True)
class LowFreq:
    r"""Taylor expansion of :math:`H_f(s) + H_r(s) e^{-s\tau}` at :math:`s = 0`.

    ``g0``: DC gain per channel (rows x channels), zeroed where it is zero to the
    accuracy of the system; ``k0``: index of the first non-zero coefficient per row
    (``K + 1`` if none up to ``K``); ``ck``: that coefficient.
    """

    g0: np.ndarray
    dc_zero: np.ndarray      # per row: every channel's DC gain is zero
    c0_zero: np.ndarray      # per row: the total DC gain (sum over channels) is zero
    k0: np.ndarray
    ck: np.ndarray
    X1: np.ndarray           # A^{-1} B


def solve_refined(A, B, with_error=False):
    r""":math:`A^{-1}B` with two steps of iterative refinement, the residual in extended
    precision (``np.longdouble``): forward error about :math:`\kappa(A)\epsilon_{ld}`
    instead of :math:`\kappa(A)\epsilon` (stiff tires give :math:`\kappa \sim 10^6`).

    With ``with_error`` also the solver's remaining error: the size of one more
    correction, :math:`|A^{-1}(B - AX)|` entry by entry, and at least the normwise effect
    :math:`\|A^{-1}\|_\infty \|\epsilon_{ld}(|A||X| + |B|)\|_\infty` of rounding that
    residual (per column). An entry that
    is exactly zero (a velocity at DC) comes out as a rounding residue of about that
    size, which no perturbation of the data reveals (the perturbed system has the same
    exact zero)."""
    X = np.linalg.solve(A, B)
    Al, Bl = A.astype(np.longdouble), B.astype(np.longdouble)
    Xl = X.astype(np.longdouble)
    for _ in range(2):
        R = Bl - Al @ Xl
        Xl = Xl + np.linalg.solve(A, R.astype(float)).astype(np.longdouble)
    if not with_error:
        return Xl.astype(float)
    err = np.abs(np.linalg.solve(A, (Bl - Al @ Xl).astype(float)))
    # the residual itself is only known to the rounding of its extended-precision
    # evaluation, eps_ld (|A||X| + |B|): its effect, bounded normwise, is a floor that
    # the correction (computed from that residual) cannot see below
    r_floor = (EPS_LONGDOUBLE * (np.abs(Al) @ np.abs(Xl) + np.abs(Bl))).astype(float)
    floor = np.linalg.norm(np.linalg.inv(A), np.inf) * r_floor.max(axis=0)
    return Xl.astype(float), np.maximum(err, floor)


def _classify(value, noise, residue=0.0):
    """Three-way decision per entry: 0 zero, 1 non-zero, -1 undecidable (gray zone).

    ``noise``: the effect of rounding the data; ``residue``: the solver's remaining
    error (an estimate of the error itself, hence the smaller factors)."""
    v = np.abs(value)
    zero = RMS_ZERO_NOISE * noise + RMS_ZERO_RESIDUE * residue
    sure = RMS_GRAY_NOISE * noise + RMS_GRAY_RESIDUE * residue
    return np.where(v <= zero, 0, np.where(v >= sure, 1, -1))


def _taylor(A, B, C, D, E, taus, K):
    r"""DC gains per channel and Taylor coefficients :math:`c_0..c_K` per output.

    :math:`H(s) = D - \sum_{m \ge 0} C A^{-(m+1)} B s^m + sE` per channel, times
    :math:`e^{-s\tau_{ch}} = \sum_j (-\tau_{ch} s)^j / j!`, summed over the channels.
    Returns ``(g0, c, X1, g0_res, c_res)``: shapes (rows, channels), (K + 1, rows),
    :math:`A^{-1}B`, and the solver residues of ``g0`` and ``c`` (:func:`solve_refined`;
    the residue of :math:`A^{-m}B` is carried through the later solves).
    """
    X, R, Xs, Rs = [], [], B, np.zeros_like(B)
    for _ in range(K + 1):
        if A.shape[0]:
            Xs, own = solve_refined(A, Xs, with_error=True)
            Rs = own + np.abs(np.linalg.solve(A, Rs))
        else:
            Xs, Rs = Xs[:0], Rs[:0]
        X.append(Xs)
        R.append(Rs)
    Ca = np.abs(C)
    g = [D - C @ X[0]] + [-C @ X[m] for m in range(1, K + 1)]
    gr = [Ca @ R[m] for m in range(K + 1)]
    c = np.zeros((K + 1, C.shape[0]))
    cr = np.zeros((K + 1, C.shape[0]))
    for k in range(K + 1):
        for ch, tau in enumerate(taus):
            for m in range(k + 1):
                f = (-tau) ** (k - m) / math.factorial(k - m)
                c[k] += g[m][:, ch] * f
                cr[k] += gr[m][:, ch] * abs(f)
            if k >= 1:
                c[k] += E[:, ch] * (-tau) ** (k - 1) / math.factorial(k - 1)
    return g[0], c, X[0], gr[0], cr


def low_frequency(prob, K, w):
    r"""Taylor coefficients :math:`c_k`, :math:`k \le K`, each classified zero or not.

    Whether a coefficient is *structurally* zero (a deflection's first derivative, the
    rear road's DC gain at the front tire of a decoupled half car) cannot be read off
    its computed value, which is rounding noise of unknown size. The noise is measured:
    the coefficients are recomputed with every entry of ``A, B, C, D, E`` perturbed by a
    random relative :math:`\delta = 10^{-10}` (exact zeros stay zero), and
    :math:`\nu = |\Delta c|\,\epsilon/\delta` is the effect of rounding the data. A
    coefficient is zero if :math:`|c| \le 10^3\nu + 10\rho`, non-zero if
    :math:`|c| \ge 10^6\nu + 10^3\rho`, undecidable in between, where :math:`\rho` is
    the solver's remaining error (:func:`solve_refined`): an exactly zero coefficient (the DC
    gain of a velocity) is computed as a residue of that size, which the perturbation
    does not reveal.

    Row by row, the first clearly non-zero coefficient is :math:`c_{k_0}`; the search
    also stops at the first order with :math:`2k + 1 > w` (the integrand
    :math:`|c_k|^2\omega^{2k}G` is integrable at 0 whatever :math:`c_k` is). An
    undecidable coefficient that decides finiteness makes the call refuse; an
    undecidable DC gain per channel counts as non-zero (the output then just leaves the
    Lyapunov path).
    """
    A, B, C, D, E = prob.A, prob.B, prob.C, prob.D, prob.E
    names = prob.names
    g0, c, X1, g0_res, c_res = _taylor(A, B, C, D, E, prob.taus, K)
    rng = np.random.default_rng(20240611)        # local generator: thread-safe, repeatable
    delta = RMS_PROBE_DELTA

    def jiggle(M):
        return M * (1 + delta * rng.uniform(-1, 1, M.shape))

    g0p, cp, *_ = _taylor(*(jiggle(M) for M in (A, B, C, D, E)), prob.taus, K)
    scale = EPS / delta
    g0_state = _classify(g0, np.abs(g0p - g0) * scale, g0_res)
    noise = np.abs(cp - c) * scale
    state = _classify(c, noise, c_res)
    if prob.direct is not None and (np.any(g0_state == -1) or np.any(state[0] == -1)):
        # the state space's gray zone is its own conditioning (a stiff tire next to soft
        # springs: forming M^-1 K); the direct M, C, K model decides the DC gains itself
        dg, dg_state, dc_, dc_noise, dc_state = _direct_dc(prob)
        gray = g0_state == -1
        g0 = np.where(gray, dg, g0)
        g0_state = np.where(gray, dg_state, g0_state)
        gray = state[0] == -1
        c[0] = np.where(gray, dc_, c[0])
        noise[0] = np.where(gray, dc_noise, noise[0])
        state[0] = np.where(gray, dc_state, state[0])
    g0 = np.where(g0_state == 0, 0.0, g0)
    nrow = C.shape[0]
    k0 = np.full(nrow, K + 1)
    ck = np.zeros(nrow)
    for r in range(nrow):
        for k in range(K + 1):
            if state[k, r] == 1 or 2 * k + 1 > w:
                k0[r], ck[r] = k, (c[k, r] if state[k, r] != 0 else 0.0)
                break
            if state[k, r] == -1:
                raise ValueError(
                    f"cannot decide whether Taylor coefficient c_{k} of output "
                    f"{names[r]!r} at s = 0 is zero: {abs(c[k, r]):.3g}, while rounding the "
                    f"system's data alone changes it by {noise[k, r]:.2g}; the state-space "
                    "system is too ill-conditioned to classify this output (its RMS on the "
                    "road is finite or infinite depending on it)")
    return LowFreq(g0, np.all(g0_state == 0, axis=1), state[0] == 0, k0, ck, X1)


def direct_static(d, f0):
    r""":math:`C_d X + D_d`, :math:`X = Z(j\omega_0)^{-1}B_k` (one refinement, residual and
    output row in extended precision) for a
    :class:`~halfcar_isd.analysis.stochastic_problem.DirectFRF`-like ``d``: the DC gains
    (the limit :math:`s \to 0` also where :math:`K` is singular, a node that only dampers
    or inerters hold), and the size :math:`|C_d||X| + |D_d|` of the terms they sum.
    Rows of ``d.Cd`` (a :math:`W_k` row is not included)."""
    Ml, Cl, Kl, Bkl = (x.astype(np.longdouble) for x in (d.M, d.C, d.K, d.Bk))
    w0 = 2 * np.pi * f0
    Z = d.K + 1j * w0 * d.C - w0**2 * d.M
    dd = np.abs(Z).max(axis=1)
    sc = 1.0 / np.sqrt(np.where(dd > 0, dd, 1.0))
    Zs = sc[:, None] * Z * sc[None, :]
    X = sc[:, None] * np.linalg.solve(Zs, sc[:, None] * d.Bk)
    wl = np.longdouble(w0)
    Xl = X.astype(np.clongdouble)
    R = Bkl - (Kl + 1j * wl * Cl - wl**2 * Ml) @ Xl
    Xl = Xl + (sc[:, None] * np.linalg.solve(Zs, sc[:, None] * R.astype(complex))).astype(
        np.clongdouble)
    Cdl, Ddl = d.Cd.astype(np.longdouble), d.Dd.astype(np.longdouble)
    h = (Cdl @ Xl + Ddl).real.astype(float)
    size = np.abs(d.Cd) @ np.abs(X) + np.abs(d.Dd)
    return h, size


def direct_f0(prob):
    mags = np.abs(prob.poles)
    mags = mags[mags > 0]
    return DIRECT_DC_RATIO * (float(mags.min()) if mags.size else 1.0) / (2 * np.pi)


def _direct_dc(prob):
    r"""DC gains of a vehicle's direct :math:`M, C, K` model, each classified (as
    :func:`_classify`): per channel and summed over the channels (:math:`c_0`).

    :func:`direct_static` at :math:`\omega_0 = 10^{-20}` of the slowest pole (the
    :math:`O(\omega_0)` terms are 1e-20 of the gains). The rounding noise is measured as
    in :func:`low_frequency`, with every entry of ``M, C, K`` and of ``B_k, C_d, D_d``
    perturbed by a relative :math:`10^{-10}`; the solver's remaining error is taken as
    :math:`\epsilon` times the size of the terms the output row sums. Unlike the state
    space's (whose :math:`A` holds :math:`M^{-1}K`), this noise does not grow with the
    span of the stiffnesses: the DC gain of ``zs`` is 1 however stiff the tire. A
    :math:`W_k` row has DC gain 0 (the filter's zero at :math:`s = 0`).
    Returns ``(g0, g0_state, c0, c0_noise, c0_state)``.
    """
    import copy

    d = prob.direct
    f0 = direct_f0(prob)
    rng = np.random.default_rng(20240612)        # local generator: thread-safe, repeatable
    delta = RMS_PROBE_DELTA
    dp = copy.copy(d)
    for n in ("M", "C", "K", "Bk", "Cd", "Dd"):
        x = getattr(d, n)
        setattr(dp, n, x * (1 + delta * rng.uniform(-1, 1, x.shape)))
    h, size = direct_static(d, f0)
    hp, _ = direct_static(dp, f0)
    if d.wk_row is not None:
        z = np.zeros((1, h.shape[1]))
        h, hp, size = np.vstack([h, z]), np.vstack([hp, z]), np.vstack([size, z])
    scale = EPS / delta
    g_noise = np.abs(hp - h) * scale
    g_state = _classify(h, g_noise, EPS * size)
    c0, c0p = h.sum(axis=1), hp.sum(axis=1)
    c_noise = np.abs(c0p - c0) * scale
    c_state = _classify(c0, c_noise, EPS * size.sum(axis=1))
    return h, g_state, c0, c_noise, c_state


def _spectrum_exponent(road):
    """Low-frequency exponent of the temporal PSD (G ~ f^-w): waviness, or 0."""
    if isinstance(road, ChannelRoad):
        return road.w_low
    return road.waviness if isinstance(road, ISORoad) else 0.0


def finite_outputs(prob, road, band, low):
    """Which outputs have a finite RMS (module docstring, *Outputs with infinite RMS*)."""
    n = len(prob.names)
    finite = np.ones(n, bool)
    if band is not None and band[0] > 0:
        return finite
    w = _spectrum_exponent(road)
    finite &= 2 * low.k0 + 1 > w
    if band is None and isinstance(road, (ISORoad, ChannelRoad)):
        w = road.waviness                 # the power-law tail
        has_d = np.any(prob.Dc != 0, axis=1)
        has_e = np.any(prob.Ec != 0, axis=1)
        finite &= (~has_d | (w > 1)) & (~has_e | (w > 3))
    return finite
