r"""Exact expected RMS responses to stationary random roads.

Front/rear split
    With road inputs :math:`z_f(t) = z(vt)` and :math:`z_r(t) = z(vt - L) = z_f(t - \tau)`,
    :math:`\tau = L/v`, every output is :math:`y(t) = y_f(t) + y_r(t - \tau)` with
    :math:`y_f = H_f z_f` and :math:`y_r = H_r z_f`, where
    :math:`H(s) = D + C(sI - A)^{-1}B + sE` (``E``: the road-velocity term of damped
    tires). Its variance is

    .. math::

        E[y^2] = \int_0^\infty \left| H_f(j\omega) + H_r(j\omega)\, e^{-j\omega\tau}
        \right|^2 G(f)\, df
        = E[y_f^2] + E[y_r^2] + 2\,E[y_f(t)\, y_r(t - \tau)],

    :math:`\omega = 2\pi f`, :math:`G(f)` the one-sided temporal road PSD. The cross term
    (the front/rear cross-spectrum through the delay) is kept exactly at every speed; no
    Pade approximation is used.

State space
    Vehicle models are used in the first-order form of their direct :math:`M, C, K`
    model (:func:`halfcar_isd.vehicles.firstorder.first_order`: exact for every legal strut
    network, no polynomial admittances); a bare ``StateSpace`` is used as given (its
    matrices are the data). The state is balanced by an exact diagonal similarity
    (powers of two, :func:`scipy.linalg.matrix_balance`): very stiff tires put entries of
    :math:`10^9` next to entries of 1 in :math:`A`, and the unbalanced Lyapunov solution
    loses every digit of the body responses.

    Forming :math:`A` from :math:`M, C, K` rounds its entries, and some variances are
    extremely sensitive to that (a near-rigid tire next to 10 N/m springs: a relative
    change of :math:`10^{-14}` in the entries moves the deflection variance by
    :math:`10^{-5}`). A probe measures it (the white-velocity variances recomputed with
    the entries perturbed, :func:`_rounding_sensitivity`); above
    :data:`QUADRATURE_RTOL` a vehicle model skips the Lyapunov path and the quadrature
    evaluates its FRFs by direct solves of :math:`Z(\omega) = K + j\omega C -
    \omega^2 M`, refined in extended precision: exact with respect to the model.

Lyapunov path (ISO 8608 road with waviness :math:`w = 2`, whole axis)
    The road *velocity* :math:`\dot z_f` is white with two-sided intensity
    :math:`q = 2\pi^2 n_0^2 G_d(n_0) v`. Every output whose DC gains from both road
    inputs vanish and that the road velocity does not reach directly has the proper
    transfer function :math:`H(s)/s = C (sI - A)^{-1} \tilde B` from road velocity,
    :math:`\tilde B = A^{-1} B`. With :math:`A P_{ab} + P_{ab} A^T + q \tilde B_a
    \tilde B_b^T = 0` (one real Schur form, three Bartels-Stewart solves) the stationary
    variances are

    .. math::

        E[y^2] = C (P_{ff} + P_{rr}) C^T + 2\, C\, e^{A\tau} P_{fr}\, C^T,

    the last term being the cross-covariance :math:`E[x_f(t) x_r(t-\tau)^T] =
    e^{A\tau} P_{fr}` at lag :math:`\tau`. Each solution is checked a posteriori: the
    residual :math:`R = AP + PA^T + Q`, computed in extended precision, is propagated to
    every output variance by one more solve (:math:`A\,\delta P + \delta P A^T + R = 0`,
    :math:`\delta\sigma^2 = c\,\delta P\,c^T`) and added (iterative refinement, at most
    twice); if the estimated error stays above :data:`LYAPUNOV_RTOL` the outputs go to
    the quadrature (``method='auto'``) or the call raises (``method='lyapunov'``). The
    solver is LAPACK's ``trsyl`` on the real Schur form; its "perturbed" flag is a
    failure, never a warning.

Spectral quadrature (any other stationary road, bands, and the pitch angle)
    Composite 16-point Gauss-Legendre panels: geometric (ratio 2) over the whole axis,
    graded around every lightly damped pole (edges at :math:`f_i \pm g_i 2^k`,
    :math:`g_i` the half-bandwidth) and adaptively bisected until the Legendre-tail
    error estimate of every output is below :data:`QUADRATURE_RTOL`. The oscillating
    factors are integrated exactly (Filon): above :math:`f = 1/\tau` the integrand is
    split into :math:`|H_f|^2 + |H_r|^2` and :math:`2\,\mathrm{Re}(\bar H_f H_r
    e^{-j\omega\tau})`, the smooth amplitudes are interpolated on each panel and
    :math:`\int_{-1}^{1} P_k(x) e^{-j\kappa x}\,dx = 2(-j)^k j_k(\kappa)` (spherical
    Bessel functions) integrates the interpolant times the exponential exactly, so the
    number of panels does not depend on the speed (the delay) at all. The
    :math:`\mathrm{sinc}^4` spectrum of a :class:`~halfcar_isd.WhiteNoiseRoad` is
    split the same way above :math:`f = 1/\Delta t` (:math:`\sin^4 u = (3 - 4\cos 2u +
    \cos 4u)/8`). The modal resolvent is evaluated as :math:`1/(j2\pi(f - \varphi_i) +
    (j2\pi\varphi_i - \lambda_i))`, :math:`\varphi_i = \mathrm{Im}\lambda_i/2\pi`, so a
    sharp resonance is not blurred by the rounding of :math:`2\pi f`; the error estimate
    includes the rounding of the nodes themselves (:math:`\epsilon f`), which no
    bisection reduces: on a state-space form (whose poles are only known to
    :math:`\epsilon\|A\|` as well) a mode with a damping ratio below about
    :math:`10^{-7}` is out of its reach. A vehicle model is then integrated by the
    direct :math:`M, C, K` solves, which take the nodes in extended precision
    (:math:`\epsilon_{ld} f`, 2048 times finer on x86-64), down to damping ratios of
    about :math:`10^{-8}`; below that the call refuses, naming the mode. Below
    :math:`f_\epsilon` (:math:`10^{-10}` of the slowest time scale) the integrand equals
    its leading low-frequency term :math:`|c_k|^2\omega^{2k}G(f)` (Taylor coefficients
    of :math:`H_f + H_r e^{-s\tau}` at :math:`s = 0`), integrated in closed form; above
    :math:`f_B = 10^8 f_{max}` the transfer functions equal their asymptotic form and
    the tail is closed in closed form as well (:math:`\int_{f_B}^\infty |H|^2 G\,df \to
    (\sum D^2 - 2\sum E\,CB) \int G + \sum E^2 \int \omega^2 G`; the neglected terms are
    :math:`O((f_{max}/f_B)^2)`).

Outputs with infinite RMS
    On an ISO road :math:`G \propto f^{-w}`: an output whose first non-zero Taylor
    coefficient at :math:`s = 0` is :math:`c_k` has a finite RMS only if
    :math:`2k + 1 > w`. Displacements with a nonzero DC gain (``zs``, ``zu_f``,
    ``zu_r``) need :math:`w < 1`; the pitch angle ``theta`` (DC gains :math:`\pm 1/L`
    that cancel: it sees the road difference :math:`z(x) - z(x - L)`) needs
    :math:`w < 3`. At high frequency a direct feedthrough (the tire load :math:`k_t
    z_r`) needs :math:`w > 1` and the road-velocity term of a damped tire :math:`w > 3`.
    Such outputs are reported as ``inf``, also for a band that starts at 0.

Errors instead of wrong numbers
    A system that is not asymptotically stable (a pole within :math:`10^2\epsilon\|A\|`
    of the imaginary axis: an unsupported body, an undamped mode), a Taylor coefficient
    that decides finiteness but cannot be told from zero (its value is between
    :math:`10^3` and :math:`10^6` times the change that rounding the system's data makes
    to it, measured by recomputing it with the data perturbed), a quadrature that cannot
    reach :data:`QUADRATURE_RTOL` (stagnating estimate, more than :data:`MAX_PANELS`
    panels, or a resonance too narrow for double precision): each raises ``ValueError``
    naming the cause. No warning is emitted and the global warning filters are never
    touched (thread-safe: all state is local, the random perturbation uses its own
    generator).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg
import scipy.linalg.lapack
import scipy.special

from .._base.validate import check_scalar
from ..roads.road import ISORoad, Sine, WhiteNoiseRoad
from ..roads.twotrack import TwoTrackRoad
from .response import _road_inputs, _road_plant
from .weighting import wk_filter

__all__ = ["LYAPUNOV_RTOL", "MAX_PANELS", "QUADRATURE_RTOL", "stochastic_rms"]

#: Estimated relative error of a variance above which a Lyapunov solution is rejected.
LYAPUNOV_RTOL = 1e-9
#: Target relative error (Legendre-tail estimate) of every variance by quadrature.
QUADRATURE_RTOL = 1e-10
#: Most quadrature panels (16 nodes each) before the quadrature gives up with an error.
MAX_PANELS = 100_000

_NG = 16
_GL_X, _GL_W = np.polynomial.legendre.leggauss(_NG)
_GL_X_LD = _GL_X.astype(np.longdouble)   # (nodes rounded to double, then exact in long double)
_K = np.arange(_NG)
_P = np.polynomial.legendre.legvander(_GL_X, _NG - 1)          # P_k(x_i), (node, k)
_TO_LEG = (_P * _GL_W[:, None] * (2 * _K + 1) / 2).T           # values -> Legendre coefs
_ZERO_NOISE = 1e3   # a Taylor coefficient below this many times its rounding noise is 0 ...
_GRAY_NOISE = 1e6   # ... above this many times it is not; in between the call refuses
_ZERO_RESIDUE = 10.0     # the same for the solver's remaining error (an error estimate,
_GRAY_RESIDUE = 1e3      # not a perturbation, so smaller factors)
_F_EPS = 1e-10      # f_eps relative to the slowest time scale
_F_B = 1e8          # f_B relative to the fastest
_CHUNK = 4096       # quadrature nodes per resolvent evaluation
_EPS = np.finfo(float).eps
_EPS_LD = float(np.finfo(np.longdouble).eps)


# ------------------------------------------------------------------ argument checking


@dataclass(frozen=True)
class _Args:
    speed: float                 # m/s
    band: tuple | None           # (n1, n2) cycles/m
    weighting: str | None
    method: str


def _check_choice(label, value, choices):
    if value is None and None in choices:
        return None
    names = [c for c in choices if c is not None]
    words = ["None"] * (None in choices) + [repr(c) for c in names]
    allowed = words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]
    if not isinstance(value, str):
        raise TypeError(f"{label} must be {allowed}; got {value!r}")
    if value not in names:
        raise ValueError(f"{label} must be {allowed}; got {value!r}")
    return value


def _check_band(band):
    """``None`` or a pair of finite spatial frequencies ``0 <= n1 < n2`` (cycles/m)."""
    if band is None:
        return None
    if not isinstance(band, (tuple, list, np.ndarray)) or (
            isinstance(band, np.ndarray) and band.ndim != 1):
        raise TypeError(f"band must be a pair (n1, n2) of spatial frequencies in cycles/m; "
                        f"got {band!r}")
    if len(band) != 2:
        raise ValueError(f"band must be a pair (n1, n2) of spatial frequencies in cycles/m; "
                         f"got {len(band)} values: {band!r}")
    n1 = check_scalar("band lower limit n1", band[0], "cycles/m")
    n2 = check_scalar("band upper limit n2", band[1], "cycles/m", positive=True)
    if not n1 < n2:
        raise ValueError(f"band must satisfy 0 <= n1 < n2 (cycles/m); got band={band!r}")
    return (n1, n2)


def check_arguments(road, speed, weighting, band, method):
    if not isinstance(road, (ISORoad, WhiteNoiseRoad, Sine, TwoTrackRoad)):
        raise TypeError(
            f"stochastic_rms needs a stationary road (ISORoad, WhiteNoiseRoad, Sine or "
            f"TwoTrackRoad); got {road!r}: simulate it with road_response() instead"
        )
    v = check_scalar("speed", speed, "m/s", positive=True)
    weighting = _check_choice("weighting", weighting, (None, "Wk"))
    method = _check_choice("method", method, ("auto", "lyapunov", "quadrature"))
    band = _check_band(band)
    lyap_ok = band is None and (
        (isinstance(road, ISORoad) and road.waviness == 2.0)
        or (isinstance(road, TwoTrackRoad) and road.road.waviness == 2.0
            and road.constant is not None))
    if method == "lyapunov" and not lyap_ok:
        raise ValueError("method='lyapunov' needs an ISORoad with waviness 2 and band=None; "
                         f"got road={road!r}, band={band!r}")
    return _Args(v, band, weighting, method)


# ------------------------------------------------------------ road-plant identification


@dataclass(frozen=True)
class _Problem:
    r"""Road channels of a balanced system :math:`H(s) = D + C(sI - A)^{-1}B + sE`.

    ``B``, ``D``, ``E`` hold only the road-input columns (front[, rear]); ``taus`` are
    their delays (0, :math:`\tau`).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    E: np.ndarray
    names: tuple
    taus: tuple
    poles: np.ndarray
    Dc: np.ndarray           # D and E with rounding-level entries set to 0: they decide
    Ec: np.ndarray           # finiteness and the tail (the transfer keeps D and E as is)
    direct: object = None    # _DirectFRF of a vehicle model (exact FRFs), or None

    @property
    def tau(self):
        return self.taus[-1]

    @property
    def nch(self):
        return len(self.taus)


