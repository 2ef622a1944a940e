"""Differential harness: ``hc.frf_peak`` and ``hc.response_map`` against an independent reference.

The reference (:func:`reference_peak`) uses none of the package's peak code. From
``model.matrices()`` (``M, C, K, Bk, Bc, Cd, Cv, Ca, Dd, Dv``) it

1. evaluates :math:`H(i\\omega) = (C_d + i\\omega C_v - \\omega^2 C_a) Z^{-1} (B_k + i\\omega B_c)
   + D_d + i\\omega D_v` with :math:`Z = K + i\\omega C - \\omega^2 M` by direct solves, each
   followed by one step of iterative refinement with the residual in extended precision
   (``np.clongdouble``), so cancellation in ``Z`` or in the output row does not matter;
2. gets the poles from ``scipy.linalg.eig`` of the linearised pencil
   ``[[0, I], [-K, -C]]`` vs ``[[I, 0], [0, M]]`` (works for a singular ``M``);
3. samples ``|H|`` on a log grid, a linear grid and, around every ``|Im p|``, a cluster of
   points spaced on fractions of ``|Re p|`` (the resonance half-width), then refines the
   best local maxima with ``minimize_scalar(method='bounded')``;
4. decides the infinite cases itself: a mode with (numerically) zero damping - the
   damper forces vanish on its mode shape - whose pole is visible in ``|H|`` (it grows
   like ``1/delta`` approaching it) is ``inf``; a stiffness matrix singular to rounding
   (an unsupported body, a creeping strut node) is probed as ``omega -> 0``: growth over
   decades is ``inf``, convergence gives the static limit.

A case passes when the package's peak equals the reference to 1e-6 relative (and its
``omega`` attains that peak), or when it returns ``inf`` / raises with a warning or
message naming a cause that the reference confirms (an undamped or nearly undamped mode
at that frequency, an unsupported body). Cases the reference cannot decide are skipped
(``assume``), never counted as passes.

Scale the hypothesis runs with ``HALFCAR_HARNESS_EXAMPLES`` (a multiplier, default 1);
``benchmarks/harness_peaks.py`` runs thousands of cases and prints a failure table.
"""

from __future__ import annotations

import itertools
import math
import os
import re
import warnings
from dataclasses import dataclass, field

import numpy as np
import pytest
import scipy.linalg
from helpers import fraction_det, poly_through_integers
from hypothesis import HealthCheck, assume, given, note, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar
from strategies import (
    VehicleSpec,
    channels,
    element_value,
    half_car_specs,
    omega_ranges,
    quarter_car_params,
    quarter_car_specs,
    rebuild,
    struts,
    vehicle_specs,
)

import halfcar_isd as hc
from halfcar_isd.vehicles.mck import MCK

RTOL = 1e-6            #: peak values must agree to this relative tolerance
NEAR_UNDAMPED = 1e-9   #: damping ratio below which "inf with a warning" is also accepted
_SCALE = float(os.environ.get("HALFCAR_HARNESS_EXAMPLES", "1") or 1)


def _n(k):
    return max(1, round(k * _SCALE))


def harness_settings(n):
    # built on the loaded profile (conftest.py: derandomised, no database, no deadline,
    # no shrinking in CI); only the example count and the health checks change
    return settings(max_examples=_n(n),
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                           HealthCheck.filter_too_much])


# ================================================================== the reference ===
class ChannelFRF:
    """Direct-solve FRF of one channel of an :class:`MCK` (scalar model), vectorised.

    ``ChannelFRF.from_arrays`` builds one from raw matrices (the deflated basis).
    """

    def __init__(self, mck, inp, out):
        ii, oo = mck.inputs.index(inp), mck.outputs.index(out)
        f = np.asarray
        self._setup(f(mck.M, float), f(mck.C, float), f(mck.K, float), f(mck.Bk, float)[:, ii],
                    f(mck.Bc, float)[:, ii], *(f(x, float)[oo] for x in (mck.Cd, mck.Cv, mck.Ca)),
                    float(mck.Dd[oo, ii]), float(mck.Dv[oo, ii]))

    @classmethod
    def from_arrays(cls, M, C, K, bk, bc, cd, cv, ca, dd, dv):
        obj = cls.__new__(cls)
        obj._setup(M, C, K, bk, bc, cd, cv, ca, dd, dv)
        return obj

    def _setup(self, M, C, K, bk, bc, cd, cv, ca, dd, dv):
        self.M, self.C, self.K = M, C, K
        self.bk, self.bc, self.cd, self.cv, self.ca = bk, bc, cd, cv, ca
        self.dd, self.dv = dd, dv
        self.n = self.M.shape[0]
        ld = np.longdouble
        self._ld = [x.astype(ld) for x in (self.M, self.C, self.K, self.bk, self.bc, self.cd,
                                           self.cv, self.ca)]
        self.max_correction = 0.0

    def deflated(self, null_tol=1e-12):
        """The same channel in the eigenbasis of K with its numerical null space exact.

        ``K = Q diag(lam) Q^T``; eigenvalues below ``null_tol * max|lam|`` (rounding of
        an exactly singular K: an unsupported body, a creeping node) are set to 0, so
        ``omega -> 0`` behaves as in exact arithmetic. Accurate at low frequencies only
        (the rotation mixes massless nodes with massive coordinates).
        """
        lam, Q = np.linalg.eigh(self.K)
        null = np.abs(lam) <= null_tol * max(np.abs(lam).max(), 1e-300)
        lam = np.where(null, 0.0, lam)
        # inside the null space, rotate to the eigenbasis of C as well: directions with no
        # damping either (free floating, inerters only) get exact zero rows in C
        Cn = Q.T @ self.C @ Q
        N = np.flatnonzero(null)
        cfree = np.zeros(lam.size, bool)
        if N.size:
            mu, P = np.linalg.eigh(Cn[np.ix_(N, N)])
            Q[:, N] = Q[:, N] @ P
            cfree[N] = np.abs(mu) <= null_tol * max(np.abs(self.C).max(), 1e-300)
        T = lambda A: Q.T @ A @ Q  # noqa: E731
        Ct = T(self.C)
        Ct[cfree, :] = 0.0
        Ct[:, cfree] = 0.0

        def clean(v):
            # an input or output with only rounding-level components along the null space
            # (a road input acts on the tire-supported wheel) does not excite or see it
            v = v.copy()
            tiny = null & (np.abs(v) <= 1e-12 * max(np.abs(v).max(), 1e-300))
            v[tiny] = 0.0
            return v

        return ChannelFRF.from_arrays(T(self.M), Ct, np.diag(lam), clean(Q.T @ self.bk),
                                      clean(Q.T @ self.bc), clean(self.cd @ Q),
                                      clean(self.cv @ Q), clean(self.ca @ Q), self.dd, self.dv)

    def _solve(self, Z, rhs):
        try:
            return np.linalg.solve(Z, rhs[..., None])[..., 0]
        except np.linalg.LinAlgError:
            out = np.full(rhs.shape, np.nan + 0j)
            for k in range(Z.shape[0]):
                try:
                    out[k] = np.linalg.solve(Z[k], rhs[k])
                except np.linalg.LinAlgError:
                    pass
            return out

    def __call__(self, w, terms=False, refine=True):
        """H(i w) for real w (array); with ``terms`` also |row| |x| + |d| (a scale).

        ``refine=False``: plain double-precision solves (fast sampling; the candidates
        are re-evaluated refined)."""
        w = np.atleast_1d(np.asarray(w, float))
        H = np.empty(w.shape, complex)
        T = np.empty(w.shape)
        self.last_rel = np.zeros(w.shape)    # per point: size of the last refinement step
        step = max(1, 200000 // max(self.n * self.n, 1))
        Ml, Cl, Kl, bkl, bcl, cdl, cvl, cal = self._ld
        for s in range(0, w.size, step):
            ww = w[s:s + step]
            jw = 1j * ww[:, None, None]
            Z = self.K - (ww[:, None, None] ** 2) * self.M + jw * self.C
            rhs = self.bk + 1j * ww[:, None] * self.bc
            x = self._solve(Z, rhs)
            # iterative refinement, residual and result in extended precision: each step
            # contracts the error by about cond(Z) * eps; max_correction keeps the last
            # step's relative size (the remaining error is far below it)
            wl = ww.astype(np.longdouble)[:, None, None]
            Zl = Kl - wl**2 * Ml + 1j * wl * Cl
            rl = bkl + 1j * wl[:, :, 0] * bcl
            xl = x.astype(np.clongdouble)
            with np.errstate(all="ignore"):
                xmax = np.max(np.abs(x), axis=1)
            rel = np.zeros(ww.shape)
            for _ in range(4 if refine else 0):
                r = rl - np.einsum("kij,kj->ki", Zl, xl)
                dx = self._solve(Z, r.astype(complex))
                ok = np.all(np.isfinite(dx), axis=1)
                xl[ok] += dx[ok].astype(np.clongdouble)
                with np.errstate(all="ignore"):
                    rel = np.max(np.abs(dx), axis=1) / xmax
                rel = np.where(np.isfinite(rel), rel, np.where(ok, 0.0, np.inf))
                if not np.any(rel >= 1e-13):
                    break
            if refine:
                # the extended-precision residual is that of Z rounded to extended
                # precision: the steps stall at an error of ~1e-19 ||Z|| ||x|| / ||b||
                # without showing it (7e-9 of |H| next to a resonance of zeta ~ 2e-9 on
                # a 1e8 N/m strut). Where that bound is above 1e-12, or the steps did not
                # settle, refinement continues with exact rational residuals (floats
                # are rationals), which converge to double precision for cond(Z) < 1e15
                with np.errstate(all="ignore"):
                    est = (1e-19 * np.linalg.norm(Z, axis=(1, 2)) * np.abs(xl).astype(float)
                           .max(axis=1) / np.maximum(np.abs(rhs).max(axis=1), 1e-300))
                for k in np.flatnonzero(np.isfinite(rel) & ((rel >= 1e-11) | (est > 1e-12))):
                    xl[k], rel[k] = self._exact_refine(float(ww[k]), Z[k], xl[k])
            self.last_rel[s:s + step] = rel
            fin = rel[np.isfinite(rel)]
            if fin.size:
                self.max_correction = max(self.max_correction, float(fin.max()))
            row = cdl + 1j * wl[:, :, 0] * cvl - wl[:, :, 0] ** 2 * cal
            prod = row * xl
            h = prod.sum(axis=1) + self.dd + 1j * ww.astype(np.longdouble) * self.dv
            H[s:s + step] = h.astype(complex)
            # rounding scale of H: |row| |x| (a relative error eps in x moves H by about
            # eps |row| |x|; an identically zero channel is then compared against it)
            nrow = np.sqrt((np.abs(row) ** 2).sum(axis=1))
            nx = np.sqrt((np.abs(xl) ** 2).sum(axis=1))
            T[s:s + step] = (nrow * nx + abs(self.dd) + np.abs(ww * self.dv)).astype(float)
        return (H, T) if terms else H

    def _exact_refine(self, w, Z, xl, rounds=6):
        """Iterative refinement of ``Z(w) x = b(w)`` with residuals in exact rational
        arithmetic; returns ``x`` (clongdouble) and the last relative step."""
        from fractions import Fraction as F

        if not hasattr(self, "_fr"):
            self._fr = [[[F(float(v)) for v in row] for row in A]
                        for A in (self.M, self.C, self.K)] + [
                            [F(float(v)) for v in vec] for vec in (self.bk, self.bc)]
        Mf, Cf, Kf, bkf, bcf = self._fr
        n, wf = self.n, F(w)
        Zr = [[Kf[i][j] - wf * wf * Mf[i][j] for j in range(n)] for i in range(n)]
        Zi = [[wf * Cf[i][j] for j in range(n)] for i in range(n)]
        # x exactly: the sum of the double parts of the extended-precision value
        x = np.asarray(xl, np.clongdouble)
        hi = x.astype(complex)
        lo = (x - hi.astype(np.clongdouble)).astype(complex)
        xr = [F(float(a.real)) + F(float(b.real)) for a, b in zip(hi, lo, strict=True)]
        xi = [F(float(a.imag)) + F(float(b.imag)) for a, b in zip(hi, lo, strict=True)]
        xmax = float(np.max(np.abs(hi))) or 1.0
        rel = math.inf
        for _ in range(rounds):
            rr = [bkf[i] - sum(Zr[i][j] * xr[j] - Zi[i][j] * xi[j] for j in range(n))
                  for i in range(n)]
            ri = [wf * bcf[i] - sum(Zr[i][j] * xi[j] + Zi[i][j] * xr[j] for j in range(n))
                  for i in range(n)]
            res = np.array([complex(float(a), float(b)) for a, b in zip(rr, ri, strict=True)])
            try:
                dx = np.linalg.solve(Z, res)
            except np.linalg.LinAlgError:
                break
            if not np.all(np.isfinite(dx)):
                break
            xr = [a + F(float(d.real)) for a, d in zip(xr, dx, strict=True)]
            xi = [a + F(float(d.imag)) for a, d in zip(xi, dx, strict=True)]
            rel = float(np.max(np.abs(dx))) / xmax
            if rel < 1e-17:
                break
        out = np.array([complex(float(a), float(b)) for a, b in zip(xr, xi, strict=True)],
                       dtype=np.clongdouble)
        out += np.array([complex(float(a - F(float(a))), float(b - F(float(b))))
                         for a, b in zip(xr, xi, strict=True)], dtype=np.clongdouble)
        return out, rel

    def mag(self, w, converged=1e-8, refine=True):
        """|H|; NaN where the solve failed or the refinement did not converge."""
        g = np.abs(self(w, refine=refine))
        return np.where(np.isfinite(g) & (self.last_rel <= converged), g, np.nan)


class Piecewise:
    """``lo`` below ``w_x``, ``hi`` from ``w_x`` up (the same interface as ChannelFRF)."""

    def __init__(self, lo, hi, w_x):
        self.lo, self.hi, self.w_x = lo, hi, w_x

    @property
    def max_correction(self):
        return max(self.lo.max_correction, self.hi.max_correction)

    def __call__(self, w, terms=False, refine=True):
        w = np.atleast_1d(np.asarray(w, float))
        H, T = np.empty(w.shape, complex), np.empty(w.shape)
        self.last_rel = np.zeros(w.shape)
        low = w < self.w_x
        for mask, h in ((low, self.lo), (~low, self.hi)):
            if mask.any():
                H[mask], T[mask] = h(w[mask], terms=True, refine=refine)
                self.last_rel[mask] = h.last_rel
        return (H, T) if terms else H

    mag = ChannelFRF.mag


def pencil_eig(mck):
    """Finite eigenvalues (and displacement parts of the eigenvectors) of the pencil
    ``[[0, I], [-K, -C]] - s [[I, 0], [0, M]]``, with a frequency scaling for accuracy."""
    M, C, K = (np.asarray(x, float) for x in (mck.M, mck.C, mck.K))
    n = M.shape[0]
    nk, nm = np.abs(K).max(), np.abs(M).max()
    om = math.sqrt(nk / nm) if nk > 0 and nm > 0 else 1.0
    # s = om * sigma: [[0, I], [-K/om^2, -C/om]] - sigma [[I, 0], [0, M]]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K / om**2, -C / om]])
    E = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), M]])
    (al, be), V = scipy.linalg.eig(A, E, homogeneous_eigvals=True)
    fin = np.abs(be) > 1e-12 * np.abs(al)
    p = om * al[fin] / be[fin]
    return p, V[:n, fin]


_OFF = np.array([0.0, 0.03, 0.07, 0.15, 0.3, 0.5, 0.75, 1.0, 1.5, 2.5, 4.0, 7.0, 12.0, 20.0,
                 40.0, 80.0, 200.0, 500.0, 1500.0])
_OFF = np.concatenate([-_OFF[:0:-1], _OFF])


