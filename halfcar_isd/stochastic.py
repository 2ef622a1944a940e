r"""Exact expected RMS responses to stationary random roads.

Front/rear split
    With road inputs :math:`z_f(t) = z(vt)` and :math:`z_r(t) = z(vt - L) = z_f(t - \tau)`,
    :math:`\tau = L/v`, every output is :math:`y(t) = y_f(t) + y_r(t - \tau)` with
    :math:`y_f = G_f z_f` and :math:`y_r = G_r z_f`. Its variance is

    .. math::

        E[y^2] = \int_0^\infty \left| G_f(j\omega) + G_r(j\omega)\, e^{-j\omega\tau}
        \right|^2 G(f)\, df
        = E[y_f^2] + E[y_r^2] + 2\,E[y_f(t)\, y_r(t - \tau)],

    :math:`\omega = 2\pi f`, :math:`G(f)` the one-sided temporal road PSD. The cross term
    (the front/rear cross-spectrum through the delay) is kept exactly; no Pade
    approximation is used.

Lyapunov path (ISO 8608 road with waviness :math:`w = 2`)
    The road *velocity* :math:`\dot z_f` is white with two-sided intensity
    :math:`q = 2\pi^2 n_0^2 G_d(n_0) v`. Every output whose DC gain from both road
    inputs vanishes has the proper transfer function :math:`G(s)/s =
    C (sI - A)^{-1} \tilde B` from road velocity, :math:`\tilde B = A^{-1} B` (since
    :math:`G(0) = D - C A^{-1} B = 0`). With :math:`A P_{ab} + P_{ab} A^T + q \tilde B_a
    \tilde B_b^T = 0` (three Lyapunov/Sylvester solves) the stationary variances are

    .. math::

        E[y^2] = C (P_{ff} + P_{rr}) C^T + 2\, C\, e^{A\tau} P_{fr}\, C^T,

    the last term being the cross-covariance :math:`E[x_f(t) x_r(t-\tau)^T] =
    e^{A\tau} P_{fr}` at lag :math:`\tau`. Exact, one matrix exponential.

Spectral quadrature (any other stationary road, and the independent check)
    Composite 16-point Gauss-Legendre quadrature of the integral above on panels no
    wider than a quarter period of :math:`\cos\omega\tau`, refined around every mode
    and dyadically towards :math:`f = 0`, up to :math:`f_B = 200 f_{max}` (fastest mode);
    beyond :math:`f_B` the transfer functions equal their feedthrough :math:`D` and
    the tail is :math:`(D_f^2 + D_r^2)\int_{f_B}^\infty G\,df`, known in closed form.

Outputs with infinite RMS
    On an ISO road with :math:`w \ge 1` the road displacement itself has no finite
    variance: displacements with a nonzero DC gain (``zs``, ``zu_f``, ``zu_r``) have
    infinite RMS and are reported as ``inf``. The pitch angle ``theta`` has DC gains
    :math:`\pm 1/L` that cancel (it sees the road *difference*
    :math:`z(x) - z(x - L)`), so it is finite for :math:`w < 3` (quadrature).
    Similarly a direct feedthrough (the tire load :math:`k_t z_r`) needs :math:`w > 1`.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ._validate import check_value
from .response import _road_plant
from .road import ISORoad, Sine, WhiteNoiseRoad
from .weighting import wk_filter, wk_response

__all__ = ["stochastic_rms"]

_GL_X, _GL_W = np.polynomial.legendre.leggauss(16)


def _arrays(sys):
    return tuple(np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))


def _append_wk(A, B, C, D, row):
    """Append the output Wk * (C[row] x) (the feedthrough D is not used)."""
    W = wk_filter()
    Aw, Bw, Cw, Dw = _arrays(W)
    n, nw = A.shape[0], Aw.shape[0]
    A2 = np.block([[A, np.zeros((n, nw))], [Bw @ C[[row]], Aw]])
    B2 = np.vstack([B, np.zeros((nw, B.shape[1]))])
    C2 = np.block([[C, np.zeros((C.shape[0], nw))], [Dw @ C[[row]], Cw]])
    D2 = np.vstack([D, np.zeros((1, D.shape[1]))])
    return A2, B2, C2, D2


def _frf(A, B, C, D, s):
    r"""H(s) for an array of Laplace points: shape (len(s), nout, nin).

    Modal form :math:`H = D + \sum_i r_i / (s - \lambda_i)`, with a direct solve of
    :math:`(sI - A) X = B` when the eigenvectors are ill-conditioned.
    """
    lam, V = np.linalg.eig(A)
    if np.linalg.cond(V) < 1e8:
        CV = C @ V
        WB = np.linalg.solve(V, B)
        G = 1.0 / (s[:, None] - lam[None, :])            # (nf, n)
        return D + (G[:, None, :] * CV[None]) @ WB
    n = A.shape[0]
    M = s[:, None, None] * np.eye(n) - A
    X = np.linalg.solve(M, np.broadcast_to(B, (s.size, *B.shape)).astype(complex))
    return D + C @ X


def _panels(A, tau, f_lo, f_hi, extra_width=np.inf):
    r"""Gauss-Legendre nodes and weights (Hz) on [f_lo, f_hi].

    Uniform panels no wider than a quarter of the fastest mode frequency and a quarter
    period of :math:`\cos\omega\tau` up to 20 times the fastest mode, geometric
    (ratio 1.1) beyond, dyadic towards 0 and refined around every pole; no panel wider
    than ``extra_width``.
    """
    lam = np.linalg.eigvals(A)
    ftop = float(np.max(np.abs(lam))) / (2 * np.pi)
    h = min(ftop / 4, extra_width, 0.25 / tau if tau > 0 else np.inf)
    f_mid = min(f_hi, max(f_lo, 20 * ftop))
    pts = [np.arange(f_lo, f_mid, h), [f_mid, f_hi]]
    if f_hi > f_mid:
        geo = f_mid * 1.1 ** np.arange(1, int(np.log(f_hi / f_mid) / np.log(1.1)) + 1)
        if np.isfinite(extra_width):
            geo = np.unique(np.concatenate([geo, np.arange(f_mid, f_hi, extra_width)]))
        pts.append(geo)
    if f_lo <= 0:
        pts.append(h * 2.0 ** -np.arange(1, 50))
    for p in lam[lam.imag > 0]:
        fi, gi = p.imag / (2 * np.pi), abs(p.real) / (2 * np.pi)
        pts.append(fi + gi * np.array([-8, -4, -2, -1, -0.5, -0.25, 0, 0.25, 0.5, 1, 2, 4, 8]))
    for p in lam[lam.imag == 0]:
        pts.append(abs(p.real) / (2 * np.pi) * np.array([0.25, 0.5, 1.0, 2.0, 4.0]))
    e = np.unique(np.concatenate(pts))
    e = e[(e >= f_lo) & (e <= f_hi)]
    a, b = e[:-1, None], e[1:, None]
    f = (0.5 * (b - a) * _GL_X + 0.5 * (a + b)).ravel()
    w = (0.5 * (b - a) * _GL_W).ravel()
    return f, w


def _quadrature_var(A, B, C, D, front, rear, tau, psd, tail, band=None, wk_row=None,
                    extra_width=np.inf, E=None, rate_tail=None):
    r"""Variance of each output by spectral quadrature (see module docstring).

    ``E`` (rows of C by inputs) is the road-rate feedthrough of damped tires: it adds
    :math:`s(E_f + E_r e^{-s\tau})` to the transfer function, and ``rate_tail(f)`` =
    :math:`\int_f^\infty (2\pi f')^2 G(f')\,df'` closes its tail.
    """
    cols = [front] if rear is None else [front, rear]
    Bs, Ds = B[:, cols], D[:, cols]
    Es = np.zeros_like(Ds) if E is None else E[:, cols]
    lam_top = float(np.max(np.abs(np.linalg.eigvals(A)))) / (2 * np.pi)
    if band is None:
        f_lo, f_hi = 0.0, 200.0 * lam_top
    else:
        f_lo, f_hi = band
    f, w = _panels(A, tau, f_lo, f_hi, extra_width)
    var = np.zeros(C.shape[0] + (wk_row is not None))
    # H(s) = H(0) + s C (sI - A)^{-1} A^{-1} B: no cancellation at low frequency, and
    # DC gains that vanish in theory are set to exactly zero
    Xs = np.linalg.solve(A, Bs)
    g0 = Ds - C @ Xs
    scale = np.abs(Ds).sum(axis=1) + np.abs(C) @ np.abs(Xs).sum(axis=1)
    g0[np.abs(g0) <= 1e-9 * scale[:, None]] = 0.0
    c0 = g0.sum(axis=1)
    c0[np.abs(c0) <= 1e-9 * scale] = 0.0
    chunk = 20000
    for i in range(0, f.size, chunk):
        fs, ws = f[i:i + chunk], w[i:i + chunk]
        s = 2j * np.pi * fs
        Hs = s[:, None, None] * _frf(A, Xs, C, np.zeros_like(Ds), s)
        if rear is None:
            Ht = g0[:, 0] + Hs[:, :, 0] + s[:, None] * Es[:, 0]
        else:
            e = np.exp(-s * tau)[:, None]
            Ht = c0 + g0[:, 1] * np.expm1(-s * tau)[:, None] + Hs[:, :, 0] + Hs[:, :, 1] * e
            Ht = Ht + s[:, None] * (Es[:, 0] + Es[:, 1] * e)
        if wk_row is not None:
            Ht = np.concatenate([Ht, (Ht[:, wk_row] * wk_response(s))[:, None]], axis=1)
        var += (np.abs(Ht) ** 2 * (psd(fs) * ws)[:, None]).sum(axis=0)
    if band is None:
        d2 = np.sum(Ds**2, axis=1)
        if wk_row is not None:
            d2 = np.append(d2, 0.0)
        e2 = np.sum(Es**2, axis=1)
        if wk_row is not None:
            e2 = np.append(e2, 0.0)
        with np.errstate(invalid="ignore"):
            var = var + np.where(d2 > 0, d2 * tail(f_hi), 0.0)
            if np.any(e2 > 0):
                var = var + np.where(e2 > 0, e2 * rate_tail(f_hi), 0.0)
    return var


def _dc_terms(A, B, C, D, front, rear, tau):
    """Low-frequency expansion of G_f(s) + G_r(s) e^{-s tau} = c0 + c1 s + O(s^2)."""
    X = np.linalg.solve(A, B)
    X2 = np.linalg.solve(A, X)
    g0 = D - C @ X          # DC gains
    g1 = -C @ X2            # first derivatives at s = 0
    scale = np.abs(D).sum(axis=1) + np.abs(C) @ np.abs(X).sum(axis=1)
    c0 = g0[:, front] + (g0[:, rear] if rear is not None else 0.0)
    c1 = g1[:, front] + (g1[:, rear] - tau * g0[:, rear] if rear is not None else 0.0)
    tol = 1e-9 * np.maximum(scale, np.finfo(float).tiny)
    zero_dc = np.all(np.abs(g0[:, [front] + ([rear] if rear is not None else [])])
                     <= tol[:, None], axis=1)
    return np.abs(c0) <= tol, np.abs(c1) <= 1e-9 * np.maximum(
        np.abs(C) @ np.abs(X2).sum(axis=1) + tau * scale, np.finfo(float).tiny), zero_dc


def _lyapunov_var(A, B, C, front, rear, tau, q):
    X = np.linalg.solve(A, B)
    bf = X[:, [front]]
    P = scipy.linalg.solve_continuous_lyapunov(A, -q * (bf @ bf.T))
    var = np.einsum("ij,jk,ik->i", C, P, C)
    if rear is not None:
        br = X[:, [rear]]
        Prr = scipy.linalg.solve_continuous_lyapunov(A, -q * (br @ br.T))
        Pfr = scipy.linalg.solve_continuous_lyapunov(A, -q * (bf @ br.T))
        E = scipy.linalg.expm(A * tau)
        var = var + np.einsum("ij,jk,ik->i", C, Prr, C)
        var = var + 2 * np.einsum("ij,jk,ik->i", C, E @ Pfr, C)
    return var


def stochastic_rms(model, road, speed, weighting=None, *, wheelbase=None, band=None,
                   method="auto"):
    r"""Exact expected (stationary) RMS of every output on a random road.

    Parameters
    ----------
    model : vehicle model or control.StateSpace
        As for :func:`~halfcar_isd.response.road_response` (road inputs ``zr`` or
        ``zr_f``, ``zr_r``; rear delayed by :math:`\tau = (l_f + l_r)/v`).
    road : ISORoad, WhiteNoiseRoad or Sine
        A stationary road. For :class:`~halfcar_isd.road.WhiteNoiseRoad` the result is
        the time average over its (cyclostationary) sample period; for
        :class:`~halfcar_isd.road.Sine` it is the steady-state RMS
        :math:`\frac{A}{\sqrt2}|G_f(j\omega_0) + G_r(j\omega_0) e^{-j\omega_0\tau}|`,
        :math:`\omega_0 = 2\pi v/\lambda`.
    speed : float
        Vehicle speed, m/s (> 0).
    weighting : {None, 'Wk'}
        ``'Wk'`` adds ``'body_acc_wk'``: the ISO 2631-1 :math:`W_k`-weighted body
        acceleration (:mod:`halfcar_isd.weighting`), m/s^2.
    wheelbase : float, optional
        :math:`L` in m for a bare ``StateSpace`` with two road inputs.
    band : (float, float), optional
        Spatial-frequency band (cycles/m) to integrate over instead of the whole
        axis, e.g. the band of a generated profile (quadrature).
    method : {'auto', 'lyapunov', 'quadrature'}
        ``'auto'``: Lyapunov for ISO roads with waviness 2 (whole axis), quadrature
        otherwise.

    Returns
    -------
    dict
        Output name -> expected RMS (SI unit of the output); ``inf`` for outputs whose
        RMS is infinite on this road (displacements with a nonzero DC gain on an ISO
        road, see the module docstring).

    Examples
    --------
    A mass on a spring from the road and a (skyhook) damper to the ground, on an ISO
    road (white road velocity): the closed form is
    :math:`\sigma_{\ddot z}^2 = q\,\omega_n^3 / (4\zeta)`,
    :math:`q = 2\pi^2 n_0^2 G_d(n_0) v`.

    >>> import control as ct
    >>> from halfcar_isd.road import ISORoad
    >>> k, c, m = 4e4, 2e3, 400.0
    >>> sdof = ct.ss([[0, 1], [-k / m, -c / m]], [[0], [k / m]],
    ...              [[-k / m, -c / m]], [[k / m]], inputs=['zr'], outputs=['acc'])
    >>> out = stochastic_rms(sdof, ISORoad('C'), speed=20.0)
    >>> wn, zeta, q = (k / m) ** 0.5, c / (2 * (k * m) ** 0.5), ISORoad('C').velocity_intensity(20)
    >>> round(out['acc'] / (q * wn**3 / (4 * zeta)) ** 0.5, 6)
    1.0
    """
    plant = _road_plant(model, wheelbase)
    v = check_value("speed", speed, "m/s", positive=True)
    if weighting not in (None, "Wk"):
        raise ValueError(f"weighting must be None or 'Wk'; got {weighting!r}")
    if method not in ("auto", "lyapunov", "quadrature"):
        raise ValueError(f"method must be 'auto', 'lyapunov' or 'quadrature'; got {method!r}")
    if not isinstance(road, (ISORoad, WhiteNoiseRoad, Sine)):
        raise TypeError(
            f"stochastic_rms needs a stationary road (ISORoad, WhiteNoiseRoad or Sine); got "
            f"{road!r}: simulate it with road_response() instead"
        )
    A, B, C, D = _arrays(plant.sys)
    E = np.asarray(plant.E, dtype=float)
    rate = np.any(E[:, plant.road_cols] != 0, axis=1)   # outputs fed by the road velocity
    names = list(plant.sys.output_labels)
    if np.max(np.linalg.eigvals(A).real) >= 0:
        raise ValueError("the system is not asymptotically stable: no stationary RMS")
    front, rear, tau = plant.front, plant.rear, plant.delay(v)
    wk_row = None
    if weighting == "Wk":
        if "body_acc" not in names:
            raise ValueError(f"weighting='Wk' needs an output 'body_acc'; outputs: {names}")
        wk_row = names.index("body_acc")
    out_names = names + (["body_acc_wk"] if wk_row is not None else [])

    if isinstance(road, Sine):
        w0 = 2 * np.pi * v / road.wavelength
        s = np.array([1j * w0])
        H = _frf(A, B, C, D, s)[0] + s[0] * E
        h = H[:, front] + (H[:, rear] * np.exp(-s[0] * tau) if rear is not None else 0.0)
        if wk_row is not None:
            h = np.append(h, h[wk_row] * wk_response(s)[0])
        return dict(zip(out_names, map(float, road.amplitude / np.sqrt(2) * np.abs(h)),
                        strict=True))

    nband = None
    if band is not None:
        n1 = check_value("band lower limit", band[0], "cycles/m")
        n2 = check_value("band upper limit", band[1], "cycles/m", positive=True)
        if n2 <= n1:
            raise ValueError(f"band must satisfy n1 < n2 (cycles/m); got {band!r}")
        nband = (n1 * v, n2 * v)

    use_lyap = (isinstance(road, ISORoad) and road.waviness == 2.0 and band is None
                and method != "quadrature")
    if method == "lyapunov" and not use_lyap:
        raise ValueError("method='lyapunov' needs an ISORoad with waviness 2 and band=None")

    # which outputs are finite?
    c0_zero, c1_zero, dc_zero = _dc_terms(A, B, C, D, front, rear, tau)
    finite = np.ones(len(names), bool)
    if isinstance(road, ISORoad) and band is None:
        w = road.waviness
        low_ok = np.where(c0_zero, np.where(c1_zero, w < 5, w < 3), w < 1)
        cols = [front] + ([rear] if rear is not None else [])
        high_ok = (w > 1) | np.all(D[:, cols] == 0, axis=1)
        finite = low_ok & high_ok & ((w > 3) | ~rate)   # |s E|^2 G(f) ~ f^(2-w)
    if wk_row is not None:
        finite = np.append(finite, finite[wk_row])

    if isinstance(road, WhiteNoiseRoad):
        psd = road.psd_temporal
        tail = road.temporal_tail
        rate_tail = road.temporal_rate_tail
        width = 0.5 / road.dt
    else:
        def psd(f):
            return road.psd_temporal(f, v)

        def tail(f):
            return road.temporal_tail(f, v)

        def rate_tail(f):
            return road.temporal_rate_tail(f, v)
        width = np.inf

    var = np.full(len(out_names), np.inf)
    need_quad = finite.copy()
    if use_lyap:
        sel = dc_zero & ~rate
        Ay, By, Cy = A, B, C
        if wk_row is not None:
            Ay, By, Cy, _ = _append_wk(A, B, C, D, wk_row)
            sel = np.append(sel, sel[wk_row])
        lv = _lyapunov_var(Ay, By, Cy, front, rear, tau, road.velocity_intensity(v))
        var[sel & finite] = lv[sel & finite]
        need_quad = finite & ~sel
    if np.any(need_quad):
        rows = np.flatnonzero(need_quad[:len(names)])
        wk_sel = None
        if wk_row is not None and need_quad[-1]:
            rows = np.union1d(rows, [wk_row])
            wk_sel = int(np.flatnonzero(rows == wk_row)[0])
        qv = _quadrature_var(A, B, C[rows], D[rows], front, rear, tau, psd, tail, band=nband,
                             wk_row=wk_sel, extra_width=width, E=E[rows],
                             rate_tail=rate_tail)
        full = np.full(len(out_names), np.nan)
        full[rows] = qv[:rows.size]
        if wk_sel is not None:
            full[-1] = qv[-1]
        var[need_quad] = full[need_quad]
    return {n: float(np.sqrt(max(x, 0.0))) for n, x in zip(out_names, var, strict=True)}
