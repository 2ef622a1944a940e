"""Road profiles: ISO 8608 PSD and realisations, white noise, deterministic roads."""

import math
from fractions import Fraction

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

import halfcar_isd.roads.profiles as road_module
from halfcar_isd.roads import (
    ISO_CLASSES,
    Bump,
    ISORoad,
    Pothole,
    Ramp,
    SampledProfile,
    Sine,
    WhiteNoiseRoad,
)
from halfcar_isd.roads.profiles import HarmonicProfile, _Grid, _node_factor


def test_iso_class_values():
    # ISO 8608 Table: geometric means 16, 64, 256, ... x 1e-6 m^3 at n0 = 0.1 cycles/m
    expected = [16, 64, 256, 1024, 4096, 16384, 65536, 262144]
    np.testing.assert_allclose([ISO_CLASSES[c] * 1e6 for c in "ABCDEFGH"], expected)
    road = ISORoad("c")
    assert road.road_class == "C"
    np.testing.assert_allclose(road.psd([0.1, 0.2, 1.0]), 256e-6 * np.array([1, 0.25, 0.01]))
    np.testing.assert_allclose(ISORoad(Gd0=1e-5, waviness=3).psd(0.2), 1e-5 / 8)


def test_iso_bad_input():
    with pytest.raises(ValueError, match="unknown ISO 8608 road class 'K'; valid classes: A, B"):
        ISORoad("K")
    with pytest.raises(TypeError, match="either an ISO class"):
        ISORoad("B", Gd0=1e-6)
    with pytest.raises(ValueError, match="Gd0 must be > 0 m\\^3; got -1"):
        ISORoad(Gd0=-1.0)
    with pytest.raises(ValueError, match="waviness w must be > 0"):
        ISORoad("A", waviness=0)
    with pytest.raises(ValueError, match="n_max must be > n_min"):
        ISORoad("A", n_min=1.0, n_max=0.5)
    with pytest.raises(ValueError, match="road length must be > 0 m"):
        ISORoad("A").profile(-3.0)


def test_band_variance_matches_numerical_integral_of_psd():
    road = ISORoad("D", waviness=2.5)
    num, _ = scipy.integrate.quad(road.psd, 0.05, 3.0, limit=200)
    np.testing.assert_allclose(road.band_variance(0.05, 3.0), num, rtol=1e-10)


def test_profile_variance_equals_psd_integral_over_band():
    # one-sided PSD: the spatial variance over the band is the integral of Gd, not half/twice
    road = ISORoad("B", n_min=0.05, n_max=5.0)
    length = 400.0
    p = road.profile(length, seed=7)
    x = np.arange(0.0, length, 0.02)  # a whole number of periods of every harmonic
    z = p.sample(0.0, 0.02, x.size)
    expected = scipy.integrate.quad(road.psd, 0.05, 5.0, limit=200)[0]
    np.testing.assert_allclose(np.mean(z**2), expected, rtol=1e-6)


def test_profile_psd_by_welch():
    # an independent estimate of the one-sided PSD of a long realisation
    road = ISORoad("C", n_min=0.02, n_max=10.0)
    dx = 0.04
    p = road.profile(4000.0, seed=3)
    z = p.sample(0.0, dx, 100000)
    n, G = scipy.signal.welch(z, fs=1 / dx, nperseg=4096)  # one-sided density, m^2/(cycles/m)
    band = (n > 0.2) & (n < 4.0)
    ratio = G[band] / road.psd(n[band])
    assert abs(np.mean(ratio) - 1) < 0.05  # a factor 2 error would give 0.5 or 2


def test_profile_reproducible_and_exact_on_grid():
    road = ISORoad("B")
    p1 = road.profile(300.0, seed=11, start=-2.5)
    p2 = road.profile(300.0, seed=11, start=-2.5)
    p3 = road.profile(300.0, seed=12, start=-2.5)
    x = np.array([-2.5, 0.3, 17.123, 296.0])
    np.testing.assert_array_equal(p1(x), p2(x))
    assert not np.allclose(p1(x), p3(x))
    # the fast chirp-z evaluation on a grid equals the direct sum of harmonics
    zg = p1.sample(-2.5, 0.0011, 200000)
    idx = np.array([0, 1, 999, 123456, 199999])
    np.testing.assert_allclose(zg[idx], p1(-2.5 + 0.0011 * idx), rtol=0, atol=1e-11 * np.std(zg))


def test_profile_outside_domain():
    p = ISORoad("B").profile(10.0, seed=0)
    with pytest.raises(ValueError, match="profile shorter than the run"):
        p(11.0)


