r"""Passive realisability of an admittance, and the best passive catalogue layout.

Positive-real test (Brune; Bott-Duffin: every positive-real function is the admittance
of a network of springs, dampers and inerters, Smith 2002). A real rational
:math:`Y(s) = n(s)/d(s)` (common factors cancelled) is positive real if and only if

1. :math:`Y` is analytic in the open right half plane (no pole with
   :math:`\mathrm{Re}\,p > 0`);
2. poles on the imaginary axis, including :math:`s = 0` (a spring, :math:`k/s`) and
   :math:`s = \infty` (an inerter, :math:`bs`), are simple with real positive residues;
3. :math:`\mathrm{Re}\,Y(j\omega) \ge 0` for every :math:`\omega`. With
   :math:`\mathrm{Re}\,Y(j\omega) = \mathrm{Re}[n(j\omega)\,d(-j\omega)] / |d(j\omega)|^2`,
   the numerator is an even polynomial :math:`P(x)`, :math:`x = \omega^2`, and the
   condition is :math:`P(x) \ge 0` for all :math:`x \ge 0`. It is decided exactly: the
   real non-negative roots of :math:`P` (eigenvalues of its companion matrix,
   :func:`numpy.roots`) split :math:`[0, \infty)` into intervals on which :math:`P` has
   one sign; :math:`P` is evaluated at one interior point of each interval and at the
   leading coefficient (the sign at infinity). No frequency sampling decides it.

A rounding tolerance ``rtol`` (relative to the size of the terms) separates "zero" from
"negative" and "on the axis" from "in the right half plane".
"""

from __future__ import annotations

from dataclasses import dataclass, field

import control as ct
import numpy as np
import scipy.optimize

__all__ = ["PassiveFit", "admittance_values", "is_positive_real", "passive_fit"]


def _polys(Y):
    """``(num, den)`` real coefficient arrays of a SISO rational admittance."""
    from ..network import OnePort

    if isinstance(Y, OnePort):
        Y = Y.admittance()
    if isinstance(Y, ct.TransferFunction):
        if Y.ninputs != 1 or Y.noutputs != 1:
            raise ValueError("Y must be a SISO transfer function")
        if not Y.isctime():
            raise ValueError("Y must be a continuous-time transfer function")
        num, den = Y.num_array[0, 0], Y.den_array[0, 0]
    elif isinstance(Y, tuple) and len(Y) == 2:
        num, den = Y
    else:
        raise TypeError(f"Y must be a control.TransferFunction, a OnePort or a (num, den) "
                        f"pair of coefficient arrays; got {type(Y).__name__}")
    num = np.trim_zeros(np.atleast_1d(np.asarray(num, float)), "f")
    den = np.trim_zeros(np.atleast_1d(np.asarray(den, float)), "f")
    if den.size == 0:
        raise ValueError("the denominator of Y is zero")
    if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
        raise ValueError("Y has non-finite coefficients")
    return num, den


def _cancel(num, den, rtol):
    """Cancel common roots (closer than ``rtol`` relative) of two polynomials.

    The coefficients are kept as given unless a factor is cancelled (then both are
    deflated by it, :func:`numpy.polydiv`), so that exact zeros (a pole at :math:`s = 0`)
    stay exact.
    """
    z, p = list(np.roots(num)), list(np.roots(den))
    common = []
    i = 0
    while i < len(z):
        d = [abs(z[i] - pj) for pj in p]
        j = int(np.argmin(d)) if d else -1
        if j >= 0 and d[j] <= rtol * max(1.0, abs(p[j])):
            common.append(p[j])
            z.pop(i)
            p.pop(j)
        else:
            i += 1
    if common:
        f = np.real(np.poly(common))
        num, den = np.polydiv(num, f)[0], np.polydiv(den, f)[0]
    return num, den, np.array(p, complex)


