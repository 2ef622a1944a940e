r"""Road excitation: random (ISO 8608, white noise) and deterministic road profiles.

Roads are defined **over distance** :math:`x` (m). A vehicle at speed :math:`v` sees
the front wheel input :math:`z_{r,f}(t) = z(v t)` and the rear one
:math:`z_{r,r}(t) = z(v t - L)`, :math:`L = l_f + l_r`, i.e. the front profile delayed
by :math:`\tau = L / v`. Because every profile can be evaluated at any :math:`x`, the
delay is exact at any speed (it is never rounded to a time step).

Two kinds of objects:

* a **road** describes the excitation (:class:`ISORoad`, :class:`WhiteNoiseRoad`, and
  the deterministic :class:`Bump`, :class:`Pothole`, :class:`Ramp`, :class:`Sine`);
  stationary random roads expose their power spectral density (PSD);
* a **profile** is one realisation :math:`z(x)` on a finite interval, reproducible
  from ``seed`` (:meth:`ISORoad.profile`, :meth:`WhiteNoiseRoad.profile`,
  :class:`SampledProfile` for measured data). Deterministic roads are their own
  profiles, defined for every :math:`x` (zero outside the feature).

PSD conventions: all PSDs are **one-sided**, so that the variance is
:math:`\sigma^2 = \int_0^\infty G(n)\,dn`. Spatial PSDs :math:`G_d(n)` are per
cycles/m (unit m^3 = m^2/(cycles/m)); temporal PSDs :math:`G(f)` at speed :math:`v` are
per Hz, :math:`G(f) = G_d(f / v) / v` (unit m^2/Hz).

ISO 8608 road
    :math:`G_d(n) = G_d(n_0)\,(n / n_0)^{-w}`, :math:`n_0 = 0.1` cycles/m, waviness
    :math:`w = 2` by default, class geometric means
    :math:`G_d(n_0) = 16\cdot 10^{-6}\cdot 4^{i}` m^3 for classes A..H (:math:`i = 0..7`).
"""

from __future__ import annotations

import numpy as np

from ._validate import check_value

__all__ = [
    "ISO_CLASSES",
    "Bump",
    "ISORoad",
    "Pothole",
    "Profile",
    "Ramp",
    "Road",
    "SampledProfile",
    "Sine",
    "WhiteNoiseRoad",
]

#: ISO 8608 classes and their geometric-mean :math:`G_d(n_0)` in m^3.
ISO_CLASSES = {c: 16e-6 * 4.0**i for i, c in enumerate("ABCDEFGH")}
N0 = 0.1  #: ISO 8608 reference spatial frequency, cycles/m


def _real(label, value, unit):
    """A finite real scalar of any sign."""
    if np.ndim(value) != 0:
        raise TypeError(f"{label} must be a real number in {unit}; got {value!r}")
    return check_value(label, value, unit, signed=True)


def _seed_rng(seed):
    return np.random.default_rng(seed)


# --------------------------------------------------------------------------- profiles


class Profile:
    """A road profile :math:`z(x)` (m) evaluable at any distance ``x`` (m) in its domain.

    Subclasses implement :meth:`_eval`. ``x_min``/``x_max`` bound the domain (m);
    deterministic roads have an infinite domain.
    """

    x_min = -np.inf
    x_max = np.inf

    def __call__(self, x):
        """Profile height (m) at distances ``x`` (m)."""
        x = np.asarray(x, dtype=float)
        self._check_domain(x)
        return self._eval(x)

    def sample(self, x0, dx, n):
        """Heights on the uniform grid ``x0 + dx * arange(n)`` (m).

        Equivalent to ``self(x0 + dx * np.arange(n))``; subclasses may use a faster
        exact algorithm.
        """
        return self(x0 + dx * np.arange(n))

    def _check_domain(self, x):
        if x.size and (np.min(x) < self.x_min - 1e-9 or np.max(x) > self.x_max + 1e-9):
            raise ValueError(
                f"road profile is defined on [{self.x_min:g}, {self.x_max:g}] m; "
                f"asked for x in [{np.min(x):g}, {np.max(x):g}] m (profile shorter than the run)"
            )

    def _eval(self, x):  # pragma: no cover - abstract
        raise NotImplementedError


