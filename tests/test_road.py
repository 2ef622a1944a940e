"""Road profiles: ISO 8608 PSD and realisations, white noise, deterministic roads."""

import numpy as np
import pytest
import scipy.integrate
import scipy.signal

from halfcar_isd.road import (
    ISO_CLASSES,
    Bump,
    ISORoad,
    Pothole,
    Ramp,
    SampledProfile,
    Sine,
    WhiteNoiseRoad,
)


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
    np.testing.assert_allclose(zg[idx], p1(-2.5 + 0.0011 * idx), atol=1e-9 * np.std(zg))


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
