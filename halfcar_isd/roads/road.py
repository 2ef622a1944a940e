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

Values
    Every road and profile of this module is an immutable value
    (:class:`~halfcar_isd._base.frozen.Frozen`): its attributes cannot be set or deleted
    (``AttributeError`` naming the class), the arrays it holds (``profile.x``,
    ``profile.z``, the harmonic amplitudes) are read-only copies of what was passed,
    two objects are equal -- and hash alike -- when they are of the same class and
    their defining values are equal, and :mod:`pickle` / :func:`copy.deepcopy` rebuild
    them through the constructor (caches are not serialised). ``Pothole(d)`` and
    ``Bump(-d)`` have the same heights but are different classes, hence unequal. For
    :class:`ISORoad` the defining values are ``Gd0``, ``waviness``, ``n_min`` and
    ``n_max``; the class letter is a label derived from ``Gd0``, so
    ``ISORoad(Gd0=6.4e-5) == ISORoad('B')`` (and its ``road_class`` is ``'B'``).

Evaluating a profile
    Every profile has two entry points, which agree to rounding:

    * ``profile(x)`` at arbitrary distances ``x`` (any shape);
    * ``profile.sample(x0, dx, n)`` on the uniform grid ``x0 + dx * arange(n)``.

    For the ISO road's sum of :math:`K` harmonics (:meth:`ISORoad.profile`, :math:`K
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
      (:class:`_HarmonicProfile`) by at most :math:`10^{-14}` times the profile's RMS,
      by construction; the measured difference from the direct sum is below
      :math:`10^{-14}` of the RMS.

    ``sample`` evaluates the exact positions :math:`x_0 + j\,dx`, ``profile(x)`` the
    doubles it is given; the rounding of those positions (:math:`\lesssim 10^{-16}
    |x| \max|z'|`) is the only difference between ``profile.sample(x0, dx, n)`` and
    ``profile(x0 + dx * np.arange(n))``. ``benchmarks/bench_road.py`` measures all this.
    Profiles longer than 5e6 harmonics or 1 GiB are refused (:meth:`ISORoad.profile`).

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

import math
import numbers

import numpy as np

from .._base.frozen import Frozen, readonly
from .._base.validate import check_scalar as _check_scalar
from .._base.validate import check_value, show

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

#: Most harmonics :meth:`ISORoad.profile` generates.
MAX_HARMONICS = 5_000_000
#: Most memory (bytes) a generated profile may need.
MAX_PROFILE_BYTES = 2**30
_BYTES_PER_HARMONIC = 112   # amplitudes, phases, coefficients, frequencies, temporaries
_BYTES_STORED = 48          # per harmonic kept by the profile (amp, phase, coef, n)
_BYTES_PER_GRID_HARMONIC = 200  # building the grid: 8 doubles per harmonic index, x 3
_BYTES_PER_SAMPLE = 48      # white-noise profile: x, z, their copies, temporaries
_GRID_PER_HARMONIC = 8      # interpolation grid points per unit of the highest index
_CALL_RTOL = 1e-14          # interpolation error bound, relative to the profile's RMS
_MAX_ORDER = 64             # most interpolation nodes
_CZT_BLOCK = 2**18          # harmonics and samples per Bluestein transform


# ------------------------------------------------------------------------- validation


def _scalar(label, value, unit, *, positive=False, signed=False):
    """:func:`~halfcar_isd._base.validate.check_scalar`; text gets check_value's message."""
    if isinstance(value, (str, bytes)):
        return check_value(label, value, unit, positive=positive, signed=signed)
    return _check_scalar(label, value, unit, positive=positive, signed=signed)


def _real(label, value, unit):
    """A finite real scalar of any sign."""
    return _scalar(label, value, unit, signed=True)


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


def _gib(nbytes):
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

    def __call__(self, x):
        """Profile height (m) at distances ``x`` (m, finite, any shape)."""
        x = _distances(x)
        self._check_domain(x)
        return self._eval(x)

    def sample(self, x0, dx, n):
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
        x0 = _real("grid start x0", x0, "m")
        dx = _real("grid step dx", dx, "m")
        n = _count("number of samples n", n)
        if n == 0:
            return np.empty(0)
        self._check_domain(np.array([x0, x0 + dx * (n - 1)]))
        return self._sample(x0, dx, n)

    def _sample(self, x0, dx, n):
        return self._eval(x0 + dx * np.arange(n))

    def _check_domain(self, x):
        if x.size and (np.min(x) < self.x_min - 1e-9 or np.max(x) > self.x_max + 1e-9):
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

    def __init__(self, x, z):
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
        x, z = readonly(x), readonly(z)
        self._set(x=x, z=z, x_min=float(x[0]), x_max=float(x[-1]))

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
    """The cached interpolation grid of a harmonic profile (see :class:`_HarmonicProfile`)."""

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
        p = _order(amp, k, size, _CALL_RTOL * rms) if order is None else int(order)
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