def test_white_noise_road():
    road = WhiteNoiseRoad(std=0.02, dt=0.005)
    p = road.profile(500.0, seed=1, speed=20.0)
    np.testing.assert_allclose(np.diff(p.x), 0.1)
    n = p.z.size
    assert abs(np.std(p.z) / 0.02 - 1) < 4 / np.sqrt(2 * n)
    # PSD integrates to the time-averaged variance 2/3 std^2 of the interpolated profile
    f = np.linspace(0, 2e4, 2_000_001)
    total = scipy.integrate.trapezoid(road.psd_temporal(f), f)
    np.testing.assert_allclose(total, 2 / 3 * 0.02**2, rtol=1e-4)
    np.testing.assert_allclose(road.temporal_tail(0.0), 2 / 3 * 0.02**2, rtol=1e-9)
    np.testing.assert_allclose(road.temporal_tail(100.0),
                               scipy.integrate.trapezoid(road.psd_temporal(f[f >= 100]),
                                                         f[f >= 100]), rtol=1e-3)
    with pytest.raises(TypeError, match="needs the speed"):
        road.profile(10.0)
    with pytest.raises(ValueError, match="sample time dt must be > 0 s"):
        WhiteNoiseRoad(std=0.01, dt=0.0)


def test_white_noise_profile_linear_between_samples():
    p = WhiteNoiseRoad(std=0.01, dt=0.01).profile(5.0, seed=2, speed=10.0, start=-2.5)
    xm = 0.5 * (p.x[:-1] + p.x[1:])
    np.testing.assert_allclose(p(xm), 0.5 * (p.z[:-1] + p.z[1:]))


def test_deterministic_roads():
    b = Bump(height=0.05, length=0.5, start=1.0)
    np.testing.assert_allclose(b([0.9, 1.0, 1.25, 1.5, 2.0]), [0, 0, 0.05, 0, 0], atol=1e-15)
    np.testing.assert_allclose(Bump(height=-0.02, length=1.0)(0.5), -0.02)
    np.testing.assert_allclose(Pothole(depth=0.02, length=1.0)(0.5), -0.02)
    np.testing.assert_allclose(Ramp(height=0.1, length=2.0)([-1, 1, 5]), [0, 0.05, 0.1])
    np.testing.assert_allclose(Sine(amplitude=0.01, wavelength=2.0)([0.5, 1.0]), [0.01, 0],
                               atol=1e-15)
    with pytest.raises(ValueError, match="length must be > 0 m; got 0"):
        Bump(height=0.05, length=0.0)
    with pytest.raises(ValueError, match="pothole depth must be > 0 m"):
        Pothole(depth=-0.01)
    with pytest.raises(TypeError, match="bump height must be a real number in m"):
        Bump(height="high")


def test_sampled_profile_validation():
    with pytest.raises(ValueError, match="strictly increasing"):
        SampledProfile([0, 2, 1], [0, 0, 0])
    with pytest.raises(ValueError, match="same length"):
        SampledProfile([0, 1], [0, 0, 0])


# ----------------------------------------------- fast evaluation of harmonic profiles

EPS = np.finfo(float).eps


def exact_heights(p, u):
    """Independent reference: sum of harmonics at periods ``u`` (Fractions), phases
    ``k u`` reduced modulo 1 in rational arithmetic, then summed in floats."""
    k = [int(v) for v in p.k0 + np.arange(p.amp.size)]
    out = []
    for ui in u:
        ui = Fraction(ui)
        cycles = np.array([float((kk * ui) % 1) for kk in k])
        out.append(float(np.sum(p.amp * np.cos(2 * np.pi * cycles + p.phase))))
    return np.array(out)


def periods(p, x):
    """The periods u = (x - x_min) / L as every evaluation path computes them."""
    return [float(v) for v in (np.asarray(x, dtype=float) - p.x_min) * p.dn]


PROFILES = {
    "B 100 m": lambda: ISORoad("B").profile(100.0, seed=1),
    "D w=1.5 300 m": lambda: ISORoad("D", waviness=1.5).profile(300.0, seed=2, start=-2.5),
    "narrow high band": lambda: ISORoad("B", n_min=5.0, n_max=7.0).profile(100.0, seed=3),
    "10 harmonics": lambda: ISORoad("A", n_max=1.0).profile(10.0, seed=4, start=1e3),
    "w=3.5 odd length": lambda: ISORoad(Gd0=1e-5, waviness=3.5, n_min=0.5).profile(57.3, seed=5),
}