@dataclass
class RefResult:
    """Verdict of the reference on one channel and interval.

    status : 'finite' | 'inf' | 'uncertain'
    peak, omega : the supremum of |H| and where (``inf`` and the mode's frequency if
        the status is 'inf')
    near_undamped : frequencies of visible modes with damping ratio < NEAR_UNDAMPED
        inside the interval ("inf with a warning" is accepted there too)
    reason : why 'inf' or 'uncertain'
    h : the channel's direct-solve FRF (for checking the package's omega)
    """

    status: str
    peak: float = math.nan
    omega: float = math.nan
    near_undamped: list = field(default_factory=list)
    reason: str = ""
    h: ChannelFRF | None = None
    scale: float = 0.0
    undamped: list = field(default_factory=list)
    static_singular: bool = False
    static_inf: bool = False
    static_limit: float | None = None


def _static_probe(h, wmax):
    """omega -> 0 when K is singular: ('inf'|'finite'|'uncertain', L0, h_joined, reason).

    In the deflated basis (exact null space) |H| is probed 40 decades down from ``wmax``:
    still growing by >= 5x per decade over the last five decades is a pole at 0 (inf);
    converged to 1e-9 over them gives the static limit L0 (0 for accelerations, which
    decay). The original-basis FRF is accurate from ``wmax`` down to where the stiffness
    rounding starts to matter; the two are joined at the lowest frequency of the probe
    where they agree to 1e-9 (below that the deflated one is used).
    """
    hd = h.deflated()
    w = wmax * 10.0 ** -np.arange(0, 41)
    Hd, Td = hd(w, terms=True)
    conv_d = hd.last_rel <= 1e-8
    Ho, To = h(w, terms=True)
    conv_o = h.last_rel <= 1e-10
    gd, go = np.abs(Hd), np.abs(Ho)
    # rounding level (an exact zero, e.g. a decoupled channel), on the scale at wmax: the
    # scale at low frequencies can be inflated by a drift the channel does not see
    zero = 1e-11 * Td[0]
    # ... and pointwise on its own terms: an exactly decoupled channel of an unsupported
    # body (Fa_f -> defl_r of a car with ms = js, lf = lr = 1: zero in exact arithmetic of
    # the float model, see test_decoupled_channel_of_an_unsupported_body) is rounding
    # noise that grows like the drift it does not see, 1/w^2, and is not a divergence
    gd = np.where((gd <= zero) | (gd <= 1e-11 * Td), 0.0, gd)
    go = np.where((go <= zero) | (go <= 1e-11 * To), 0.0, go)
    gd = np.where(conv_d, gd, np.nan)      # NaN: no plateau / decision through there
    L0, w_plateau = None, None
    for j in range(w.size - 4):                     # first plateau (4 flat decades)
        seg = gd[j:j + 5]
        if np.all(np.isfinite(seg)) and seg.max() > 0 and np.all(
                np.abs(np.diff(seg)) <= 1e-9 * seg.max()):
            L0, w_plateau = float(seg[-1]), float(w[j + 4])
            break
    tail = gd[-6:]
    if L0 is None and not np.all(np.isfinite(tail)):
        return "uncertain", None, None, "deflated FRF not accurate as omega -> 0"
    if L0 is None:
        if np.all(tail > 0) and np.all(tail[1:] >= 5.0 * tail[:-1]):
            return "inf", None, None, "diverges as omega -> 0 (unsupported / free motion excited)"
        if (np.all(tail[1:] <= 0.2 * tail[:-1]) or not tail.any()
                or (tail.max() <= 1e-12 * np.nanmax(gd) and tail[-1] <= 1e-3 * tail[0])):
            L0 = 0.0                         # decays to 0 (accelerations, tire loads)
            nz = np.flatnonzero(gd <= 1e-9 * np.nanmax(gd))
            w_plateau = float(w[nz[0]]) if nz.size else float(w[-1])
        else:
            return "uncertain", None, None, "static limit undecided"
    agree = np.flatnonzero(conv_o & np.isfinite(go) & np.isfinite(gd)
                           & (np.abs(go - gd) <= 1e-9 * np.maximum(gd, go) + zero))
    if agree.size == 0:
        return "uncertain", None, None, "original and deflated FRFs never agree"
    # join in the first run of agreement from the top, two decades above its lowest point
    # (the original basis degrades gradually as the unseen drift grows)
    j0 = j = agree[0]
    aset = set(agree.tolist())
    while j + 1 < w.size and (j + 1) in aset:
        j += 1
    joined = Piecewise(hd, h, float(w[max(j - 2, j0)]))
    joined.w_plateau = w_plateau
    return "finite", L0, joined, ""


def _k_regular(mck):
    lam = np.linalg.eigvalsh(np.asarray(mck.K, float))
    return lam.min() > 1e-12 * max(np.abs(lam).max(), 1e-300)


def _undamped_visible(mck, inp, out, p, X, pk, Cn):
    """Does the eigenspace of ``pk`` hold an undamped mode (no damper force, ``C u = 0``)
    that this channel excites and sees?

    Asked only for a computed mode ``x`` with ``C x`` at rounding level (so ``x`` lies in
    the null space of ``C`` restricted to the span below). Next to a close frequency the
    eigensolver mixes the modes by ~eps ||A|| / gap (a js = ms lf lr car: front and rear
    body modes 3e-7 apart; the rear one undamped and exactly decoupled from the front
    road, the front one damped by a front tire damper, zeta ~ 2e-9): the computed rear
    vector then has a 3e-11 front-wheel component, which makes its (zero) residue look
    visible. The span of all pencil eigenvectors within 1e-4 of ``pk`` is free of that
    mixing; its undamped directions (null space of ``C`` on it, which contains the mode)
    count when their residue ``row U (U^T M U)^-1 U^T f`` (basis-free) is above the
    rounding level 1e-13 of ``|row| |U (U^T M U)^-1 U^T| |f|``.
    """
    near = np.flatnonzero((np.abs(p - pk) <= 1e-4 * abs(pk)) & (np.sign(p.imag)
                                                                  == np.sign(pk.imag)))
    Q, _ = np.linalg.qr(X[:, near])
    C = np.asarray(mck.C, float)
    _, sv, Wh = np.linalg.svd(C @ Q)
    U = Q @ Wh.conj().T[:, sv <= 1e-9 * Cn]
    if U.shape[1] == 0:
        return False
    ii, oo = mck.inputs.index(inp), mck.outputs.index(out)
    w = abs(pk.imag)
    f = np.asarray(mck.Bk, float)[:, ii] + 1j * w * np.asarray(mck.Bc, float)[:, ii]
    row = (np.asarray(mck.Cd, float)[oo] + 1j * w * np.asarray(mck.Cv, float)[oo]
           - w**2 * np.asarray(mck.Ca, float)[oo])
    # the residue of the undamped subspace as a whole, basis-free: row U (U^T M U)^-1 U^T f
    # (an arbitrary basis of it mixes visible and invisible modes again)
    M = np.asarray(mck.M, float)
    Mu = U.conj().T @ M @ U
    try:
        P = U @ np.linalg.solve(Mu, U.conj().T)
    except np.linalg.LinAlgError:
        return True                                   # undecided: keep the old verdict
    res = abs(row @ P @ f)
    return bool(res > 1e-13 * np.linalg.norm(row) * np.linalg.norm(P, 2) * np.linalg.norm(f))


def reference_peak(mck, inp, out, wmin, wmax, n_refine=6):
    """Independent sup of |H(i w)| over [wmin, wmax] (see the module docstring)."""
    h = ChannelFRF(mck, inp, out)
    res = RefResult("finite", h=h)
    p, X = pencil_eig(mck)
    C = np.asarray(mck.C, float)
    Cn = max(np.abs(C).max(), 1e-300)
    # -- lightly damped / undamped modes inside the interval
    exclude, undamped = [], []
    pmax = np.abs(p).max() if p.size else 1.0
    for pk, x in zip(p, X.T, strict=True):
        wk, sig = abs(pk.imag), abs(pk.real)
        if wk == 0 or not (wmin <= wk <= wmax):
            continue
        zeta = sig / abs(pk)
        if zeta >= 1e-7:
            continue
        xn = max(np.abs(x).max(), 1e-300)
        # truly undamped: the dampers do no work on the mode shape. A tiny computed
        # damping ratio alone is not proof: next to a repeated frequency the pencil's real
        # parts are not resolved below ~1e-9 (a rear body mode damped only through its
        # wheel's tire, zeta ~ 2e-10, computed as < 1e-12; direct solves show its finite
        # half-width), so such modes are "near undamped": inf with a warning or the
        # matching finite peak are both accepted
        truly = zeta < 1e-9 and np.abs(C @ x).max() <= 1e-9 * Cn * xn
        # ... and infinite in this channel only if the undamped mode itself is seen (not a
        # damped neighbour at nearly the same frequency, see _undamped_visible)
        seen = truly and _undamped_visible(mck, inp, out, p, X, pk, Cn)
        if not truly and zeta >= NEAR_UNDAMPED:
            continue                         # an ordinary (if light) resonance
        # visibility: |H| grows like 1/delta approaching a pole with a residue; offsets
        # well above the accuracy of a repeated eigenvalue (~sqrt(eps) |p|)
        ds = np.array([1e-3, 1e-5, 1e-7, 1e-9])
        gs = h.mag(np.concatenate([wk * (1 - ds), wk * (1 + ds)]), converged=1e-3).reshape(
            2, -1).max(axis=0)                 # (ratios need only a few digits)
        if not np.all(np.isfinite(gs)):
            if wk < 1e-6 * pmax:
                continue                     # a rounding-level pole near 0 (static part)
            res.status, res.reason = "uncertain", f"solve failed next to the mode {wk:.6g}"
            return res
        # |H| at rounding level of its terms just beside the pole (1e-3 away): growth
        # towards the pole is amplified noise of an exactly decoupled channel
        _, terms = h(np.array([wk * (1 + ds[0])]), terms=True)
        if np.isfinite(terms[0]) and gs[0] <= 1e-10 * float(terms[0]):
            if truly:
                exclude.append(wk)
            continue
        ratios = gs[1:] / np.maximum(gs[:-1], 1e-300)
        if ratios.max() > 30:                # the pole is visible
            if seen:
                undamped.append(wk)
            else:
                res.near_undamped.append(wk)
        elif ratios[-2:].max() < 3:          # flat next to it (a close pole may be not)
            if truly:
                exclude.append(wk)           # hidden (cancelled) undamped mode
        elif not truly:
            res.near_undamped.append(wk)     # some residue: accept inf with a warning too
        elif wk > 1e-6 * pmax:               # (rounding-level poles near 0 are ignored)
            res.status, res.reason = "uncertain", f"mode {wk:.6g} neither visible nor hidden"
            return res
    if undamped:
        res.status, res.peak, res.omega = "inf", math.inf, min(undamped)
        res.undamped = sorted(undamped)
        res.reason = f"undamped mode(s) at {', '.join(f'{w:.6g}' for w in res.undamped)} rad/s"
        if wmin == 0.0 and not _k_regular(mck):
            res.static_singular = True
            res.static_inf = _static_probe(h, wmax)[0] == "inf"
        return res
    # -- omega = 0
    lower = wmin
    static = None
    if wmin == 0.0:
        if _k_regular(mck):
            static = float(abs(h(np.array([0.0]))[0]))
            lower = wmax * 1e-12
        else:
            res.static_singular = True
            verdict, L0, joined, why = _static_probe(h, wmax)
            if verdict == "inf":
                res.status, res.peak, res.omega, res.reason = "inf", math.inf, 0.0, why
                res.static_inf = True
                return res
            if verdict == "uncertain":
                res.status, res.reason = "uncertain", why
                return res
            static, h = L0, joined
            res.h = h
            # sample down to where the limit L0 holds (below it |H| = L0 to 1e-9)
            lower = min(joined.w_plateau, wmax * 1e-12)
        res.static_limit = static
    # -- sample
    decades = math.log10(wmax / lower) if lower > 0 else 12.0
    pts = [np.geomspace(max(lower, 1e-300), wmax, int(min(800, max(60, 40 * decades)))),
           np.linspace(wmin, wmax, 801)]
    for pk in p:
        if pk.imag < 0:
            continue
        c, sig = abs(pk.imag), max(abs(pk.real), 1e-12 * abs(pk))
        if c - 1500 * sig > wmax or c + 1500 * sig < wmin:
            continue
        cl = c + sig * _OFF
        if pk.imag == 0 or c < sig:
            cl = sig * np.abs(_OFF[_OFF >= 0])         # real pole: 0 .. 1500 |p|
        pts.append(cl)
    S = np.unique(np.clip(np.concatenate(pts), lower, wmax))
    for wk in exclude:
        S = S[np.abs(S - wk) > 1e-5 * wk]
    G = h.mag(S, refine=False)
    ok = np.isfinite(G)
    S, G = S[ok], G[ok]
    if S.size:                                     # the best samples, refined
        top = np.argsort(-G)[:6 * n_refine]
        G[top] = h.mag(S[top])
        ok = np.isfinite(G)
        S, G = S[ok], G[ok]
    best_g, best_w = -1.0, math.nan
    if static is not None:
        best_g, best_w = static, 0.0
    if S.size:
        # local maxima (ends one-sided), best few refined
        left = np.concatenate([[-np.inf], G[:-1]])
        right = np.concatenate([G[1:], [-np.inf]])
        loc = np.flatnonzero((G >= left) & (G >= right))
        loc = loc[np.argsort(-G[loc])][:n_refine]
        for k in loc:
            # only refined values are candidates: a local maximum outside the refined top
            # samples may carry a plain-solve value, which is noise where Z is
            # ill-conditioned (0.500007 instead of 0.5 at 1.9e-12 rad/s for zr_f -> zs of
            # the (Spring(10) + Damper(1)) half car; exact rational arithmetic gives 0.5)
            gk = float(h.mag(np.array([S[k]]))[0])
            cands = [(gk, S[k])] if np.isfinite(gk) else []
            lo, hi = S[max(k - 1, 0)], S[min(k + 1, S.size - 1)]
            if hi > lo:
                # local coordinate u in [0, 1]: Brent's tolerance sqrt(eps)*|u| is then
                # relative to the bracket, not to omega (a sharp peak at large omega)
                span = hi - lo
                r = minimize_scalar(lambda u, lo=lo, span=span: -float(
                                        h.mag(np.array([lo + u * span]))[0]),
                                    bounds=(0.0, 1.0), method="bounded",
                                    options={"xatol": 1e-12, "maxiter": 500})
                if np.isfinite(r.fun):
                    cands.append((-r.fun, float(min(max(lo + r.x * span, lo), hi))))
            for g, wv in cands:
                # a bracket may straddle the band excluded around a hidden undamped mode;
                # the refinement must not enter it either: there the solves are accurate
                # only to ~eps cond(Z) of |row||x| (1e-8 of it 1e-11 from the pole of an
                # exactly decoupled channel, e.g. zr_f -> zu_r of a js = ms lf lr car),
                # which is noise, not a peak
                if any(abs(wv - wx) <= 1e-5 * wx for wx in exclude):
                    continue
                if g > best_g:
                    best_g, best_w = float(g), float(wv)
    if best_g < 0:
        res.status, res.reason = "uncertain", "no finite sample"
        return res
    res.peak, res.omega = best_g, best_w
    # conditioning at the peak: the last refinement step must be negligible there
    for hh in (h.lo, h.hi) if isinstance(h, Piecewise) else (h,):
        hh.max_correction = 0.0
    _, T = h(np.array([best_w if best_w > 0 else lower or wmax * 1e-12]), terms=True)
    res.scale = float(T[0])
    if h.max_correction > 1e-8:
        res.status, res.reason = "uncertain", (f"direct solves ill-conditioned at the peak "
                                               f"(refinement step {h.max_correction:.1e})")
    return res


