r"""Road profiles and the base classes of roads: what a road is, how a profile is evaluated.

Roads are defined **over distance** :math:`x` (m). A vehicle at speed :math:`v` sees
the front wheel input :math:`z_{r,f}(t) = z(v t)` and the rear one
:math:`z_{r,r}(t) = z(v t - L)`, :math:`L = l_f + l_r`, i.e. the front profile delayed
by :math:`\tau = L / v`. Because every profile can be evaluated at any :math:`x`, the
delay is exact at any speed (it is never rounded to a time step).

Two kinds of objects:

* a **road** (:class:`Road`) describes the excitation: the random roads
  :class:`~halfcar_isd.roads.random_roads.ISORoad` and
  :class:`~halfcar_isd.roads.random_roads.WhiteNoiseRoad`
  (:mod:`halfcar_isd.roads.random_roads`, stationary, with a power spectral density)
  and the deterministic :class:`~halfcar_isd.roads.deterministic.Bump`,
  :class:`~halfcar_isd.roads.deterministic.Pothole`,
  :class:`~halfcar_isd.roads.deterministic.Ramp` and
  :class:`~halfcar_isd.roads.deterministic.Sine`
  (:mod:`halfcar_isd.roads.deterministic`);
* a **profile** (:class:`Profile`) is one realisation :math:`z(x)` on a finite
  interval, reproducible from ``seed`` (``ISORoad.profile``, a
  :class:`HarmonicProfile`; ``WhiteNoiseRoad.profile``, a :class:`SampledProfile`, as
  for measured data). Deterministic roads are their own profiles, defined for every
  :math:`x` (zero outside the feature).

This module holds the base classes, the profiles and the argument checks the road
modules share (:func:`scalar_arg`, :func:`real_arg`, :func:`profile_args`).

Values
    Every road and profile of this module is an immutable value
    (:class:`~halfcar_isd._base.frozen.Frozen`): its attributes cannot be set or deleted
    (``AttributeError`` naming the class), the arrays it holds (``profile.x``,
    ``profile.z``, the harmonic amplitudes) are read-only copies of what was passed,
    two objects are equal -- and hash alike -- when they are of the same class and
    their defining values are equal, and :mod:`pickle` / :func:`copy.deepcopy` rebuild
    them through the constructor (caches are not serialised). ``Pothole(d)`` and
    ``Bump(-d)`` have the same heights but are different classes, hence unequal. For
    :class:`~halfcar_isd.ISORoad` the defining values are ``Gd0``, ``waviness``, ``n_min`` and
    ``n_max``; the class letter is a label derived from ``Gd0``, so
    ``ISORoad(Gd0=6.4e-5) == ISORoad('B')`` (and its ``road_class`` is ``'B'``).

Evaluating a profile
    Every profile has two entry points, which agree to rounding:

    * ``profile(x)`` at arbitrary distances ``x`` (any shape);
    * ``profile.sample(x0, dx, n)`` on the uniform grid ``x0 + dx * arange(n)``.

    For the ISO road's sum of :math:`K` harmonics (``ISORoad.profile``, :math:`K
    \approx 50` per metre by default) the direct sum costs :math:`K` complex
    exponentials per point: 0.3-0.4 ms per point at :math:`K = 5000` (100 m), 2-3 ms at
    :math:`K = 50\,000`. Neither entry point does that:

    * ``sample`` evaluates the sum exactly (to FFT rounding, ~1e-15 of the RMS) by a
      chirp z-transform (Bluestein) in blocks, :math:`O((n + K)\log(n + K))`, with every
      phase reduced modulo one cycle in error-free arithmetic: 6 ms for
      :math:`10^4` samples of 100 m, 40 ms for :math:`10^5` samples of 1 km;
    * ``profile(x)`` interpolates the exact values on a uniform grid of about
      :math:`8 k_{max}` points per period (:math:`k_{max}` the highest harmonic
      index) by a local Lagrange polynomial through :math:`p \approx 30` nodes. The grid
      is one inverse FFT, built at the first call and cached (8 ms at 100 m, 30 ms at
      1 km; about 5 s and 1 GiB at the limit of 5e6 harmonics); then each point costs
      :math:`O(p)`, about 0.2 microseconds. The interpolation error is bounded
      (:class:`HarmonicProfile`) by at most :math:`10^{-14}` times the profile's RMS,
      by construction; the measured difference from the direct sum is below
      :math:`10^{-14}` of the RMS.

    ``sample`` evaluates the exact positions :math:`x_0 + j\,dx`, ``profile(x)`` the
    doubles it is given; the rounding of those positions (:math:`\lesssim 10^{-16}
    |x| \max|z'|`) is the only difference between ``profile.sample(x0, dx, n)`` and
    ``profile(x0 + dx * np.arange(n))``. ``benchmarks/bench_road.py`` measures all this.
    Profiles longer than 5e6 harmonics or 1 GiB are refused (``ISORoad.profile``).
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._base.frozen import Frozen, readonly
from .._base.tolerances import PROFILE_CALL_RTOL, PROFILE_DOMAIN_TOL
from .._base.validate import check_scalar as _check_scalar
from .._base.validate import check_value, show

__all__ = ["HarmonicProfile", "Profile", "Road", "SampledProfile"]

_GRID_PER_HARMONIC = 8      # interpolation grid points per unit of the highest index
_MAX_ORDER = 64             # most interpolation nodes
_CZT_BLOCK = 2**18          # harmonics and samples per Bluestein transform


# ------------------------------------------------------------------------- validation


def scalar_arg(label, value, unit, *, positive=False, signed=False):
    """:func:`~halfcar_isd._base.validate.check_scalar`; text gets check_value's message."""
    if isinstance(value, (str, bytes)):
        return check_value(label, value, unit, positive=positive, signed=signed)
    return _check_scalar(label, value, unit, positive=positive, signed=signed)


