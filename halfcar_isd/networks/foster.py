r"""From a strut network to a proper state-space block (the Foster split).

A passive admittance has at most simple poles at :math:`s = \infty` and
:math:`s = 0`, so

.. math:: Y(s) = b_\infty s + \frac{k_0}{s} + Y_r(s),\qquad Y_r \text{ proper}.

* :math:`b_\infty` is an inerter in parallel with the strut: it goes into the mass
  matrix of the vehicle (it couples body point and wheel accelerations);
* :math:`k_0` is a static spring on the relative displacement :math:`x`;
* :math:`Y_r` is realised as a minimal state-space block from the relative
  velocity :math:`v` to force.

The strut block therefore has inputs ``x`` (m) and ``v`` (m/s) and output
:math:`F = k_0 x + Y_r(s) v` (N, tension positive), with no algebraic loop: the
masses it connects output displacement and velocity, which do not feed through
from force.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.linalg
import scipy.signal

from .._base.linalg import balance

if TYPE_CHECKING:
    import control

    from .oneport import OnePort

__all__ = ["FosterSplit", "foster_split", "strut_block"]


@dataclass(frozen=True)
class FosterSplit:
    """Result of :func:`foster_split`: ``Y = b_inf s + k0 / s + Yr``.

    Attributes
    ----------
    b_inf : float
        Parallel inertance at high frequency, kg.
    k0 : float
        Static stiffness, N/m.
    num, den : ndarray
        Proper remainder ``Yr = num / den`` (highest power first, ``den`` monic).
    """

    b_inf: float
    k0: float
    num: np.ndarray
    den: np.ndarray

    @property
    def order(self) -> int:
        """Number of states of the remainder."""
        return len(self.den) - 1


def foster_split(strut: OnePort | None) -> FosterSplit:
    r"""Split a strut's admittance into inerter, spring and proper parts.

    Parameters
    ----------
    strut : OnePort or None
        Scalar-valued network (``None``: open, everything zero).

    Returns
    -------
    FosterSplit

    Examples
    --------
    >>> from halfcar_isd import Spring, Damper, Inerter
    >>> f = foster_split(Spring(2e4) | Damper(1e3) | Inerter(50))
    >>> float(f.b_inf), float(f.k0), f.num.tolist(), f.order
    (50.0, 20000.0, [1000.0], 0)
    """
    if strut is None:
        return FosterSplit(0.0, 0.0, np.zeros(1), np.ones(1))
    Y = strut.admittance()
    num = np.trim_zeros(np.asarray(Y.num_array[0, 0], float), "f")
    den = np.asarray(Y.den_array[0, 0], float)
    num, den = (num / den[0], den / den[0]) if num.size else (np.zeros(1), np.ones(1))
    b_inf: Any = 0.0                  # a float, or a numpy scalar from the coefficients
    k0: Any = 0.0
    if num.size > den.size:           # pole at infinity: Y ~ b_inf s
        b_inf = num[0]
        num = np.polysub(num, np.polymul([b_inf, 0.0], den))[1:]
    if den.size > 1 and den[-1] == 0.0:   # pole at zero: Y ~ k0 / s
        den1 = den[:-1]
        k0 = np.polyval(num, 0.0) / np.polyval(den1, 0.0)
        rem = np.polysub(num, k0 * den1)
        rem = rem[:-1] if rem.size > 1 else np.zeros(1)   # exact division by s
        num, den = rem, den1
    num = np.trim_zeros(num, "f")
    if num.size == 0:
        num, den = np.zeros(1), np.ones(1)
    return FosterSplit(float(b_inf), float(k0), num, den)


def strut_block(strut: OnePort | None, name: str) -> tuple[control.StateSpace, float]:
    """State-space block of a strut: inputs ``x``, ``v``; output ``F``; plus ``b_inf``.

    The remainder is realised in controllable canonical form and then balanced
    (an exact diagonal similarity by powers of 2, Osborne's iteration) for conditioning.

    Parameters
    ----------
    strut : OnePort or None
    name : str
        Name of the python-control system.

    Returns
    -------
    block : control.StateSpace
    b_inf : float
        Parallel inertance to add to the mass matrix, kg.

    Examples
    --------
    >>> from halfcar_isd import paper_isd
    >>> block, b_inf = strut_block(paper_isd(), 'strut_f')
    >>> block.nstates, block.input_labels, block.output_labels, b_inf
    (2, ['x', 'v'], ['F'], 0.0)
    """
    import control as ct

    split = foster_split(strut)
    if split.order == 0:
        A, B, C = np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0))
        D = np.array([[split.k0, split.num[-1] / split.den[-1] if split.num.any() else 0.0]])
    else:
        Ar, Br, Cr, Dr = scipy.signal.tf2ss(split.num, split.den)
        # exact powers of 2 (LAPACK's balancing gave invalid scale factors for degree ~120)
        Ar, scale = balance(Ar)
        Br, Cr = Br / scale[:, None], Cr * scale
        A = Ar
        B = np.hstack([np.zeros_like(Br), Br])
        C = Cr
        D = np.array([[split.k0, Dr[0, 0]]])
    states = [f"x{i}" for i in range(A.shape[0])]
    block = ct.ss(A, B, C, D, inputs=["x", "v"], outputs=["F"], states=states, name=name)
    return block, split.b_inf