def exact_frf(mck, inp, out, w):
    """|H(i w)| in exact rational arithmetic (``fractions``): the float model's matrices
    and ``w`` are exact binary fractions, so this is the true value of the float model
    (slow; for checking the reference on small systems)."""
    from fractions import Fraction as F

    ii, oo = mck.inputs.index(inp), mck.outputs.index(out)
    n = mck.ndof
    w = F(float(w))
    M, C, K = ([[F(float(v)) for v in row] for row in np.asarray(x)] for x in (mck.M, mck.C,
                                                                             mck.K))
    # complex numbers as (re, im) pairs
    Z = [[(K[i][j] - w * w * M[i][j], w * C[i][j]) for j in range(n)] for i in range(n)]
    b = [(F(float(mck.Bk[i, ii])), w * F(float(mck.Bc[i, ii]))) for i in range(n)]

    def mul(a, c):
        return (a[0] * c[0] - a[1] * c[1], a[0] * c[1] + a[1] * c[0])

    def div(a, c):
        d = c[0] * c[0] + c[1] * c[1]
        return ((a[0] * c[0] + a[1] * c[1]) / d, (a[1] * c[0] - a[0] * c[1]) / d)

    def sub(a, c):
        return (a[0] - c[0], a[1] - c[1])

    A = [row[:] + [b[i]] for i, row in enumerate(Z)]
    for k in range(n):
        piv = next(i for i in range(k, n) if A[i][k] != (0, 0))
        A[k], A[piv] = A[piv], A[k]
        for i in range(k + 1, n):
            if A[i][k] != (0, 0):
                f = div(A[i][k], A[k][k])
                A[i] = [sub(A[i][j], mul(f, A[k][j])) if j >= k else A[i][j]
                        for j in range(n + 1)]
    x = [None] * n
    for i in reversed(range(n)):
        acc = A[i][n]
        for j in range(i + 1, n):
            acc = sub(acc, mul(A[i][j], x[j]))
        x[i] = div(acc, A[i][i])
    H = (F(float(mck.Dd[oo, ii])), w * F(float(mck.Dv[oo, ii])))
    for i in range(n):
        r = (F(float(mck.Cd[oo, i])) - w * w * F(float(mck.Ca[oo, i])),
             w * F(float(mck.Cv[oo, i])))
        H = (H[0] + mul(r, x[i])[0], H[1] + mul(r, x[i])[1])
    return math.sqrt(float(H[0] * H[0] + H[1] * H[1]))


# ======================================================================= judging ===
@dataclass
class Verdict:
    ok: bool
    cls: str = ""              # failure class ("" when ok, "skip" when undecided)
    detail: str = ""


_CAUSE = re.compile(r"undamped|not statically supported|unsupported|infinite", re.I)
_NUM = re.compile(r"[-+]?\d[\d.]*(e[-+]?\d+)?", re.I)


def _messages(record):
    return [str(w.message) for w in record if issubclass(w.category, Warning)]


def _names_light(msgs, freqs, rtol=1e-6):
    """A warning names a barely damped mode at one of ``freqs`` (rad/s)."""
    for m in msgs:
        mm = re.search(r"barely damped mode at ([-+]?[\d.]+(?:e[-+]?\d+)?) rad/s", m)
        if mm and any(abs(float(mm.group(1)) - f) <= max(rtol * f, 1e-5 * f, 1e-12)
                      for f in freqs):
            return True
    return False


def _names_sensitivity(msgs, rel_err):
    """A warning says the peak is sensitive to the state matrices' accuracy, with a bound
    on the relative change that covers ``rel_err``."""
    for m in msgs:
        mm = re.search(r"sensitive to the accuracy of the state matrices.*change it by up "
                       r"to a relative ([\d.]+(?:e[-+]?\d+)?)", m)
        if mm and float(mm.group(1)) >= rel_err:
            return True
    return False


def _named_undamped(msgs):
    """The frequency (rad/s) of the undamped mode a warning names, or None."""
    for m in msgs:
        mm = re.search(r"undamped mode at ([-+]?[\d.]+(?:e[-+]?\d+)?) rad/s", m)
        if mm is not None:
            return float(mm.group(1))
    return None


def _names_mode(msgs, freqs, rtol=1e-6):
    """A warning names an undamped mode at one of ``freqs`` (rad/s)."""
    for m in msgs:
        if not re.search(r"undamped", m, re.I):
            continue
        mm = re.search(r"at ([-+]?[\d.]+(?:e[-+]?\d+)?) rad/s", m)
        if mm is None:
            return True                       # names the mode without a frequency
        w = float(mm.group(1))
        if any(abs(w - f) <= max(rtol * f, 1e-5 * f, 1e-12) for f in freqs):
            return True
    return False


#: absolute tolerance in units of the rounding scale |row| |x| of H: the tests use 1e-8
#: (identically zero channels of a symmetric car, FRFs of 1e-30 at 1e9 rad/s are not
#: compared beyond that), the benchmark 1e-12 and reports those as their own class
ATOL_SCALE = 1e-8


def _scale(ref, omega=None):
    scale = ref.scale
    if omega is not None and np.isfinite(omega) and omega > 0:
        _, T = ref.h(np.array([omega]), terms=True)
        scale = max(scale, float(T[0]) if np.isfinite(T[0]) else 0.0)
    return scale


def _tol(ref, omega=None, atol_scale=None):
    a = ATOL_SCALE if atol_scale is None else atol_scale
    return RTOL * ref.peak + a * _scale(ref, omega)


def _exact_value(h, w, max_dofs=64):
    """|H(i w)| of a reference FRF in exact rational arithmetic (nan for large models).

    (About 1 s for 42 coordinates; a harness case has at most about 40.)"""
    h = h.hi if isinstance(h, Piecewise) else h
    if h is None or h.n > max_dofs:
        return math.nan
    a1, a2 = (lambda v: np.asarray(v, float)[:, None]), (lambda v: np.asarray(v, float)[None])
    one = MCK(M=h.M, C=h.C, K=h.K, Bk=a1(h.bk), Bc=a1(h.bc), Cd=a2(h.cd), Cv=a2(h.cv),
              Ca=a2(h.ca), Dd=np.array([[h.dd]]), Dv=np.array([[h.dv]]),
              dofs=tuple(f"q{i}" for i in range(h.n)), inputs=("u",), outputs=("y",))
    try:
        return exact_frf(one, "u", "y", w)
    except (StopIteration, ZeroDivisionError):      # Z(w) exactly singular
        return math.nan


def _exact_at(ref, w):
    """|H(i w)| of the reference's channel in exact rational arithmetic of the float model
    (cached; nan where it is not defined by one solve: w = 0 with a singular K, whose
    value is a limit, Z(w) exactly singular, or too many coordinates)."""
    if not (np.isfinite(w) and w >= 0) or (w == 0 and ref.static_singular):
        return math.nan
    cache = ref.__dict__.setdefault("_exact", {})
    if w not in cache:
        cache[w] = _exact_value(ref.h, float(w))
    return cache[w]


def adjudicate(ref, wmin, wmax, peak, omega, atol_scale=None):
    """Decide a disagreement of two finite peaks by exact arithmetic at both frequencies.

    Each side's maximum must be attained at its own ``omega`` in exact rational
    arithmetic of the float model; the larger exact value is a lower bound of the true
    sup, so the package passes only if its value is attained and not below the exact
    value at the reference's ``omega``. Returns a :class:`Verdict`, or ``None`` where
    exact values are not available (the caller then uses the reference's own solves).
    """
    e_got, e_ref = _exact_at(ref, omega), _exact_at(ref, ref.omega)
    if not (np.isfinite(e_got) and np.isfinite(e_ref)):
        return None
    a = ATOL_SCALE if atol_scale is None else atol_scale
    scale = _scale(ref, omega)
    tol = RTOL * max(e_got, e_ref) + a * scale
    both = (f"package {peak:.10g} at {omega:.10g} (exact there {e_got:.10g}), reference "
            f"{ref.peak:.10g} at {ref.omega:.10g} (exact there {e_ref:.10g})")
    if not abs(e_got - peak) <= RTOL * max(e_got, peak) + a * scale:
        return Verdict(False, "value not attained at its omega (exact arithmetic)", both)
    if e_ref > e_got + tol:
        return Verdict(False, "peak too small (exact arithmetic at both frequencies)", both)
    if abs(e_ref - ref.peak) <= tol:
        return Verdict(True, "reference search missed the maximum (exact arithmetic)", both)
    return Verdict(True, "reference value not attained (exact arithmetic)", both)


def _pdiv(p, q):
    """Remainder of polynomials over Q (coefficient lists, lowest degree first)."""
    r = list(p)
    while len(r) >= len(q) and any(r):
        f, k = r[-1] / q[-1], len(r) - len(q)
        r = [c - (f * q[i - k] if 0 <= i - k < len(q) else 0) for i, c in enumerate(r)]
        while r and r[-1] == 0:
            r.pop()
    return r


def exact_static_limit(mck):
    """:math:`\\lim_{s \\to 0} H(s)` of a one-channel MCK, exactly (independent of the
    package's deflation): ``H = N/D`` with ``D = det Z(s)`` and ``N = -det [[Z, f], [r, 0]]
    + (d_d + s d_v) D`` (``f = b_k + s b_c``, ``r = c_d + s c_v + s^2 c_a``), both
    interpolated exactly at integer ``s``; the orders of their zeros at ``s = 0`` decide:
    ``inf`` (a divergence), 0, or the ratio of the lowest coefficients. ``None`` where
    ``det Z(s)`` vanishes identically."""
    from fractions import Fraction as F

    n = mck.ndof
    M, C, K = ([[F(float(v)) for v in row] for row in np.asarray(X, float)]
               for X in (mck.M, mck.C, mck.K))
    bk, bc, cd, cv, ca = ([F(float(v)) for v in np.asarray(x, float).reshape(-1)]
                          for x in (mck.Bk, mck.Bc, mck.Cd, mck.Cv, mck.Ca))
    dd, dv = F(float(mck.Dd.reshape(-1)[0])), F(float(mck.Dv.reshape(-1)[0]))

    def Z(sv):
        return [[K[i][j] + sv * C[i][j] + sv * sv * M[i][j] for j in range(n)]
                for i in range(n)]

    def bordered(sv):
        rows = [z + [bk[i] + sv * bc[i]] for i, z in enumerate(Z(sv))]
        return fraction_det(rows + [[cd[j] + sv * cv[j] + sv * sv * ca[j]
                                     for j in range(n)] + [F(0)]])

    D = poly_through_integers([fraction_det(Z(F(s))) for s in range(2 * n + 1)])
    Bd = poly_through_integers([bordered(F(s)) for s in range(2 * n + 3)])
    N = [-b for b in Bd]
    for k, c in enumerate(D):                          # + (dd + s dv) D
        N[k] += dd * c
        N[k + 1] += dv * c
    if not any(D):
        return None
    if not any(N):
        return 0.0
    kn = next(k for k, c in enumerate(N) if c)
    kd = next(k for k, c in enumerate(D) if c)
    return math.inf if kn < kd else 0.0 if kn > kd else float(abs(N[kn] / D[kd]))