def is_positive_real(Y, rtol=1e-9, explain=False):
    r"""Exact positive-real test of a rational admittance (module docstring).

    Parameters
    ----------
    Y : control.TransferFunction or OnePort or (num, den)
        Force per relative velocity, N s/m (e.g.
        :meth:`~halfcar_isd.control._design.LinearDesign.equivalent_admittance`).
    rtol : float
        Relative rounding tolerance of the decisions.
    explain : bool
        Also return the reason (str).

    Returns
    -------
    bool, or (bool, str) with ``explain=True``

    Examples
    --------
    >>> import control as ct, halfcar_isd as hc
    >>> from halfcar_isd.control import is_positive_real
    >>> is_positive_real(hc.paper_isd())                       # springs, damper, inerter
    True
    >>> s = ct.tf('s')
    >>> is_positive_real((s - 1) / (s + 1), explain=True)
    (False, 'Re Y(0) < 0')
    """
    num, den = _polys(Y)
    if num.size == 0 or not np.any(num):
        return (True, "Y = 0 (an open circuit)") if explain else True

    def out(ok, why):
        return (ok, why) if explain else ok

    num, den, poles = _cancel(num / den[0], den / den[0], 1e-7)
    dn, dd = num.size - 1, den.size - 1
    if abs(dn - dd) > 1:
        return out(False, f"degrees of numerator and denominator differ by {dn - dd} "
                          "(more than one)")
    if dn == dd + 1 and num[0] / den[0] <= 0:
        return out(False, f"pole at infinity with residue {num[0] / den[0]:.4g} <= 0 "
                          "(a negative inertance)")
    scale = max(1.0, float(np.max(np.abs(poles), initial=0.0)))

    def tol(p):        # rounding of a computed root: relative, or absolute for small ones
        return rtol * max(abs(p), 1e-3 * scale)

    for p in poles:
        if p.real > tol(p):
            return out(False, f"pole {p:.6g} in the right half plane")
    axis = [p for p in poles if abs(p.real) <= tol(p)]
    dden = np.polyder(den)
    for p in axis:
        close = [q for q in poles if abs(q - p) <= 1e-6 * max(1.0, abs(p))]
        if len(close) > 1:
            return out(False, f"repeated pole {p:.6g} on the imaginary axis")
        res = np.polyval(num, p) / np.polyval(dden, p)
        if abs(res.imag) > 1e-6 * abs(res) or res.real <= 0:
            return out(False, f"pole {p:.6g} on the imaginary axis with residue {res:.4g} "
                              "(not real positive)")
    # P(x) = Re[n(jw) d(-jw)], x = w^2
    jw_n = num * (1j) ** np.arange(dn, -1, -1)            # coefficients of n(jw) in w
    jw_d = den * (-1j) ** np.arange(dd, -1, -1)           # d(-jw)
    prod = np.real(np.polymul(jw_n, jw_d))                # polynomial in w (even)
    noise = np.polymul(np.abs(jw_n), np.abs(jw_d))        # size of the summed products
    prod[np.abs(prod) <= 1e3 * np.finfo(float).eps * noise] = 0.0   # exact cancellations
    even = prod[::-1][0::2]                               # coefficients of x^k, k = 0..
    P = np.trim_zeros(even[::-1], "f")                    # highest power first
    if P.size == 0:
        return out(True, "lossless: Re Y(jw) = 0 for all w")
    mag = np.abs(P[::-1])                                 # |c_k|, k ascending

    def size(x):
        return float(np.sum(mag * x ** np.arange(mag.size)))

    roots = np.roots(P) if P.size > 1 else np.array([])
    real = np.sort([r.real for r in roots
                    if abs(r.imag) <= 1e-7 * max(1.0, abs(r)) and r.real > 0])
    edges = np.concatenate([[0.0], real])
    tests = list((edges[:-1] + edges[1:]) / 2) + [edges[-1] * 2 + 1.0]
    if P[-1] < -rtol * mag.sum():
        return out(False, "Re Y(0) < 0")
    for x in tests:
        if np.polyval(P, x) < -rtol * size(x):
            lo = edges[np.searchsorted(edges, x) - 1]
            hi = edges[np.searchsorted(edges, x)] if x < edges[-1] else np.inf
            return out(False, f"Re Y(jw) < 0 for w in ({np.sqrt(lo):.4g}, {np.sqrt(hi):.4g})")
    return out(True, "positive real")


def admittance_values(net, s):
    """Admittance of a strut network at complex frequencies ``s`` (numeric, fast).

    Springs :math:`k/s`, dampers :math:`c`, inerters :math:`bs`; parallel branches add
    admittances, series ones impedances.

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> from halfcar_isd.control import admittance_values
    >>> complex(admittance_values(hc.Spring(1e4) | hc.Damper(500.0), 2j))
    (500-5000j)
    """
    from ..elements import Damper, Inerter, Spring
    from ..network import Parallel, Series

    s = np.asarray(s, complex)
    if isinstance(net, Spring):
        return net.k / s
    if isinstance(net, Damper):
        return np.full(s.shape, float(net.c), complex)
    if isinstance(net, Inerter):
        return net.b * s
    if isinstance(net, Parallel):
        return sum(admittance_values(c, s) for c in net.children)
    if isinstance(net, Series):
        return 1.0 / sum(1.0 / admittance_values(c, s) for c in net.children)
    raise TypeError(f"cannot evaluate the admittance of {net!r}")