@lru_cache(maxsize=1)
def _wk_arrays():
    W = wk_filter()
    return tuple(np.asarray(m, dtype=float) for m in (W.A, W.B, W.C, W.D))


def _append_wk(A, B, C, D, E, row):
    r"""Append :math:`W_k` applied to output ``row`` as one more output (exact).

    The filter input :math:`y_b = C_b x + D_b u + E_b\dot u` is realised with the
    filter state shifted by :math:`B_w E_b u`, which removes :math:`\dot u` from the
    state equation: :math:`B_2 = B_w D_b + A_w B_w E_b`, :math:`D_2 = D_w D_b +
    C_w B_w E_b`, :math:`E_2 = D_w E_b`.
    """
    Aw, Bw, Cw, Dw = _wk_arrays()
    n, nw = A.shape[0], Aw.shape[0]
    cb, db, eb = C[[row]], D[[row]], E[[row]]
    A2 = np.block([[A, np.zeros((n, nw))], [Bw @ cb, Aw]])
    B2 = np.vstack([B, Bw @ db + Aw @ Bw @ eb])
    C2 = np.vstack([np.hstack([C, np.zeros((C.shape[0], nw))]), np.hstack([Dw @ cb, Cw])])
    D2 = np.vstack([D, Dw @ db + Cw @ Bw @ eb])
    E2 = np.vstack([E, Dw @ eb])
    return A2, B2, C2, D2, E2


def _is_vehicle(model):
    return callable(getattr(model, "matrices", None)) and hasattr(model, "is_scalar")