def real_arg(label, value, unit):
    """A finite real scalar of any sign."""
    return scalar_arg(label, value, unit, signed=True)


def _count(label, value):
    """A non-negative integer (bool and floats rejected)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{label} must be an integer; got {show(value)}")
    if value < 0:
        raise ValueError(f"{label} must be >= 0; got {value}")
    return int(value)


def _seed_rng(seed):
    """``numpy.random.default_rng(seed)`` with a message naming the parameter."""
    if isinstance(seed, (bool, np.bool_, str, bytes, float, complex, np.inexact)):
        raise TypeError(
            "seed must be None, a non-negative integer or a numpy.random.Generator; "
            f"got {show(seed)}"
        )
    if isinstance(seed, numbers.Integral) and seed < 0:
        raise ValueError(f"seed must be a non-negative integer; got {seed}")
    try:
        return np.random.default_rng(seed)
    except (TypeError, ValueError):
        raise TypeError(
            "seed must be None, a non-negative integer or a numpy.random.Generator; "
            f"got {show(seed)}"
        ) from None


def _distances(x):
    """Distances ``x`` (m) as a float array; ``TypeError``/``ValueError`` naming ``x``."""
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError):  # ragged sequences
        arr = np.asarray(None)
    if arr.dtype.kind not in "iuf":
        raise TypeError(f"distance x must be real numbers in m; got {show(x)}")
    arr = arr.astype(float, copy=False)
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"distance x must be finite (m); got {show(x)}")
    return arr


def gib(nbytes):
    return nbytes / 2**30


# ------------------------------------------------------- error-free phase arithmetic

_SPLITTER = 134217729.0  # 2**27 + 1 (Veltkamp)


def _split(a):
    c = _SPLITTER * a
    hi = c - (c - a)
    return hi, a - hi


def _two_prod(a, b):
    """``p, e`` with ``p = fl(a b)`` and ``a b = p + e`` exactly (Dekker)."""
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def _frac_prod(a, b):
    r"""The fractional part of the *exact* product ``a * b`` (in [0, 1)), to ~1e-16.

    Dekker's two-product gives :math:`a b = p + e` exactly (``p = fl(a b)``), so a
    phase of ``a b`` cycles is reduced modulo 1 without the rounding of ``p``
    (``|a b| * 1e-16`` cycles: 6e-9 rad at 1e7 cycles).

    Examples
    --------
    >>> a, b = 123456789.0, 0.1           # exactly 12345678.90000000068532...
    >>> float(_frac_prod(a, b))
    0.9000000006853228
    >>> float(np.modf(a * b)[0])          # the rounded product keeps 9 digits
    0.900000000372529
    """
    p, e = _two_prod(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    f = (p - np.floor(p)) + e
    return f - np.floor(f)


def _frac_iprod(q, b):
    """``_frac_prod`` for an integer array ``q`` of any size up to 2**62 (int64)."""
    q = np.asarray(q, dtype=np.int64)
    hi, lo = (q >> 26).astype(float), (q & (2**26 - 1)).astype(float)
    f = _frac_prod(hi, b * 2.0**26) + _frac_prod(lo, b)
    return f - np.floor(f)


def _cis(cycles):
    """``exp(2 pi i cycles)``."""
    return np.exp(2j * np.pi * cycles)


# --------------------------------------------------------------------------- profiles


class Profile:
    """A road profile :math:`z(x)` (m) evaluable at any distance ``x`` (m) in its domain.

    An abstract interface: subclasses implement :meth:`_eval` (and may override
    :meth:`_sample` with a faster exact algorithm for uniform grids). ``x_min``/``x_max``
    bound the domain (m); deterministic roads have an infinite domain. The profiles of
    this module are also :class:`~halfcar_isd._base.frozen.Frozen` values; a user's own
    subclass need not be.
    """

    x_min = -np.inf
    x_max = np.inf

    def __call__(self, x: ArrayLike) -> NDArray[np.float64]:
        """Profile height (m) at distances ``x`` (m, finite, any shape)."""
        x = _distances(x)
        self._check_domain(x)
        return self._eval(x)

    def sample(self, x0: float, dx: float, n: int) -> NDArray[np.float64]:
        """Heights (m) on the uniform grid ``x0 + dx * arange(n)`` (m).

        Equal (to rounding) to ``self(x0 + dx * np.arange(n))``; subclasses may use a
        faster exact algorithm.

        Parameters
        ----------
        x0 : float
            First distance, m.
        dx : float
            Grid step, m (any sign).
        n : int
            Number of samples (>= 0).
        """
        x0 = real_arg("grid start x0", x0, "m")
        dx = real_arg("grid step dx", dx, "m")
        n = _count("number of samples n", n)
        if n == 0:
            return np.empty(0)
        self._check_domain(np.array([x0, x0 + dx * (n - 1)]))
        return self._sample(x0, dx, n)

    def _sample(self, x0, dx, n):
        return self._eval(x0 + dx * np.arange(n))

    def _check_domain(self, x):
        if x.size and (np.min(x) < self.x_min - PROFILE_DOMAIN_TOL
                       or np.max(x) > self.x_max + PROFILE_DOMAIN_TOL):
            raise ValueError(
                f"road profile is defined on [{self.x_min:g}, {self.x_max:g}] m; "
                f"asked for x in [{np.min(x):g}, {np.max(x):g}] m (profile shorter than the run)"
            )

    def _eval(self, x):  # pragma: no cover - abstract
        raise NotImplementedError


class SampledProfile(Frozen, Profile):
    """A profile given by samples, linearly interpolated (e.g. measured data).

    The arrays are stored as read-only copies: changing the arrays passed in does not
    change the profile. Two sampled profiles are equal when their ``x`` and ``z`` are.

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

    def __init__(self, x: ArrayLike, z: ArrayLike) -> None:
        x = check_value("profile distances x", x, "m", signed=True)
        z = check_value("profile heights z", z, "m", signed=True)
        x, z = np.asarray(x), np.asarray(z)
        if x.ndim != 1 or x.shape != z.shape or x.size < 2:
            raise ValueError(
                f"x and z must be 1-D arrays of the same length >= 2; got shapes "
                f"{x.shape} and {z.shape}"
            )
        if np.any(np.diff(x) <= 0):
            raise ValueError("profile distances x (m) must be strictly increasing")
        xr, zr = readonly(x), readonly(z)
        self._set(x=xr, z=zr, x_min=float(xr[0]), x_max=float(xr[-1]))

    def _args(self):
        return (self.x, self.z)

    def _eval(self, x):
        return np.interp(x, self.x, self.z)

    def __repr__(self):
        return (f"SampledProfile({self.x.size} samples on [{self.x_min:g}, {self.x_max:g}] m)")