@pytest.mark.parametrize("name", PROFILES)
def test_call_equals_direct_sum_within_the_proved_bound(name):
    p = PROFILES[name]()
    grid = p._grid()
    rng = np.random.default_rng(0)
    x = np.concatenate([
        rng.uniform(p.x_min, p.x_max, 2000),
        [p.x_min, p.x_max, p.x_min - 5e-10, p.x_max + 5e-10],    # ends (within tolerance)
        p.x_min + p.length * np.array([1, 2, 17, grid.size - 1]) / grid.size,   # nodes
        p.x_min + p.length * (np.array([0.5, 3.5, grid.size - 0.5]) / grid.size),  # wrap
    ])
    z = p(x)
    ref = p._direct_sum(x)
    rounding = 32 * EPS * float(np.sum(p.amp))
    assert grid.bound <= 1e-14 * p.rms
    assert np.max(np.abs(z - ref)) <= grid.bound + rounding
    assert np.max(np.abs(z - ref)) <= 1e-13 * p.rms
    # the reference itself against rational phase reduction (independent of _frac_prod)
    idx = np.r_[0:6, 2000:2004]
    exact = exact_heights(p, periods(p, x[idx]))
    np.testing.assert_allclose(ref[idx], exact, rtol=0, atol=1e-14 * p.rms)
    np.testing.assert_allclose(z[idx], exact, rtol=0, atol=1e-13 * p.rms)


def test_call_is_faster_than_the_direct_sum_path_and_keeps_shapes():
    # (no wall-clock assertion: the grid is built once and reused, and shapes survive)
    p = ISORoad("B").profile(100.0, seed=1)
    assert "_cache_grid" not in p.__dict__
    assert p(50.0).shape == ()
    grid = p._grid()
    x = np.linspace(1.0, 99.0, 12).reshape(3, 4)
    z = p(x)
    assert z.shape == (3, 4)
    assert p._grid() is grid
    np.testing.assert_allclose(z, p._direct_sum(x), rtol=0, atol=1e-13 * p.rms)
    # a point alone or inside a batch: the same value to rounding, bounded by the
    # forward error of the barycentric sum (whatever order its terms are added in)
    alone = np.array([float(p(v)) for v in x.ravel()])
    assert np.all(np.abs(alone - z.ravel()) <= barycentric_rounding_bound(p, x.ravel()))


def barycentric_rounding_bound(p, x):
    """Twice the forward rounding bound of the interpolation ``sum(c v) / sum(c)`` at the
    distances ``x`` (m): ``gamma_n (sum|c v| + |z| sum|c|) / |sum c|`` per evaluation,
    ``gamma_n = n eps / (1 - n eps)`` with ``n`` = 2 x order + 2 operations per term;
    on (or within rounding of) a grid node, ``2 gamma_n max|v|``."""
    g = p._grid()
    s = (x - p.x_min) * p.dn * g.size
    j = np.floor(s)
    t = s - j
    hit = t == 0.0
    c = g.weights / (np.where(hit, 0.5, t)[:, None] - g.nodes)
    v = g.grid[(j.astype(np.int64)[:, None] - g.left + np.arange(g.order)) % g.size]
    n = 2 * g.order + 2
    gamma = n * np.finfo(float).eps / (1 - n * np.finfo(float).eps)
    z = np.abs(np.sum(c * v, axis=1) / np.sum(c, axis=1))
    bound = 2 * gamma * (np.sum(np.abs(c * v), axis=1) + z * np.sum(np.abs(c), axis=1)) \
        / np.abs(np.sum(c, axis=1))
    return np.where(hit, 2 * gamma * np.abs(v).max(axis=1), bound)


@pytest.mark.parametrize("k0", [1, 8, 40])
@pytest.mark.parametrize("order", [4, 6, 8, 12])
def test_interpolation_bound_holds_and_is_tight_for_one_harmonic(k0, order):
    # a single harmonic: the Lagrange remainder bound is attained (up to the phase)
    p = HarmonicProfile(0.0, 1.0, k0, [1.0], [0.3])
    grid = _Grid(p.amp, p.coef, p.k0, p.rms, order=order)
    u = np.random.default_rng(1).uniform(0.0, 1.0, 20000)
    err = np.max(np.abs(grid(u) - np.cos(2 * np.pi * k0 * u + 0.3)))
    assert err <= grid.bound * (1 + 1e-6) + 64 * EPS
    if grid.bound > 1e-12:
        assert err >= 0.5 * grid.bound   # the bound is not loose (a wrong constant fails)


def test_interpolation_bound_holds_for_a_road_at_low_order():
    p = ISORoad("B").profile(100.0, seed=1)
    u = np.random.default_rng(2).uniform(0.0, 1.0, 3000)
    ref = p._direct_sum(p.x_min + u * p.length)
    for order in (4, 8, 16):
        grid = _Grid(p.amp, p.coef, p.k0, p.rms, order=order)
        err = np.max(np.abs(grid(u) - ref))
        assert 1e-3 * grid.bound < err <= grid.bound


