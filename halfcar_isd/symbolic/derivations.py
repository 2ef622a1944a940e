r"""Derivations a course on the quarter car uses: invariant points, comfort index.

* :func:`invariant_points` -- the frequencies where the body-acceleration magnitude of a
  quarter car does not depend on its damper (Hedrick and Butsuen);
* :func:`comfort_index` -- the variance :math:`J_1^2` of the body acceleration of the
  conventional quarter car on a white road-velocity input, from a symbolic Lyapunov
  equation;
* :func:`optimal_damper` -- the damper minimising :math:`J_1`,
  :math:`c^* = k\sqrt{(m_s + m_u)/k_t}`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from .._base.tolerances import INVARIANT_ROOT_RTOL
from ..vehicles.cars import QuarterCar
from .admittances import admittance, parameter_values
from .channels import transfer_function
from .motion import vehicle_symbols
from .naming import laplace_s

__all__ = ["ComfortIndex", "InvariantPoints", "comfort_index", "invariant_points",
           "optimal_damper"]


@dataclass(frozen=True, eq=False)
class InvariantPoints:
    r"""Result of :func:`invariant_points`.

    Attributes
    ----------
    omega : tuple of sympy.Expr
        The invariant frequencies :math:`\omega_i` (rad/s) in the model's symbols,
        ascending at the model's numbers.
    numeric : numpy.ndarray
        The same at the model's numbers, rad/s.
    damper : sympy.Symbol
        The damper symbol the magnitude does not depend on at ``omega``.
    A, B, C, D : sympy.Expr
        :math:`|H(j\omega)|^2 = (A + c^2 B)/(C + c^2 D)`, polynomials in
        :math:`x = \omega^2` (rad^2/s^2).
    x : sympy.Symbol
        :math:`x = \omega^2`.
    values : dict
        Symbol -> number (SI).
    """

    omega: tuple
    numeric: np.ndarray
    damper: sp.Symbol
    A: sp.Expr
    B: sp.Expr
    C: sp.Expr
    D: sp.Expr
    x: sp.Symbol
    values: dict = field(default_factory=dict)


def _conventional(model):
    """``(k, c, values)`` of a quarter car whose strut is a spring parallel a damper."""
    if not isinstance(model, QuarterCar):
        raise TypeError(f"expected a QuarterCar, got {type(model).__name__}")
    values = {**vehicle_symbols(model), **parameter_values(model.strut)}
    if any(str(sym) == "c_t" for sym in values):
        raise ValueError("the derivation assumes no tire damping (ct = 0)")
    s = laplace_s()
    sY = sp.Poly(sp.cancel(admittance(model.strut) * s), s)
    coeffs = sY.all_coeffs()
    if sY.degree() != 1 or not all(isinstance(a, sp.Symbol) for a in coeffs):
        raise ValueError("the strut must be a spring in parallel with a damper, "
                         f"Y(s) = k/s + c; got Y(s) = {admittance(model.strut)}")
    c, k = coeffs
    return k, c, values


def _squared_magnitude(expr, s, w):
    """``|expr(j w)|^2`` for real ``w`` and real symbols, expanded."""
    e = sp.expand(expr.subs(s, sp.I * w))
    re, im = sp.re(e), sp.im(e)
    return sp.expand(re**2 + im**2)


def invariant_points(model: QuarterCar) -> InvariantPoints:
    r"""Invariant points of a quarter car: where :math:`|\ddot z_s / z_r|` is free of :math:`c`.

    The channel ``zr -> body_acc`` of :func:`~halfcar_isd.symbolic.transfer_function`,
    :math:`H(s) = N(s)/D(s)` (m/s^2 per m of road), has at :math:`s = j\omega` real parts
    free of the damper :math:`c` and imaginary parts proportional to it, so

    .. math::
        |H(j\omega)|^2 = \frac{A(x) + c^2 B(x)}{C(x) + c^2 D(x)},\qquad x = \omega^2,

    and :math:`\partial |H|^2/\partial (c^2) = (BC - AD)/(C + c^2 D)^2` vanishes for
    every :math:`c` where :math:`A D - B C = 0` (Hedrick and Butsuen). For the
    conventional strut this is :math:`k_t^2 x^3 \big[k^2((m_s + m_u)x - k_t)^2 -
    (m_s m_u x^2 - (k(m_s + m_u) + k_t m_s)x + k k_t)^2\big] = 0`: one point is the
    wheel-hop frequency :math:`\sqrt{k_t/m_u}`, the others the positive roots of the
    remaining factors.

    Parameters
    ----------
    model : QuarterCar
        A quarter car whose strut is a spring :math:`k` (N/m) in parallel with a damper
        :math:`c` (N s/m), tire stiffness :math:`k_t` (N/m), no tire damping.

    Returns
    -------
    InvariantPoints
        The frequencies (rad/s) as sympy expressions and as floats.

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> from halfcar_isd.symbolic import invariant_points
    >>> pts = invariant_points(hc.QuarterCar(strut=hc.layouts.get('conventional').named()))
    >>> pts.omega[1]
    sqrt(k_t)/sqrt(m_u)
    >>> [round(float(w), 3) for w in pts.numeric]
    [10.127, 63.246, 70.023]
    """
    _, c, values = _conventional(model)
    H = transfer_function(model, "zr", "body_acc")
    s, w, x = laplace_s(), sp.Symbol("omega", positive=True), sp.Symbol("x", positive=True)
    polys = []
    for part in (H.num, H.den):
        p = sp.Poly(_squared_magnitude(part, s, w), c)
        if p.degree() > 2 or p.coeff_monomial(c) != 0:
            raise ValueError("|H|^2 is not of the form (A + c^2 B)/(C + c^2 D)")
        polys.append([sp.expand(p.coeff_monomial(c**j)).subs(w, sp.sqrt(x)) for j in (0, 2)])
    (A, B), (C, D) = polys
    roots = []
    for factor, _ in sp.factor_list(sp.expand(A * D - B * C), x)[1]:
        if sp.degree(factor, x) < 1:
            continue
        for r in sp.solve(factor, x):
            num = complex(r.evalf(subs=values))
            if abs(num.imag) <= INVARIANT_ROOT_RTOL * abs(num) and num.real > 0:
                roots.append((np.sqrt(num.real), sp.sqrt(sp.simplify(r))))
    roots.sort(key=lambda t: t[0])
    return InvariantPoints(tuple(r for _, r in roots), np.array([v for v, _ in roots]),
                           c, A, B, C, D, x, values)


@dataclass(frozen=True, eq=False)
class ComfortIndex:
    r"""Result of :func:`comfort_index`.

    Attributes
    ----------
    variance : sympy.Expr
        :math:`J_1^2` (m^2/s^4) in the symbols of the model, ``kappa`` and ``V``.
    lyapunov : sympy.Matrix
        The state covariance :math:`P` per unit intensity :math:`q` of the road
        velocity (states :math:`z_s - z_u, \dot z_s, z_u - z_r, \dot z_u`).
    intensity : sympy.Expr
        :math:`q = 4\pi^2\kappa V` (m^2/s), the road velocity's two-sided intensity.
    kappa, V : sympy.Symbol
        Road roughness :math:`\kappa` (m) and speed :math:`V` (m/s).
    damper : sympy.Symbol
        The damper symbol :math:`c`.
    values : dict
        Symbol -> number (SI) of the vehicle and the strut.
    """

    variance: sp.Expr
    lyapunov: sp.Matrix
    intensity: sp.Expr
    kappa: sp.Symbol
    V: sp.Symbol
    damper: sp.Symbol
    values: dict = field(default_factory=dict)

    def rms(self, kappa: float, speed: float) -> float:
        """:math:`J_1` (m/s^2) at the model's numbers, roughness ``kappa`` (m) and
        ``speed`` (m/s)."""
        subs = {**self.values, self.kappa: kappa, self.V: speed}
        return float(sp.sqrt(self.variance).evalf(subs=subs))


def comfort_index(model: QuarterCar) -> ComfortIndex:
    r"""Comfort index :math:`J_1` of the conventional quarter car on a white road velocity.

    In the states :math:`x = (z_s - z_u, \dot z_s, z_u - z_r, \dot z_u)` (m, m/s) with
    input the road velocity :math:`w = \dot z_r` (m/s),

    .. math::
        \dot x = A x + B w,\quad
        A = \begin{pmatrix} 0 & 1 & 0 & -1\\ -k/m_s & -c/m_s & 0 & c/m_s\\
        0 & 0 & 0 & 1\\ k/m_u & c/m_u & -k_t/m_u & -c/m_u\end{pmatrix},\quad
        B = \begin{pmatrix}0\\0\\-1\\0\end{pmatrix},

    and :math:`\ddot z_s = C_a x` with :math:`C_a = (-k/m_s, -c/m_s, 0, c/m_s)`. For a
    white :math:`w` with :math:`E[w(t)w(t+\tau)] = q\,\delta(\tau)` the stationary
    covariance solves :math:`A P + P A^T + q B B^T = 0` (solved symbolically), and

    .. math::
        J_1^2 = C_a P C_a^T = \frac{q\,(c^2 k_t + k^2 (m_s + m_u))}{2 c m_s^2}
        = \frac{4\pi^2\kappa V\,(c^2 k_t + k^2 (m_s + m_u))}{2 c m_s^2}.

    Convention: the road's two-sided spatial displacement PSD is
    :math:`S_d(n) = \kappa\,n^{-2}` (m^2 per cycles/m, :math:`n` in cycles/m), so its
    velocity at speed :math:`V` has the two-sided PSD :math:`(2\pi n V)^2 S_d(n)/V =
    4\pi^2\kappa V` per Hz, white: :math:`q = 4\pi^2\kappa V` (m^2/s). The one-sided ISO
    8608 road of waviness 2, :math:`G_d(n) = G_d(n_0)(n/n_0)^{-2}`, has
    :math:`\kappa = G_d(n_0)\,n_0^2/2`.

    Parameters
    ----------
    model : QuarterCar
        A quarter car whose strut is a spring :math:`k` (N/m) in parallel with a damper
        :math:`c` (N s/m), masses :math:`m_s, m_u` (kg), tire :math:`k_t` (N/m), no tire
        damping.

    Returns
    -------
    ComfortIndex

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> from halfcar_isd.symbolic import comfort_index
    >>> J = comfort_index(hc.QuarterCar(strut=hc.layouts.get('conventional').named()))
    >>> J.variance
    2*pi**2*V*kappa*(c**2*k_t + k**2*m_s + k**2*m_u)/(c*m_s**2)
    """
    k, c, values = _conventional(model)
    sym = {str(key): key for key in values}
    ms, mu, kt = sym["m_s"], sym["m_u"], sym["k_t"]
    A = sp.Matrix([[0, 1, 0, -1], [-k / ms, -c / ms, 0, c / ms], [0, 0, 0, 1],
                   [k / mu, c / mu, -kt / mu, -c / mu]])
    B = sp.Matrix([0, 0, -1, 0])
    Ca = sp.Matrix([[-k / ms, -c / ms, 0, c / ms]])
    p = sp.symbols("p0:10")
    P = sp.Matrix(4, 4, lambda i, j: p[(min(i, j) * (7 - min(i, j))) // 2 + max(i, j)])
    residual = A * P + P * A.T + B * B.T
    eqs = [residual[i, j] for i in range(4) for j in range(i, 4)]
    solution = sp.solve(eqs, p, dict=True)[0]
    P = P.subs(solution).applyfunc(sp.factor)
    kappa, V = sp.Symbol("kappa", positive=True), sp.Symbol("V", positive=True)
    q = 4 * sp.pi**2 * kappa * V
    variance = sp.factor(sp.simplify(q * (Ca * P * Ca.T)[0, 0]))
    return ComfortIndex(variance, P, q, kappa, V, c, values)


def optimal_damper(model: QuarterCar) -> tuple[sp.Expr, float]:
    r"""The damper minimising the comfort index of the conventional quarter car.

    From :func:`comfort_index`, :math:`J_1^2 \propto c\,k_t/m_s^2 + k^2(m_s + m_u)/(c\,m_s^2)`;
    :math:`\partial J_1^2/\partial c = 0` gives

    .. math:: c^* = k\sqrt{\frac{m_s + m_u}{k_t}}\quad\text{(N s/m)},

    independent of road roughness and speed (a minimum: :math:`J_1^2 \to \infty` as
    :math:`c \to 0` or :math:`\infty`).

    Parameters
    ----------
    model : QuarterCar
        As for :func:`comfort_index`.

    Returns
    -------
    (sympy.Expr, float)
        :math:`c^*` in the model's symbols, and at its numbers (N s/m).

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> from halfcar_isd.symbolic import optimal_damper
    >>> expr, value = optimal_damper(hc.QuarterCar(strut=hc.layouts.get('conventional').named()))
    >>> expr
    k*sqrt(m_s + m_u)/sqrt(k_t)
    >>> round(value, 3)
    983.87
    """
    J = comfort_index(model)
    c = J.damper
    roots = [r for r in sp.solve(sp.diff(J.variance, c), c) if r.is_positive is not False]
    if len(roots) != 1:
        raise ValueError(f"dJ1/dc = 0 has no unique positive root: {roots}")
    expr = sp.simplify(roots[0])
    return expr, float(expr.evalf(subs=J.values))
