r"""Deterministic roads: bump, pothole, ramp and sine.

Each is its own profile (a :class:`~halfcar_isd.roads.profiles.Road` and a
:class:`~halfcar_isd.roads.profiles.Profile`), defined for every distance :math:`x`
(m) and zero outside its feature (the ramp stays at its height); a frozen value
(:class:`~halfcar_isd._base.frozen.Frozen`). :class:`Sine` is also stationary:
:func:`~halfcar_isd.stochastic_rms` gives its exact steady-state RMS.
"""

from __future__ import annotations

import numpy as np

from .._base.frozen import Frozen
from .profiles import Profile, Road, real_arg, scalar_arg

__all__ = ["Bump", "Pothole", "Ramp", "Sine"]


class _Deterministic(Frozen, Road, Profile):
    """A deterministic road: its own profile, defined for every ``x``; a frozen value."""

    def _common(self, name, length, start):
        self._set(length=scalar_arg(f"{name} length", length, "m", positive=True),
                  start=real_arg(f"{name} start", start, "m"))


class Bump(_Deterministic):
    r"""Half-sine bump (``height > 0``) or pothole (``height < 0``).

    .. math:: z(x) = h \sin\!\left(\pi \frac{x - x_0}{\ell}\right), \quad
        x_0 \le x \le x_0 + \ell, \qquad 0 \text{ elsewhere}.

    Parameters
    ----------
    height : float
        Height :math:`h`, m (negative: pothole).
    length : float
        Length :math:`\ell` along the road, m (> 0).
    start : float
        Where the bump begins, m (the front wheel is at ``x = 0`` at ``t = 0``).

    Examples
    --------
    >>> b = Bump(height=0.05, length=0.5)
    >>> round(float(b(0.25)), 6)
    0.05
    >>> float(b(-1.0)), float(b(1.0))
    (0.0, 0.0)
    """

    height: float
    length: float
    start: float

    def __init__(self, height: float = 0.05, length: float = 0.5, start: float = 0.0) -> None:
        self._set(height=real_arg("bump height", height, "m"))
        self._common("bump", length, start)

    def _args(self):
        return (self.height, self.length, self.start)

    def _eval(self, x):
        u = (x - self.start) / self.length
        inside = (u >= 0) & (u <= 1)
        return np.where(inside, self.height * np.sin(np.pi * np.clip(u, 0, 1)), 0.0)

    def __repr__(self):
        return (f"{type(self).__name__}(height={self.height:g} m, length={self.length:g} m, "
                f"start={self.start:g} m)")


class Pothole(Bump):
    """Half-sine pothole of the given ``depth`` (m, > 0): ``Bump(height=-depth)``.

    Examples
    --------
    >>> round(float(Pothole(depth=0.03, length=0.4)(0.2)), 6)
    -0.03
    """

    depth: float

    def __init__(self, depth: float = 0.05, length: float = 0.5, start: float = 0.0) -> None:
        depth = scalar_arg("pothole depth", depth, "m", positive=True)
        self._set(depth=depth, height=-depth)
        self._common("pothole", length, start)

    def _args(self):
        return (self.depth, self.length, self.start)

    def __repr__(self):
        return (f"Pothole(depth={-self.height:g} m, length={self.length:g} m, "
                f"start={self.start:g} m)")


class Ramp(_Deterministic):
    r"""Ramp from 0 to ``height`` over ``length`` (m), constant afterwards.

    .. math:: z(x) = h\,\min\!\big(\max((x - x_0)/\ell, 0), 1\big)

    Examples
    --------
    >>> r = Ramp(height=0.1, length=2.0, start=1.0)
    >>> float(r(2.0)), float(r(10.0))
    (0.05, 0.1)
    """

    height: float
    length: float
    start: float

    def __init__(self, height: float = 0.05, length: float = 1.0, start: float = 0.0) -> None:
        self._set(height=real_arg("ramp height", height, "m"))
        self._common("ramp", length, start)

    def _args(self):
        return (self.height, self.length, self.start)

    def _eval(self, x):
        return self.height * np.clip((x - self.start) / self.length, 0.0, 1.0)

    def __repr__(self):
        return (f"Ramp(height={self.height:g} m, length={self.length:g} m, "
                f"start={self.start:g} m)")


class Sine(_Deterministic):
    r"""Sinusoidal road :math:`z(x) = A \sin(2\pi x/\lambda + \varphi)`.

    At speed :math:`v` it excites the single frequency :math:`f = v/\lambda` Hz;
    :func:`~halfcar_isd.stochastic_rms` gives its exact steady-state RMS.

    Parameters
    ----------
    amplitude : float
        :math:`A`, m (> 0).
    wavelength : float
        :math:`\lambda`, m (> 0).
    phase : float
        :math:`\varphi`, rad.

    Examples
    --------
    >>> s = Sine(amplitude=0.01, wavelength=4.0)
    >>> round(float(s(1.0)), 6)
    0.01
    """

    amplitude: float
    wavelength: float
    phase: float

    def __init__(self, amplitude: float = 0.01, wavelength: float = 5.0,
                 phase: float = 0.0) -> None:
        self._set(amplitude=scalar_arg("sine amplitude", amplitude, "m", positive=True),
                  wavelength=scalar_arg("sine wavelength", wavelength, "m", positive=True),
                  phase=real_arg("sine phase", phase, "rad"))

    def _args(self):
        return (self.amplitude, self.wavelength, self.phase)

    def _eval(self, x):
        return self.amplitude * np.sin(2 * np.pi * x / self.wavelength + self.phase)

    def __repr__(self):
        return (f"Sine(amplitude={self.amplitude:g} m, wavelength={self.wavelength:g} m, "
                f"phase={self.phase:g} rad)")