def _node_factor(p):
    r""":math:`\max_{0\le t\le 1}\prod_j |t - j| / p!` over the nodes
    :math:`j = 1 - p/2, \dots, p/2` (the maximum is at :math:`t = 1/2`)."""
    half = p // 2
    return math.exp(2.0 * (math.lgamma(half + 0.5) - math.lgamma(0.5)) - math.lgamma(p + 1))


def _lagrange_bound(amp, k, size, p):
    r"""Bound of the central-interval Lagrange error with ``p`` nodes on ``size`` points.

    For :math:`z(s) = \sum_k A_k \cos(2\pi k s / N + \varphi_k)` (``s`` in grid units),
    :math:`|z^{(p)}| \le \sum_k A_k (2\pi k / N)^p`, times :func:`_node_factor`.
    """
    r = 2.0 * np.pi * np.asarray(k, dtype=float) / size
    return float(np.sum(np.asarray(amp) * r**p)) * _node_factor(p)


def _weights(p):
    """Barycentric weights of ``p`` equispaced nodes: ``(-1)^j binom(p-1, j)``."""
    return np.array([(-1.0) ** j * math.comb(p - 1, j) for j in range(p)])


def _order(amp, k, size, target):
    """The smallest even ``p`` (4 .. _MAX_ORDER) whose bound is <= ``target``."""
    lo, hi = 2, _MAX_ORDER // 2      # the bound falls with p: bisect on p / 2
    while lo < hi:
        mid = (lo + hi) // 2
        if _lagrange_bound(amp, k, size, 2 * mid) <= target:
            hi = mid
        else:
            lo = mid + 1
    return 2 * lo