class _HarmonicProfile(Frozen, Profile):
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

    def __init__(self, start, length, k0, amp, phase):
        start = _real("profile start", start, "m")
        length = _scalar("profile length", length, "m", positive=True)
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

    A road yields spatial profiles (:meth:`profile`) that :func:`road_response`
    samples under each wheel; stationary random roads also expose their PSD, which
    :func:`stochastic_rms` integrates.
    """

    #: True when the road is a stationary random process with a PSD.
    stationary = False

    def profile(self, length, seed=None, start=0.0, speed=None):
        """A realisation on ``[start, start + length]`` (m); deterministic roads: ``self``."""
        _profile_args(length, seed, start, speed)
        return self


def _profile_args(length, seed, start, speed):
    """Validated ``(length, rng, start, speed)`` of a ``profile()`` call."""
    length = _scalar("road length", length, "m", positive=True)
    start = _real("road start", start, "m")
    if speed is not None:
        speed = _scalar("speed", speed, "m/s", positive=True)
    return length, _seed_rng(seed), start, speed


class ISORoad(Frozen, Road):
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
        :func:`~halfcar_isd.stochastic_rms`) covers the whole axis.
        Defaults 0.011 cycles/m (the lower limit of ISO 8608's classification band) and
        50 cycles/m (2 cm wavelength, shorter than any tire contact patch).

    Notes
    -----
    An immutable value: two ISO roads are equal (and hash alike) when ``Gd0``,
    ``waviness``, ``n_min`` and ``n_max`` are equal. ``road_class`` is a label derived
    from ``Gd0``: a ``Gd0`` equal to a class's geometric mean gets that letter
    (``ISORoad(Gd0=6.4e-5).road_class == 'B'``), any other value ``None``.

    Examples
    --------
    >>> road = ISORoad('B')
    >>> road
    ISORoad('B', Gd0=6.4e-05 m^3, waviness=2)
    >>> road == ISORoad(Gd0=6.4e-5)
    True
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
            if not isinstance(road_class, str):
                raise TypeError(
                    f"road_class must be one of 'A'..'H' (str); got {show(road_class)}"
                )
            key = road_class.upper()
            if key not in ISO_CLASSES:
                raise ValueError(
                    f"unknown ISO 8608 road class {road_class!r}; valid classes: "
                    f"{', '.join(ISO_CLASSES)}"
                )
            Gd0 = ISO_CLASSES[key]
        else:
            Gd0 = _scalar("displacement PSD Gd0", Gd0, "m^3", positive=True)
            key = next((c for c, g in ISO_CLASSES.items() if g == Gd0), None)
        waviness = _scalar("waviness w", waviness, "(dimensionless)", positive=True)
        n_min = _scalar("lowest spatial frequency n_min", n_min, "cycles/m", positive=True)
        n_max = _scalar("highest spatial frequency n_max", n_max, "cycles/m", positive=True)
        if n_max <= n_min:
            raise ValueError(
                f"highest spatial frequency n_max must be > n_min = {n_min:g} cycles/m; "
                f"got {n_max:g}"
            )
        self._set(road_class=key, Gd0=Gd0, waviness=waviness, n_min=n_min, n_max=n_max)

    def _args(self):
        # the defining values (the constructor takes them by keyword: see __reduce__)
        return (self.Gd0, self.waviness, self.n_min, self.n_max)

    def __reduce__(self):
        return (_rebuild, (type(self), {"Gd0": self.Gd0, "waviness": self.waviness,
                                        "n_min": self.n_min, "n_max": self.n_max}))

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
        can be evaluated at any ``x`` (the rear wheel's ``x - L`` included), to within
        1e-14 of its RMS, at a fraction of a microsecond per point (module docstring).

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
            Evaluate it at arbitrary distances (``profile(x)``) or on a uniform grid
            (``profile.sample(x0, dx, n)``); see the module docstring for the cost.

        Raises
        ------
        ValueError
            A length so short that no harmonic falls in ``[n_min, n_max]``, or so long
            that the profile would need more than 5e6 harmonics
            (:math:`(n_{max} - n_{min})\,\text{length}`) or more than 1 GiB of memory.
        """
        length, rng, start, _ = _profile_args(length, seed, start, speed)
        dn = 1.0 / length
        k0 = max(1, math.ceil(self.n_min / dn - 0.5))
        k1 = math.floor(self.n_max / dn + 0.5)
        if k1 < k0:
            raise ValueError(
                f"road length {length:g} m is too short to contain any wavelength of the band "
                f"[{self.n_min:g}, {self.n_max:g}] cycles/m"
            )
        self._check_size(length, k1 - k0 + 1, k1)
        k = np.arange(k0, k1 + 1)
        edges = np.clip(np.concatenate([(k - 0.5) * dn, [(k1 + 0.5) * dn]]),
                        self.n_min, self.n_max)
        var = self.band_variance(edges[:-1], edges[1:])
        amp = np.sqrt(2.0 * np.maximum(var, 0.0))
        phase = rng.uniform(0.0, 2 * np.pi, size=k.size)
        return _HarmonicProfile(start, length, k0, amp, phase)

    def _check_size(self, length, count, k1):
        # peak memory: generating the profile, or later building its interpolation grid
        nbytes = max(_BYTES_PER_HARMONIC * count,
                     _BYTES_STORED * count + _BYTES_PER_GRID_HARMONIC * k1)
        if count <= MAX_HARMONICS and nbytes <= MAX_PROFILE_BYTES:
            return
        band = self.n_max - self.n_min
        per_metre = max(_BYTES_PER_HARMONIC * band,
                        _BYTES_STORED * band + _BYTES_PER_GRID_HARMONIC * self.n_max)
        longest = min(MAX_HARMONICS / band, MAX_PROFILE_BYTES / per_metre)
        raise ValueError(
            f"road length {length:g} m needs {count} harmonics over [{self.n_min:g}, "
            f"{self.n_max:g}] cycles/m (about {_gib(nbytes):.3g} GiB with its interpolation "
            "grid); the limits are "
            f"{MAX_HARMONICS:.0e} harmonics and {_gib(MAX_PROFILE_BYTES):g} GiB: use a shorter "
            f"run (<= {0.999 * longest:.4g} m here) or a lower n_max"
        )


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