class SampledProfile(Profile):
    """A profile given by samples, linearly interpolated (e.g. measured data).

    Parameters
    ----------
    x : array_like
        Strictly increasing distances, m.
    z : array_like
        Heights at ``x``, m.

    Examples
    --------
    >>> p = SampledProfile([0.0, 1.0, 2.0], [0.0, 0.01, 0.0])
    >>> float(p(0.5))
    0.005
    >>> p(3.0)
    Traceback (most recent call last):
    ...
    ValueError: road profile is defined on [0, 2] m; asked for x in [3, 3] m (profile ...)
    """

    def __init__(self, x, z):
        x = np.asarray(x, dtype=float)
        z = np.asarray(z, dtype=float)
        if x.ndim != 1 or x.shape != z.shape or x.size < 2:
            raise ValueError(
                f"x and z must be 1-D arrays of the same length >= 2; got shapes "
                f"{x.shape} and {z.shape}"
            )
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
            raise ValueError("profile samples x (m) and z (m) must be finite")
        if np.any(np.diff(x) <= 0):
            raise ValueError("profile distances x (m) must be strictly increasing")
        self.x, self.z = x, z
        self.x_min, self.x_max = float(x[0]), float(x[-1])

    def _eval(self, x):
        return np.interp(x, self.x, self.z)

    def __repr__(self):
        return (f"SampledProfile({self.x.size} samples on [{self.x_min:g}, {self.x_max:g}] m)")