class _Grid:
    """The cached interpolation grid of a harmonic profile (see :class:`HarmonicProfile`)."""

    __slots__ = ("bound", "grid", "left", "nodes", "order", "size", "weights", "windows")

    def __init__(self, amp, coef, k0, rms, order=None):
        from numpy.lib.stride_tricks import sliding_window_view
        from scipy import fft

        k1 = k0 + coef.size - 1
        size = max(fft.next_fast_len(_GRID_PER_HARMONIC * k1, real=True), 2 * _MAX_ORDER)
        spec = np.zeros(size // 2 + 1, dtype=complex)
        spec[k0:k1 + 1] = coef * (size / 2.0)
        grid = fft.irfft(spec, n=size)          # z(x_min + j L / size), exactly (rounding)
        del spec
        grid.flags.writeable = False
        k = np.arange(k0, k1 + 1)
        p = _order(amp, k, size, PROFILE_CALL_RTOL * rms) if order is None else int(order)
        self.size, self.order, self.left = size, p, p // 2 - 1
        self.bound = _lagrange_bound(amp, k, size, p)
        self.grid = grid
        self.windows = sliding_window_view(grid, p)   # windows[i] = grid[i : i + p]
        self.weights = _weights(p)
        self.nodes = np.arange(p, dtype=float) - self.left

    def __call__(self, u):
        """Interpolated heights at periods ``u`` (1-D; the profile at ``x_min + u L``)."""
        size, p = self.size, self.order
        s, err = _two_prod(u, float(size))         # s + err = u * size exactly
        j = np.floor(s)
        t = (s - j) + err                          # s = j + t, 0 <= t < 1
        low, high = t < 0.0, t >= 1.0
        j = (j - low + high).astype(np.int64) % size
        t = t + low - high
        first = j - self.left                      # first node
        inside = (first >= 0) & (first <= size - p)
        if np.all(inside):
            vals = self.windows[first]
        else:                                      # nodes wrap around the period
            vals = self.grid[(first[:, None] + np.arange(p)) % size]
        hit = t == 0.0
        c = self.weights / (np.where(hit, 0.5, t)[:, None] - self.nodes)
        out = np.einsum("ij,ij->i", c, vals) / np.sum(c, axis=1)
        if np.any(hit):
            out[hit] = self.grid[j[hit]]
        return out


class HarmonicProfile(Frozen, Profile):
    r"""Sum of harmonics :math:`z(x) = \sum_k A_k \cos(2\pi k u + \varphi_k)`,
    :math:`u = (x - x_{min})/L`, :math:`k = k_0, \dots, k_1` (periodic with period
    :math:`L`, the length).

    Parameters
    ----------
    start : float
        :math:`x_{min}`, m.
    length : float
        :math:`L`, m (> 0); the profile is defined on ``[start, start + length]``.
    k0 : int
        Index of the first harmonic (>= 1): frequencies :math:`n_k = k / L` cycles/m.
    amp, phase : array_like
        :math:`A_k` (m, >= 0) and :math:`\varphi_k` (rad).

    Attributes
    ----------
    x_min, x_max, length, k0, amp, phase
        As given (``x_max = start + length``); the arrays are read-only copies.
    dn : float
        :math:`1/L`, cycles/m.
    n, coef : numpy.ndarray
        Frequencies :math:`n_k` (cycles/m) and complex amplitudes
        :math:`A_k e^{i\varphi_k}` (m), read-only.
    rms : float
        Spatial RMS over one period, :math:`\sqrt{\sum_k A_k^2 / 2}` (m).
    harmonics : int
        :math:`K`.

    Notes
    -----
    *Uniform grids* (:meth:`sample`): :math:`z_j = \operatorname{Re}\sum_m c_m W^{mj}`
    (:math:`c_m = A_m e^{i\varphi_m}`, :math:`W = e^{2\pi i\,dx/L}`) is a chirp
    z-transform, computed by Bluestein's identity :math:`mj = (m^2 + j^2 - (j-m)^2)/2`
    with FFTs in blocks of at most :math:`2^{18}` harmonics by :math:`2^{18}` samples:
    :math:`O((n + K)\log)` time, bounded memory. Every phase (the chirp's
    :math:`(dx/L)\,l^2/2` cycles included) is reduced modulo 1 in error-free arithmetic
    (:func:`_frac_prod`), so the result has the rounding of an FFT (~1e-15 of the RMS)
    -- ``scipy.signal.czt``'s ``W ** (l**2 / 2)`` loses ``|phase| * 1e-16`` and had
    errors of 1e-8 of the RMS on a 3 km profile. ``sample`` evaluates the exact grid
    :math:`u_j = u_0 + j\,dx/L`; ``self(x0 + dx * arange(n))`` evaluates the rounded
    doubles of the same positions, so the two differ by that rounding,
    :math:`\lesssim 10^{-16}|x|\max|z'|` (1e-13 to 1e-12 of the RMS on 100 m to 1 km
    of an ISO road), and agree to 1e-14 where the positions are exact doubles.

    *Arbitrary points* (``__call__``): :math:`z` is a trigonometric polynomial of degree
    :math:`k_1`. Its exact values :math:`g_i = z(x_{min} + iL/N)` on :math:`N \ge 8 k_1`
    points per period are one inverse real FFT (built at the first call, cached). At
    :math:`s = uN = j + t`, :math:`0 \le t < 1`, the profile is the Lagrange polynomial
    :math:`P` through the :math:`p` nodes :math:`j + 1 - p/2, \dots, j + p/2`
    (barycentric form, periodic indices), :math:`O(p)` per point, and

    .. math::

        |z - P| \le \frac{\Pi_p}{p!}\sum_k A_k \left(\frac{2\pi k}{N}\right)^p,
        \qquad \Pi_p = \prod_{i=1}^{p/2} \left(i - \tfrac12\right)^2 ,
        \qquad \frac{2\pi k}{N} \le \frac{\pi}{4}.

    Proof: the Lagrange remainder is :math:`z^{(p)}(\xi)\,\omega(s)/p!`,
    :math:`\omega(s) = \prod_i (s - s_i)`; in grid units
    :math:`|z^{(p)}| \le \sum_k A_k (2\pi k/N)^p`; and on the central interval
    :math:`|\omega| \le \Pi_p`, its value at :math:`t = 1/2`, because :math:`\omega` is
    symmetric about that point and has exactly one critical point between two
    consecutive nodes. :math:`p` (even, :math:`\le 64`, about 30) is the smallest with a
    bound :math:`\le 10^{-14}` times the RMS (``_grid().order``, ``_grid().bound``);
    for a single harmonic the error reaches 0.8 to 1 times the bound (tested). The
    split :math:`s = j + t` is exact (two-product), so ``__call__`` evaluates the same
    :math:`u` as the direct sum (:meth:`_direct_sum`, the reference) and they differ
    by the bound plus rounding (~1e-15 of the RMS).
    """

    k0: int
    amp: NDArray[np.float64]
    phase: NDArray[np.float64]
    n: NDArray[np.float64]

    def __init__(self, start, length, k0, amp, phase):
        start = real_arg("profile start", start, "m")
        length = scalar_arg("profile length", length, "m", positive=True)
        k0 = _count("first harmonic index k0", k0)
        amp = np.asarray(check_value("harmonic amplitudes", amp, "m"))
        phase = np.asarray(check_value("harmonic phases", phase, "rad", signed=True))
        if amp.ndim != 1 or amp.shape != phase.shape or amp.size == 0 or k0 < 1:
            raise ValueError(
                "a harmonic profile needs k0 >= 1 and 1-D amplitudes and phases of one "
                f"length >= 1; got k0 = {k0}, shapes {amp.shape} and {phase.shape}"
            )
        amp, phase = readonly(amp), readonly(phase)
        coef = amp * np.exp(1j * phase)           # complex amplitudes c_k
        coef.flags.writeable = False
        dn = 1.0 / length
        n = readonly((k0 + np.arange(amp.size)) * dn)   # spatial frequencies, cycles/m
        self._set(x_min=start, x_max=start + length, length=length, dn=dn, k0=k0,
                  amp=amp, phase=phase, coef=coef, n=n,
                  rms=float(np.sqrt(0.5 * np.sum(amp**2))))

    def _args(self):
        return (self.x_min, self.length, self.k0, self.amp, self.phase)

    @property
    def harmonics(self):
        """Number of harmonics :math:`K`."""
        return self.amp.size

    def _grid(self):
        grid = self.__dict__.get("_cache_grid")
        if grid is None:
            grid = _Grid(self.amp, self.coef, self.k0, self.rms)
            self._set(_cache_grid=grid)
        return grid

    def _eval(self, x):
        grid = self._grid()
        flat = x.ravel()
        out = np.empty(flat.size)
        chunk = max(1, 2**18 // grid.order)
        for i in range(0, flat.size, chunk):
            out[i:i + chunk] = grid((flat[i:i + chunk] - self.x_min) * self.dn)
        return out.reshape(x.shape)

    def _direct_sum(self, x):
        """Reference: the sum of harmonics at ``x`` (m), O(K) per point (phases mod 1)."""
        x = np.asarray(x, dtype=float)
        u = (x.ravel() - self.x_min) * self.dn
        k = self.k0 + np.arange(self.coef.size, dtype=float)
        out = np.empty(u.size)
        chunk = max(1, 2**20 // k.size)
        for i in range(0, u.size, chunk):
            cycles = _frac_prod(u[i:i + chunk, None], k)
            out[i:i + chunk] = np.real(_cis(cycles) @ self.coef)
        return out.reshape(x.shape)

    def _sample(self, x0, dx, n):
        r"""``z`` at :math:`u_j = u_0 + j\alpha` by blocks of Bluestein transforms.

        :math:`u_0 = (x_0 - x_{min})/L` and :math:`\alpha = dx/L` are rounded once; every
        phase after that is reduced exactly (so the blocking does not change the result).
        Harmonics and samples are split in blocks of at most ``2**18`` (bounded memory).
        """
        from scipy import fft

        K, block = self.coef.size, _CZT_BLOCK
        kb, mb = min(K, block), min(n, block)
        u0, alpha = (x0 - self.x_min) * self.dn, dx * self.dn
        ell = np.arange(max(kb, mb))
        chirp = _cis(_frac_prod(0.5 * ell.astype(float) ** 2, alpha))   # W^(l^2/2)
        size = fft.next_fast_len(mb + kb - 1)
        h = np.zeros(size, dtype=complex)        # conj(chirp) at l = -(kb-1) .. mb-1
        h[:mb] = np.conj(chirp[:mb])
        if kb > 1:
            h[size - kb + 1:] = np.conj(chirp[kb - 1:0:-1])
        h = fft.fft(h)
        out = np.zeros(n)
        for j0 in range(0, n, mb):
            m = min(mb, n - j0)
            j = ell[:m]
            for i0 in range(0, K, kb):
                coef = self.coef[i0:i0 + kb]
                q = ell[:coef.size]
                k = self.k0 + i0                 # z_j = Re sum_q c e^{2 pi i (k+q) u_(j0+j)}
                a = coef * chirp[:coef.size] * _cis(
                    _frac_prod(q, u0) + _frac_iprod(q * j0, alpha))
                y = fft.ifft(fft.fft(a, size) * h)[:m]
                pre = _frac_prod(k, u0) + _frac_iprod(k * (j0 + j), alpha)
                out[j0:j0 + m] += np.real(_cis(pre) * chirp[:m] * y)
        return out

    def __repr__(self):
        return (f"<road profile: {self.coef.size} harmonics on [{self.x_min:g}, "
                f"{self.x_max:g}] m>")


# ---------------------------------------------------------------------------- roads


class Road:
    """Base class of road descriptions.

    A road yields spatial profiles (:meth:`profile`) that :func:`~halfcar_isd.road_response`
    samples under each wheel; stationary random roads also expose their PSD, which
    :func:`~halfcar_isd.stochastic_rms` integrates.
    """

    #: True when the road is a stationary random process with a PSD.
    stationary = False

    def profile(self, length: float, seed: int | np.random.Generator | None = None,
                start: float = 0.0, speed: float | None = None) -> Any:
        """A realisation on ``[start, start + length]`` (m); deterministic roads: ``self``.

        Returns a :class:`Profile` (a :class:`~halfcar_isd.TwoTrackProfile` for a
        two-track road).
        """
        profile_args(length, seed, start, speed)
        return self


def profile_args(length, seed, start, speed):
    """Validated ``(length, rng, start, speed)`` of a ``profile()`` call."""
    length = scalar_arg("road length", length, "m", positive=True)
    start = real_arg("road start", start, "m")
    if speed is not None:
        speed = scalar_arg("speed", speed, "m/s", positive=True)
    return length, _seed_rng(seed), start, speed


# ---------------------------------------------------------------- deterministic roads


def rebuild(cls, kwargs):
    """Unpickle a value whose constructor takes keywords."""
    return cls(**kwargs)