class WhiteNoiseRoad(Frozen, Road):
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
        self._set(std=_scalar("white-noise road std", std, "m", positive=True),
                  dt=_scalar("white-noise road sample time dt", dt, "s", positive=True))

    def _args(self):
        return (self.std, self.dt)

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

        Raises
        ------
        ValueError
            A profile that would need more than 1 GiB (about 2e7 samples).
        """
        if speed is None:
            raise TypeError(
                "WhiteNoiseRoad.profile() needs the speed (m/s): its samples are speed*dt apart"
            )
        length, rng, start, v = _profile_args(length, seed, start, speed)
        dx = v * self.dt
        first, last = math.floor(start / dx), math.ceil((start + length) / dx)
        count = last - first + 1
        if _BYTES_PER_SAMPLE * count > MAX_PROFILE_BYTES:
            longest = (MAX_PROFILE_BYTES / _BYTES_PER_SAMPLE - 2) * dx
            raise ValueError(
                f"road length {length:g} m needs {count} white-noise samples {dx:g} m apart "
                f"(about {_gib(_BYTES_PER_SAMPLE * count):.3g} GiB, limit "
                f"{_gib(MAX_PROFILE_BYTES):g} GiB): use a shorter run (<= {longest:.4g} m "
                "here) or a longer sample time dt"
            )
        k = np.arange(first, last + 1, dtype=float)
        z = rng.normal(0.0, self.std, size=k.size)
        return SampledProfile(k * dx, z)


# ---------------------------------------------------------------- deterministic roads


class _Deterministic(Frozen, Road, Profile):
    """A deterministic road: its own profile, defined for every ``x``; a frozen value."""

    def _common(self, name, length, start):
        self._set(length=_scalar(f"{name} length", length, "m", positive=True),
                  start=_real(f"{name} start", start, "m"))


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
        self._set(height=_real("bump height", height, "m"))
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

    def __init__(self, depth=0.05, length=0.5, start=0.0):
        depth = _scalar("pothole depth", depth, "m", positive=True)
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

    def __init__(self, height=0.05, length=1.0, start=0.0):
        self._set(height=_real("ramp height", height, "m"))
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

    def __init__(self, amplitude=0.01, wavelength=5.0, phase=0.0):
        self._set(amplitude=_scalar("sine amplitude", amplitude, "m", positive=True),
                  wavelength=_scalar("sine wavelength", wavelength, "m", positive=True),
                  phase=_real("sine phase", phase, "rad"))

    def _args(self):
        return (self.amplitude, self.wavelength, self.phase)

    def _eval(self, x):
        return self.amplitude * np.sin(2 * np.pi * x / self.wavelength + self.phase)

    def __repr__(self):
        return (f"Sine(amplitude={self.amplitude:g} m, wavelength={self.wavelength:g} m, "
                f"phase={self.phase:g} rad)")


def _rebuild(cls, kwargs):
    """Unpickle a value whose constructor takes keywords."""
    return cls(**kwargs)