def exact_undamped_count(mck, lo, hi):
    """Number of distinct undamped modes ``lo < omega <= hi`` of the float model, decided
    exactly and independently of the package's subspace method: ``s = i omega`` is a root
    of ``det Z(s) = E(-s^2) + s O(-s^2)`` (interpolated from exact rational determinants
    at integer ``s``), i.e. ``omega^2`` a root of ``gcd(E, O)``, counted by Sturm."""
    from fractions import Fraction as F

    n = mck.ndof
    M, C, K = ([[F(float(v)) for v in row] for row in np.asarray(X, float)]
               for X in (mck.M, mck.C, mck.K))

    D = poly_through_integers([fraction_det(
        [[K[i][j] + s * C[i][j] + s * s * M[i][j] for j in range(n)] for i in range(n)])
        for s in map(F, range(2 * n + 1))])
    E = [c * (-1) ** (k // 2) for k, c in enumerate(D) if k % 2 == 0]
    O_ = [c * (-1) ** (k // 2) for k, c in enumerate(D) if k % 2 == 1]
    for poly in (E, O_):
        while poly and poly[-1] == 0:
            poly.pop()
    g, r = E, O_
    while r:
        g, r = r, _pdiv(g, r)
    if len(g) <= 1:
        return 0
    dg = [k * c for k, c in enumerate(g)][1:]        # squarefree part: g / gcd(g, g')
    a, b = g, dg
    while b:
        a, b = b, _pdiv(a, b)
    if len(a) > 1:
        q, rem = [], list(g)
        while len(rem) >= len(a):
            f, k = rem[-1] / a[-1], len(rem) - len(a)
            q.append((k, f))
            rem = [c - (f * a[i - k] if 0 <= i - k < len(a) else 0) for i, c in enumerate(rem)]
            while rem and rem[-1] == 0:
                rem.pop()
        g = [F(0)] * (max(k for k, _ in q) + 1)
        for k, f in q:
            g[k] = f
    seq = [g, [k * c for k, c in enumerate(g)][1:]]
    while True:
        r = _pdiv(seq[-2], seq[-1])
        if not r:
            break
        seq.append([-c for c in r])

    def changes(x):
        vals = [sum(c * x**k for k, c in enumerate(q)) for q in seq]
        sg = [v > 0 for v in vals if v != 0]
        return sum(1 for u, v in itertools.pairwise(sg) if u != v)

    lo2, hi2 = F(float(lo)) ** 2, F(float(hi)) ** 2
    return changes(lo2) - changes(hi2)


def _ref_mck(ref):
    """The reference's channel as a one-input, one-output MCK (original basis)."""
    h = ref.h.hi if isinstance(ref.h, Piecewise) else ref.h
    return MCK(M=h.M, C=h.C, K=h.K, Bk=h.bk[:, None], Bc=h.bc[:, None], Cd=h.cd[None],
               Cv=h.cv[None], Ca=h.ca[None], Dd=np.array([[h.dd]]), Dv=np.array([[h.dv]]),
               dofs=tuple(f"q{i}" for i in range(h.n)), inputs=("u",), outputs=("y",))


def refute_reference_inf(ref, peak, omega, atol_scale=None):
    """A finite package peak against a reference "undamped mode" verdict: exact arithmetic
    decides. The reference is refuted when no mode is undamped in exact arithmetic near
    its frequencies, the package's value is attained at its omega, and exact values at and
    1e-9 beside the reference's frequencies do not exceed it. ``None``: undecided."""
    one = _ref_mck(ref)
    if one.ndof > 16 or not ref.undamped or not (np.isfinite(omega) and omega >= 0):
        return None
    if any(exact_undamped_count(one, w * (1 - 1e-6), w * (1 + 1e-6)) for w in ref.undamped):
        return None                                   # the reference is right
    a = ATOL_SCALE if atol_scale is None else atol_scale
    tol = RTOL * peak + a * _scale(ref, omega)
    e_got = _exact_at(ref, omega)
    probes = [_exact_at(ref, w * (1 + d)) for w in ref.undamped for d in (-1e-9, 0.0, 1e-9)]
    if not (np.isfinite(e_got) and abs(e_got - peak) <= tol
            and all(np.isfinite(x) and x <= peak + tol for x in probes)):
        return None
    return Verdict(True, "reference inf refuted (exact arithmetic)",
                   f"no exactly undamped mode near {ref.undamped}; package {peak:.10g} at "
                   f"{omega:.10g} attained, exact beside the modes <= {max(probes):.6g}")


def judge_static(ref, peak, omega, atol_scale=None):
    """A finite package peak against a reference "diverges as omega -> 0": the exact static
    limit (:func:`exact_static_limit`) decides. A finite limit refutes the reference when
    the package's peak is at least that limit and is attained at its omega (at 0: is the
    limit); an infinite one confirms the reference. ``None``: undecided (too large)."""
    one = _ref_mck(ref)
    if one.ndof > 16:
        return None
    lim = exact_static_limit(one)
    if lim is None:
        return None
    if lim == math.inf:
        return Verdict(False, "finite where the static limit diverges (exact arithmetic)",
                       f"got {peak!r} at {omega!r}; exact limit at 0: inf")
    a = ATOL_SCALE if atol_scale is None else atol_scale
    tol = RTOL * peak + a * _scale(ref, omega)
    e_got = lim if omega == 0 else _exact_at(ref, omega)
    if np.isfinite(e_got) and abs(e_got - peak) <= tol and peak >= lim - tol:
        return Verdict(True, "reference static divergence refuted (exact arithmetic)",
                       f"exact limit {lim:.10g}; package {peak:.10g} at {omega:.10g}")
    return None


def confirm_unresolved(ref, wmin, wmax, omega):
    """Confirm the refusal "barely damped mode at omega, not resolvable" (NaN) exactly:

    1. no mode is undamped in exact arithmetic within 1e-6 of ``omega``, nor at any
       frequency the reference calls undamped (:func:`exact_undamped_count`);
    2. the resonance is narrower than 512 spacings of doubles: exact rational values at
       ``omega +- 512 ulp`` are both below ``|H(omega)| / sqrt(2)`` (for an isolated
       pole this bounds the half-power half-width by 512 ulp wherever ``omega`` lies).
    """
    if not (np.isfinite(omega) and wmin <= omega <= wmax and omega > 0):
        return Verdict(False, "not resolvable, unconfirmed", f"omega {omega!r}")
    one = _ref_mck(ref)
    if one.ndof > 16:
        return Verdict(True, "skip", "not resolvable: too large to confirm exactly")
    for w in [omega] + list(ref.undamped):
        if exact_undamped_count(one, w * (1 - 1e-6), w * (1 + 1e-6)):
            return Verdict(False, "not resolvable, but undamped in exact arithmetic",
                           f"an exactly undamped mode near {w:.10g} rad/s")
    u = float(np.spacing(omega))
    e0 = _exact_at(ref, omega)
    side = max(_exact_at(ref, omega - 512 * u), _exact_at(ref, omega + 512 * u))
    if not (np.isfinite(e0) and np.isfinite(side)):
        return Verdict(True, "skip", "not resolvable: exact values unavailable")
    if not side < e0 / math.sqrt(2):
        return Verdict(False, "not resolvable, but exact arithmetic resolves it",
                       f"|H| = {e0:.6g} at {omega:.10g}, {side:.6g} 512 ulp away")
    return Verdict(True, "not resolvable, confirmed (exact arithmetic)",
                   f"|H| = {e0:.6g} at {omega:.10g}, {side:.6g} 512 ulp away")


_UNRESOLVED = re.compile(r"barely damped mode at ([-+]?[\d.]+(?:e[-+]?\d+)?) rad/s[^;]*"
                         r"not resolvable")


def judge_unresolved(ref, wmin, wmax, omega, msgs):
    """A NaN "not resolvable" answer: confirmed at the frequency the warning names (a map's
    warning names only its first point; then the package is asked for the reference's own
    channel, whose warning names its mode)."""
    ws = [omega] if np.isfinite(omega) else []
    ws += [float(m.group(1)) for m in map(_UNRESOLVED.search, msgs) if m]
    v = None
    for w in ws:
        v = confirm_unresolved(ref, wmin, wmax, w)
        if v.ok:
            return v
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        hc.frf_peak(_ref_mck(ref), "u", "y", omega_max=wmax, omega_min=wmin)
    for m in map(_UNRESOLVED.search, _messages(rec)):
        if m:
            v = confirm_unresolved(ref, wmin, wmax, float(m.group(1)))
            if v.ok:
                return v
    return v or Verdict(False, "not resolvable, unconfirmed", f"no frequency in {msgs}")


def judge_values(ref, wmin, wmax, got, exc, msgs, grid=False, atol_scale=None):
    """Compare one package result ``got = (peak, omega)`` (or exception) with ``ref``.

    ``grid``: the result is one point of a map, whose single warning names only the first
    infinite point; any warning naming an undamped mode then counts.
    """
    if ref.status == "uncertain":
        return Verdict(True, "skip", ref.reason)
    if exc is not None:
        text = f"{type(exc).__name__}: {exc}"
        if not isinstance(exc, np.linalg.LinAlgError) and _CAUSE.search(str(exc)):
            if ref.status == "inf" or ref.near_undamped:
                return Verdict(True)
        why = "reference inf" if ref.status == "inf" else f"reference finite {ref.peak:.6g}"
        return Verdict(False, f"raises {type(exc).__name__}", f"{text[:200]} ({why})")
    peak, omega = got
    if math.isnan(peak) and any("not resolvable" in m for m in msgs):
        return judge_unresolved(ref, wmin, wmax, omega, msgs)
    if ref.status == "inf":
        if peak == math.inf:
            freqs = (ref.undamped + ref.near_undamped) or [ref.omega]
            if grid and any(_CAUSE.search(m) for m in msgs):
                return Verdict(True)
            if _names_mode(msgs, freqs) or (ref.static_inf and any(
                    re.search(r"undamped mode at 0 rad|not statically supported|unsupported"
                              r"|static response .* infinite", m, re.I) for m in msgs)):
                return Verdict(True)
            named = _named_undamped(msgs)
            if named is not None and 0 < named and _ref_mck(ref).ndof <= 16 and (
                    exact_undamped_count(_ref_mck(ref), named * (1 - 1e-6),
                                         named * (1 + 1e-6))):
                # both sides say inf; the package names another mode, which exact
                # arithmetic confirms undamped (a mode the reference did not list)
                return Verdict(True, "inf naming another undamped mode (exact arithmetic)")
            if any(_CAUSE.search(m) for m in msgs):
                return Verdict(False, "inf with a warning naming another mode",
                               f"ref: {ref.reason}; warnings: {msgs}")
            return Verdict(False, "inf without a warning", ref.reason)
        v = refute_reference_inf(ref, peak, omega, atol_scale) if np.isfinite(peak) else None
        if v is None and ref.static_inf and np.isfinite(peak):
            v = judge_static(ref, peak, omega, atol_scale)
        if v is not None:
            return v
        return Verdict(False, "finite where the reference is inf",
                       f"got {peak!r} at {omega!r}; ref: {ref.reason}")
    # reference finite
    where = ("w=0" if ref.omega == 0 else "w=omega_min" if ref.omega == wmin
             else "w=omega_max" if ref.omega == wmax else "interior")
    if not np.isfinite(peak):
        if peak == math.inf and ref.near_undamped and (
                _names_mode(msgs, ref.near_undamped)
                or (grid and any(_CAUSE.search(m) for m in msgs))):
            return Verdict(True)
        if (peak == math.inf and omega == 0.0 and wmin == 0.0
                and any(re.search(r"static response .* infinite", m) for m in msgs)
                and _ref_mck(ref).ndof <= 16
                and exact_static_limit(_ref_mck(ref)) == math.inf):
            return Verdict(True, "static divergence confirmed (exact arithmetic)")
        return Verdict(False, f"{peak!r} where the reference is finite (peak at {where})",
                       f"ref {ref.peak:.10g} at {ref.omega:.10g} rad/s; warnings: "
                       f"{[m[:120] for m in msgs]}")
    err = abs(peak - ref.peak)
    tol = _tol(ref, omega, atol_scale)
    if err > tol and ref.near_undamped and _names_light(msgs, ref.near_undamped):
        # damping below what double precision resolves (zeta < 1e-9): a finite value with
        # a warning naming the mode and saying the accuracy is limited is a clear answer
        return Verdict(True, "barely damped mode, warned",
                       f"got {peak:.10g}, ref {ref.peak:.10g}; {msgs[0][:100]}")
    if err > tol and _names_sensitivity(msgs, err / max(ref.peak, 1e-300)):
        # frf_peak(model.system()): the block interconnection's matrices are accurate to
        # ~1e-11 only; a warning that says so with a bound at least the actual error names
        # the cause (the package is exact for the matrices it was given)
        return Verdict(True, "sensitive state matrices, warned",
                       f"got {peak:.10g}, ref {ref.peak:.10g}; {msgs[0][:100]}")
    if err > tol and wmin <= omega <= wmax:
        # every disagreement is decided by exact arithmetic at both frequencies first
        v = adjudicate(ref, wmin, wmax, peak, omega, atol_scale)
        if v is not None:
            return v
    if err > tol and peak > ref.peak and wmin <= omega <= wmax and omega > 0:
        # larger than the reference's sup: if the reference's own evaluator attains that
        # value at the reported omega, the sup is at least that and the reference's search
        # missed the maximum (seen next to resonances ~1e-10 wide)
        g = float(ref.h.mag(np.array([omega]))[0])
        if not np.isfinite(g):
            # its refined solves did not converge there (a resonance ~1e-10 wide): exact
            # rational arithmetic of the float model decides (small models only)
            g = _exact_value(ref.h, omega)
        if np.isfinite(g) and abs(g - peak) <= _tol(ref, omega, atol_scale):
            return Verdict(True, "reference search missed the maximum",
                           f"got {peak:.10g} at {omega:.10g} (attained per the reference), "
                           f"ref {ref.peak:.10g}")
    if err > tol and peak < ref.peak and wmin <= omega <= wmax and ref.omega > 0:
        # smaller than the reference's claimed maximum: exact rational arithmetic of the
        # float model evaluates |H| at the reference's own omega; a reference value that
        # is not attained there (the refined solves overshoot next to a resonance of
        # zeta ~ 1e-6 on repeated modes) is the reference's error, provided the package's
        # value is at least the exact one there
        g = _exact_value(ref.h, ref.omega)
        if np.isfinite(g) and abs(g - ref.peak) > tol and peak >= g - _tol(ref, omega,
                                                                           atol_scale):
            return Verdict(True, "reference overestimates (exact arithmetic)",
                           f"got {peak:.10g}, ref {ref.peak:.10g} at {ref.omega:.10g}, "
                           f"exact there {g:.10g}")
    if err > tol:
        kind = "too small" if peak < ref.peak else "too large"
        tiny = ("near-zero channel (|H| < 1e-8 |row||x|): "
                if max(peak, ref.peak) < 1e-8 * _scale(ref, omega) else "")
        return Verdict(False, f"{tiny}peak {kind} (reference peak at {where})",
                       f"got {peak:.10g} at {omega:.10g}, ref {ref.peak:.10g} at "
                       f"{ref.omega:.10g} rad/s (rel err {err / max(ref.peak, 1e-300):.2e})")
    if not (wmin <= omega <= wmax):
        return Verdict(False, "omega outside the interval", f"omega {omega!r}")
    if omega == 0 and ref.static_singular:
        g = ref.static_limit
    else:
        g = float(ref.h.mag(np.array([omega]))[0])
    if not (np.isfinite(g) and abs(g - ref.peak) <= 2 * tol):
        # the reference's solves are not converged there or disagree: exact arithmetic
        e = _exact_at(ref, omega)
        g = e if np.isfinite(e) else g
    if not np.isfinite(g):
        return Verdict(True, "skip", f"reference not converged at the reported omega {omega!r}")
    if not (abs(g - ref.peak) <= 2 * tol):
        return Verdict(False, "omega does not attain the peak",
                       f"|H({omega:.10g})| = {g:.10g}, peak {ref.peak:.10g} at {ref.omega:.10g}")
    if not grid and any(re.search(r"infinite", m, re.I) for m in msgs):
        return Verdict(False, "finite right peak but a warning says infinite", msgs[0][:200])
    return Verdict(True)


def call_frf_peak(model, inp, out, wmin, wmax):
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        try:
            got = hc.frf_peak(model, input=inp, output=out, omega_max=wmax, omega_min=wmin)
            exc = None
        except Exception as e:  # the harness classifies every failure
            got, exc = None, e
    return got, exc, _messages(rec)


def judge_case(spec, inp, out, wmin, wmax, system=False):
    """Reference vs ``hc.frf_peak`` for one case; ``system=True`` uses ``model.system()``."""
    model = spec.build() if isinstance(spec, VehicleSpec) else spec
    ref = reference_peak(model.matrices(), inp, out, wmin, wmax)
    if system:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model = model.system()
    got, exc, msgs = call_frf_peak(model, inp, out, wmin, wmax)
    v = judge_values(ref, wmin, wmax, got, exc, msgs)
    v.detail = f"{v.detail}\n  case: frf_peak({spec!r}, input={inp!r}, output={out!r}, " \
               f"omega_max={wmax!r}, omega_min={wmin!r})"
    return v, ref, got


def case_code(spec, inp, out, wmin, wmax, system=False):
    model = f"{spec!r}.system()" if system else repr(spec)
    return (f"import halfcar_isd as hc\nmodel = {model}\nprint(hc.frf_peak(model, "
            f"input={inp!r}, output={out!r}, omega_max={wmax!r}, omega_min={wmin!r}))")


def assert_case(spec, inp, out, wmin, wmax, system=False):
    note(case_code(spec, inp, out, wmin, wmax, system))
    v, _, _ = judge_case(spec, inp, out, wmin, wmax, system)
    if v.cls == "skip":
        assume(False)
    assert v.ok, f"[{v.cls}] {v.detail}"


# ====================================================== the reference is trustworthy ===
def sdof(m, c, k):
    a = lambda v: np.array([[float(v)]])  # noqa: E731
    return MCK(M=a(m), C=a(c), K=a(k), Bk=a(1), Bc=a(0), Cd=a(1), Cv=a(0), Ca=a(0),
               Dd=a(0), Dv=a(0), dofs=("x",), inputs=("F",), outputs=("x",))


@pytest.mark.parametrize("zeta", [1e-4, 3e-4, 1e-3, 0.01, 0.05, 0.2, 0.5, 0.7])
@pytest.mark.parametrize("wn", [1e-2, 1.0, 37.0, 1e4])
def test_reference_sdof_closed_form(zeta, wn):
    m = 3.0
    k = m * wn**2
    c = 2 * zeta * m * wn
    exact = 1 / (2 * zeta * math.sqrt(1 - zeta**2)) / k
    w_exact = wn * math.sqrt(1 - 2 * zeta**2)
    for wmax in (10 * wn, 1e6 * wn):
        ref = reference_peak(sdof(m, c, k), "F", "x", 0.0, wmax)
        assert ref.status == "finite"
        assert abs(ref.peak - exact) <= 1e-9 * exact, (ref.peak, exact)
        assert abs(ref.omega - w_exact) <= 1e-4 * wn
    if zeta > 0.5:
        return
    # the peak at the upper end when the resonance is outside
    wmax = 0.5 * wn
    ref = reference_peak(sdof(m, c, k), "F", "x", 0.0, wmax)
    val = 1 / abs(k - m * wmax**2 + 1j * c * wmax)
    assert ref.omega == wmax and abs(ref.peak - val) <= 1e-12 * val


@pytest.mark.parametrize("zeta", [0.71, 2.0, 1e3])
def test_reference_sdof_overdamped_peak_is_static(zeta):
    ref = reference_peak(sdof(1.0, 2 * zeta, 1.0), "F", "x", 0.0, 1e3)
    assert ref.status == "finite" and ref.omega == 0.0 and abs(ref.peak - 1.0) <= 1e-14


def test_reference_sdof_interval_away_from_zero():
    # [omega_min, omega_max] above the resonance: the peak is at omega_min
    ref = reference_peak(sdof(1.0, 0.02, 1.0), "F", "x", 2.0, 5.0)
    assert ref.omega == 2.0 and abs(ref.peak - 1 / abs(1 - 4 + 0.04j)) <= 1e-14


def test_reference_undamped_and_nearly_undamped():
    ref = reference_peak(sdof(2.0, 0.0, 8.0), "F", "x", 0.0, 10.0)
    assert ref.status == "inf" and abs(ref.omega - 2.0) <= 1e-12
    ref = reference_peak(sdof(2.0, 0.0, 8.0), "F", "x", 0.0, 1.0)    # mode outside
    assert ref.status == "finite" and abs(ref.peak - 1 / 6.0) <= 1e-15
    zeta = 1e-10
    ref = reference_peak(sdof(2.0, 2 * zeta * 2.0 * 2.0, 8.0), "F", "x", 0.0, 10.0)
    exact = 1 / (2 * zeta * math.sqrt(1 - zeta**2)) / 8.0
    assert ref.status == "finite" and ref.near_undamped
    assert abs(ref.peak - exact) <= 1e-6 * exact


def test_reference_static_cases():
    # a slow real pole is not an undamped mode: static compliance 1/k + 1/kt
    car = hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(1e-5) | hc.Damper(1100))
    ref = reference_peak(car.matrices(), "F_s", "zs", 0.0, 50.0)
    assert ref.status == "finite" and ref.omega == 0.0
    assert abs(ref.peak - (1 / 1e-5 + 1 / 200e3)) <= 1e-9 * ref.peak
    # unsupported body: the static compliance is infinite
    with pytest.warns(RuntimeWarning, match="not statically supported"):
        car = hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(2e4) + hc.Damper(1e3))
    assert reference_peak(car.matrices(), "F_s", "zs", 0.0, 50.0).status == "inf"
    assert reference_peak(car.matrices(), "F_s", "zs", 0.1, 50.0).status == "finite"
    # a creeping strut node (no stiffness) with a supported body: finite static limit
    st_ = (hc.Spring(22e3) | hc.Damper(1100)) | (hc.Inerter(100) + hc.Damper(800)
                                                 + hc.Spring(1e4))
    ref = reference_peak(hc.QuarterCar(hc.QuarterCarParams(), st_).matrices(), "F_s", "zs",
                         0.0, 1e-3)
    assert ref.status == "finite" and ref.static_singular
    assert abs(ref.static_limit - (1 / 22e3 + 1 / 200e3)) <= 1e-10 * ref.peak


def test_reference_agrees_with_brute_force_on_the_paper_model():
    model = hc.paper_model(k1=30e3, b=120.0, c=900.0, lf=1.1, lr=1.4, js=1200.0)
    mck = model.matrices()
    for inp, out in [("F_s", "zs"), ("zr_f", "body_acc"), ("M_s", "theta"), ("zr_r", "tire_f")]:
        ref = reference_peak(mck, inp, out, 0.0, 200.0)
        w = np.linspace(0.0, 200.0, 400001)
        H = mck.frf(w, inp, out)[:, 0, 0]
        k = int(np.argmax(np.abs(H)))
        brute = minimize_scalar(lambda x, i=inp, o=out: -abs(mck.frf([x], i, o)[0, 0, 0]),
                                bounds=(w[max(k - 1, 0)], w[min(k + 1, w.size - 1)]),
                                method="bounded", options={"xatol": 1e-12})
        assert ref.status == "finite"
        assert abs(ref.peak - max(-brute.fun, abs(H[k]))) <= 1e-10 * ref.peak


def test_reference_frf_equals_exact_rational_arithmetic():
    """The direct solves (with refinement) against exact rational arithmetic, including
    next to a lightly damped resonance and where the FRF is 1e-20 (cancellation)."""
    cases = [
        (hc.QuarterCar(hc.QuarterCarParams(ms=100.0, mu=1.0, kt=1e4),
                       hc.Spring(10.0) | ((hc.Spring(1e4) | hc.Damper(10.0)) + hc.Inerter(100.0))),
         "zr", "zs", [0.2235509168, 0.22355091686676581, 3.0]),
        (hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(22e3) | hc.Damper(1e9)), "F_s", "zs",
         [22.360679775507226, 22.3607, 1e-3]),
        (hc.QuarterCar(hc.QuarterCarParams(ct=300.0), ST_SINGULAR_M), "zr", "tire",
         [1e-4, 8.0, 1e7]),
        (hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(10.0) | hc.Damper(1.0)), "zr", "zs",
         [1e7, 1e8]),
    ]
    for car, inp, out, ws in cases:
        mck = car.matrices()
        h = ChannelFRF(mck, inp, out)
        for w in ws:
            exact = exact_frf(mck, inp, out, w)
            assert abs(h.mag([w])[0] - exact) <= 2e-9 * exact, (inp, out, w)


