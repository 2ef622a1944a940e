"""Two-track roads: isotropic coherence, profiles, exact RMS with the 4x4 cross-spectrum."""

import warnings

import numpy as np
import pytest
import scipy.integrate

import halfcar_isd as hc
from halfcar_isd.roads.twotrack import TwoTrackProfile, TwoTrackRoad, isotropic_coherence

ISO = hc.ISORoad("B")


@pytest.mark.parametrize("w", [2.0, 2.5, 1.6])
def test_isotropic_coherence_against_the_2d_spectrum(w):
    """gamma = int S(sqrt(k^2 + eta^2)) cos(eta B) d eta / int S d eta, S ~ k^-(w+1)."""
    B = 1.5
    for n in (0.01, 0.05, 0.2, 0.6):
        k = 2 * np.pi * n

        def S(e, k=k):
            return (k * k + e * e) ** (-(w + 1) / 2)

        num = scipy.integrate.quad(S, 0, np.inf, weight="cos", wvar=B)[0]
        den = scipy.integrate.quad(S, 0, np.inf)[0]
        assert isotropic_coherence(n, B, w) == pytest.approx(num / den, rel=1e-6, abs=1e-12)
    assert isotropic_coherence(0.0, B, w) == 1.0


def test_one_minus_coherence_has_no_cancellation():
    import scipy.special

    x = np.array([1e-7, 1e-3, 0.3, 0.99])
    road = TwoTrackRoad(ISO, track_width=1.0)
    omc = road.one_minus_coherence(x / (2 * np.pi))
    # leading terms of 1 - x K1(x) = -(x^2/2)(ln(x/2) + gamma_E - 1/2) + O(x^4 ln x)
    lead = -(x[:2] ** 2 / 2) * (np.log(x[:2] / 2) + np.euler_gamma - 0.5)
    np.testing.assert_allclose(omc[:2], lead, rtol=1e-5)
    np.testing.assert_allclose(omc[2:], 1 - x[2:] * scipy.special.k1(x[2:]), rtol=1e-13)


def test_arguments():
    with pytest.raises(TypeError, match="ISORoad"):
        TwoTrackRoad(hc.Bump(0.05, 0.5), 1.5)
    with pytest.raises(ValueError, match="track width"):
        TwoTrackRoad(ISO, -1.0)
    with pytest.raises(ValueError, match=r"\[-1, 1\]"):
        TwoTrackRoad(ISO, 1.5, coherence=1.5)
    with pytest.raises(ValueError, match="isotropic"):
        TwoTrackRoad(ISO, 1.5, coherence="iso")
    r = TwoTrackRoad(ISO, 1.5, coherence=0.3)
    assert r == TwoTrackRoad(ISO, 1.5, coherence=0.3) and r.constant == 0.3
    car = hc.FullCar(struts=hc.conventional())
    with pytest.raises(TypeError, match="TwoTrackRoad"):
        hc.stochastic_rms(car, ISO, speed=20.0)
    with pytest.raises(ValueError, match="track_width"):
        hc.stochastic_rms(car, TwoTrackRoad(ISO, 1.4), speed=20.0)
    with pytest.raises(TypeError, match="left and right"):
        hc.stochastic_rms(hc.paper_model(), TwoTrackRoad(ISO, 1.5), speed=20.0)


def test_profile_has_the_cross_spectrum():
    """Per harmonic E[c_L conj(c_R)] = gamma A^2; over a long profile the variance of
    z_L - z_R is 2 int G (1 - gamma) dn within sampling error."""
    road = TwoTrackRoad(hc.ISORoad("B", n_min=0.05, n_max=5.0), track_width=1.5)
    prof = road.profile(4000.0, seed=4)
    x = np.linspace(0.0, 4000.0, 400_001)
    d = prof.left(x) - prof.right(x)
    ref = scipy.integrate.quad(lambda n: 2 * road.road.psd(n) * road.one_minus_coherence(
        np.array(n)), 0.05, 5.0, limit=200)[0]
    assert np.mean(d**2) == pytest.approx(ref, rel=0.03)
    assert np.mean(prof.left(x) ** 2) == pytest.approx(road.road.band_variance(0.05, 5.0),
                                                       rel=0.05)
    same = TwoTrackRoad(ISO, 1.5, coherence=1.0).profile(50.0, seed=2)
    np.testing.assert_allclose(same.left(x[:500]), same.right(x[:500]), atol=1e-15)