def test_node_factor_is_the_maximum_of_the_node_polynomial():
    for p in (2, 4, 10, 30):
        t = np.linspace(0.0, 1.0, 100001)
        nodes = np.arange(p) - (p // 2 - 1)
        w = np.max(np.prod(np.abs(t[:, None] - nodes), axis=1)) / math.factorial(p)
        np.testing.assert_allclose(_node_factor(p), w, rtol=1e-9)


def test_sample_has_exact_phases():
    # scipy's czt (the former path) was 4e-10 of the RMS off here, 1e-8 on 3 km
    p = ISORoad("B").profile(300.0, seed=11, start=-2.5)
    x0, dx, n = -2.5, 0.0011, 200000
    z = p.sample(x0, dx, n)
    idx = np.array([0, 1, 999, 123456, 199999])
    u0, alpha = Fraction(float((x0 - p.x_min) * p.dn)), Fraction(float(dx * p.dn))
    exact = exact_heights(p, [u0 + int(j) * alpha for j in idx])
    np.testing.assert_allclose(z[idx], exact, rtol=0, atol=1e-14 * p.rms)


def test_sample_blocks_do_not_change_the_result(monkeypatch):
    p = ISORoad("C").profile(20.0, seed=3, start=5.0)          # 1000 harmonics
    x0, dx, n = 5.3, 0.0123, 1500
    whole = p.sample(x0, dx, n)
    monkeypatch.setattr(road_module, "_CZT_BLOCK", 64)        # 16 x 24 blocks
    blocked = p.sample(x0, dx, n)
    np.testing.assert_allclose(blocked, whole, rtol=0, atol=1e-14 * p.rms)
    idx = np.array([0, 63, 64, 65, 1000, 1499])
    u0, alpha = Fraction(float((x0 - p.x_min) * p.dn)), Fraction(float(dx * p.dn))
    exact = exact_heights(p, [u0 + int(j) * alpha for j in idx])
    np.testing.assert_allclose(blocked[idx], exact, rtol=0, atol=1e-14 * p.rms)


def test_sample_and_call_agree():
    # dyadic length and step: the grid positions are exact doubles, both paths see the
    # same periods and agree to rounding
    p = ISORoad("B").profile(128.0, seed=4)
    n, dx = 8192, 2.0**-6
    np.testing.assert_allclose(p.sample(0.0, dx, n), p(dx * np.arange(n)), rtol=0,
                               atol=1e-14 * p.rms)
    # otherwise they differ by the rounding of the positions, eps |x| max|z'|
    p = ISORoad("B", waviness=1.5).profile(300.0, seed=5, start=3.0)
    x0, dx, n = 3.0, 0.0123, 24000
    slope = float(np.sum(2 * np.pi * p.n * p.amp))              # >= max |z'|
    np.testing.assert_allclose(p.sample(x0, dx, n), p(x0 + dx * np.arange(n)), rtol=0,
                               atol=1e-14 * p.rms + 4 * EPS * 303.0 * slope)


def test_profile_evaluation_rejects_bad_distances():
    p = ISORoad("B").profile(10.0, seed=0)
    with pytest.raises(ValueError, match="distance x must be finite"):
        p(np.nan)
    with pytest.raises(ValueError, match="distance x must be finite"):
        p([1.0, np.inf])
    with pytest.raises(TypeError, match="distance x must be real numbers in m; got 'a'"):
        p("a")
    with pytest.raises(TypeError, match="distance x must be real numbers"):
        p([1.0 + 2j])
    with pytest.raises(TypeError, match=r"number of samples n must be an integer; got 10\.0"):
        p.sample(0.0, 0.1, 10.0)
    with pytest.raises(TypeError, match="number of samples n must be an integer; got True"):
        p.sample(0.0, 0.1, True)
    with pytest.raises(ValueError, match="number of samples n must be >= 0; got -1"):
        p.sample(0.0, 0.1, -1)
    with pytest.raises(TypeError, match="grid step dx must be a single real number in m"):
        p.sample(0.0, [0.1], 3)
    with pytest.raises(ValueError, match="profile shorter than the run"):
        p.sample(0.0, 0.1, 102)
    assert p.sample(0.0, 0.1, 0).shape == (0,)
    np.testing.assert_array_equal(Bump(0.05, 1.0).sample(0.0, 0.25, 5),
                                  Bump(0.05, 1.0)(0.25 * np.arange(5)))