# ==================================================================== known reproducers ===
ST_SINGULAR_M = ((hc.Spring(22e3) | hc.Damper(1100))
                 | (hc.Inerter(100) + hc.Damper(800) + hc.Spring(1e4)))


def _ref(model, inp="F_s", out="zs", wmax=50.0, wmin=0.0):
    return reference_peak(model.matrices(), inp, out, wmin, wmax)


def _close(a, b, rtol=RTOL):
    return abs(a - b) <= rtol * abs(b)


def test_singular_mass_quarter_car_equals_system_and_reference():
    car = hc.QuarterCar(hc.QuarterCarParams(), ST_SINGULAR_M)
    ref = _ref(car)
    sys_peak, _ = hc.frf_peak(car.system())
    assert ref.status == "finite" and _close(sys_peak, ref.peak)
    peak, _ = hc.frf_peak(car)
    assert _close(peak, ref.peak) and _close(peak, sys_peak)


def test_singular_mass_half_car_equals_reference():
    car = hc.HalfCar(hc.HalfCarParams(), ST_SINGULAR_M, ST_SINGULAR_M)
    for inp, out in [("F_s", "zs"), ("zr_f", "body_acc"), ("M_s", "theta")]:
        ref = _ref(car, inp, out)
        peak, _ = hc.frf_peak(car, inp, out)
        assert _close(peak, ref.peak), (inp, out, peak, ref.peak)


def test_singular_mass_response_map_equals_reference():
    def build(k, c):
        return hc.QuarterCar(hc.QuarterCarParams(), (hc.Spring(k) | hc.Damper(1100))
                             | (hc.Inerter(100) + hc.Damper(c) + hc.Spring(1e4)))

    ks, cs = np.array([1.5e4, 22e3, 4e4]), np.array([300.0, 800.0, 2000.0])
    m = hc.response_map(build, x=("k", ks), y=("c", cs))
    for i, c in enumerate(cs):
        for j, k in enumerate(ks):
            ref = _ref(build(float(k), float(c)))
            assert _close(m.peak[i, j], ref.peak), (k, c, m.peak[i, j], ref.peak)


def test_paper_model_wide_interval_keeps_the_resonance():
    model = hc.paper_model()
    ref = _ref(model, wmax=1e10)
    assert abs(ref.peak - 1.0791e-4) <= 1e-3 * 1.0791e-4 and abs(ref.omega - 5.255) < 0.01
    peak, w = hc.frf_peak(model, omega_max=1e10)
    assert _close(peak, ref.peak) and abs(w - ref.omega) < 1e-3 * ref.omega


def test_paper_model_body_acc_up_to_1e12():
    model = hc.paper_model()
    ref = _ref(model, "zr_f", "body_acc", wmax=1e12)
    assert ref.status == "finite" and ref.peak > 100.0
    peak, _ = hc.frf_peak(model, "zr_f", "body_acc", omega_max=1e12)
    assert _close(peak, ref.peak), (peak, ref.peak)


def test_paper_response_map_omega_max_1e9_has_no_zero_points():
    k1 = np.linspace(20e3, 100e3, 21)
    b = np.linspace(20.0, 220.0, 21)
    m = hc.response_map(hc.paper_model, x=("k1", k1), y=("b", b), fixed={"c": 1100.0},
                        omega_max=1e9)
    assert np.count_nonzero(m.peak == 0.0) == 0
    bad = []
    for i in range(0, 21, 5):
        for j in range(0, 21, 5):
            ref = _ref(hc.paper_model(k1=k1[j], b=b[i], c=1100.0), wmax=1e9)
            if not _close(m.peak[i, j], ref.peak):
                bad.append((k1[j], b[i], m.peak[i, j], ref.peak))
    assert not bad, bad


def test_stiff_damper_is_a_lightly_damped_mode_not_inf():
    car = hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(22e3) | hc.Damper(1e9))
    ref = _ref(car)
    assert ref.status == "finite" and not ref.near_undamped
    assert 0.7 < ref.peak < 0.76 and abs(ref.omega - 22.36) < 0.01
    peak, w = hc.frf_peak(car)
    assert _close(peak, ref.peak), (peak, w, ref.peak, ref.omega)


def test_soft_spring_slow_real_pole_gives_the_static_value():
    car = hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(1e-5) | hc.Damper(1100))
    ref = _ref(car)
    assert ref.status == "finite" and ref.omega == 0.0
    assert _close(ref.peak, 1 / 1e-5 + 1 / 200e3, 1e-9)
    peak, w = hc.frf_peak(car)
    assert _close(peak, ref.peak), (peak, w)


def test_conventional_map_over_six_decades_matches_reference():
    """Every checked point judged like a single case (exact arithmetic adjudicates a
    disagreement). Issue 16: k = 1e8, c = 10 (a body mode of zeta 1.7e-9) gave 1465.8871
    against the reference's 1465.2287: exact rational arithmetic gives 1465.8871070 at
    the package's omega and 1465.2287074 at the reference's, whose refined solves had
    stalled (NaN or 7e-9 off) there; the reference now refines with exact residuals."""
    ks, cs = np.geomspace(1e2, 1e8, 25), np.geomspace(1e1, 1e7, 25)

    def build(k, c):
        return hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(k) | hc.Damper(c))

    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        m = hc.response_map(build, x=("k", ks), y=("c", cs))
    msgs = _messages(rec)
    # every point reported non-finite, and a stratified third of the others
    pts = {(i, j) for i in range(cs.size) for j in range(ks.size)
           if not np.isfinite(m.peak[i, j]) or (i + 2 * j) % 3 == 0}
    pts.add((0, 24))                                   # k = 1e8, c = 10
    bad, classes = [], {}
    for i, j in sorted(pts):
        ref = _ref(build(float(ks[j]), float(cs[i])))
        v = judge_values(ref, 0.0, 50.0, (float(m.peak[i, j]), float(m.omega_peak[i, j])),
                         None, msgs, grid=True)
        classes[v.cls] = classes.get(v.cls, 0) + 1
        if not v.ok:
            bad.append(f"k={ks[j]:g}, c={cs[i]:g}: [{v.cls}] {v.detail}")
    assert not bad, f"{len(bad)} of {len(pts)} points checked differ:\n" + "\n".join(bad[:4])
    assert classes.get("skip", 0) <= len(pts) // 20, classes
    # the issue's point: the reference itself now agrees with exact arithmetic
    ref = _ref(build(1e8, 10.0))
    e = exact_frf(build(1e8, 10.0).matrices(), "F_s", "zs", ref.omega)
    assert ref.status == "finite" and abs(ref.peak - e) <= 1e-9 * e
    assert abs(m.peak[0, 24] - 1465.8871070) <= 1e-6 * 1465.8871070


def test_exactly_decoupled_channel_of_a_symmetric_car_is_zero():
    """Class 1 (issue 7): with js = ms lf lr the half car is two independent quarter cars,
    so the front road is seen by nothing at the rear, exactly. Equal struts make every
    eigenvalue double; the residues of a pair are large and of opposite sign, and their
    rounding-level separation used to leave a spurious resonance (3.9e11 next to the
    undamped body mode). Repeated poles now carry the sum of their residues."""
    for strut, wmax in [(hc.Spring(10.0), 50.0), (hc.Spring(1000.0) | hc.Spring(316.2), 10.0),
                        (hc.Spring(22e3) | (hc.Inerter(220.0) + hc.Spring(1e4)), 100.0)]:
        car = hc.HalfCar(hc.HalfCarParams(), strut, strut)
        for inp, out in [("zr_f", "zu_r"), ("zr_r", "zu_f"), ("zr_f", "defl_r")]:
            ref = _ref(car, inp, out, wmax)
            with warnings.catch_warnings():
                warnings.simplefilter("error")        # no warning: nothing is infinite
                peak, _ = hc.frf_peak(car, inp, out, omega_max=wmax)
            assert ref.status == "finite"
            assert peak <= 1e-8 * ref.scale, (strut, inp, out, peak, ref.scale)
        # the coupled channels of the same car (repeated poles, visible residues) are
        # unchanged: the undamped modes are still reported
        with pytest.warns(RuntimeWarning, match="undamped mode at"):
            peak, _ = hc.frf_peak(car, "zr_f", "zu_f", omega_max=wmax)
        assert np.isinf(peak)
    # damped: the symmetric paper car's coupled channels equal the reference
    car = hc.paper_model()
    for inp, out in [("zr_f", "zs"), ("zr_r", "zu_r"), ("F_s", "zs")]:
        ref = _ref(car, inp, out, 100.0)
        assert _close(hc.frf_peak(car, inp, out, omega_max=100.0)[0], ref.peak)
    assert hc.frf_peak(car, "zr_f", "zu_r", omega_max=100.0)[0] <= 1e-8 * _ref(
        car, "zr_f", "zu_r", 100.0).scale


def test_state_space_path_of_stiff_series_inerters_is_exact():
    """Class 3 (issue 7): the block interconnection of stiff series inerters has state
    matrices with entries from 1e-4 to 3e10; rounding levels taken from the unbalanced
    norm made every pole look like noise (peak 1.0 at 0 rad/s instead of 1.5447 at
    1 rad/s). frf_peak(model.system()) now works on the exactly balanced matrices."""
    branch = hc.Spring(1e8) + hc.Inerter(1.0)
    cases = [(hc.QuarterCar(hc.QuarterCarParams(), branch | branch | hc.Spring(1e3)), "zr",
              "zs", 1.0),
             (hc.QuarterCar(hc.QuarterCarParams(), branch | branch | hc.Spring(1e3)), "zr",
              "zs", 1e3),
             (hc.QuarterCar(hc.QuarterCarParams(), (hc.Spring(1e8) + hc.Inerter(3.0))
                            | hc.Spring(2e4) | hc.Damper(1e3)), "F_s", "defl", 1e5)]
    for car, inp, out, wmax in cases:
        ref = _ref(car, inp, out, wmax)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sys_ = car.system()
        got, exc, msgs = call_frf_peak(sys_, inp, out, 0.0, wmax)
        v = judge_values(ref, 0.0, wmax, got, exc, msgs)
        assert v.ok, (inp, out, wmax, v)
    peak, w = hc.frf_peak(cases[0][0].system(), "zr", "zs", omega_max=1.0)
    assert _close(peak, _ref(*cases[0]).peak) and w == 1.0