class _HarmonicProfile(Profile):
    r"""Sum of sinusoids :math:`z(x) = \sum_k A_k \cos(2\pi n_k (x - x_0) + \varphi_k)`."""

    def __init__(self, x0, length, dn, k0, amp, phase):
        self.x_min, self.x_max = float(x0), float(x0 + length)
        self.dn, self.k0 = float(dn), int(k0)
        self.coef = amp * np.exp(1j * phase)        # complex amplitudes c_k
        self.n = (k0 + np.arange(amp.size)) * dn    # spatial frequencies, cycles/m

    def _eval(self, x):
        flat = x.ravel() - self.x_min
        out = np.empty(flat.size)
        chunk = max(1, int(2e6 // max(self.n.size, 1)))
        for i in range(0, flat.size, chunk):
            xs = flat[i:i + chunk]
            out[i:i + chunk] = np.real(np.exp(2j * np.pi * np.outer(xs, self.n)) @ self.coef)
        return out.reshape(x.shape)

    def sample(self, x0, dx, n):
        """Exact values on a uniform grid by a chirp z-transform (O(N log N))."""
        from scipy.signal import czt

        n = int(n)
        self._check_domain(np.array([x0, x0 + dx * (n - 1)]))
        if n * self.n.size < 4e6:
            return Profile.sample(self, x0, dx, n)
        # z_j = Re sum_m c_m exp(2 pi i n_m (x0 - xmin + j dx)),  n_m = (k0 + m) dn
        c = self.coef * np.exp(2j * np.pi * self.n * (x0 - self.x_min))
        w = np.exp(2j * np.pi * self.dn * dx)
        s = czt(c, m=n, w=w, a=1.0)
        j = np.arange(n)
        return np.real(s * np.exp(2j * np.pi * self.k0 * self.dn * dx * j))

    def __repr__(self):
        return (f"<road profile: {self.n.size} harmonics on [{self.x_min:g}, {self.x_max:g}] m>")


# ---------------------------------------------------------------------------- roads


class Road:
    """Base class of road descriptions.

    A road yields spatial profiles (:meth:`profile`) that :func:`road_response`
    samples under each wheel; stationary random roads also expose their PSD, which
    :func:`stochastic_rms` integrates.
    """

    #: True when the road is a stationary random process with a PSD.
    stationary = False

    def profile(self, length, seed=None, start=0.0, speed=None):
        """A realisation on ``[start, start + length]`` (m); deterministic roads: ``self``."""
        return self


class ISORoad(Road):
    r"""ISO 8608 random road with a power-law displacement PSD.

    .. math:: G_d(n) = G_d(n_0) \left(\frac{n}{n_0}\right)^{-w}, \qquad n_0 = 0.1
        \text{ cycles/m},

    one-sided (:math:`\sigma^2 = \int_0^\infty G_d\,dn`). The class letter gives the
    geometric mean :math:`G_d(n_0) = 16\cdot 10^{-6}\cdot 4^{i}` m^3, :math:`i = 0..7` for
    A..H. With the default waviness :math:`w = 2` the road *slope* is white: the
    displacement is a random walk over distance and has no finite variance, but every
    suspension output of interest (accelerations, deflections, tire loads) is stationary.

    Parameters
    ----------
    road_class : str, optional
        ISO class ``'A'`` .. ``'H'`` (case-insensitive). Give either this or ``Gd0``.
    Gd0 : float, optional
        :math:`G_d(n_0)` in m^3 (m^2 per cycles/m), > 0.
    waviness : float
        Exponent :math:`w` (> 0), default 2.
    n_min, n_max : float
        Band of spatial frequencies (cycles/m) of generated profiles
        (:meth:`profile`); the PSD itself (:meth:`psd`, used by
        :func:`~halfcar_isd.stochastic.stochastic_rms`) covers the whole axis.
        Defaults 0.011 cycles/m (the lower limit of ISO 8608's classification band) and
        50 cycles/m (2 cm wavelength, shorter than any tire contact patch).

    Examples
    --------
    >>> road = ISORoad('B')
    >>> road
    ISORoad('B', Gd0=6.4e-05 m^3, waviness=2)
    >>> float(road.psd(0.1))
    6.4e-05
    >>> z = road.profile(100.0, seed=1)
    >>> z(50.0).shape
    ()
    >>> ISORoad('K')
    Traceback (most recent call last):
    ...
    ValueError: unknown ISO 8608 road class 'K'; valid classes: A, B, C, D, E, F, G, H
    """

    stationary = True

    def __init__(self, road_class=None, *, Gd0=None, waviness=2.0, n_min=0.011, n_max=50.0):
        if (road_class is None) == (Gd0 is None):
            raise TypeError("give either an ISO class ('A'..'H') or Gd0 (m^3), not both")
        if road_class is not None:
            key = road_class.upper() if isinstance(road_class, str) else road_class
            if key not in ISO_CLASSES:
                raise ValueError(
                    f"unknown ISO 8608 road class {road_class!r}; valid classes: "
                    f"{', '.join(ISO_CLASSES)}"
                )
            self.road_class = key
            self.Gd0 = ISO_CLASSES[key]
        else:
            self.road_class = None
            self.Gd0 = check_value("displacement PSD Gd0", Gd0, "m^3", positive=True)
        self.waviness = check_value("waviness w", waviness, "(dimensionless)", positive=True)
        self.n_min = check_value("lowest spatial frequency n_min", n_min, "cycles/m",
                                 positive=True)
        self.n_max = check_value("highest spatial frequency n_max", n_max, "cycles/m",
                                 positive=True)
        if self.n_max <= self.n_min:
            raise ValueError(
                f"highest spatial frequency n_max must be > n_min = {self.n_min:g} cycles/m; "
                f"got {self.n_max:g}"
            )

    def __repr__(self):
        head = f"{self.road_class!r}, " if self.road_class else ""
        return f"ISORoad({head}Gd0={self.Gd0:g} m^3, waviness={self.waviness:g})"

    def psd(self, n):
        """One-sided spatial displacement PSD :math:`G_d(n)` in m^3 at ``n`` cycles/m."""
        n = np.asarray(n, dtype=float)
        with np.errstate(divide="ignore"):
            return self.Gd0 * (n / N0) ** (-self.waviness)

    def psd_temporal(self, f, speed):
        """One-sided temporal PSD :math:`G(f) = G_d(f/v)/v` in m^2/Hz at ``f`` Hz."""
        v = check_value("speed", speed, "m/s", positive=True)
        return self.psd(np.asarray(f, dtype=float) / v) / v

    def band_variance(self, n1, n2):
        r"""Exact :math:`\int_{n_1}^{n_2} G_d(n)\,dn` in m^2 (band in cycles/m)."""
        n1, n2 = np.asarray(n1, dtype=float), np.asarray(n2, dtype=float)
        w = self.waviness
        if w == 1.0:
            return self.Gd0 * N0 * np.log(n2 / n1)
        return self.Gd0 * N0**w * (n2 ** (1 - w) - n1 ** (1 - w)) / (1 - w)

    def velocity_intensity(self, speed):
        r"""Two-sided intensity :math:`q` (m^2/s) of the white road *velocity* (waviness 2).

        For :math:`w = 2` the time derivative of the road at the wheel is white noise with
        :math:`E[\dot z(t)\dot z(t')] = q\,\delta(t - t')`,

        .. math:: q = 2\pi^2 n_0^2 G_d(n_0)\, v

        (its one-sided PSD is :math:`(2\pi f)^2 G(f) = 4\pi^2 n_0^2 G_d(n_0) v`).

        Examples
        --------
        >>> round(ISORoad('B').velocity_intensity(10.0), 8)
        0.00012633
        """
        if self.waviness != 2.0:
            raise ValueError(
                f"road velocity is white only for waviness w = 2; got w = {self.waviness:g}"
            )
        v = check_value("speed", speed, "m/s", positive=True)
        return 2 * np.pi**2 * N0**2 * self.Gd0 * v

    def temporal_tail(self, f, speed):
        r""":math:`\int_f^\infty G(f')\,df'` in m^2 (``inf`` when ``w <= 1``)."""
        v = check_value("speed", speed, "m/s", positive=True)
        if self.waviness <= 1:
            return np.inf
        w = self.waviness
        return self.Gd0 * N0**w * (f / v) ** (1 - w) / (w - 1)

    def temporal_rate_tail(self, f, speed):
        r""":math:`\int_f^\infty (2\pi f')^2 G(f')\,df'` in m^2/s^2 (``inf`` when ``w <= 3``).

        The tail of the road *velocity* spectrum, needed for outputs that the road
        velocity reaches directly (damped tires).
        """
        v = check_value("speed", speed, "m/s", positive=True)
        w = self.waviness
        if w <= 3:
            return np.inf
        return (2 * np.pi) ** 2 * self.Gd0 * N0**w * v ** (w - 1) * f ** (3 - w) / (w - 3)

    def profile(self, length, seed=None, start=0.0, speed=None):
        r"""A reproducible realisation on ``[start, start + length]`` (m).

        Sum of harmonics with uniformly random phases (ISO 8608 Annex F):

        .. math::

            z(x) = \sum_k A_k \cos\!\big(2\pi n_k (x - x_s) + \varphi_k\big),
            \qquad A_k = \sqrt{2 \int_{\text{bin } k} G_d(n)\,dn},

        :math:`n_k = k\,\Delta n`, :math:`\Delta n = 1/\text{length}` over
        ``[n_min, n_max]``. The bins tile the band, so the spatial variance of a profile
        over its length is exactly :math:`\int_{n_{min}}^{n_{max}} G_d\,dn`. The profile
        can be evaluated exactly at any ``x`` (the rear wheel's ``x - L`` included).

        Parameters
        ----------
        length : float
            Length of the realisation, m (> 0).
        seed : int or numpy.random.Generator, optional
            Seed of the random phases (same seed and length: same profile).
        start : float
            Distance of the first point, m.
        speed : float, optional
            Unused (the ISO road is defined over distance).

        Returns
        -------
        Profile
        """
        length = check_value("road length", length, "m", positive=True)
        start = _real("road start", start, "m")
        dn = 1.0 / length
        k0 = max(1, int(np.ceil(self.n_min / dn - 0.5)))
        k1 = int(np.floor(self.n_max / dn + 0.5))
        if k1 < k0:
            raise ValueError(
                f"road length {length:g} m is too short to contain any wavelength of the band "
                f"[{self.n_min:g}, {self.n_max:g}] cycles/m"
            )
        k = np.arange(k0, k1 + 1)
        edges = np.clip(np.concatenate([(k - 0.5) * dn, [(k1 + 0.5) * dn]]),
                        self.n_min, self.n_max)
        var = self.band_variance(edges[:-1], edges[1:])
        amp = np.sqrt(2.0 * np.maximum(var, 0.0))
        phase = _seed_rng(seed).uniform(0.0, 2 * np.pi, size=k.size)
        return _HarmonicProfile(start, length, dn, k0, amp, phase)


def _sinc4_tail(u0, power=0):
    r""":math:`\int_{u_0}^\infty u^p \operatorname{sinc}^4 u\,du` for ``power`` p = 0 or 2.

    p = 0 totals 1/3 from 0; p = 2 is the road-velocity tail (needs :math:`u_0 > 0`).
    Gauss-Legendre on half-unit panels over 2000 units, then :math:`\sin^4` by its mean 3/8.
    """
    nodes, weights = np.polynomial.legendre.leggauss(16)
    span = 2000.0
    edges = np.arange(u0, u0 + span + 0.25, 0.5)
    a, b = edges[:-1, None], edges[1:, None]
    u = 0.5 * (b - a) * nodes + 0.5 * (a + b)
    body = float(np.sum(0.5 * (b - a) * weights * u**power * np.sinc(u) ** 4))
    u1 = edges[-1]
    return body + 3.0 / (8.0 * np.pi**4 * (3 - power) * u1 ** (3 - power))


class WhiteNoiseRoad(Road):
    r"""The paper's "white Gaussian noise" road: i.i.d. heights every ``dt`` seconds.

    At speed :math:`v` the samples are :math:`\Delta x = v\,\Delta t` apart over distance
    (at :math:`x_k = k\Delta x`), with linear interpolation between them, so the rear
    wheel's :math:`z(x - L)` is exact for this piecewise-linear profile. Its
    time-averaged (cyclostationary) one-sided PSD is

    .. math:: G(f) = 2\sigma^2 \Delta t\, \operatorname{sinc}^4(f\,\Delta t),\qquad
        \int_0^\infty G\,df = \tfrac{2}{3}\sigma^2,

    with :math:`\operatorname{sinc} x = \sin(\pi x)/(\pi x)`. It decays only as
    :math:`f^{-4}`, and the dynamic tire load :math:`k_t (z_r - z_u)` passes road
    heights straight through, so its RMS depends on the sample time :math:`\Delta t`
    (in the limit of ideal white noise it is infinite). Body responses depend on the
    product :math:`\sigma^2\Delta t` (the low-frequency PSD level).

    Parameters
    ----------
    std : float
        Standard deviation :math:`\sigma` of the samples, m (> 0).
    dt : float
        Sample time :math:`\Delta t`, s (> 0).

    Examples
    --------
    >>> road = WhiteNoiseRoad(std=0.01, dt=0.01)
    >>> road
    WhiteNoiseRoad(std=0.01 m, dt=0.01 s)
    >>> p = road.profile(10.0, seed=0, speed=10.0)
    >>> float(p.x[1] - p.x[0])
    0.1
    """

    stationary = True

    def __init__(self, std, dt):
        self.std = check_value("white-noise road std", std, "m", positive=True)
        self.dt = check_value("white-noise road sample time dt", dt, "s", positive=True)

    def __repr__(self):
        return f"WhiteNoiseRoad(std={self.std:g} m, dt={self.dt:g} s)"

    def psd_temporal(self, f, speed=None):
        """One-sided time-averaged PSD in m^2/Hz at ``f`` Hz (independent of speed)."""
        f = np.asarray(f, dtype=float)
        return 2.0 * self.std**2 * self.dt * np.sinc(f * self.dt) ** 4

    def psd(self, n, speed):
        """One-sided spatial PSD in m^3 at ``n`` cycles/m for a run at ``speed`` m/s."""
        v = check_value("speed", speed, "m/s", positive=True)
        return self.psd_temporal(np.asarray(n, dtype=float) * v) * v

    def temporal_tail(self, f, speed=None):
        r""":math:`\int_f^\infty G(f')\,df'` in m^2."""
        f = check_value("frequency f", f, "Hz")
        return 2.0 * self.std**2 * _sinc4_tail(f * self.dt)

    def temporal_rate_tail(self, f, speed=None):
        r""":math:`\int_f^\infty (2\pi f')^2 G(f')\,df'` in m^2/s^2 (road-velocity tail)."""
        f = check_value("frequency f", f, "Hz", positive=True)
        return 2.0 * self.std**2 * (2 * np.pi / self.dt) ** 2 * _sinc4_tail(f * self.dt, power=2)

    def profile(self, length, seed=None, start=0.0, speed=None):
        """Samples every ``speed*dt`` m at ``x = k*speed*dt`` covering the interval.

        Parameters
        ----------
        length : float
            Length to cover, m (> 0).
        seed : int or numpy.random.Generator, optional
        start : float
            Start of the interval, m.
        speed : float
            Vehicle speed, m/s (required: the road is defined by its sample time).

        Returns
        -------
        SampledProfile
        """
        if speed is None:
            raise TypeError(
                "WhiteNoiseRoad.profile() needs the speed (m/s): its samples are speed*dt apart"
            )
        v = check_value("speed", speed, "m/s", positive=True)
        length = check_value("road length", length, "m", positive=True)
        start = _real("road start", start, "m")
        dx = v * self.dt
        k = np.arange(np.floor(start / dx), np.ceil((start + length) / dx) + 1)
        z = _seed_rng(seed).normal(0.0, self.std, size=k.size)
        return SampledProfile(k * dx, z)


# ---------------------------------------------------------------- deterministic roads


class _Deterministic(Road, Profile):
    def _common(self, length, start):
        self.length = check_value("length", length, "m", positive=True)
        self.start = _real("start", start, "m")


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

    def __init__(self, height=0.05, length=0.5, start=0.0):
        self.height = _real("bump height", height, "m")
        self._common(length, start)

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

    def __init__(self, depth=0.05, length=0.5, start=0.0):
        depth = check_value("pothole depth", depth, "m", positive=True)
        super().__init__(height=-depth, length=length, start=start)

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

    def __init__(self, height=0.05, length=1.0, start=0.0):
        self.height = _real("ramp height", height, "m")
        self._common(length, start)

    def _eval(self, x):
        return self.height * np.clip((x - self.start) / self.length, 0.0, 1.0)

    def __repr__(self):
        return (f"Ramp(height={self.height:g} m, length={self.length:g} m, "
                f"start={self.start:g} m)")


class Sine(_Deterministic):
    r"""Sinusoidal road :math:`z(x) = A \sin(2\pi x/\lambda + \varphi)`.

    At speed :math:`v` it excites the single frequency :math:`f = v/\lambda` Hz;
    :func:`~halfcar_isd.stochastic.stochastic_rms` gives its exact steady-state RMS.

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

    def __init__(self, amplitude=0.01, wavelength=5.0, phase=0.0):
        self.amplitude = check_value("sine amplitude", amplitude, "m", positive=True)
        self.wavelength = check_value("sine wavelength", wavelength, "m", positive=True)
        self.phase = _real("sine phase", phase, "rad")

    def _eval(self, x):
        return self.amplitude * np.sin(2 * np.pi * x / self.wavelength + self.phase)

    def __repr__(self):
        return (f"Sine(amplitude={self.amplitude:g} m, wavelength={self.wavelength:g} m, "
                f"phase={self.phase:g} rad)")
