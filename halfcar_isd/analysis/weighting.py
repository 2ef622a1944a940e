r"""ISO 2631-1 frequency weighting of whole-body vibration (:math:`W_k`).

ISO 2631-1:1997 (Annex A) defines the weightings as products of analog filters in
the Laplace variable :math:`s` (rad/s), with :math:`\omega_i = 2\pi f_i`:

band limiting (high pass and low pass, second-order Butterworth)

.. math::

    H_h(s) = \frac{s^2}{s^2 + \omega_1 s / Q_1 + \omega_1^2}, \qquad
    H_l(s) = \frac{\omega_2^2}{s^2 + \omega_2 s / Q_2 + \omega_2^2},

acceleration-velocity transition

.. math::

    H_t(s) = \frac{1 + s/\omega_3}{1 + s/(Q_4 \omega_4) + s^2/\omega_4^2},

upward step

.. math::

    H_s(s) = \frac{s^2 + \omega_5 s / Q_5 + \omega_5^2}{s^2 + \omega_6 s / Q_6 + \omega_6^2},

and :math:`W = H_h H_l H_t H_s`. For :math:`W_k` (vertical, seated/standing/recumbent):
:math:`f_1 = 0.4` Hz, :math:`f_2 = 100` Hz, :math:`Q_1 = Q_2 = 1/\sqrt 2`,
:math:`f_3 = f_4 = 12.5` Hz, :math:`Q_4 = 0.63`, :math:`f_5 = 2.37` Hz,
:math:`Q_5 = 0.91`, :math:`f_6 = 3.35` Hz, :math:`Q_6 = 0.91`.

The weighted RMS acceleration :math:`a_w` of ISO 2631-1 is the RMS of the body
acceleration filtered by :math:`W_k`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:
    import control as ct

__all__ = ["WK_PARAMETERS", "wk_filter", "wk_gain"]

#: ISO 2631-1 Annex A parameters of the Wk weighting (frequencies in Hz).
WK_PARAMETERS = {
    "f1": 0.4, "Q1": 1 / np.sqrt(2), "f2": 100.0, "Q2": 1 / np.sqrt(2),
    "f3": 12.5, "f4": 12.5, "Q4": 0.63, "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91,
}


def _factors():
    p = WK_PARAMETERS
    w1, w2, w3, w4, w5, w6 = (2 * np.pi * p[k] for k in ("f1", "f2", "f3", "f4", "f5", "f6"))
    # (numerator, denominator) polynomials in s, highest power first
    return [
        ([1.0, 0.0, 0.0], [1.0, w1 / p["Q1"], w1**2]),
        ([w2**2], [1.0, w2 / p["Q2"], w2**2]),
        ([1 / w3, 1.0], [1 / w4**2, 1 / (p["Q4"] * w4), 1.0]),
        ([1.0, w5 / p["Q5"], w5**2], [1.0, w6 / p["Q6"], w6**2]),
    ]


def wk_gain(f: ArrayLike) -> NDArray[np.float64]:
    r"""Magnitude :math:`|W_k(j 2\pi f)|` of the ISO 2631-1 :math:`W_k` weighting.

    Parameters
    ----------
    f : float or array_like
        Frequency in Hz (>= 0).

    Returns
    -------
    float or numpy.ndarray
        The weighting factor (dimensionless), same shape as ``f``.

    Examples
    --------
    >>> round(float(wk_gain(1.0)), 3)
    0.482
    >>> round(float(wk_gain(6.3)), 3)
    1.054
    """
    f = np.asarray(f, dtype=float)
    if np.any(f < 0) or not np.all(np.isfinite(f)):
        raise ValueError(f"frequency f must be finite and >= 0 Hz; got {f}")
    return np.abs(wk_response(2j * np.pi * f))


def wk_response(s: ArrayLike) -> NDArray[np.complex128]:
    """Complex value of the Wk weighting at Laplace points ``s`` (rad/s)."""
    s = np.asarray(s, dtype=complex)
    out = np.ones_like(s)
    for num, den in _factors():
        out = out * np.polyval(num, s) / np.polyval(den, s)
    return out


def wk_filter() -> ct.StateSpace:
    r"""The ISO 2631-1 :math:`W_k` weighting as a python-control state-space system.

    The product :math:`H_h H_l H_t H_s` (module docstring) of order 8, with input
    ``acc`` and output ``acc_wk`` (both m/s^2).

    Returns
    -------
    control.StateSpace
        Strictly proper, stable, with named input ``acc`` and output ``acc_wk``.

    Examples
    --------
    >>> import numpy as np
    >>> W = wk_filter()
    >>> W.nstates
    8
    >>> round(abs(complex(W(2j * np.pi * 0.5))), 3)
    0.418
    """
    import control as ct

    sys: Any = None
    for n, d in _factors():  # a cascade of second-order sections keeps it well conditioned
        sec = ct.ss(ct.tf(n, d))
        sys = sec if sys is None else ct.series(sys, sec)
    return ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=["acc"], outputs=["acc_wk"], name="Wk")
