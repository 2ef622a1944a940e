r"""Symbolic transfer functions of a quarter car.

One channel :math:`H(s) = Y(s)/U(s)` of the equations of :func:`halfcar_isd.symbolic.equations`,

.. math::
    H(s) = (C_d + s C_v + s^2 C_a)\,Z(s)^{-1}(B_k + s B_c) + D_d + s D_v,\qquad
    Z(s) = M s^2 + C s + K,

by Cramer's rule: :math:`H = \big(\sum_j c_j \det Z_j + d \det Z\big) / \det Z`, where
:math:`Z_j` is :math:`Z` with column :math:`j` replaced by the input column; common
factors are cancelled and numerator and denominator are collected in powers of
:math:`s`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import sympy as sp

from ..vehicles.cars import QuarterCar
from .motion import equations
from .naming import laplace_s

__all__ = ["RationalFunction", "transfer_function"]


@dataclass(frozen=True, eq=False)
class RationalFunction:
    """A channel ``num(s) / den(s)`` with symbolic coefficients.

    Attributes
    ----------
    num, den : sympy.Expr
        Numerator and denominator, polynomials in ``s`` collected in its powers, no
        common factor.
    input, output : str
        The channel (names of ``model.system()``).
    values : dict
        Symbol -> number (SI) of every parameter.
    seconds : float
        Wall time the derivation took, s.
    """

    num: sp.Expr
    den: sp.Expr
    input: str
    output: str
    values: dict = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def s(self) -> sp.Symbol:
        """The Laplace variable."""
        return laplace_s()

    @property
    def expr(self) -> sp.Expr:
        """``num / den`` as one sympy expression."""
        return self.num / self.den

    def coefficients(self) -> tuple[list[sp.Expr], list[sp.Expr]]:
        """Coefficients of ``num`` and ``den``, highest power of ``s`` first."""
        s = self.s
        return sp.Poly(self.num, s).all_coeffs(), sp.Poly(self.den, s).all_coeffs()

    def degrees(self) -> tuple[int, int]:
        """Degrees in ``s`` of the numerator and the denominator."""
        s = self.s
        return sp.degree(self.num, s), sp.degree(self.den, s)

    def lambdify(self) -> Callable[..., Any]:
        """A numpy function ``f(s, **params)`` (params by symbol name, SI; missing ones
        take :attr:`values`), vectorised over ``s``."""
        syms = list(self.values)
        f = sp.lambdify([self.s, *syms], self.expr, "numpy")
        defaults = {str(k): v for k, v in self.values.items()}

        def evaluate(s: Any, **params: float) -> Any:
            unknown = set(params) - set(defaults)
            if unknown:
                raise TypeError(f"unknown parameter(s) {', '.join(sorted(unknown))}; "
                                f"available: {', '.join(defaults)}")
            vals = {**defaults, **params}
            return f(np.asarray(s), *(vals[str(k)] for k in syms))
        return evaluate

    def _repr_latex_(self) -> str:
        return (rf"$$\frac{{{self.output}}}{{{self.input}}}(s) = "
                rf"\frac{{{sp.latex(self.num)}}}{{{sp.latex(self.den)}}}$$")


def transfer_function(model: QuarterCar, input: str, output: str) -> RationalFunction:
    r"""One channel of a quarter car as a rational function of :math:`s`.

    .. math::
        H(s) = (C_d + s C_v + s^2 C_a)(M s^2 + C s + K)^{-1}(B_k + s B_c) + D_d + s D_v

    over the symbolic matrices of :func:`halfcar_isd.symbolic.equations` (the strut's
    internal nodes included), cancelled, numerator and denominator collected in powers
    of :math:`s`. Units are those of the channel: ``zs``, ``zu``, ``defl`` in m and
    ``tire`` in N per m of ``zr`` or per N of ``F_s``/``Fa``; ``body_acc`` in m/s^2,
    ``body_vel`` in m/s per unit input.

    Parameters
    ----------
    model : QuarterCar
        Scalar parameters. A tire damping that is not zero enters as ``c_t`` (the road
        velocity then feeds through to ``tire``, a term ``model.system()`` omits).
    input : str
        ``'zr'`` (road, m), ``'F_s'`` (load on the body, N) or ``'Fa'`` (actuator, N).
    output : str
        ``'zs'``, ``'zu'``, ``'defl'``, ``'tire'``, ``'body_acc'`` or ``'body_vel'``.

    Returns
    -------
    RationalFunction

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> from halfcar_isd.symbolic import transfer_function
    >>> H = transfer_function(hc.QuarterCar(strut=hc.layouts.get('conventional').named()),
    ...                       'zr', 'zs')
    >>> H.num
    c*k_t*s + k*k_t
    >>> H.den
    c*k_t*s + k*k_t + m_s*m_u*s**4 + s**3*(c*m_s + c*m_u) + s**2*(k*m_s + k*m_u + k_t*m_s)
    >>> float(abs(H.lambdify()(1j * 0.0)))
    1.0
    """
    if not isinstance(model, QuarterCar):
        raise TypeError("transfer_function() takes a QuarterCar for now; the half car's "
                        "channels need a time-limit strategy (issue 19); got "
                        f"{type(model).__name__}")
    t0 = time.perf_counter()
    eq = equations(model)
    for name, pool in (("input", eq.inputs), ("output", eq.outputs)):
        value = input if name == "input" else output
        if value not in pool:
            raise ValueError(f"unknown {name} {value!r}; available: {', '.join(pool)}")
    i, o = eq.inputs.index(input), eq.outputs.index(output)
    s = laplace_s()
    Z = eq.M * s**2 + eq.C * s + eq.K
    b = eq.Bk[:, i] + s * eq.Bc[:, i]
    c = eq.Cd[o, :] + s * eq.Cv[o, :] + s**2 * eq.Ca[o, :]
    d = eq.Dd[o, i] + s * eq.Dv[o, i]
    den = Z.det(method="berkowitz")
    num = d * den
    for j in range(Z.shape[0]):
        if c[j] != 0:
            Zj = Z.copy()
            Zj[:, j] = b
            num += c[j] * Zj.det(method="berkowitz")
    num, den = sp.fraction(sp.cancel(sp.expand(num) / sp.expand(den)))
    return RationalFunction(sp.collect(sp.expand(num), s), sp.collect(sp.expand(den), s),
                            input, output, dict(eq.values), time.perf_counter() - t0)