def test_tire_damped_front_and_undamped_rear_at_one_frequency():
    """Class 4 (issue 7): js = ms lf lr splits the car into two quarter cars whose body
    modes are 3e-7 apart; the front one is damped by the front tire damper only
    (zeta ~ 2e-9), the rear one is undamped and exactly decoupled from the front road.
    The reference used to call the channel infinite (the computed rear eigenvector mixes
    in a rounding-level front-wheel part; see ``_undamped_visible``). The front quarter
    car alone proves the finite value: zs = (lr z_f + lf z_r)/(lf + lr) = z_f / 2."""
    params = dict(ms=158.5, mu_f=499.8, mu_r=74.76, kt_f=30000.0, lf=1.0, ct_f=1.0,
                  ct_r=0.0, kt_r=30000.0, lr=1.0, js=158.5)
    car = hc.HalfCar(hc.HalfCarParams(**params), hc.Spring(10.0), hc.Spring(10.0))
    front = hc.QuarterCar(hc.QuarterCarParams(ms=79.25, mu=499.8, kt=30000.0, ct=1.0),
                          hc.Spring(10.0))
    q = _ref(front, "zr", "zs", 1.0)
    assert q.status == "finite" and 1e8 < q.peak < 1e9
    ref = _ref(car, "zr_f", "zs", 1.0)
    assert ref.status == "finite" and _close(ref.peak, q.peak / 2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        peak, w = hc.frf_peak(car, "zr_f", "zs", omega_max=1.0)
    assert _close(peak, q.peak / 2) and abs(w - q.omega) <= 1e-9 * q.omega
    # the rear road and the body force excite the undamped rear mode: infinite, named
    for inp in ("zr_r", "F_s"):
        assert _ref(car, inp, "zs", 1.0).status == "inf"
        with pytest.warns(RuntimeWarning, match=r"undamped mode at 0\.355163 rad/s"):
            assert np.isinf(hc.frf_peak(car, inp, "zs", omega_max=1.0)[0])


def test_damped_wheel_hop_beside_a_hidden_undamped_one_at_one_frequency():
    """Both wheel hops at sqrt(kt/mu) = 282.17 rad/s (equal wheels and tires, no tire
    damping): the rear one undamped (a bare 10 N/m strut) and exactly unseen from the
    front road, the front one damped by a 3000 N s/m damper behind a 10 N/m spring
    (zeta ~ 1.5e-10, below its pole's rounding level). The exact undamped count near
    282.17 rad/s (one mode, unseen) made the front pole's verdict "hidden": 67.08 at
    0.447 rad/s without a warning, where exact arithmetic gives 4232.49 at 282.17 rad/s.
    Two computed poles there against one exact undamped eigenvalue: one is damped, and
    its resonance decides (with the "barely damped" warning)."""
    params = dict(ct_f=0.0, lr=1.0, lf=1.0, kt_r=398100.0, mu_r=5.0, ms=100.0,
                  kt_f=398100.0, ct_r=0.0, mu_f=5.0, js=100.0)
    car = hc.HalfCar(hc.HalfCarParams(**params), hc.Spring(10.0) + hc.Damper(3000.0),
                     hc.Spring(10.0))
    ref = _ref(car, "zr_f", "theta", 341.0)
    assert ref.status == "finite" and 4e3 < ref.peak < 5e3
    got, exc, msgs = call_frf_peak(car, "zr_f", "theta", 0.0, 341.0)
    v = judge_values(ref, 0.0, 341.0, got, exc, msgs)
    assert v.ok, v
    peak, w = got
    assert _close(peak, ref.peak) and abs(w - ref.omega) <= 1e-9 * ref.omega
    assert any("barely damped mode at 282.174 rad/s" in m for m in msgs)
    # the rear road sees the undamped rear hop: infinite, named
    with pytest.warns(RuntimeWarning, match=r"undamped mode at 282\.174 rad/s"):
        assert np.isinf(hc.frf_peak(car, "zr_r", "theta", omega_max=341.0)[0])


def test_state_space_path_warns_when_the_matrices_limit_the_accuracy():
    """Class 3 (issue 7), the rest: a barely damped body mode (zeta ~ 2.4e-7) of a layout
    whose system() matrices come from interconnect's finite differences (~1e-11), to
    which that peak is sensitive (relative 1.5e-3 per the warning). frf_peak(system)
    returns the given system's peak and warns, with a bound covering its distance from
    the M, C, K truth; frf_peak(model) is exact. (With the float-composed strut admittance
    that distance was 1.2e-5; since the admittance is exact and rounded once, issue 16,
    it is 2.9e-9 on one machine: the test no longer asserts that it exceeds 1e-6.)"""
    car = hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(10.0) | (
        (hc.Spring(10.0) | hc.Damper(1000.0)) + hc.Inerter(1.0)))
    ref = _ref(car, "zr", "zs", 1.0)
    sys_ = car.system()
    with pytest.warns(RuntimeWarning, match="sensitive to the accuracy of the state "
                                             "matrices") as rec:
        peak, _ = hc.frf_peak(sys_, "zr", "zs", omega_max=1.0)
    bound = float(re.search(r"relative ([\d.e+-]+);", str(rec[0].message)).group(1))
    assert abs(peak - ref.peak) <= bound * ref.peak
    assert _close(hc.frf_peak(car, "zr", "zs", omega_max=1.0)[0], ref.peak)
    # a well-damped peak through system() is exact and quiet
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        p2, _ = hc.frf_peak(hc.paper_model().system(), "F_s", "zs")
    assert _close(p2, _ref(hc.paper_model()).peak)