def _balanced(A, B, C):
    """Exact diagonal similarity (powers of two) balancing ``A``."""
    if not A.shape[0]:
        return A, B, C
    _, (s, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    return A * s[None, :] / s[:, None], B / s[:, None], C * s[None, :]


class _DirectFRF:
    r"""Road FRFs of a vehicle's direct model by solves of :math:`Z(\omega) = K +
    j\omega C - \omega^2 M`, refined once with the residual (and the output rows, which
    cancel: a deflection, a stiff tire's load) in extended precision. Exact with
    respect to ``M, C, K`` however stiff the model; the optional :math:`W_k` row is
    ``body_acc`` times the weighting."""

    def __init__(self, mck, cols, wk_row=None, rows=None):
        f = np.asarray
        rows = slice(None) if rows is None else rows
        self.M, self.C, self.K = (f(getattr(mck, x), float) for x in ("M", "C", "K"))
        self.Bk, self.Bc = f(mck.Bk, float)[:, cols], f(mck.Bc, float)[:, cols]
        self.Cd, self.Cv, self.Ca = (f(getattr(mck, x), float)[rows]
                                     for x in ("Cd", "Cv", "Ca"))
        self.Dd, self.Dv = f(mck.Dd, float)[rows][:, cols], f(mck.Dv, float)[rows][:, cols]
        self.wk_row = wk_row
        ld = np.longdouble
        self._ld = [x.astype(ld) for x in (self.M, self.C, self.K, self.Bk, self.Bc, self.Cd,
                                           self.Cv, self.Ca, self.Dd, self.Dv)]

    def __call__(self, f):
        Ml, Cl, Kl, Bkl, Bcl, Cdl, Cvl, Cal, Ddl, Dvl = self._ld
        wl = (2 * np.pi * np.asarray(f, np.longdouble))[:, None, None]
        w = wl.astype(float)
        Z = self.K - w**2 * self.M + 1j * w * self.C
        d = np.abs(Z).max(axis=2)
        sc = (1.0 / np.sqrt(np.where(d > 0, d, 1.0)))[:, :, None]   # equilibration
        Zs = sc * Z * np.swapaxes(sc, 1, 2)
        X = sc * np.linalg.solve(Zs, sc * (self.Bk + 1j * w * self.Bc))
        Zl = Kl - wl**2 * Ml + 1j * wl * Cl
        Xl = X.astype(np.clongdouble)
        R = (Bkl + 1j * wl * Bcl) - Zl @ Xl
        Xl = Xl + (sc * np.linalg.solve(Zs, sc * R.astype(complex))).astype(np.clongdouble)
        H = ((Cdl + 1j * wl * Cvl - wl**2 * Cal) @ Xl + Ddl + 1j * wl * Dvl).astype(complex)
        if self.wk_row is not None:
            from .weighting import wk_response

            wk = H[:, [self.wk_row]] * wk_response(2j * np.pi * np.asarray(f, float))[:, None,
                                                                                      None]
            H = np.concatenate([H, wk], axis=1)
        return H


def _state_arrays(model, wheelbase):
    r"""Balanced road-channel ``(A, B, C, D, E)``, output names, road channels, :math:`L`,
    and (vehicle models) the direct model.

    A vehicle model is used in the first-order form of its direct :math:`M, C, K` model
    (:func:`~halfcar_isd.vehicles.firstorder.first_order`); a ``StateSpace`` as given.
    """
    if not _is_vehicle(model):
        plant = _road_plant(model, wheelbase)
        sys, cols = plant.sys, plant.road_cols
        A, B, C = _balanced(*(np.asarray(m, dtype=float) for m in (sys.A, sys.B[:, cols],
                                                                    sys.C)))
        D, E = np.asarray(sys.D, float)[:, cols], np.asarray(plant.E, float)[:, cols]
        return (A, B, C, D, E), list(sys.output_labels), cols, plant.wheelbase, None
    from ..vehicles.firstorder import first_order

    if not model.is_scalar:
        raise ValueError("stochastic_rms needs a model with scalar parameters; this one "
                         "holds arrays (a grid): evaluate one point at a time")
    mck = model.matrices()
    front, rear, L = _road_inputs(mck.inputs, model, wheelbase)
    cols = [front] + ([rear] if rear is not None else [])
    (g,) = first_order(mck)
    A, B, C, D, E = (np.asarray(m[0], dtype=float) for m in (g.A, g.B, g.C, g.D, g.E))
    A, B, C = _balanced(A, B[:, cols], C)
    return (A, B, C, D[:, cols], E[:, cols]), list(mck.outputs), cols, L, mck


def _rate_rounding_level(mck, cols):
    r"""Size of the terms that form :math:`E = D_v + C_a Y_u`
    (:mod:`~halfcar_isd.vehicles.firstorder`).

    :math:`Y_u` holds :math:`M_{rr}^{-1} B_{c,r}` in the rotated inertial coordinates, so
    an exactly zero entry of :math:`E` (no inertial path from a damped tire to a body
    acceleration) comes out as a residue of about :math:`\epsilon` times
    :math:`|D_v| + \|C_{a,i}\|\,\|M_{rr}^{-1}\|\,\|B_{c,j}\|`, returned here
    (rows: outputs, columns: the road channels).
    """
    M = np.asarray(mck.M, float).reshape(mck.M.shape[-2:])
    mu = np.linalg.eigvalsh(M)
    top = float(mu.max()) if mu.size else 0.0
    pos = mu[mu > 1e-12 * top] if top > 0 else mu[:0]
    inv_norm = 1.0 / float(pos.min()) if pos.size else 0.0
    Ca = np.asarray(mck.Ca, float).reshape(mck.Ca.shape[-2:])
    Bc = np.asarray(mck.Bc, float).reshape(mck.Bc.shape[-2:])[:, cols]
    Dv = np.asarray(mck.Dv, float).reshape(mck.Dv.shape[-2:])[:, cols]
    return (np.abs(Dv) + np.linalg.norm(Ca, axis=1)[:, None] * inv_norm
            * np.linalg.norm(Bc, axis=0)[None, :])


def _requested(outputs):
    """``outputs`` of :func:`stochastic_rms` as a list of names (``None``: every output)."""
    if outputs is None:
        return None
    want = [outputs] if isinstance(outputs, str) else outputs
    try:
        return list(want)
    except TypeError:
        raise TypeError(f"outputs must be an output name or a sequence of them; got "
                        f"{outputs!r}") from None


def _output_rows(names, want, weighting):
    """Rows of the requested outputs ``want`` (a list from :func:`_requested`; ``None``:
    all), and whether ``body_acc_wk`` is wanted; ``body_acc`` is kept as the source of the
    weighted row."""
    if want is None:
        return list(range(len(names))), weighting == "Wk"
    known = list(names) + (["body_acc_wk"] if weighting == "Wk" else [])
    for n in want:
        if not isinstance(n, str) or n not in known:
            raise ValueError(f"unknown output {n!r}; the model's outputs are {known}")
    if not want:
        raise ValueError("outputs is empty: name at least one output")
    wk = "body_acc_wk" in want
    need = [n for n in want if n != "body_acc_wk"]
    if wk and "body_acc" not in need:
        need.append("body_acc")
    return [names.index(n) for n in dict.fromkeys(need)], wk


def _identify(model, wheelbase, speed, weighting, outputs=None):
    """Road inputs, delays, outputs and the balanced, checked matrices."""
    (A, B, C, D, E), names, cols, L, mck = _state_arrays(model, wheelbase)
    if weighting == "Wk" and "body_acc" not in names:
        raise ValueError(f"weighting='Wk' needs an output 'body_acc'; outputs: {names}")
    rows, want_wk = _output_rows(names, outputs, weighting)
    C, D, E = C[rows], D[rows], E[rows]
    names = [names[r] for r in rows]
    wk_row = None
    if want_wk:
        wk_row = names.index("body_acc")
        A, B, C, D, E = _append_wk(A, B, C, D, E, wk_row)
        names.append("body_acc_wk")
        A, B, C = _balanced(A, B, C)
    taus = (0.0,) if len(cols) == 1 else (0.0, L / speed)
    poles = np.linalg.eigvals(A) if A.shape[0] else np.zeros(0, complex)
    _check_stable(A, poles)
    e_level = None
    if mck is not None:
        e_level = _rate_rounding_level(mck, cols)[rows]
        if wk_row is not None:                         # the weighted copy of body_acc
            e_level = np.vstack([e_level, e_level[wk_row]])
    Dc, Ec = _clean_feedthrough(A, B, C, D, E, poles, e_level)
    direct = None if mck is None else _DirectFRF(mck, cols, wk_row, rows)
    return _Problem(A, B, C, D, E, tuple(names), taus, poles, Dc, Ec, direct)


def _clean_feedthrough(A, B, C, D, E, poles, e_level=None):
    r"""Set rounding-level entries of ``D`` and ``E`` to exactly zero.

    Whether an output has a feedthrough decides its finiteness on rough roads, so the
    ``1e-30`` that a product like :math:`C_a M^{-1} B_k` leaves in place of an exact zero
    must not count for finiteness: an entry of :math:`D` (of :math:`E\omega_{max}`) is zero
    if it is below :math:`10^{-11}` of the size
    :math:`|D| + |E|\omega_{max} + |C(j\omega_{max} I - A)^{-1}B|` of the transfer function
    at the fastest pole :math:`\omega_{max}`. An entry of ``E`` is also zero if it is
    below :math:`10^3\epsilon` times ``e_level``, the size of the terms it was formed
    from (:func:`_rate_rounding_level`): a body behind a series damper has no
    acceleration feedthrough, but its computed ``E`` is a residue of :math:`10^{-17}`
    that the transfer-function size (itself small there) would keep.
    """
    w = float(np.abs(poles).max()) if poles.size else 1.0
    w = w if w > 0 else 1.0
    n = A.shape[0]
    G = C @ np.linalg.solve(1j * w * np.eye(n) - A, B) if n else np.zeros(D.shape)
    size = np.abs(D) + np.abs(E) * w + np.abs(G)
    e_zero = np.abs(E) * w <= 1e-11 * size
    if e_level is not None:
        e_zero |= np.abs(E) <= 1e3 * _EPS * e_level
    return np.where(np.abs(D) <= 1e-11 * size, 0.0, D), np.where(e_zero, 0.0, E)


def _check_stable(A, poles):
    r"""Refuse poles in the closed right half plane, or within rounding of it.

    A pole whose real part is below :math:`10^2\epsilon\,\|A\|_1` in magnitude cannot be
    told from the imaginary axis (e.g. the rigid-body mode of an unsupported body).
    """
    if poles.size == 0:
        return
    lim = 1e2 * np.finfo(float).eps * np.abs(A).sum(axis=0).max()
    worst = poles[np.argmax(poles.real)]
    if worst.real >= -lim:
        raise ValueError(
            f"the system is not asymptotically stable (pole {worst:.6g} rad/s, within "
            f"{lim:.2g} of the imaginary axis or right of it): no stationary RMS. An "
            "unsupported body (no static spring path from body to wheel) or an undamped "
            "mode causes this"
        )


# ------------------------------------------------------------- finiteness classification


@dataclass(frozen=True)
class _LowFreq:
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


def _solve(A, B, with_error=False):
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
    r_floor = (_EPS_LD * (np.abs(Al) @ np.abs(Xl) + np.abs(Bl))).astype(float)
    floor = np.linalg.norm(np.linalg.inv(A), np.inf) * r_floor.max(axis=0)
    return Xl.astype(float), np.maximum(err, floor)


def _classify(value, noise, residue=0.0):
    """Three-way decision per entry: 0 zero, 1 non-zero, -1 undecidable (gray zone).

    ``noise``: the effect of rounding the data; ``residue``: the solver's remaining
    error (an estimate of the error itself, hence the smaller factors)."""
    v = np.abs(value)
    zero = _ZERO_NOISE * noise + _ZERO_RESIDUE * residue
    sure = _GRAY_NOISE * noise + _GRAY_RESIDUE * residue
    return np.where(v <= zero, 0, np.where(v >= sure, 1, -1))


def _taylor(A, B, C, D, E, taus, K):
    r"""DC gains per channel and Taylor coefficients :math:`c_0..c_K` per output.

    :math:`H(s) = D - \sum_{m \ge 0} C A^{-(m+1)} B s^m + sE` per channel, times
    :math:`e^{-s\tau_{ch}} = \sum_j (-\tau_{ch} s)^j / j!`, summed over the channels.
    Returns ``(g0, c, X1, g0_res, c_res)``: shapes (rows, channels), (K + 1, rows),
    :math:`A^{-1}B`, and the solver residues of ``g0`` and ``c`` (:func:`_solve`;
    the residue of :math:`A^{-m}B` is carried through the later solves).
    """
    X, R, Xs, Rs = [], [], B, np.zeros_like(B)
    for _ in range(K + 1):
        if A.shape[0]:
            Xs, own = _solve(A, Xs, with_error=True)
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


def _low_frequency(prob, K, w):
    r"""Taylor coefficients :math:`c_k`, :math:`k \le K`, each classified zero or not.

    Whether a coefficient is *structurally* zero (a deflection's first derivative, the
    rear road's DC gain at the front tire of a decoupled half car) cannot be read off
    its computed value, which is rounding noise of unknown size. The noise is measured:
    the coefficients are recomputed with every entry of ``A, B, C, D, E`` perturbed by a
    random relative :math:`\delta = 10^{-10}` (exact zeros stay zero), and
    :math:`\nu = |\Delta c|\,\epsilon/\delta` is the effect of rounding the data. A
    coefficient is zero if :math:`|c| \le 10^3\nu + 10\rho`, non-zero if
    :math:`|c| \ge 10^6\nu + 10^3\rho`, undecidable in between, where :math:`\rho` is
    the solver's remaining error (:func:`_solve`): an exactly zero coefficient (the DC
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
    delta = 1e-10

    def jiggle(M):
        return M * (1 + delta * rng.uniform(-1, 1, M.shape))

    g0p, cp, *_ = _taylor(*(jiggle(M) for M in (A, B, C, D, E)), prob.taus, K)
    scale = _EPS / delta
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
    return _LowFreq(g0, np.all(g0_state == 0, axis=1), state[0] == 0, k0, ck, X1)


def _direct_static(d, f0):
    r""":math:`C_d X + D_d`, :math:`X = Z(j\omega_0)^{-1}B_k` (one refinement, residual and
    output row in extended precision) for a :class:`_DirectFRF`-like ``d``: the DC gains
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


def _direct_f0(prob):
    mags = np.abs(prob.poles)
    mags = mags[mags > 0]
    return 1e-20 * (float(mags.min()) if mags.size else 1.0) / (2 * np.pi)


def _direct_dc(prob):
    r"""DC gains of a vehicle's direct :math:`M, C, K` model, each classified (as
    :func:`_classify`): per channel and summed over the channels (:math:`c_0`).

    :func:`_direct_static` at :math:`\omega_0 = 10^{-20}` of the slowest pole (the
    :math:`O(\omega_0)` terms are 1e-20 of the gains). The rounding noise is measured as
    in :func:`_low_frequency`, with every entry of ``M, C, K`` and of ``B_k, C_d, D_d``
    perturbed by a relative :math:`10^{-10}`; the solver's remaining error is taken as
    :math:`\epsilon` times the size of the terms the output row sums. Unlike the state
    space's (whose :math:`A` holds :math:`M^{-1}K`), this noise does not grow with the
    span of the stiffnesses: the DC gain of ``zs`` is 1 however stiff the tire. A
    :math:`W_k` row has DC gain 0 (the filter's zero at :math:`s = 0`).
    Returns ``(g0, g0_state, c0, c0_noise, c0_state)``.
    """
    import copy

    d = prob.direct
    f0 = _direct_f0(prob)
    rng = np.random.default_rng(20240612)        # local generator: thread-safe, repeatable
    delta = 1e-10
    dp = copy.copy(d)
    for n in ("M", "C", "K", "Bk", "Cd", "Dd"):
        x = getattr(d, n)
        setattr(dp, n, x * (1 + delta * rng.uniform(-1, 1, x.shape)))
    h, size = _direct_static(d, f0)
    hp, _ = _direct_static(dp, f0)
    if d.wk_row is not None:
        z = np.zeros((1, h.shape[1]))
        h, hp, size = np.vstack([h, z]), np.vstack([hp, z]), np.vstack([size, z])
    scale = _EPS / delta
    g_noise = np.abs(hp - h) * scale
    g_state = _classify(h, g_noise, _EPS * size)
    c0, c0p = h.sum(axis=1), hp.sum(axis=1)
    c_noise = np.abs(c0p - c0) * scale
    c_state = _classify(c0, c_noise, _EPS * size.sum(axis=1))
    return h, g_state, c0, c_noise, c_state


def _spectrum_exponent(road):
    """Low-frequency exponent of the temporal PSD (G ~ f^-w): waviness, or 0."""
    if isinstance(road, _ChannelRoad):
        return road.w_low
    return road.waviness if isinstance(road, ISORoad) else 0.0


def _finite_outputs(prob, road, band, low):
    """Which outputs have a finite RMS (module docstring, *Outputs with infinite RMS*)."""
    n = len(prob.names)
    finite = np.ones(n, bool)
    if band is not None and band[0] > 0:
        return finite
    w = _spectrum_exponent(road)
    finite &= 2 * low.k0 + 1 > w
    if band is None and isinstance(road, (ISORoad, _ChannelRoad)):
        w = road.waviness                 # the power-law tail
        has_d = np.any(prob.Dc != 0, axis=1)
        has_e = np.any(prob.Ec != 0, axis=1)
        finite &= (~has_d | (w > 1)) & (~has_e | (w > 3))
    return finite


# ---------------------------------------------------------------------- Lyapunov path


class _LyapunovFailure(Exception):
    pass


def _lyap(T, U, Q):
    """Solve :math:`A X + X A^T + Q = 0` with :math:`A = U T U^T` (real Schur form)."""
    F = U.T @ Q @ U
    Y, scale, info = scipy.linalg.lapack.dtrsyl(T, T, -F, trana="N", tranb="T", isgn=1)
    if info != 0:
        raise _LyapunovFailure(
            "the Bartels-Stewart solver had to perturb the problem (two eigenvalues of A "
            "with a sum near zero)")
    return U @ (Y / scale) @ U.T


def _lyapunov_variances(prob, rows, q):
    r"""Variances of ``rows`` by Lyapunov equations (module docstring), checked.

    Each solution gets up to two steps of iterative refinement with the residual
    :math:`R = AP + PA^T + Q` computed in extended precision; the last correction
    :math:`c\,\delta P\,c^T` estimates the error of every variance. Raises
    :class:`_LyapunovFailure` (with the reason) if it exceeds :data:`LYAPUNOV_RTOL`.
    """
    A, C = prob.A, prob.C[rows]
    Bt = _solve(A, prob.B)
    T, U = scipy.linalg.schur(A, output="real")
    pairs = [(0, 0)] + ([(1, 1), (0, 1)] if prob.nch == 2 else [])
    Qs = {p: q * np.outer(Bt[:, p[0]], Bt[:, p[1]]) for p in pairs}
    Ps = {p: _lyap(T, U, Qs[p]) for p in pairs}
    Phi = None
    if prob.nch == 2:
        with np.errstate(under="ignore"):
            Phi = scipy.linalg.expm(A * prob.tau)
    Al = A.astype(np.longdouble)

    def variances(P, Cm=C):
        var = np.einsum("ij,jk,ik->i", Cm, P[(0, 0)], Cm)
        if Phi is not None:
            var = var + np.einsum("ij,jk,ik->i", Cm, P[(1, 1)], Cm)
            var = var + 2 * np.einsum("ij,jk,ik->i", Cm, Phi @ P[(0, 1)], Cm)
        return var

    def correction(p):
        Pl = Ps[p].astype(np.longdouble)
        R = Al @ Pl + Pl @ Al.T + Qs[p].astype(np.longdouble)
        return _lyap(T, U, R.astype(float))

    absC = np.abs(C)
    for _ in range(2):
        dP = {p: correction(p) for p in pairs}
        Ps = {p: Ps[p] + dP[p] for p in pairs}
        var = variances(Ps)
        scale = variances({p: np.abs(Ps[p]) for p in pairs}, absC)
        err = np.abs(variances(dP)) / np.maximum(np.abs(var), 1e-14 * scale + 1e-300)
        if np.all(err <= LYAPUNOV_RTOL * 1e-2) or (_ == 1 and np.all(err <= LYAPUNOV_RTOL)):
            break
    else:
        i = int(np.argmax(err))
        raise _LyapunovFailure(
            f"the Lyapunov solution is inaccurate: estimated relative error {err[i]:.2g} of "
            f"the variance of {prob.names[rows[i]]!r} after two refinements (pole magnitudes "
            f"from {np.abs(prob.poles).min():.3g} to {np.abs(prob.poles).max():.3g} rad/s)")
    if not np.all(np.isfinite(var)):
        raise _LyapunovFailure("a variance is not finite (overflow)")
    if np.any(var < -1e-12 * scale):
        i = int(np.argmin(var))
        raise _LyapunovFailure(f"the variance of {prob.names[rows[i]]!r} came out negative "
                               f"({var[i]:.3g})")
    return var


def _rounding_sensitivity(prob, low, finite):
    r"""Estimated relative error of the variances that the rounding of the state-space
    data causes: the white-velocity variances (Lyapunov, :math:`q = 1`) recomputed with
    every entry of ``A, B, C`` perturbed by a random relative :math:`\delta = 10^{-11}`,
    :math:`|\Delta\sigma^2/\sigma^2|\,\epsilon/\delta`, times 100 (forming ``A`` from
    :math:`M, C, K` rounds every entry by more than one :math:`\epsilon`). A stiff tire
    next to soft springs makes this :math:`10^{-7}`: the variance is then that sensitive to
    the last bit of :math:`M^{-1}K`."""
    rows = np.flatnonzero(finite & low.dc_zero & ~np.any(prob.Ec != 0, axis=1))
    if rows.size == 0 or prob.A.shape[0] == 0:
        return 0.0
    from dataclasses import replace

    rng = np.random.default_rng(7)              # local generator: thread-safe, repeatable
    delta = 1e-11
    try:
        v0 = _lyapunov_variances(prob, rows, 1.0)
        worst = 0.0
        for _ in range(2):
            p2 = replace(prob, **{k: getattr(prob, k) * (1 + delta * rng.uniform(
                -1, 1, getattr(prob, k).shape)) for k in ("A", "B", "C")})
            v1 = _lyapunov_variances(p2, rows, 1.0)
            worst = max(worst, float(np.max(np.abs(v1 - v0) / np.maximum(np.abs(v0),
                                                                         1e-300))))
    except _LyapunovFailure:
        return np.inf
    return 100 * worst * _EPS / delta


# ----------------------------------------------------------------------- quadrature path


@dataclass(frozen=True)
class _Spectrum:
    """Temporal road PSD G(f) (m^2/Hz) at one speed, with what the quadrature needs."""

    psd: object              # callable f -> G(f), f > 0
    w: float                 # G ~ f^-w near 0 (0: flat) and, for ISO roads, everywhere
    dt: float | None         # white-noise sample time (sinc^4 split above 1/dt)
    var_scale: float         # sigma^2 dt of a white-noise road (m^2 s)
    w_tail: float | None = None   # G ~ f^-w_tail at high frequency (None: w)


@dataclass(frozen=True)
class _ChannelRoad:
    r"""The sum (``sign = +1``) or difference (``-1``) channel of a two-track road:
    PSD :math:`G_d(n)(1 \pm \gamma(n))/2` (:mod:`halfcar_isd.roads.twotrack`)."""

    two: TwoTrackRoad
    sign: int

    @property
    def waviness(self):
        return float(self.two.road.waviness)

    @property
    def constant(self):
        r"""The constant factor :math:`(1 \pm \gamma)/2`, or ``None``."""
        g = self.two.constant
        return None if g is None else (1.0 + self.sign * g) / 2

    @property
    def w_low(self):
        c = self.constant
        if self.sign > 0 or (c is not None and c > 0):
            return self.waviness
        return self.waviness - self.two.low_exponent_difference()

    def factor(self, n):
        omc = self.two.one_minus_coherence(n)
        return (2.0 - omc) / 2 if self.sign > 0 else omc / 2


def _spectrum(road, v):
    if isinstance(road, _ChannelRoad):
        base = road.two.road

        def psd(f):
            f = np.asarray(f, dtype=float)
            return base.psd_temporal(f, v) * road.factor(f / v)

        return _Spectrum(psd, float(road.w_low), None, 0.0, road.waviness)
    if isinstance(road, ISORoad):
        return _Spectrum(lambda f: road.psd_temporal(f, v), float(road.waviness), None, 0.0)
    dt, std = float(road.dt), float(road.std)
    f = np.array([0.1, 0.7, 1.9]) / dt        # the split form assumes this PSD exactly
    ref = 2.0 * std**2 * dt * np.sinc(f * dt) ** 4
    if not np.allclose(road.psd_temporal(f), ref, rtol=1e-12, atol=0.0):
        raise NotImplementedError("WhiteNoiseRoad.psd_temporal is not 2 std^2 dt sinc^4(f dt)")
    return _Spectrum(road.psd_temporal, 0.0, dt, std**2 * dt)


class _Resolvent:
    r""":math:`C (j2\pi f I - A)^{-1} [X_1, B]` at arrays of frequencies ``f`` (Hz).

    Modal form :math:`\sum_i r_i / (s - \lambda_i)` when the eigenvectors are
    well-conditioned and it agrees with direct solves at test points to
    :math:`10^{-9}`; direct batched solves otherwise. In the modal form
    :math:`s - \lambda_i = j2\pi(f - \varphi_i) + (j2\pi\varphi_i - \lambda_i)`,
    :math:`\varphi_i = \mathrm{Im}\,\lambda_i/2\pi`: the difference :math:`f - \varphi_i`
    is exact, so a lightly damped resonance is not blurred by the rounding of
    :math:`2\pi f` (which is :math:`\epsilon f`, not small against a half-width
    :math:`\zeta f`).
    """

    def __init__(self, A, X, C, test_f):
        self.A, self.X, self.C = A, X, C
        self.modal = None
        n = A.shape[0]
        if n == 0:
            return
        lam, V = np.linalg.eig(A)
        if np.linalg.cond(V) < 1e8:
            M = (C @ V)[:, :, None] * np.linalg.solve(V, X)[None, :, :]   # (p, n, m)
            phi = lam.imag / (2 * np.pi)
            self.modal = (phi, 2j * np.pi * phi - lam, np.moveaxis(M, 1, 0).reshape(n, -1))
            ref = self._direct(test_f)
            mod = self._modal(test_f)
            tol = 1e-9 * np.maximum(np.abs(ref).max(axis=0, keepdims=True), 1e-300)
            if not np.all(np.abs(mod - ref) <= tol):
                self.modal = None

    def _modal(self, f):
        phi, c, M = self.modal
        G = 1.0 / (2j * np.pi * (f[:, None] - phi[None, :]) + c[None, :])
        return (G @ M).reshape(f.size, self.C.shape[0], self.X.shape[1])

    def _direct(self, f):
        n = self.A.shape[0]
        Z = (2j * np.pi * f)[:, None, None] * np.eye(n) - self.A
        Y = np.linalg.solve(Z, np.broadcast_to(self.X.astype(complex), (f.size, *self.X.shape)))
        return self.C @ Y

    def __call__(self, f):
        if self.A.shape[0] == 0:
            return np.zeros((f.size, self.C.shape[0], self.X.shape[1]), complex)
        return self._modal(f) if self.modal is not None else self._direct(f)


def _edges(prob, spec, f_lo, f_hi):
    """Initial panel edges on [f_lo, f_hi] (Hz), module docstring."""
    f_bot = _time_scales(prob, spec)[1]
    start = min(_F_EPS * f_bot, f_hi / 2) if f_lo == 0 else f_lo
    e0 = 2.0 ** np.floor(np.log2(start))
    pts = [[start, f_hi], e0 * 2.0 ** np.arange(0, np.log2(f_hi / e0) + 2)]
    for T in (prob.tau, spec.dt):
        if T:                 # resolve cos(2 pi f T) below the split at 1/T (_split_at)
            pts.append([0.25 / T, 0.5 / T, 0.75 / T, _split_at(T)])
    for p in prob.poles[prob.poles.imag > 0]:
        fi, gi = p.imag / (2 * np.pi), abs(p.real) / (2 * np.pi)
        if gi < fi:
            k = 2.0 ** np.arange(-3, np.ceil(np.log2(fi / gi)) + 2)
            pts.append(fi + gi * np.concatenate([-k, [0.0], k]))
    e = np.unique(np.concatenate([np.asarray(x, float).ravel() for x in pts]))
    e = e[(e >= start) & (e <= f_hi)]
    keep = np.concatenate([[True], np.diff(e) > 1e-12 * e[1:]])
    e = e[keep]
    e[-1] = f_hi
    return e


def _split_at(T):
    """Frequency (Hz) above which the factor with period 1/T is integrated by Filon."""
    return 1.0 / T


def _time_scales(prob, spec):
    """Fastest and slowest frequencies (Hz) of the problem: poles, delay, road."""
    mags = np.abs(prob.poles) / (2 * np.pi)
    scales = list(mags[mags > 0])
    for T in (prob.tau, spec.dt):
        if T:
            scales.append(1.0 / T)
    if not scales:
        scales = [1.0]
    return max(scales), min(scales)


class _Integrand:
    r"""Amplitudes of the integrand on a set of panels, as ``(T, alpha)`` terms.

    The integrand is :math:`\mathrm{Re}\sum_T \alpha_T(f) e^{-j2\pi fT}` with smooth
    :math:`\alpha_T` (module docstring); below the split frequencies the oscillating
    factors are kept inside :math:`\alpha_0`.
    """

    def __init__(self, prob, rows, spec, low, direct=False):
        self.prob, self.spec = prob, spec
        self.rows, self.direct = rows, direct
        # relative rounding of the quadrature nodes as the transfer sees them: the
        # direct M, C, K solves take the extended-precision nodes (and refine in
        # extended precision), the state-space forms see them rounded to double
        self.node_eps = _EPS_LD if direct else _EPS
        self.C, self.D, self.E = prob.C[rows], prob.D[rows], prob.E[rows]
        self.g0 = low.g0[rows]
        self.c0_zero = low.c0_zero[rows]
        self.names = [prob.names[r] for r in rows]
        mags = np.abs(prob.poles)
        self.w_top = float(mags.max()) if mags.size else 0.0     # fastest pole, rad/s
        w_bot = float(mags.min()) if mags.size else 1.0
        test = np.concatenate([np.geomspace(w_bot * 1e-3, max(self.w_top, 1.0) * 10, 7),
                               np.abs(prob.poles.imag) * (1 + 1e-3)]) / (2 * np.pi)
        self.res = _Resolvent(prob.A, np.hstack([low.X1, prob.B]), self.C, test)
        self.dc_residue = None
        if direct:
            # a DC gain classified zero is, in the direct solves, the assembly's rounding
            # of an exact zero (k + k_t rounded: 1e-12 of its terms); on a rough road
            # (G ~ f^-w) that constant would be integrated as if it were real, so it is
            # taken off below the fastest mode, as the state space's g0 = 0 does
            h0, _ = _direct_static(prob.direct, _direct_f0(prob))
            if prob.direct.wk_row is not None:
                h0 = np.vstack([h0, np.zeros((1, h0.shape[1]))])
            h0 = h0[rows]
            sub = np.where(self.g0 == 0, h0, 0.0)
            rest = np.where(self.c0_zero, (h0 - sub).sum(axis=1), 0.0)
            sub[:, 0] += rest                     # a total DC gain (sum) classified zero
            self.dc_residue = sub

    def transfer(self, f):
        r"""Per-channel :math:`H(j2\pi f)`, shape (nodes, rows, channels).

        :math:`g_0 + sC(sI - A)^{-1}A^{-1}B + sE` below the fastest mode (no cancellation
        at low frequency, exact zero DC gains), :math:`D + C(sI-A)^{-1}B + sE` above; or,
        with ``direct``, the vehicle's exact :class:`_DirectFRF`.
        """
        out = np.empty((f.size, self.C.shape[0], self.prob.nch), complex)
        m = self.prob.nch
        if self.direct:           # nodes in extended precision (``node_eps``)
            for i in range(0, f.size, _CHUNK // 4):
                out[i:i + _CHUNK // 4] = self.prob.direct(f[i:i + _CHUNK // 4])[:, self.rows]
            if np.any(self.dc_residue):
                low = (2 * np.pi * np.asarray(f, float) <= self.w_top)[:, None, None]
                out -= np.where(low, self.dc_residue[None], 0.0)
            return out
        f = np.asarray(f, float)
        s = 2j * np.pi * f
        for i in range(0, f.size, _CHUNK):
            ss = s[i:i + _CHUNK]
            R = self.res(f[i:i + _CHUNK])
            low = self.g0 + ss[:, None, None] * R[:, :, :m]
            high = self.D + R[:, :, m:]
            hi = (np.abs(ss) > self.w_top)[:, None, None]
            out[i:i + _CHUNK] = np.where(hi, high, low) + ss[:, None, None] * self.E
        return out

    def terms(self, f, delay_split, sinc_split):
        """``[(T, alpha)]`` at nodes ``f`` (all in one mode), alpha (nodes, rows).

        ``f`` may be in extended precision (the transfer uses what it can of it)."""
        H = self.transfer(f)
        f = np.asarray(f, float)
        tau = self.prob.tau
        if self.prob.nch == 1:
            delay = [(0.0, np.abs(H[:, :, 0]) ** 2)]
        elif delay_split:
            delay = [(0.0, np.abs(H[:, :, 0]) ** 2 + np.abs(H[:, :, 1]) ** 2),
                     (tau, 2 * np.conj(H[:, :, 0]) * H[:, :, 1])]
        else:
            delay = [(0.0, np.abs(self._combined(H, f)) ** 2)]
        spec = self.spec
        if sinc_split:
            b = spec.var_scale / (4 * (np.pi * f * spec.dt) ** 4)
            dt = spec.dt
            road = [(0.0, 3 * b), (dt, -2 * b), (-dt, -2 * b), (2 * dt, b / 2),
                    (-2 * dt, b / 2)]
        else:
            road = [(0.0, spec.psd(f))]
        return [(T1 + T2, a1 * a2[:, None]) for T1, a1 in delay for T2, a2 in road]

    def _combined(self, H, f):
        r""":math:`H_f + H_r e^{-s\tau}` without cancellation of the DC gains."""
        s = 2j * np.pi * f
        tau = self.prob.tau
        e = np.exp(-s * tau)[:, None]
        if self.direct:       # exact FRFs: the state space's DC gains would not cancel them
            return H[:, :, 0] + H[:, :, 1] * e
        g0 = self.g0
        c0 = np.where(self.c0_zero, 0.0, g0[:, 0] + g0[:, 1])
        return (c0 + g0[:, 1] * np.expm1(-s * tau)[:, None] + (H[:, :, 0] - g0[:, 0])
                + (H[:, :, 1] - g0[:, 1]) * e)


def _filon_weights(a, b, T):
    r"""Weights :math:`W_{pi}` with :math:`\int_a^b \alpha(f) e^{-j2\pi fT} df \approx
    \sum_i W_{pi}\alpha(f_{pi})` (exact for the degree-15 interpolant of
    :math:`\alpha`), shape (panels, nodes)."""
    c, h = (a + b) / 2, (b - a) / 2
    if T == 0:
        return (h[:, None] * _GL_W[None, :]).astype(complex)
    kappa = 2 * np.pi * h * T
    J = scipy.special.spherical_jn(_K[None, :], np.abs(kappa)[:, None])
    sign = np.sign(kappa)[:, None] ** _K[None, :]
    coef = (2 * _K + 1) * (-1j) ** _K * sign * J                  # (panels, k)
    W = (coef @ _P.T) * _GL_W[None, :]                            # (panels, nodes)
    return W * (h * np.exp(-2j * np.pi * c * T))[:, None]


def _panel_integrals(integrand, a, b):
    r"""Integral, Legendre-tail error estimate and node-rounding error of every panel.

    Shapes (panels, rows). The node-rounding error :math:`4\epsilon b\max|\alpha|`
    bounds :math:`\sum_i W_i|\alpha'(f_i)|\,\epsilon f_i` (the nodes are only known
    to :math:`\epsilon f`); bisection does not reduce it. The nodes are formed in
    extended precision; :math:`\epsilon` is ``integrand.node_eps``: that of long double
    for the direct :math:`M, C, K` solves (which take the extended-precision nodes),
    that of double for the state-space forms (where it also stands for the rounding
    of the eigenvalues, :math:`\epsilon\|A\|`, which moves a pole by as much).
    """
    spec, tau = integrand.spec, integrand.prob.tau
    al, bl = a.astype(np.longdouble), b.astype(np.longdouble)
    f = ((bl - al)[:, None] / 2 * _GL_X_LD + (al + bl)[:, None] / 2)
    nrow = integrand.C.shape[0]
    val = np.zeros((a.size, nrow))
    err = np.zeros((a.size, nrow))
    nerr = np.zeros((a.size, nrow))
    dsplit = (a >= _split_at(tau)) if tau else np.zeros(a.size, bool)
    ssplit = (a >= _split_at(spec.dt)) if spec.dt else np.zeros(a.size, bool)
    for ds in (False, True):
        for sp in (False, True):
            sel = np.flatnonzero((dsplit == ds) & (ssplit == sp))
            if sel.size == 0:
                continue
            fs = f[sel].ravel()
            for T, alpha in integrand.terms(fs, ds, sp):
                al = alpha.reshape(sel.size, _NG, nrow)
                W = _filon_weights(a[sel], b[sel], T)
                val[sel] += np.real(np.einsum("pi,pir->pr", W, al))
                leg = np.einsum("ki,pir->pkr", _TO_LEG, al)
                tail = np.abs(leg[:, -1]) + np.abs(leg[:, -2])
                err[sel] += (b[sel] - a[sel])[:, None] * tail
                nerr[sel] += (4 * integrand.node_eps * b[sel][:, None]
                              * np.abs(al).max(axis=1))
    return val, err, nerr


class _QuadratureRefusal(ValueError):
    """The spectral quadrature cannot reach :data:`QUADRATURE_RTOL` (message: why)."""


def _quadrature_body(integrand, edges):
    """Adaptive composite integral over the panels of ``edges`` (bisection).

    Panels whose Legendre-tail estimate exceeds their share of the tolerance are
    bisected until the total is below :data:`QUADRATURE_RTOL` of every variance; the call
    refuses if the estimate stagnates, the panels exceed :data:`MAX_PANELS`, or the
    irreducible node-rounding error is too large (a resonance narrower than the
    resolution of double-precision frequencies).
    """
    a, b = edges[:-1], edges[1:]
    val, err, nerr = _panel_integrals(integrand, a, b)
    history = []
    reason = None
    while True:
        total = val.sum(axis=0)
        tol = QUADRATURE_RTOL * np.maximum(np.abs(total), np.finfo(float).tiny)
        rel = err.sum(axis=0) / tol
        if np.all(rel <= 1):
            break
        history.append(rel.max())
        if len(history) > 4 and history[-1] > 0.5 * history[-5]:
            reason = "the error estimate stopped decreasing"
            break
        bad = np.any(err > 0.5 * tol / a.size, axis=1)
        if a.size + bad.sum() > MAX_PANELS:
            reason = f"it needs more than {MAX_PANELS} panels"
            break
        mid = (a[bad] + b[bad]) / 2
        na = np.concatenate([a[bad], mid])
        nb = np.concatenate([mid, b[bad]])
        nv, ne, nn = _panel_integrals(integrand, na, nb)
        a, b = np.concatenate([a[~bad], na]), np.concatenate([b[~bad], nb])
        val, err = np.concatenate([val[~bad], nv]), np.concatenate([err[~bad], ne])
        nerr = np.concatenate([nerr[~bad], nn])
    node = nerr.sum(axis=0) / np.maximum(np.abs(total), np.finfo(float).tiny)
    if reason is None and np.all(node <= QUADRATURE_RTOL):
        return total
    rel = np.maximum(err.sum(axis=0) / np.maximum(np.abs(total), np.finfo(float).tiny), node)
    i = int(np.argmax(rel))
    raise _QuadratureRefusal(
        f"the spectral quadrature cannot reach {QUADRATURE_RTOL:g}: estimated relative error "
        f"{rel[i]:.2g} of the variance of {integrand.names[i]!r} with {a.size} panels "
        f"({reason or 'the frequencies themselves are rounded'}); "
        f"{_narrowest_mode(integrand.prob)}")


def _narrowest_mode(prob):
    """A description of the most lightly damped mode (the usual cause of a refusal)."""
    p = prob.poles[prob.poles.imag > 0]
    if p.size == 0:
        return "the system is too ill-conditioned for an exact RMS"
    zeta = np.abs(p.real) / np.abs(p)
    i = int(np.argmin(zeta))
    return (f"the most lightly damped mode, at {p[i].imag / (2 * np.pi):.6g} Hz, has damping "
            f"ratio {zeta[i]:.2g} (a resonance that narrow is not resolved: the "
            "quadrature reaches damping ratios of about 1e-7 on a state-space form and "
            "about 1e-8 by a vehicle's direct M, C, K solves)")


def _head(integrand, low, rows, spec, f_eps):
    r""":math:`\int_0^{f_\epsilon}` by the leading term :math:`|c_k|^2\omega^{2k}G(f)`."""
    k0, ck = low.k0[rows], low.ck[rows]
    expo = 2 * k0 + 1 - spec.w
    G = float(spec.psd(np.array([f_eps]))[0])
    with np.errstate(over="ignore", invalid="ignore"):
        head = ck**2 * (2 * np.pi) ** (2 * k0) * G * f_eps ** (2 * k0 + 1) / expo
    return np.where(ck == 0, 0.0, head)


def _tail(integrand, spec, f_b, rows):
    r""":math:`\int_{f_B}^\infty` of the asymptotic integrand (module docstring)."""
    prob = integrand.prob
    D, E, C = prob.Dc[rows], prob.Ec[rows], integrand.C
    CB = C @ prob.B
    const = np.sum(D**2, axis=1) - 2 * np.sum(E * CB, axis=1)
    rate = (2 * np.pi) ** 2 * np.sum(E**2, axis=1)
    if spec.dt is None:
        w = spec.w if spec.w_tail is None else spec.w_tail
        G = float(spec.psd(np.array([f_b]))[0])
        t0 = G * f_b / (w - 1) if w > 1 else np.inf
        t2 = G * f_b**3 / (w - 3) if w > 3 else np.inf
    else:                               # mean of sin^4 = 3/8; relative error O(1/(f_B dt))
        amp = 2 * spec.var_scale * 3 / (8 * np.pi**4 * spec.dt**4)
        t0, t2 = amp / (3 * f_b**3), amp / f_b
    with np.errstate(invalid="ignore"):
        return np.where(const != 0, const * t0, 0.0) + np.where(rate != 0, rate * t2, 0.0)


def _quadrature_variances(prob, rows, road, spec, band_hz, low, direct=False):
    """Variances of ``rows`` by the spectral quadrature (module docstring)."""
    integrand = _Integrand(prob, rows, spec, low, direct)
    f_top = _time_scales(prob, spec)[0]
    if band_hz is None:
        f_lo = 0.0
        f_hi = _F_B * f_top * (1.0 if spec.dt is None else max(1.0, 10.0 / (f_top * spec.dt)))
    else:
        f_lo, f_hi = band_hz
    edges = _edges(prob, spec, f_lo, f_hi)
    var = _quadrature_body(integrand, edges)
    if f_lo == 0:
        var = var + _head(integrand, low, rows, spec, edges[0])
    if band_hz is None:
        var = var + _tail(integrand, spec, f_hi, rows)
    return var


# ------------------------------------------------------------------ Sine road, assembly


def _sine_variances(prob, road, v, band):
    r"""Steady-state variance :math:`\frac{A^2}{2}|H_f + H_r e^{-j\omega_0\tau}|^2`."""
    n0 = 1.0 / road.wavelength
    if band is not None and not band[0] <= n0 <= band[1]:
        return np.zeros(len(prob.names))
    s = 2j * np.pi * v * n0
    n = prob.A.shape[0]
    X = np.linalg.solve(s * np.eye(n) - prob.A, prob.B.astype(complex)) if n else prob.B[:0]
    H = prob.D + prob.C @ X + s * prob.E
    h = H[:, 0] + (H[:, 1] * np.exp(-s * prob.tau) if prob.nch == 2 else 0.0)
    return road.amplitude**2 / 2 * np.abs(h) ** 2


def _result(names, var):
    """Output name -> RMS; tiny negative rounding of a zero variance becomes 0."""
    return {n: float(np.sqrt(max(x, 0.0))) for n, x in zip(names, var, strict=True)}


def stochastic_rms(model, road, speed, weighting=None, *, wheelbase=None, band=None,
                   method="auto", outputs=None):
    r"""Exact expected (stationary) RMS of every output on a random road.

    Parameters
    ----------
    model : vehicle model or control.StateSpace
        As for :func:`~halfcar_isd.road_response` (road inputs ``zr`` or
        ``zr_f``, ``zr_r``; rear delayed by :math:`\tau = (l_f + l_r)/v`).
    road : ISORoad, WhiteNoiseRoad or Sine
        A stationary road. For :class:`~halfcar_isd.WhiteNoiseRoad` the result is
        the time average over its (cyclostationary) sample period; for
        :class:`~halfcar_isd.Sine` it is the steady-state RMS
        :math:`\frac{A}{\sqrt2}|H_f(j\omega_0) + H_r(j\omega_0) e^{-j\omega_0\tau}|`,
        :math:`\omega_0 = 2\pi v/\lambda`.
    speed : float
        Vehicle speed, m/s (a real scalar > 0).
    weighting : {None, 'Wk'}
        ``'Wk'`` adds ``'body_acc_wk'``: the ISO 2631-1 :math:`W_k`-weighted body
        acceleration (:mod:`halfcar_isd.analysis.weighting`), m/s^2.
    outputs : str or sequence of str, optional
        Only these outputs (default: every output of the model, plus
        ``'body_acc_wk'`` with ``weighting='Wk'``). The others are not computed at all,
        so an output that cannot be computed exactly (say, the velocity of a barely
        damped mode) does not make the call refuse the ones asked for.
    wheelbase : float, optional
        :math:`L` in m for a bare ``StateSpace`` with two road inputs.
    band : (float, float), optional
        Spatial-frequency band :math:`0 \le n_1 < n_2` (cycles/m) to integrate over
        instead of the whole axis, e.g. the band of a generated profile (quadrature;
        a band from 0 keeps the infinite outputs infinite). A Sine road counts if its
        spatial frequency :math:`1/\lambda` lies in the band.
    method : {'auto', 'lyapunov', 'quadrature'}
        ``'auto'``: Lyapunov for ISO roads with waviness 2 (whole axis), quadrature
        otherwise and for outputs the Lyapunov path cannot take (the pitch angle) or
        cannot solve to :data:`LYAPUNOV_RTOL`. ``'lyapunov'`` raises instead of falling
        back.

    Returns
    -------
    dict
        Output name -> expected RMS (SI unit of the output); ``inf`` for outputs whose
        RMS is infinite on this road (see the module docstring).

    Raises
    ------
    TypeError
        A road that is not stationary, a non-scalar speed, arguments of the wrong type.
    ValueError
        Invalid values; a system that is not asymptotically stable; a result that
        cannot be computed exactly (the message names the cause).

    Examples
    --------
    A mass on a spring from the road and a (skyhook) damper to the ground, on an ISO
    road (white road velocity): the closed form is
    :math:`\sigma_{\ddot z}^2 = q\,\omega_n^3 / (4\zeta)`,
    :math:`q = 2\pi^2 n_0^2 G_d(n_0) v`.

    >>> import control as ct
    >>> from halfcar_isd.roads.road import ISORoad
    >>> k, c, m = 4e4, 2e3, 400.0
    >>> sdof = ct.ss([[0, 1], [-k / m, -c / m]], [[0], [k / m]],
    ...              [[-k / m, -c / m]], [[k / m]], inputs=['zr'], outputs=['acc'])
    >>> out = stochastic_rms(sdof, ISORoad('C'), speed=20.0)
    >>> wn, zeta, q = (k / m) ** 0.5, c / (2 * (k * m) ** 0.5), ISORoad('C').velocity_intensity(20)
    >>> round(out['acc'] / (q * wn**3 / (4 * zeta)) ** 0.5, 6)
    1.0
    """
    args = check_arguments(road, speed, weighting, band, method)
    outputs = _requested(outputs)
    if isinstance(road, TwoTrackRoad):
        out = _result(*_two_track_variances(model, road, args, wheelbase, outputs))
    elif _road_sides(model) is not None:
        raise TypeError(f"{type(model).__name__} has left and right road inputs: give a "
                        f"TwoTrackRoad (e.g. TwoTrackRoad({road!r}, track_width, "
                        "coherence='isotropic')); coherence=1.0 drives both tracks alike")
    else:
        prob = _identify(model, wheelbase, args.speed, args.weighting, outputs)
        if isinstance(road, Sine):
            out = _result(prob.names, _sine_variances(prob, road, args.speed, args.band))
        else:
            out = _result(prob.names, _variances(prob, road, args))
    if outputs is not None:                # only what was asked for, in that order
        out = {n: out[n] for n in outputs}
    return out


def _variances(prob, road, args):
    """Variances of every output of an identified problem on a stationary road."""
    spec = _spectrum(road, args.speed)
    K = max(1, math.ceil((spec.w - 1) / 2))
    low = _low_frequency(prob, K, spec.w)
    finite = _finite_outputs(prob, road, args.band, low)
    var = np.full(len(prob.names), np.inf)
    todo = finite.copy()
    # a vehicle whose state space is too sensitive to its own rounding is integrated
    # with exact direct solves of Z(w) instead (quadrature only)
    direct = prob.direct is not None and _rounding_sensitivity(prob, low, finite) > \
        QUADRATURE_RTOL
    if direct and args.method == "lyapunov":
        raise ValueError("method='lyapunov': the state-space form of this model is too "
                         "sensitive to rounding for the Lyapunov path (estimated relative "
                         "error above 1e-10); use method='auto'")
    if isinstance(road, _ChannelRoad) and road.constant is not None:
        lyap_road, q_scale = road.two.road, road.constant      # a scaled ISO road
    else:
        lyap_road, q_scale = road, 1.0
    use_lyap = (isinstance(lyap_road, ISORoad) and lyap_road.waviness == 2.0
                and args.band is None and args.method != "quadrature" and not direct)
    if use_lyap:
        rows = np.flatnonzero(finite & low.dc_zero & ~np.any(prob.Ec != 0, axis=1))
        if rows.size:
            try:
                var[rows] = _lyapunov_variances(
                    prob, rows, q_scale * lyap_road.velocity_intensity(args.speed))
                todo[rows] = False
            except _LyapunovFailure as exc:
                if args.method == "lyapunov":
                    raise ValueError(f"method='lyapunov': {exc}") from None
    rows = np.flatnonzero(todo)
    if rows.size:
        band_hz = None if args.band is None else (args.band[0] * args.speed,
                                                  args.band[1] * args.speed)
        try:
            var[rows] = _quadrature_variances(prob, rows, road, spec, band_hz, low, direct)
        except _QuadratureRefusal:
            # a resonance too narrow for the state-space form (its nodes and poles are
            # only known to double precision): a vehicle's exact M, C, K solves take the
            # nodes in extended precision
            if direct or prob.direct is None:
                raise
            var[rows] = _quadrature_variances(prob, rows, road, spec, band_hz, low, True)
    return var


# ------------------------------------------------------------------ two-track roads


def _road_sides(model):
    """``road_layout()`` of a model with left/right road inputs, else ``None``."""
    layout = getattr(model, "road_layout", None)
    if callable(layout):
        lay = tuple(layout())
        if any(side is not None for _, _, side in lay):
            return lay
        return None
    names = list(getattr(model, "input_labels", None) or [])
    if {"zr_fl", "zr_fr", "zr_rl", "zr_rr"} <= set(names):
        return "bare"
    return None


class _TrackChannel:
    """A vehicle-like view of one two-track channel: its direct model, with the road
    columns of each left/right pair added (sum) or subtracted (difference)."""

    params = None
    is_scalar = True

    def __init__(self, mck):
        self._mck = mck

    def matrices(self):
        return self._mck


def _combine_columns(mat, pairs, sign, rest):
    cols = [mat[..., li] + sign * mat[..., ri] for li, ri in pairs]
    return np.concatenate([np.stack(cols, -1), mat[..., rest]], -1)


_TEST_W = np.geomspace(1e-3, 1e5, 170)     # rad/s (w = 0 would be singular for some struts)


def _silent_rows(H, pairs, sign):
    r"""Outputs that a channel cannot excite: :math:`|H_L \pm H_R| \le 10^{-12}
    (|H_L| + |H_R|)` at every test frequency (the symmetry of the vehicle makes them
    exactly zero; what is left is rounding). ``H`` has shape (..., nw, p, m) (a leading
    grid shape gives one answer per model, shape (..., p))."""
    silent = np.ones(H.shape[:-3] + H.shape[-2:-1], bool)
    for li, ri in pairs:
        comb = np.abs(H[..., li] + sign * H[..., ri]).max(axis=-2)
        size = (np.abs(H[..., li]) + np.abs(H[..., ri])).max(axis=-2)
        silent &= comb <= 1e-12 * size
    return silent


def _channel_models(model, road, wheelbase):
    r"""The sum and difference channels of a vehicle with left/right road inputs.

    Returns ``[(channel, wheelbase), ...]`` for signs +1, -1; each channel has the road
    inputs ``zr`` (one axle) or ``zr_f``, ``zr_r`` (two axles, delayed by their
    distance) and the other inputs unchanged.
    """
    import control as ct

    layout = _road_sides(model)
    if layout == "bare":
        names = list(model.input_labels)
        if wheelbase is None:
            raise TypeError("a bare StateSpace with inputs zr_fl, zr_fr, zr_rl, zr_rr needs "
                            "wheelbase=lf+lr (m)")
        wheelbase = check_scalar("wheelbase lf+lr", wheelbase, "m", positive=True)
        layout = (("zr_fl", 0.0, "left"), ("zr_fr", 0.0, "right"),
                  ("zr_rl", wheelbase, "left"), ("zr_rr", wheelbase, "right"))
    elif layout is None:
        raise TypeError(f"a TwoTrackRoad needs a vehicle with left and right road inputs "
                        f"(FullCar, a Vehicle with tire sides); got {type(model).__name__}")
    elif wheelbase is not None:
        raise ValueError("wheelbase applies only to a bare StateSpace (models know theirs)")
    tracks = getattr(model, "track_widths", None)
    if callable(tracks):
        for t in tracks():
            if abs(t - road.track_width) > 1e-9 * road.track_width:
                raise ValueError(
                    f"the road's track_width = {road.track_width:g} m differs from the "
                    f"vehicle's track {t:g} m: the wheels must run in the two tracks "
                    "(use TwoTrackRoad(..., track_width=2*tf) with tf == tr)")
    xs = sorted({x for _, x, _ in layout})
    if len(xs) > 2:
        raise NotImplementedError("stochastic_rms handles at most two axles on a two-track "
                                  f"road; this vehicle has road inputs at x = {xs} m")
    names = [n for n, _, _ in layout]
    by = {(x, side): n for n, x, side in layout}
    if any(side is None for _, _, side in layout) or len(by) != 2 * len(xs):
        raise ValueError("every axle on a two-track road needs one left and one right road "
                         f"input; layout: {layout}")
    pairs_names = [(by[(x, "left")], by[(x, "right")]) for x in xs]
    L = xs[-1] - xs[0] if len(xs) == 2 else None
    road_names = ["zr_f", "zr_r"] if len(xs) == 2 else ["zr"]
    out = []
    if _road_sides(model) == "bare" or isinstance(model, ct.StateSpace):
        inputs = list(model.input_labels)      # (a closed loop carries its road_layout)
        pairs = [(inputs.index(a), inputs.index(b)) for a, b in pairs_names]
        rest = [i for i, n in enumerate(inputs) if n not in names]
        A, C = np.asarray(model.A, float), np.asarray(model.C, float)
        n = A.shape[0]
        H = np.stack([C @ np.linalg.solve(1j * w * np.eye(n) - A, np.asarray(model.B, float))
                      for w in _TEST_W]) + np.asarray(model.D, float)
        for sign in (1, -1):
            B = _combine_columns(np.asarray(model.B, float), pairs, sign, rest)
            D = _combine_columns(np.asarray(model.D, float), pairs, sign, rest)
            silent = _silent_rows(H, pairs, sign)
            Cs, D = C.copy(), D.copy()
            Cs[silent], D[silent] = 0.0, 0.0
            sys = ct.ss(A, B, Cs, D, inputs=road_names + [inputs[i] for i in rest],
                        outputs=list(model.output_labels))
            out.append((sys, L))
        return out
    if not model.is_scalar:
        raise ValueError("stochastic_rms needs a model with scalar parameters; this one "
                         "holds arrays (a grid): evaluate one point at a time")
    mck = model.matrices()
    return [(_TrackChannel(ch), L) for ch in _channel_mcks(mck, pairs_names, road_names)]


def _channel_mcks(mck, pairs_names, road_names, outputs=None, omega=_TEST_W):
    r"""The sum and difference channels (signs +1, -1) of a direct model ``mck``.

    Each left/right pair ``pairs_names`` of road columns of :math:`B_k, B_c, D_d, D_v`
    becomes one column (left :math:`\pm` right) named by ``road_names``; the other
    inputs are kept. Output rows that a channel cannot excite (:func:`_silent_rows`)
    are set exactly to zero. ``mck`` may hold a grid (one test per model); ``outputs``
    (names) limits the test to those rows (the others are left as they are); ``omega``
    (rad/s) are the test frequencies.
    """
    from dataclasses import replace

    inputs = list(mck.inputs)
    names = {n for pair in pairs_names for n in pair}
    pairs = [(inputs.index(a), inputs.index(b)) for a, b in pairs_names]
    rest = [i for i, n in enumerate(inputs) if n not in names]
    test = list(mck.outputs) if outputs is None else list(outputs)
    rows_t = [list(mck.outputs).index(n) for n in test]
    H = mck.frf(omega, inputs=[inputs[i] for p in pairs for i in p], outputs=test)
    local = [(2 * k, 2 * k + 1) for k in range(len(pairs))]
    out = []
    for sign in (1, -1):
        silent = np.zeros(mck.shape + (len(mck.outputs),), bool)
        silent[..., rows_t] = _silent_rows(H, local, sign)
        rows = {f: np.where(silent[..., None], 0.0, np.asarray(getattr(mck, f)))
                for f in ("Cd", "Cv", "Ca")}
        cols = {f: _combine_columns(np.asarray(getattr(mck, f)), pairs, sign, rest)
                for f in ("Bk", "Bc", "Dd", "Dv")}
        for f in ("Dd", "Dv"):
            cols[f] = np.where(silent[..., None], 0.0, cols[f])
        out.append(replace(mck, **rows, **cols,
                           inputs=tuple(road_names + [inputs[i] for i in rest])))
    return out


def _two_track_variances(model, road, args, wheelbase, outputs=None):
    r"""Variances on a :class:`~halfcar_isd.TwoTrackRoad`: the sum channel on
    :math:`G_d(1 + \gamma)/2` plus the difference channel on :math:`G_d(1 - \gamma)/2`
    (uncorrelated, :mod:`halfcar_isd.roads.twotrack`)."""
    names, total = None, None
    for (channel, L), sign in zip(_channel_models(model, road, wheelbase), (1, -1),
                                  strict=True):
        croad = _ChannelRoad(road, sign)
        if croad.constant == 0.0:
            continue                      # coherence +-1: this channel carries nothing
        prob = _identify(channel, L, args.speed, args.weighting, outputs)
        var = _variances(prob, croad, args)
        names = prob.names
        total = var if total is None else total + var
    return names, total