def _car(**kw):
    return hc.FullCar(hc.FullCarParams(**kw), struts={
        "fl": hc.paper_isd(), "fr": hc.paper_isd(b=150.0), "rl": hc.conventional(),
        "rr": hc.conventional(c=1300.0)}, antiroll={"front": hc.Spring(1.5e4) | hc.Inerter(40)})


def _spectral_4x4(car, road, v, band):
    """Independent reference: int H S H^H df with the 4x4 cross-spectral matrix."""
    mck = car.matrices()
    lay = car.road_layout()
    names = [n for n, _, _ in lay]
    taus = np.array([x / v for _, x, _ in lay])
    sides = [s for _, _, s in lay]
    edges = np.geomspace(band[0] * v, band[1] * v, 400)
    xg, wg = np.polynomial.legendre.leggauss(24)
    f = ((edges[1:] - edges[:-1])[:, None] / 2 * xg + (edges[1:] + edges[:-1])[:, None] / 2)
    wts = ((edges[1:] - edges[:-1])[:, None] / 2 * wg).ravel()
    f = f.ravel()
    H = mck.frf(2 * np.pi * f, inputs=names)                 # (nf, p, 4)
    G = road.road.psd_temporal(f, v)
    gam = road.coherence_at(f / v)
    var = np.zeros(H.shape[1])
    for i in range(4):
        for j in range(4):
            c = 1.0 if sides[i] == sides[j] else gam
            ph = np.exp(-2j * np.pi * f * (taus[i] - taus[j]))
            var += np.real(np.einsum("k,kp->p", wts * G * c * ph,
                                     H[:, :, i] * np.conj(H[:, :, j])))
    return dict(zip(mck.outputs, np.sqrt(var), strict=True))


def test_exact_rms_against_the_4x4_cross_spectrum():
    car = _car(mu_fr=55.0, jx=500.0)              # left/right asymmetric
    road = TwoTrackRoad(hc.ISORoad("B"), 1.5)
    band = (0.02, 20.0)
    ex = hc.stochastic_rms(car, road, speed=20.0, band=band)
    ref = _spectral_4x4(car, road, 20.0, band)
    for k in ("body_acc", "pitch_acc", "roll_acc", "phi", "theta", "defl_fl", "tire_rr",
              "point_acc_fr", "zu_rl"):
        assert ex[k] == pytest.approx(ref[k], rel=1e-9), k
    whole = hc.stochastic_rms(car, road, speed=20.0)
    assert np.isfinite(whole["phi"]) and whole["zs"] == np.inf
    assert whole["roll_acc"] > ex["roll_acc"]


def test_coherence_one_is_the_half_car():
    p = hc.FullCarParams()
    car = hc.FullCar(p, struts=hc.paper_isd(), antiroll={"front": hc.Spring(1e4)})
    r1 = hc.stochastic_rms(car, TwoTrackRoad(ISO, 1.5, coherence=1.0), speed=20.0)
    hp = hc.HalfCarParams(ms=p.ms, js=p.jy, mu_f=2 * p.mu_fl, mu_r=2 * p.mu_rl,
                          kt_f=2 * p.kt_fl, kt_r=2 * p.kt_rl, lf=p.lf, lr=p.lr)
    s = hc.paper_isd() | hc.paper_isd()
    r0 = hc.stochastic_rms(hc.HalfCar(hp, s, s), ISO, speed=20.0)
    for k in ("body_acc", "pitch_acc", "theta", "defl_f", "zu_r"):
        assert r1[{"defl_f": "defl_fl", "zu_r": "zu_rr"}.get(k, k)] == pytest.approx(
            r0[k], rel=1e-9)
    assert r1["tire_fr"] == pytest.approx(r0["tire_f"] / 2, rel=1e-9)
    assert r1["phi"] == 0.0 and r1["roll_acc"] == 0.0
    # constant coherence: both channels by Lyapunov, = the quadrature
    road = TwoTrackRoad(ISO, 1.5, coherence=0.4)
    a = hc.stochastic_rms(car, road, speed=20.0)
    b = hc.stochastic_rms(car, road, speed=20.0, method="quadrature")
    for k in ("body_acc", "roll_acc", "defl_fl", "tire_rl"):
        assert a[k] == pytest.approx(b[k], rel=1e-8)