def test_response_map_with_an_open_branch_equals_single_points():
    """An open branch (Spring(0) + Spring(0)) leaves an empty coordinate in the map's
    models; the re-checks by direct solves of Z(w) left it in (Z singular, every value inf
    or garbage: 5e-7 instead of an undamped mode). Found by the harness."""
    def build(x, y):
        return hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(x) + (
            hc.Spring(y) | (hc.Spring(0.0) + hc.Spring(0.0))))

    xs, ys = np.array([1.0, 100.0]), np.array([3.0, 30.0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = hc.response_map(build, x=("x", xs), y=("y", ys), input="zr", output="zs",
                            omega_max=1.0)
        m2 = hc.response_map(lambda ms, k: hc.QuarterCar(hc.QuarterCarParams(ms=ms), (
            hc.Spring(2e4) + (hc.Spring(k) | (hc.Spring(0.0) + hc.Spring(0.0))))
            | hc.Damper(1e3)), x=("ms", np.array([300.0, 400.0])), y=("k", ys * 1e3))
    assert np.all(np.isinf(m.peak))             # body on a soft spring, no damper
    for a, y in enumerate(ys * 1e3):
        for b, x in enumerate([300.0, 400.0]):
            ref = _ref(hc.QuarterCar(hc.QuarterCarParams(ms=x), (hc.Spring(2e4) + hc.Spring(y))
                                     | hc.Damper(1e3)))
            assert _close(m2.peak[a, b], ref.peak), (x, y, m2.peak[a, b], ref.peak)


def test_response_map_with_a_floating_spring_equals_single_points():
    """Found by the 3000-case survey: zero inertances in series (``Inerter(0) + Spring(k) +
    Inerter(0)``) leave a spring between two strut nodes that float together (a
    direction with no mass, damping, stiffness or force, not a coordinate: the open
    branch above is the special case of a unit direction). The map's models keep those
    nodes (the scalar probe's ``simplify()`` prunes them); the direct solves of Z(w)
    were singular at every frequency, and the undamped verdict on the body mode at
    0.0926 rad/s, fed nothing but inf, kept the wheel-hop terms' 1.07e-6 at omega_max,
    silently, where the mode is undamped and seen (exact count). One coordinate per
    empty direction is now held at zero in those solves."""
    def build(k1, k3, c=0.0):
        strut = (hc.Inerter(0.0) + hc.Spring(k1) + hc.Inerter(0.0)) | hc.Spring(k3)
        strut = strut | hc.Damper(c) if c else strut
        return hc.HalfCar(hc.HalfCarParams(), strut, strut)

    k1s, k3s = np.array([1e3, 1e5]), np.array([3.0, 30.0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = hc.response_map(build, x=("k1", k1s), y=("k3", k3s), input="zr_f",
                            output="zs", omega_max=1.0)
        md = hc.response_map(build, x=("k1", k1s), y=("k3", k3s), fixed={"c": 40.0},
                             input="zr_f", output="zs", omega_max=1.0)
    assert np.all(np.isinf(m.peak))
    one = build(1e3, 3.0).matrices()
    assert exact_undamped_count(one, 0.09, 0.095) == 1
    assert exact_frf(one, "zr_f", "zs", 0.0925813) > 1e6          # seen: it grows there
    for a, k3 in enumerate(k3s):
        for b, k1 in enumerate(k1s):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                ref, _ = hc.frf_peak(build(k1, k3, 40.0), "zr_f", "zs", omega_max=1.0)
            assert abs(md.peak[a, b] - ref) <= 1e-9 * ref, (k1, k3, md.peak[a, b], ref)
            exact = exact_frf(build(k1, k3, 40.0).matrices(), "zr_f", "zs",
                              md.omega_peak[a, b])
            assert abs(exact - md.peak[a, b]) <= 1e-9 * ref


def test_zero_channels_of_symmetric_unsupported_cars():
    """Found by the harness once unsupported bodies ran in the suite: the body force seen
    in pitch of a symmetric car (exactly 0) next to hidden undamped poles (1.3e10 of
    noise), and a modal value at w = 0 that missed the exact static limit by 1.2e-6."""
    S, D = hc.Spring, hc.Damper
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sym = hc.HalfCar(hc.HalfCarParams(), hc.Inerter(100.0) + S(10.0),
                         hc.Inerter(100.0) + S(10.0))
        st_ = ((((S(10.0) + S(10.0)) | S(10.0)) + S(0.0)) | S(100000.0)) + D(1.0)
        creep = hc.HalfCar(hc.HalfCarParams(), st_, st_)
    for model, inp, out in [(sym, "F_s", "theta"), (creep, "zr_f", "zs")]:
        ref = _ref(model, inp, out, 1.0)
        got, exc, msgs = call_frf_peak(model, inp, out, 0.0, 1.0)
        v = judge_values(ref, 0.0, 1.0, got, exc, msgs)
        assert v.ok and v.cls != "skip", (inp, out, v)
    assert hc.frf_peak(sym, "F_s", "theta", omega_max=1.0)[0] <= 1e-10
    assert hc.frf_peak(creep, "zr_f", "zs", omega_max=1.0)[0] == pytest.approx(
        exact_frf(creep.matrices(), "zr_f", "zs", 1e-12), rel=1e-12)


def test_overdamped_body_peak_between_real_poles():
    """Real poles only (an overdamped body): the sampling took every real pole for a zero
    pole (|p| equals its half-width), so no decade below 1e-3 omega_max was sampled and
    the broad maximum at 0.064 rad/s was missed (1.0158 at 0.1 instead of 1.0172)."""
    car = hc.QuarterCar(hc.QuarterCarParams(ms=1000.0, mu=1.0, kt=1e4),
                        hc.Spring(10.0) | hc.Damper(1000.0) | hc.Spring(10.0))
    for wmax in (100.0, 1e4):
        ref = _ref(car, "zr", "zs", wmax)
        peak, w = hc.frf_peak(car, "zr", "zs", omega_max=wmax)
        assert _close(peak, ref.peak) and abs(w - ref.omega) <= 1e-6, (wmax, peak, w)


def test_omega_max_string_raises_type_error():
    with pytest.raises(TypeError, match="omega_max"):
        hc.frf_peak(hc.paper_model(), omega_max="50")


def test_admittance_at_huge_omega_is_not_nan():
    m = hc.paper_model()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            Zi = hc.admittance_matrix(m, [1e300])
    except (ValueError, OverflowError, FloatingPointError, RuntimeWarning) as err:
        assert re.search(r"omega|overflow|large", str(err), re.I), err
        return
    Zi = np.asarray(Zi)
    assert np.all(np.isfinite(Zi)), "admittance_matrix returned non-finite values"
    assert np.abs(Zi).max() <= 1e-290          # |Z^-1| ~ 1/(w^2 m) underflows to 0


def test_bool_grid_raises_type_error():
    with pytest.raises(TypeError):
        hc.response_map(hc.paper_model, x=("k1", [True, False]), y=("b", [100.0, 200.0]))


# ============================================================ hypothesis differential ===
#: The generated cases cover every domain by default (quarter and half cars, the paper's
#: js = ms lf lr car, bodies without static support, the state-space path); scale them
#: with HALFCAR_HARNESS_EXAMPLES (docs/robustness.rst), or run
#: benchmarks/harness_peaks.py for a survey with a failure table.


#: Reproducers of the former open failure class "omega -> 0 limits of unsupported bodies"
#: (found by the harness), with what the exact arithmetic of the float model says
_UNSUPPORTED = [
    # (model code, input, output, omega_max, why)
    ("hc.HalfCar(hc.HalfCarParams(), hc.Spring(10.0) + hc.Inerter(1.0), "
     "hc.Spring(10.0) + hc.Inerter(1.0))", "zr_f", "defl_f", 1.0, "finite static limit"),
    # the reference's old 0.5000070 at 1.9e-12 rad/s was a plain-solve value (see
    # reference_peak); exact rational arithmetic gives 0.5 there
    ("hc.HalfCar(hc.HalfCarParams(), hc.Spring(10.0) + hc.Damper(1.0), "
     "hc.Spring(10.0) + hc.Damper(1.0))", "zr_f", "zs", 1.0, "limit 0.5 approached from below"),
    # decoupled to the rounding of its terms (|H|/(|row||x|) ~ 5e-18 down to 1e-12 rad/s):
    # not a divergence (the reference's old verdict), a zero channel
    ("hc.HalfCar(hc.HalfCarParams(), hc.Inerter(31.62) + hc.Spring(10000.0), "
     "hc.Inerter(31.62) + hc.Spring(10000.0))", "Fa_f", "defl_r", 1.0, "zero channel"),
    ("(lambda front: hc.HalfCar(hc.HalfCarParams(), front, front))(hc.Spring(10000.0) "
     "+ hc.Spring(10000.0) + hc.Inerter(300.0))", "F_s", "zs", 1.0, "free drift: inf"),
    ("hc.QuarterCar(hc.QuarterCarParams(), hc.Damper(1.0) + hc.Inerter(10.0) + "
     "hc.Damper(3000.0) + hc.Spring(10000.0) + (hc.Damper(3000.0) | hc.Spring(10.0)))",
     "zr", "zs", 908.0, "inerter-carried body: finite"),
    ("hc.QuarterCar(hc.QuarterCarParams(), hc.Damper(500.0) + hc.Spring(10.0) + "
     "hc.Spring(10.0) + hc.Damper(3000.0) + hc.Inerter(1.0) + hc.Spring(10000.0))",
     "zr", "zs", 1.0, "finite"),
    ("hc.QuarterCar(hc.QuarterCarParams(), hc.Inerter(50.0) | (hc.Inerter(220.0) + "
     "hc.Damper(1.0)))", "zr", "zs", 1.0, "static limit b/(ms + b)"),
    ("hc.QuarterCar(hc.QuarterCarParams(), hc.Damper(1.0) + hc.Inerter(200.0) + "
     "hc.Damper(3000.0) + hc.Spring(10000.0) + (hc.Spring(10000.0) | hc.Spring(10.0)))",
     "zr", "zs", 908.0, "static limit b/(ms + mu + b)"),
    ("(lambda front: hc.HalfCar(hc.HalfCarParams(lr=1.0, lf=1.0, ms=1603.0, js=1603.0), "
     "front, front))(hc.Spring(39640.0) + hc.Inerter(181.3))", "Fa_f", "defl_r", 2.35e7,
     "exactly zero"),
]


@pytest.mark.parametrize("code, inp, out, wmax, why", _UNSUPPORTED)
def test_unsupported_body_limits(code, inp, out, wmax, why):
    """Class 2 (issue 7): omega -> 0 of bodies without static support. frf_peak takes
    the limit of the exact (deflated) structure (``halfcar_isd.analysis.lowfreq``) instead of
    solves at representable small frequencies, where K's rounding acts as a spring."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = eval(code, {"hc": hc})
    ref = _ref(model, inp, out, wmax)
    got, exc, msgs = call_frf_peak(model, inp, out, 0.0, wmax)
    v = judge_values(ref, 0.0, wmax, got, exc, msgs)
    # (a zero channel may report the omega of an undamped pole, where the reference does
    # not converge; its value is checked in exact arithmetic below)
    assert v.ok and (v.cls != "skip" or why == "exactly zero"), (why, v)


def test_unsupported_body_limits_in_exact_arithmetic():
    """The limits above against exact rational arithmetic of the float model (fractions)
    at small frequencies, independent of both the package and the reference."""
    S, D, In = hc.Spring, hc.Damper, hc.Inerter
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        qc = hc.QuarterCar(hc.QuarterCarParams(), In(50.0) | (In(220.0) + D(1.0)))
        hcar = hc.HalfCar(hc.HalfCarParams(), S(10.0) + In(1.0), S(10.0) + In(1.0))
        zero = hc.HalfCar(hc.HalfCarParams(lr=1.0, lf=1.0, ms=1603.0, js=1603.0),
                          S(39640.0) + In(181.3), S(39640.0) + In(181.3))
        free = hc.HalfCar(hc.HalfCarParams(), S(1e4) + S(1e4) + In(300.0),
                          S(1e4) + S(1e4) + In(300.0))
    assert hc.frf_peak(qc, "zr", "zs", omega_max=1.0)[0] == pytest.approx(
        exact_frf(qc.matrices(), "zr", "zs", 1e-9), rel=1e-9)
    assert hc.frf_peak(hcar, "zr_f", "defl_f", omega_max=1.0)[0] == pytest.approx(
        exact_frf(hcar.matrices(), "zr_f", "defl_f", 1e-9), rel=1e-9)
    assert exact_frf(zero.matrices(), "Fa_f", "defl_r", 1e-12) == 0.0
    assert hc.frf_peak(zero, "Fa_f", "defl_r", omega_max=10.0)[0] <= 1e-12
    g = [exact_frf(free.matrices(), "F_s", "zs", w) for w in (1e-3, 1e-4)]
    assert g[1] >= 90 * g[0]                          # grows like 1/w^2: a free drift
    with pytest.warns(RuntimeWarning, match="static response .* infinite"):
        assert np.isinf(hc.frf_peak(free, "F_s", "zs", omega_max=1.0)[0])


def _lf_equals_lr_drifting_car(k=1000.0, c=54.04):
    """The harness's counterexample: a half car with ``lf == lr`` on struts
    ``Spring(k) + (Damper(c) | (Inerter + Damper))`` (no static force: heave and pitch
    drift), unequal wheels."""
    strut = hc.Spring(k) + (hc.Damper(c) | (hc.Inerter(0.5786) + hc.Damper(32070.0)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")               # "not statically supported"
        return hc.HalfCar(hc.HalfCarParams(
            ms=887.3, ct_r=1.319, kt_r=73150.0, lf=0.5012, kt_f=73150.0, lr=0.5012,
            mu_f=18.27, ct_f=1.319, mu_r=500.0, js=222.89103771199996), strut, strut)


def test_channel_blind_to_a_drift_is_not_refused():
    """A pitch moment seen in heave of an unsupported body with ``lf == lr`` (found by
    the harness; the verdict flipped with the BLAS kernel). The moment makes the pitch
    drift (``1/s``), but with ``lf == lr`` the struts' damper forces do not couple it to
    heave: in exact rational arithmetic of the float model ``|zs/M_s|`` is 0 at
    ``w = 0`` and grows monotonically to 6.6715e-10 at 1 rad/s. The deflated static
    limit's ``1/s`` coefficient is an exact zero computed as one rounded term of ~1e-18;
    taken for a divergence, it made the peak ``inf`` ("undamped mode at 0 rad/s"). An
    infinite limit is now claimed only above the bound of the coefficient's error, and
    the peak is the exact one at ``omega_max``."""
    from halfcar_isd.analysis.lowfreq import static_limit

    model = _lf_equals_lr_drifting_car()
    mck = model.matrices()
    ii, th, zs = mck.inputs.index("M_s"), mck.outputs.index("theta"), mck.outputs.index("zs")

    def limit(o):
        return static_limit(mck.M, mck.C, mck.K, mck.Bk[:, ii], mck.Bc[:, ii], mck.Cd[o],
                            mck.Cv[o], mck.Ca[o], mck.Dd[o, ii])

    # not vacuous: K is singular, the moment does excite a drift, and the limit that
    # sees it is still refused (exact arithmetic: |theta/M_s| grows like 1/w)
    assert not _k_regular(mck)
    g = [exact_frf(mck, "M_s", "theta", w) for w in (1e-3, 1e-4)]
    assert g[1] >= 9 * g[0]
    assert np.isinf(limit(th))
    # heave does not see it: exact values increase from ~0 to the sup at omega_max
    ws = (1e-6, 1e-3, 0.1, 0.5, 0.9, 0.99, 1.0)
    ex = [exact_frf(mck, "M_s", "zs", w) for w in ws]
    assert ex[0] <= 1e-18 and all(a < b for a, b in itertools.pairwise(ex))
    # its static limit is finite: 0 up to the rounding of its terms (far below the sup)
    v = limit(zs)
    assert np.isfinite(v) and abs(v) <= 1e-3 * ex[-1]
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        peak, omega = hc.frf_peak(model, "M_s", "zs", omega_max=1.0)
    assert not any("infinite" in m or "undamped" in m for m in _messages(rec))
    assert 0.0 <= omega <= 1.0 and math.isfinite(peak)
    assert abs(peak - ex[-1]) <= RTOL * ex[-1]                  # the exact sup
    assert abs(peak - exact_frf(mck, "M_s", "zs", omega)) <= RTOL * ex[-1]   # attained
    # ... and as a point of the harness's map (the batched path), against the reference
    xs, ys = np.array([1e3, 1e4, 1e5]), np.array([54.04, 5404.0])
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        m = hc.response_map(_lf_equals_lr_drifting_car, x=("k", xs),
                            y=("c", ys), input="M_s", output="zs", omega_max=1.0)
    assert np.all(np.isfinite(m.peak))
    assert abs(m.peak[0, 0] - ex[-1]) <= RTOL * ex[-1]
    msgs = _messages(rec)
    for a, yv in enumerate(ys):
        for b, xv in enumerate(xs):
            ref = reference_peak(_lf_equals_lr_drifting_car(xv, yv).matrices(), "M_s", "zs",
                                 0.0, 1.0)
            verdict = judge_values(ref, 0.0, 1.0, (float(m.peak[a, b]),
                                                   float(m.omega_peak[a, b])), None, msgs,
                                   grid=True)
            assert verdict.ok and verdict.cls != "skip", (xv, yv, verdict)


def test_close_creep_poles_are_not_taken_for_one_repeated_pole():
    """The car above on intervals that do not start at 0. Its equal struts on unequal
    wheels have two internal creep poles at -0.1225 rad/s, 1.1e-9 apart: closer than
    their rounding levels (9.7e-10 each), so the modal form took them for one repeated
    pole and summed their residues (+-9.2e-3, cancelling to -1.7e-10). The term that
    sum drops, :math:`r\\,(p_1 - p_2)/((i\\omega - p_1)(i\\omega - p_2))`, is 6.8e-10 near
    ``w = 0``, the whole value of the channel: the merged modal curve fell from 6.81e-10
    at 0 rad/s instead of rising from 0 to 6.67e-10 at 1 rad/s, and every interval got
    the modal value at its lower end (6.81e-10 at 1e-3 rad/s, where the FRF is 4.5e-14,
    on every BLAS kernel; on [0, 1] the modal maximum fell at ``w = 0``, where the
    static re-check caught it, or with one kernel at 6e-10 rad/s, where nothing did).
    A merge whose split can move the curve beyond the tolerance now sends the point to
    the direct search."""
    model = _lf_equals_lr_drifting_car()
    mck = model.matrices()
    for lo, hi in ((0.0, 1.0), (0.5, 1.0), (0.1, 0.5), (1e-3, 0.2)):
        ex = exact_frf(mck, "M_s", "zs", hi)       # |zs/M_s| increases on [0, 1] (above)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")           # "sensitive to the state matrices"
            peak, omega = hc.frf_peak(model, "M_s", "zs", omega_min=lo, omega_max=hi)
        assert lo <= omega <= hi and math.isfinite(peak)
        assert abs(peak - ex) <= RTOL * ex, (lo, hi, peak, omega)         # the exact sup
        assert abs(peak - exact_frf(mck, "M_s", "zs", omega)) <= RTOL * ex  # attained
    # the batched path of a map, on an interval above 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        m = hc.response_map(_lf_equals_lr_drifting_car, x=("k", np.array([1e3, 2e3])),
                            y=("c", np.array([54.04])), input="M_s", output="zs",
                            omega_min=1e-3, omega_max=0.2)
    assert abs(m.peak[0, 0] - exact_frf(mck, "M_s", "zs", 0.2)) <= RTOL * m.peak[0, 0]
    for b, k in enumerate((1e3, 2e3)):
        w = float(m.omega_peak[0, b])
        assert 1e-3 <= w <= 0.2
        other = _lf_equals_lr_drifting_car(k).matrices()
        assert abs(m.peak[0, b] - exact_frf(other, "M_s", "zs", w)) <= RTOL * m.peak[0, b]


@harness_settings(120)
@given(spec=quarter_car_specs(), data=st.data())
def test_frf_peak_quarter_cars(spec, data):
    model = spec.build()
    inp, out = data.draw(channels(model), label="channel")
    wmin, wmax = data.draw(omega_ranges(), label="omega")
    assert_case(spec, inp, out, wmin, wmax)


@harness_settings(80)
@given(spec=half_car_specs(), data=st.data())
def test_frf_peak_half_cars(spec, data):
    model = spec.build()
    inp, out = data.draw(channels(model), label="channel")
    wmin, wmax = data.draw(omega_ranges(), label="omega")
    assert_case(spec, inp, out, wmin, wmax)


@harness_settings(40)
@given(spec=half_car_specs(params=st.just({})), data=st.data())
def test_frf_peak_paper_half_car_random_struts(spec, data):
    """The paper's js = ms lf lr car (repeated eigenvalues when both struts are equal)."""
    model = spec.build()
    inp, out = data.draw(channels(model), label="channel")
    wmin, wmax = data.draw(omega_ranges(), label="omega")
    assert_case(spec, inp, out, wmin, wmax)


@harness_settings(25)
@given(spec=vehicle_specs(max_leaves=12), data=st.data())
def test_frf_peak_state_space_path(spec, data):
    """``frf_peak(model.system())`` (block interconnection) against the same reference."""
    model = spec.build()
    inp, out = data.draw(channels(model), label="channel")
    E = model.rate_feedthrough()
    assume(E[model.outputs.index(out), model.inputs.index(inp)] == 0)
    wmin, wmax = data.draw(omega_ranges(hi=1e5), label="omega")
    assert_case(spec, inp, out, wmin, wmax, system=True)


def _map_case(spec, i, j, fx, fy):
    """Builder sweeping leaves i and j of the (first) strut, and the scalar models."""
    strut = spec.struts[0]
    vals = [leaf.value for leaf in strut.leaves()]

    def build(x, y):
        v = list(vals)
        v[i], v[j] = x, y
        s = rebuild(strut, v)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if spec.kind == "quarter":
                return hc.QuarterCar(hc.QuarterCarParams(**spec.params), s)
            return hc.HalfCar(hc.HalfCarParams(**spec.params), s, s)

    return build, vals[i] * np.asarray(fx), vals[j] * np.asarray(fy)


@harness_settings(20)
@given(spec=st.one_of(quarter_car_specs(struts(12)),
                      half_car_specs(struts(8), max_leaves=8).map(
                          lambda s: VehicleSpec("half", s.params, (s.struts[0],) * 2))),
       data=st.data())
def test_response_map_points_equal_reference(spec, data):
    strut = spec.struts[0]
    vals = [leaf.value for leaf in strut.leaves()]
    nz = [k for k, v in enumerate(vals) if v > 0]
    assume(len(nz) >= 2)
    i, j = data.draw(st.permutations(nz), label="swept leaves")[:2]
    fx = data.draw(st.sampled_from([(0.1, 1.0, 10.0), (0.5, 1.0), (1e-3, 1.0, 1e3)]))
    fy = data.draw(st.sampled_from([(0.3, 1.0, 3.0), (1.0, 100.0)]))
    model = spec.build()
    inp, out = data.draw(channels(model), label="channel")
    wmin, wmax = data.draw(omega_ranges(), label="omega")
    build, xs, ys = _map_case(spec, i, j, fx, fy)
    note(f"spec={spec!r}\nswept leaves {i}, {j}: x={xs.tolist()}, y={ys.tolist()}")
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        try:
            m = hc.response_map(build, x=("x", xs), y=("y", ys), input=inp, output=out,
                                omega_max=wmax, omega_min=wmin)
            exc = None
        except Exception as e:
            exc = e
    msgs = _messages(rec)
    fails, skipped = [], 0
    for a, yv in enumerate(ys):
        for b, xv in enumerate(xs):
            ref = reference_peak(build(float(xv), float(yv)).matrices(), inp, out, wmin, wmax)
            got = None if exc else (float(m.peak[a, b]), float(m.omega_peak[a, b]))
            v = judge_values(ref, wmin, wmax, got, exc, msgs, grid=True)
            if v.cls == "skip":
                skipped += 1
            elif not v.ok:
                fails.append(f"x={xv!r}, y={yv!r}: [{v.cls}] {v.detail}")
    assume(skipped < xs.size * ys.size)
    assert not fails, "\n".join(fails[:4])


@harness_settings(60)
@given(k=element_value("k", zero=False), c=element_value("c", zero=False),
       params=st.one_of(st.just({}), quarter_car_params()), data=st.data())
def test_frf_peak_conventional_strut_all_channels(k, c, params, data):
    """Two-element struts ``k | c`` over the full value ranges: slow real poles, stiff
    dampers (lightly damped locked modes), soft springs."""
    spec = VehicleSpec("quarter", params, (hc.Spring(k) | hc.Damper(c),))
    model = spec.build()
    inp, out = data.draw(channels(model), label="channel")
    wmin, wmax = data.draw(omega_ranges(), label="omega")
    assert_case(spec, inp, out, wmin, wmax)


def test_overdamped_body_overshoot_behind_a_near_rigid_tire():
    """Found by the suite: the slow pole's residue (2e-7) is below its rounding level and
    is dropped, so the modal curve peaks at w = 0 (1.0000316); the refined value there
    (1.0) was within 1e-3 of it and the modal location was kept, missing the true
    overshoot 1.0000314 at 0.0906 rad/s. A refined value off the modal one by more than
    1e-8 now sends the point to the direct search."""
    model = hc.QuarterCar(hc.QuarterCarParams(ms=10.0, mu=1.0, kt=1e7, ct=0.0),
                          hc.Spring(10.0) | hc.Damper(1778.0))
    v, _, got = judge_case(model, "zr", "zs", 0.0, 1.0)
    assert v.ok, v.detail
    assert got[1] == pytest.approx(0.0906, rel=1e-2)       # (peak, omega)


def test_slow_pole_with_a_dropped_residue_goes_to_the_direct_search():
    """Like the overshoot case above but found at the modal stage: the dropped residue's
    effect |r|/|Re p| (3e-5 of the value) puts the modal maximum at w = 0 with 1.0000340
    where |H(0)| = 1; the true peak is 1.0000337 at 0.052 rad/s."""
    model = hc.QuarterCar(hc.QuarterCarParams(ms=31.62, mu=10.0, kt=1e7, ct=0.0),
                          hc.Spring(10.0) | hc.Damper(3051.0))
    v, _, got = judge_case(model, "zr", "zs", 0.0, 1.0)
    assert v.ok, v.detail
    assert got[1] == pytest.approx(0.052, rel=1e-2)


@pytest.mark.filterwarnings("ignore:the body is not statically supported")
def test_floating_body_creep_terms_below_rounding_reach_the_static_limit():
    """Found by the 3000-case survey (``benchmarks/harness_peaks.py``): a body held only by
    an inerter and a Maxwell element (``Inerter(1e5) | (Spring(4e7) + Damper(1))``) creeps
    on two real poles of ~4e-5 rad/s whose rounding level is 1e-2 (zero poles), with
    residues below their rounding level. Their terms lift the transmissibility from
    0.99651 to its static limit 1 as w -> 0, but zero poles were left out of the bound
    of dropped residues, so the modal curve peaked at omega_max: 0.99850 at 1 rad/s, 1.5e-3
    low and silent. A zero pole's dropped term now counts with its distance from the
    interval less its rounding level (unbounded from w = 0: the direct search decides).
    Exact rational arithmetic of the float model is the independent side."""
    model = hc.QuarterCar(hc.QuarterCarParams(),
                          hc.Inerter(1e5) | (hc.Spring(4e7) + hc.Damper(1.0)))
    mck = model.matrices()
    peak, w = hc.frf_peak(model, "zr", "zs", omega_max=1.0)
    assert w == 0.0 and abs(peak - 1.0) <= 1e-12
    # exact values: 1 at w -> 0 falling to 0.99651 near 1e-2 rad/s, 0.99850 at 1 rad/s
    ws = [1e-9, 1e-6, 1e-4, 1e-2, 0.5, 1.0]
    vals = [exact_frf(mck, "zr", "zs", x) for x in ws]
    assert abs(vals[0] - 1.0) <= 1e-10 and max(vals) <= peak * (1 + 1e-12)
    assert vals[3] == pytest.approx(0.9965124, rel=1e-6)
    # from omega_min = 0.01 the peak is the value at omega_max, exact too
    peak, w = hc.frf_peak(model, "zr", "zs", omega_min=0.01, omega_max=1.0)
    assert w == 1.0 and abs(peak - vals[-1]) <= 1e-12 * peak


@pytest.mark.filterwarnings("ignore:the body is not statically supported")
def test_state_space_zero_pole_below_rounding_stays_noise():
    """The counterpart of the test above on ``model.system()``: the block
    interconnection of a car with a bare ``Damper(1)`` rear strut has a rounding-level
    eigenvalue (3.9e-14) that the channel sees with a residue of 3.8e-15, far below its
    rounding level. Counted as a dropped term it sent the point to the direct search,
    whose static value of the given matrices made the peak inf; without a second-order
    model to decide its effect exactly, such a zero pole is noise, and the peak is the
    model's (found by the survey with seed 7; exact rational values of the model)."""
    car = hc.HalfCar(hc.HalfCarParams(lr=0.8343, ms=100.0, lf=0.8343, js=69.61),
                     hc.Spring(200.0), hc.Damper(1.0))
    peak, w = hc.frf_peak(car.system(), "zr_f", "defl_r", omega_max=1.0)
    ref, w_ref = hc.frf_peak(car, "zr_f", "defl_r", omega_max=1.0)
    exact = exact_frf(car.matrices(), "zr_f", "defl_r", 1.0)
    assert w == pytest.approx(1.0, rel=1e-12) and w_ref == pytest.approx(1.0, rel=1e-12)
    assert abs(peak - exact) <= 1e-9 * exact and abs(ref - exact) <= 1e-9 * exact


@pytest.mark.filterwarnings("ignore:the body is not statically supported")
@pytest.mark.parametrize("c", [7e6, 7.467e6])
def test_drift_below_the_static_bound_is_decided_exactly(c):
    """Found by the 3000-case survey, unconfirmed until the exact static limit of the
    test side (``exact_static_limit``): struts of ``Damper(7e6) + Inerter(200) +
    (Damper(3000) | (Inerter(50) + Spring(10)))`` leave the body floating, and the pitch
    rate under a constant body force grows like 1.04e-4/omega. The package's bound of
    that 1/s coefficient (1.35e-4: a 10 N/m spring beside a 7e6 N s/m damper leaves the
    null space of K known to 3e-5 only) could not prove it non-zero, and the channel was
    taken as finite: 2.3236 at 4.47e-5 rad/s, silently. Such an undetermined coefficient
    is now decided in rational arithmetic (``lowfreq._exact_divergence``) where the
    float stiffness is exactly singular (7e6); with 7.467e6 it is singular to rounding
    only (its exact limit is a finite 3.3e9, from that rounding), and the direct search
    finds the divergence of the deflated structure instead: |h| grows tenfold per decade
    down to its floor, where no pole but the zero ones is left. The test side checks the
    divergence by exact values over four decades."""
    strut = (hc.Damper(c) + hc.Inerter(200.0)
             + (hc.Damper(3000.0) | (hc.Inerter(50.0) + hc.Spring(10.0))))
    car = hc.HalfCar(hc.HalfCarParams(lr=0.438, kt_r=746700.0), strut, strut)
    mck = car.matrices()
    with pytest.warns(RuntimeWarning, match="static response .* is infinite"):
        peak, w = hc.frf_peak(car, "F_s", "pitch_vel", omega_max=8.39e7)
    assert peak == math.inf and w == 0.0
    lim = exact_static_limit(mck.select("F_s", "pitch_vel"))
    assert lim == math.inf if c == 7e6 else lim > 1e9
    vals = [exact_frf(mck, "F_s", "pitch_vel", x) for x in (1e-9, 1e-7, 1e-5)]
    assert vals[0] == pytest.approx(100 * vals[1], rel=1e-6)        # ~ 1/omega
    assert vals[1] == pytest.approx(100 * vals[2], rel=1e-6)
    assert vals[2] > 10.0
    # a channel that the same drift leaves finite stays finite (with K exactly singular
    # the exact limit is the deflated one; with 7.467e6 the float model's own limit is
    # that of its rounding-level stiffness, reached only below ~1e-13 rad/s)
    peak0 = hc.frf_peak(car, "zr_f", "zs", omega_max=1e-6)[0]
    assert np.isfinite(peak0)
    if c == 7e6:
        assert peak0 >= exact_static_limit(mck.select("zr_f", "zs")) * (1 - 1e-9)


@pytest.mark.filterwarnings("ignore:the body is not statically supported")
def test_direct_search_values_its_candidates_where_solves_amplify_rounding():
    """Found by a survey with another seed (``harness_peaks.py --seed 7``): the rear strut
    is a bare ``Inerter(20)``, so the body drifts freely at the rear; solves of Z(w) near
    1e-8 rad/s amplify rounding along that drift (1e65 where the FRF is 0.5). The direct
    search's best candidate was such a value; its exact-residual re-solve gave 0.5 at
    8.9e-9 rad/s, which was returned, while the FRF rises to 0.50100 at omega_max
    (exact rational values). A candidate whose value is not attained at all now sends
    every candidate to the exact-residual solves, and the largest is the peak."""
    model = hc.HalfCar(hc.HalfCarParams(),
                       hc.Damper(3e5) | hc.Spring(0.0) | hc.Damper(0.0)
                       | ((hc.Inerter(1.0) | hc.Spring(1e4) | hc.Spring(1e4)) + hc.Spring(10.0)
                          + hc.Spring(1e4) + hc.Spring(10.0)),
                       hc.Inerter(20.0))
    mck = model.matrices()
    peak, w = hc.frf_peak(model, "zr_f", "zs", omega_max=1.0)
    ex = [exact_frf(mck, "zr_f", "zs", x) for x in (1e-8, 1e-4, 0.5, 1.0)]
    assert all(a < b for a, b in itertools.pairwise(ex))        # rising to omega_max
    assert w == 1.0 and abs(peak - ex[-1]) <= 1e-12 * peak


def test_slow_well_conditioned_pole_is_not_a_free_drift():
    """Issue 16 (found by the harness under OPENBLAS_CORETYPE=Prescott and Sandybridge,
    fails on every kernel): a symmetric half car whose Maxwell strut nodes creep at
    1e-4 rad/s. The point went to the direct search, which took the (well-conditioned)
    slow pole for a zero pole by a sqrt(eps) ||A|| level and replaced the FRF below
    1e-4 of the next pole by its static value: 0.050005 at omega_min = 1e-3 instead of
    |H(1e-3)| = 0.0049711. Exact rational arithmetic decides."""
    strut = (hc.Spring(10000.0) + hc.Damper(100000.0)) | hc.Spring(10.0)
    car = hc.HalfCar(hc.HalfCarParams(ms=100.0, mu_f=10.0, mu_r=10.0, kt_f=1e5, kt_r=1e5,
                                      lf=1.0, lr=1.0, js=100.0), strut, strut)
    v, _, got = judge_case(car, "F_s", "zs", 1e-3, 1.0)
    assert v.ok and v.cls == "", v.detail
    exact = exact_frf(car.matrices(), "F_s", "zs", 1e-3)
    assert got[1] == 1e-3 and abs(got[0] - exact) <= 1e-12 * exact
    # from w = 0 the static value is the peak, and it is exact too
    peak, w = hc.frf_peak(car, "F_s", "zs", omega_max=1.0)
    assert w == 0.0 and abs(peak - exact_frf(car.matrices(), "F_s", "zs", 0.0)) <= 1e-12 * peak


def test_judge_accepts_inf_naming_another_exactly_undamped_mode():
    """Found by the survey with seed 7: a car on bare ``Spring(10)`` struts has two
    undamped body modes in [0, 1] rad/s; both sides say inf, the package's warning names
    the one at 0.410 rad/s, the reference lists only 0.497. The judge accepts a named
    mode that exact arithmetic confirms undamped, and no other."""
    car = hc.HalfCar(hc.HalfCarParams(lr=0.3173, lf=0.4652, ms=100.0, js=14.76),
                     hc.Spring(10.0), hc.Spring(10.0))
    ref = reference_peak(car.matrices(), "zr_f", "zu_f", 0.0, 1.0)
    got, exc, msgs = call_frf_peak(car, "zr_f", "zu_f", 0.0, 1.0)
    assert ref.status == "inf" and got[0] == math.inf
    v = judge_values(ref, 0.0, 1.0, got, exc, msgs)
    assert v.ok and v.cls == "inf naming another undamped mode (exact arithmetic)", v
    wrong = [m.replace("at 0.410125 rad/s", "at 0.3 rad/s") for m in msgs]
    assert not judge_values(ref, 0.0, 1.0, got, exc, wrong).ok


def test_disagreements_are_adjudicated_by_exact_arithmetic():
    """Issue 16: a symmetric half car (js = ms lf lr exactly in floats), Spring(10) struts,
    ct_f = 1, zr_f -> zu_r: on another machine the reference claimed 1758 at 0.447 rad/s
    where the package gives ~1e-21. The judge evaluates both sides' claims exactly: a
    value not attained at its own omega is that side's error, and the larger exact value
    must be the package's (to the tolerance)."""
    from dataclasses import replace

    car = hc.HalfCar(hc.HalfCarParams(ms=100.0, js=100.0, lf=1.0, lr=1.0, mu_f=5.0,
                                      mu_r=5.0, kt_f=3e4, kt_r=3e4, ct_f=1.0),
                     hc.Spring(10.0), hc.Spring(10.0))
    ref = _ref(car, "zr_f", "zu_r", 1.0)
    got, exc, msgs = call_frf_peak(car, "zr_f", "zu_r", 0.0, 1.0)
    assert judge_values(ref, 0.0, 1.0, got, exc, msgs).ok
    w_body = 0.4471                                  # next to the undamped body modes
    assert exact_frf(car.matrices(), "zr_f", "zu_r", w_body) == 0.0   # exactly decoupled
    # a wrong reference (the issue's claim) is found out by exact arithmetic
    wrong = replace(ref, peak=1758.0, omega=w_body, scale=1.0)
    v = judge_values(wrong, 0.0, 1.0, got, exc, msgs)
    assert v.ok and v.cls == "reference value not attained (exact arithmetic)", v
    # ... and a package claim that exact arithmetic does not attain fails
    v = judge_values(replace(ref, scale=1.0), 0.0, 1.0, (1758.0, w_body), None, [])
    assert not v.ok and v.cls == "value not attained at its omega (exact arithmetic)", v
    # a package value below what exact arithmetic attains at the reference's omega fails
    q = hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(1e8) | hc.Damper(10.0))
    ref = _ref(q)
    w_low = ref.omega * (1 + 3e-9)                   # 1.5 half-widths off the peak
    low = exact_frf(q.matrices(), "F_s", "zs", w_low)
    assert low < 0.9 * ref.peak
    v = judge_values(ref, 0.0, 50.0, (low, w_low), None, [])
    assert not v.ok and v.cls == "peak too small (exact arithmetic at both frequencies)", v
    # and a reference that missed the maximum is found out the same way
    got, exc, msgs = call_frf_peak(q, "F_s", "zs", 0.0, 50.0)
    v = judge_values(replace(ref, peak=low, omega=w_low), 0.0, 50.0, got, exc, msgs)
    assert v.ok and v.cls == "reference search missed the maximum (exact arithmetic)", v


def test_barely_damped_map_points_are_finite_or_refused_not_infinite():
    """Issue 16: 18 of the 625 points of response_map(paper_model, k1 = geomspace(1e2,
    1e8, 25), b = geomspace(1e-2, 1e4, 25)), F_s -> zs, were reported infinite ("undamped
    mode") where the mode is damped in exact arithmetic (damping ratio ~7e-13 at k1 = 1e8,
    b = 0.1). Now: the finite peak where doubles resolve it (a half-power half-width of at
    least 512 spacings), equal to exact rational arithmetic at the reported frequency and
    a local maximum there; otherwise NaN with the "not resolvable" warning, confirmed by
    exact arithmetic (no exactly undamped mode; the resonance is narrower)."""
    k1, b = np.array([100.0, 1e8]), np.array([0.01, 0.1])
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        m = hc.response_map(hc.paper_model, x=("k1", k1), y=("b", b))
    msgs = _messages(rec)
    assert not np.any(np.isinf(m.peak))
    assert any("not resolvable" in x for x in msgs)
    for i, bv in enumerate(b):
        for j, kv in enumerate(k1):
            model = hc.paper_model(k1=float(kv), b=float(bv))
            mck, peak, w = model.matrices(), float(m.peak[i, j]), float(m.omega_peak[i, j])
            assert exact_undamped_count(mck, 0.0, 50.0) == 0       # no undamped mode at all
            if np.isnan(peak):
                assert (kv, bv) == (1e8, 0.01) and np.isnan(w)    # no peak, no frequency
                v = judge_unresolved(_ref(model), 0.0, 50.0, w, msgs)
                assert v.ok and v.cls.startswith("not resolvable, confirmed"), v
                continue
            e = [exact_frf(mck, "F_s", "zs", w + k * np.spacing(w)) for k in (-1, 0, 1)]
            assert abs(peak - e[1]) <= 1e-12 * e[1]                   # attained exactly
            assert max(e) <= peak * (1 + 1e-9)                        # a local maximum
    assert m.peak[1, 1] == pytest.approx(1879622.88, rel=1e-8)       # k1 = 1e8, b = 0.1


def test_barely_damped_mode_with_a_residue_below_its_rounding_level_is_checked():
    """Survey case (the peak survey's "narrow 0.01 rad/s resonance"): behind a 10 N/m main
    spring an asymmetric car has a mode at 0.0100047 rad/s damped (exactly) to a ratio of
    ~5e-12; zr_f -> tire_f sees it with a residue of 9.4e-6, 4e-5 of that residue's
    (normwise) rounding level, so the modal stage dropped it and, with the pole's real
    part within its rounding level of 0, counted no bound of its effect: 4.8e5 at
    omega_max, silently, where exact rational arithmetic attains 1.9e8 at 0.01 rad/s.
    Every numerically undamped pole now goes to the direct-solve verdict; the peak is
    the barely damped resonance, with the warning, attained in exact arithmetic."""
    front = hc.Spring(10.0) | ((hc.Spring(98380.0) | hc.Damper(1.0)) + hc.Inerter(98380.0))
    car = hc.HalfCar(hc.HalfCarParams(ms=1222.0, kt_r=2927000.0, mu_r=100.0, ct_f=0.0,
                                      mu_f=107.2, ct_r=0.0, lr=1.0, kt_f=2512000.0,
                                      lf=0.315, js=1070.0), front, front)
    v, ref, got = judge_case(car, "zr_f", "tire_f", 0.0, 7.38)
    assert v.ok, v.detail
    peak, w = got
    mck = car.matrices()
    assert abs(w - 0.0100047) <= 1e-6
    exact = exact_frf(mck, "zr_f", "tire_f", w)
    assert abs(peak - exact) <= 1e-9 * exact                   # attained exactly
    assert peak >= exact_frf(mck, "zr_f", "tire_f", ref.omega) * (1 - 1e-9)
    assert peak > 1e8                                          # not the value at 7.38
    _, _, msgs = call_frf_peak(car, "zr_f", "tire_f", 0.0, 7.38)
    assert _names_light(msgs, [w], rtol=1e-6), msgs