@dataclass
class PassiveFit:
    """Result of :func:`passive_fit`.

    Attributes
    ----------
    layout : str
        Name of the best catalogue layout.
    params : dict
        Its fitted parameters (SI units).
    strut : OnePort
        The fitted network.
    error : float
        Relative RMS error :math:`\\sqrt{\\mathrm{mean}|Y_L - Y|^2/|Y|^2}` over the band.
    omega : ndarray
        The band, rad/s.
    results : list of dict
        Every layout's best fit (``layout``, ``params``, ``error``), best first.
    """

    layout: str
    params: dict
    strut: object
    error: float
    omega: np.ndarray
    results: list = field(default_factory=list)


def passive_fit(Y, layouts=None, omega=None, *, starts=4, seed=0):
    r"""Best passive catalogue layout for an admittance over a frequency band.

    For every layout the parameters :math:`p` (log scale, within the layout's
    ``bounds``) minimise the relative error

    .. math:: e(p)^2 = \frac{1}{N}\sum_i \frac{|Y_L(j\omega_i; p) - Y(j\omega_i)|^2}
              {|Y(j\omega_i)|^2}

    (:func:`scipy.optimize.least_squares` from the default parameters and from the
    ``starts - 1`` best of :math:`32 n_p` random points of the log-box); the layout
    with the smallest error wins. A local fit: a lossless resonance of the target
    (an undamped ``k2 + b`` branch) makes the error landscape rugged.

    Parameters
    ----------
    Y : control.TransferFunction or OnePort or callable
        Target admittance (N s/m); a callable is evaluated as ``Y(1j * omega)``.
    layouts : sequence of LayoutInfo or str, optional
        Catalogue entries (:func:`halfcar_isd.layouts.catalogue`, the default) or names.
    omega : array_like, optional
        Band, rad/s (default: 100 points from 1 to 100 rad/s, log spaced).
    starts : int
        Starting points per layout.
    seed : int
        Seed of the random starts.

    Returns
    -------
    PassiveFit

    Examples
    --------
    >>> import numpy as np, halfcar_isd as hc
    >>> from halfcar_isd.control import passive_fit
    >>> fit = passive_fit(hc.layouts.parallel_inerter(k=3e4, c=2e3, b=80.0),
    ...                   layouts=['conventional', 'parallel_inerter'])
    >>> fit.layout, round(fit.params['b'], 3), fit.error < 1e-8
    ('parallel_inerter', 80.0, True)
    """
    from .. import layouts as L
    from ..network import OnePort

    w = np.geomspace(1.0, 100.0, 100) if omega is None else np.asarray(omega, float)
    if w.ndim != 1 or w.size < 2 or np.any(~np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("omega must be a 1-D array of at least 2 positive frequencies, rad/s")
    s = 1j * w
    if isinstance(Y, OnePort):
        target = admittance_values(Y, s)
    elif isinstance(Y, ct.TransferFunction) or callable(Y):
        target = np.ravel(np.asarray(Y(s), complex))
    else:
        raise TypeError(f"Y must be a TransferFunction, a OnePort or a callable; got "
                        f"{type(Y).__name__}")
    if np.any(target == 0) or not np.all(np.isfinite(target)):
        raise ValueError("Y must be finite and nonzero over the band")
    infos = [L.get(x) for x in (L.catalogue() if layouts is None else layouts)]
    if not infos:
        raise ValueError("no layouts given")
    rng = np.random.default_rng(seed)
    results = []
    for info in infos:
        names = info.parameters
        lo = np.log([info.bounds[p][0] for p in names])
        hi = np.log([info.bounds[p][1] for p in names])
        defaults = _defaults(info)

        def resid(lp, info=info, names=names):
            net = info(**dict(zip(names, np.exp(lp), strict=True)))
            r = (admittance_values(net, s) - target) / np.abs(target)
            return np.concatenate([r.real, r.imag])

        # starts: the defaults, then the best of a random sample of the log-box
        cand = rng.uniform(lo, hi, size=(32 * len(names), len(names)))
        cost = [np.sum(resid(c) ** 2) for c in cand]
        x0s = [np.clip(np.log([defaults[p] for p in names]), lo, hi)]
        x0s += [cand[i] for i in np.argsort(cost)[: max(0, starts - 1)]]
        best = None
        for x0 in x0s:
            sol = scipy.optimize.least_squares(resid, x0, bounds=(lo, hi), x_scale=1.0,
                                               xtol=1e-14, ftol=1e-14, gtol=1e-14)
            if best is None or sol.cost < best.cost:
                best = sol
        err = float(np.sqrt(2 * best.cost / w.size))
        results.append({"layout": info.name, "error": err,
                        "params": dict(zip(names, np.exp(best.x).tolist(), strict=True))})
    results.sort(key=lambda r: r["error"])
    top = results[0]
    info = L.get(top["layout"])
    return PassiveFit(top["layout"], top["params"], info(**top["params"]), top["error"], w,
                      results)


def _defaults(info):
    import inspect

    sig = inspect.signature(info.factory)
    return {p: float(sig.parameters[p].default) for p in info.parameters}