def test_road_response_against_exact_rms():
    car = _car()
    road = TwoTrackRoad(hc.ISORoad("B"), 1.5)
    resp = hc.road_response(car, road, speed=20.0, duration=150.0, seed=1, dt=0.0025)
    assert resp.input_labels[:4] == ["zr_fl", "zr_fr", "zr_rl", "zr_rr"]
    u = resp.inputs
    # the rear wheels see the front profile 2.5 m later: 0.125 s at 20 m/s
    lag = round(0.125 / (resp.time[1] - resp.time[0]))
    np.testing.assert_allclose(u[2, lag:], u[0, :-lag], atol=1e-9)
    sim = hc.rms(resp, skip=5.0)
    ex = hc.stochastic_rms(car, road, speed=20.0, band=(road.road.n_min, road.road.n_max))
    for k in ("body_acc", "roll_acc", "pitch_acc", "point_acc_fl", "tire_rr"):
        assert sim[k] == pytest.approx(ex[k], rel=0.05), k
    # identical tracks: no roll at all on a symmetric car
    sym = hc.FullCar(struts=hc.paper_isd())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = hc.road_response(sym, TwoTrackRoad(ISO, 1.5, coherence=1.0), speed=20.0,
                             duration=2.0, seed=3)
    assert np.abs(r.outputs[list(r.output_labels).index("phi")]).max() < 1e-15
    prof = TwoTrackProfile(hc.Bump(0.05, 0.5), hc.SampledProfile([-10.0, 100.0], [0.0, 0.0]))
    one = hc.road_response(sym, prof, speed=5.0, duration=2.0)
    assert np.abs(one.outputs[list(one.output_labels).index("phi")]).max() > 1e-3


def _gamma(n):
    return 1.0 / (1.0 + (3.0 * np.asarray(n)) ** 2)


def _complement(n):
    a = (3.0 * np.asarray(n)) ** 2
    return a / (1.0 + a)


def test_user_coherence_and_other_waviness_against_the_4x4_cross_spectrum():
    car = _car(mu_rl=60.0)
    band = (0.02, 20.0)
    roads = [TwoTrackRoad(ISO, 1.5, coherence=_gamma, complement=_complement),
             TwoTrackRoad(hc.ISORoad("B", waviness=2.5), 1.5)]
    for road in roads:
        ex = hc.stochastic_rms(car, road, speed=15.0, band=band)
        ref = _spectral_4x4(car, road, 15.0, band)
        for k in ("body_acc", "roll_acc", "phi", "defl_rl", "tire_fr"):
            assert ex[k] == pytest.approx(ref[k], rel=1e-9), (road, k)
        whole = hc.stochastic_rms(car, road, speed=15.0)
        assert np.isfinite(whole["phi"]) and whole["phi"] > ex["phi"]
    # 1 - gamma of the isotropic model off w = 2 (series) against the 2-D integral
    k, B, w = 2 * np.pi * 0.004, 1.5, 2.5

    def S(e):
        return (k * k + e * e) ** (-(w + 1) / 2)

    num = scipy.integrate.quad(lambda e: S(e) * 2 * np.sin(e * B / 2) ** 2, 0, np.inf,
                               limit=400)[0]
    den = scipy.integrate.quad(S, 0, np.inf)[0]
    assert 1 - isotropic_coherence(0.004, B, w) == pytest.approx(num / den, rel=1e-6)
