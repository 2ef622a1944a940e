"""Exact stochastic RMS: closed forms, two quarter cars, quadrature, simulations, Wk."""

import itertools
import threading
import time
import warnings

import control as ct
import numpy as np
import pytest
import scipy.integrate

import halfcar_isd as hc
from halfcar_isd.analysis.response import rms, road_response
from halfcar_isd.analysis.stochastic import stochastic_rms
from halfcar_isd.analysis.weighting import wk_filter, wk_gain
from halfcar_isd.roads import Bump, ISORoad, Sine, WhiteNoiseRoad

V = 40 / 3.6
METRICS = ["body_acc", "pitch_acc", "defl_f", "defl_r", "tire_f", "tire_r"]


@pytest.fixture(scope="module")
def models():
    return {s: hc.paper_model(s) for s in ("isd", "conventional", "conventional_rigid")}


def _skyhook(k=4e4, c=2e3, m=400.0):
    """Mass on a spring from the road, damper to the ground: outputs acc and zs."""
    return ct.ss([[0, 1], [-k / m, -c / m]], [[0], [k / m]],
                 [[-k / m, -c / m], [1, 0]], [[k / m], [0]], inputs=["zr"],
                 outputs=["acc", "zs"])


def test_sdof_closed_forms():
    k, c, m = 4e4, 2e3, 400.0
    wn, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    road = ISORoad("C")
    q = road.velocity_intensity(20.0)
    np.testing.assert_allclose(q, 2 * np.pi**2 * 0.1**2 * 256e-6 * 20.0)
    out = stochastic_rms(_skyhook(k, c, m), road, speed=20.0)
    np.testing.assert_allclose(out["acc"] ** 2, q * wn**3 / (4 * zeta), rtol=1e-9)
    assert out["zs"] == np.inf  # a random-walk road has no finite displacement variance
    # relative damper, suspension deflection: the classic q / (4 zeta wn), indep. of k
    g = ct.tf([-m, 0, 0], [m, c, k])
    defl = ct.ss(g, inputs=["zr"], outputs=["defl"])
    out = stochastic_rms(defl, road, speed=20.0)
    np.testing.assert_allclose(out["defl"] ** 2, q / (4 * zeta * wn), rtol=1e-9)


def test_white_noise_road_closed_form():
    # dt -> 0 with std^2*dt fixed: white displacement noise of two-sided PSD std^2*dt
    k, c, m = 4e4, 2e3, 400.0
    wn, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    road = WhiteNoiseRoad(std=0.01, dt=1e-5)
    out = stochastic_rms(_skyhook(k, c, m), road, speed=10.0)
    np.testing.assert_allclose(out["zs"] ** 2, 1e-4 * 1e-5 * wn / (4 * zeta), rtol=1e-4)


def test_delay_cross_term_closed_form():
    # y = G z(t) - G z(t - tau), G = a s / (s + a): var = q a (1 - exp(-a tau))
    a, L, v = 3.0, 2.5, 5.0
    sys = ct.ss(np.diag([-a, -a]), np.eye(2), [[-a**2, a**2]], [[a, -a]],
                inputs=["zr_f", "zr_r"], outputs=["y"])
    road = ISORoad("D")
    q = road.velocity_intensity(v)
    out = stochastic_rms(sys, road, v, wheelbase=L)
    np.testing.assert_allclose(out["y"] ** 2, q * a * (1 - np.exp(-a * L / v)), rtol=1e-9)
    quad = stochastic_rms(sys, road, v, wheelbase=L, method="quadrature")
    np.testing.assert_allclose(quad["y"], out["y"], rtol=1e-5)


@pytest.mark.parametrize("layout", ["isd", "conventional", "conventional_rigid"])
def test_lyapunov_equals_quadrature(models, layout):
    road = ISORoad("B")
    lyap = stochastic_rms(models[layout], road, V, method="lyapunov")
    quad = stochastic_rms(models[layout], road, V, method="quadrature")
    for k in METRICS:
        np.testing.assert_allclose(lyap[k], quad[k], rtol=1e-6, err_msg=k)
    assert np.isfinite(lyap["theta"]) and lyap["zs"] == np.inf and lyap["zu_f"] == np.inf


def _acc_autocov_quarter(qc, road, v, tau):
    """Variance and lag-tau autocovariance of body_acc by python-control FRF + trapezoid."""
    f = np.concatenate([np.linspace(1e-6, 40.0, 100001), np.geomspace(40.0, 4000.0, 4001)[1:]])
    H = ct.frequency_response(qc[qc.output_labels.index("body_acc"), 0], 2 * np.pi * f)
    S = np.abs(H.complex.ravel()) ** 2 * road.psd_temporal(f, v)
    return (scipy.integrate.trapezoid(S, f),
            scipy.integrate.trapezoid(S * np.cos(2 * np.pi * f * tau), f))


def test_half_car_splits_into_two_quarter_cars(models):
    # Table 1 has js = ms*lf*lr: the half car is two independent quarter cars of ms/2
    p = models["isd"].params
    np.testing.assert_allclose(p.js, p.ms * p.lf * p.lr)
    qc = hc.quarter_car(hc.QuarterCarParams(ms=p.ms / 2, mu=p.mu_f, kt=p.kt_f), hc.paper_isd())
    road = ISORoad("B")
    half = stochastic_rms(models["isd"], road, V)
    quarter = stochastic_rms(qc, road, V)
    for hk, qk in [("defl_f", "defl"), ("defl_r", "defl"), ("tire_f", "tire"),
                   ("tire_r", "tire")]:
        np.testing.assert_allclose(half[hk], quarter[qk], rtol=1e-8, err_msg=hk)
    # body and pitch acceleration mix the two corners with the delay tau = L/v:
    # zs = (zf + zr)/2, theta = (zf - zr)/L for lf = lr
    L = p.lf + p.lr
    var, cov = _acc_autocov_quarter(qc, road, V, L / V)
    np.testing.assert_allclose(var, quarter["body_acc"] ** 2, rtol=1e-5)
    np.testing.assert_allclose(half["body_acc"] ** 2, (var + cov) / 2, rtol=1e-5)
    np.testing.assert_allclose(half["pitch_acc"] ** 2, 2 * (var - cov) / L**2, rtol=1e-5)


def test_general_waviness_against_scipy_quad():
    k, c, m = 4e4, 2e3, 400.0
    road = ISORoad("C", waviness=2.5)
    out = stochastic_rms(_skyhook(k, c, m), road, speed=15.0)

    def integrand(f):
        s = 2j * np.pi * f
        return abs(s**2 * k / (m * s**2 + c * s + k)) ** 2 * road.psd_temporal(f, 15.0)

    ref = sum(scipy.integrate.quad(integrand, a, b, limit=400)[0]
              for a, b in [(0, 1), (1, 3), (3, 10), (10, 100), (100, np.inf)])
    np.testing.assert_allclose(out["acc"] ** 2, ref, rtol=1e-6)


def _batch_check(resp, exact, keys, skip=2.0, nbatch=12):
    t = resp.time
    keep = t >= skip
    for k in keys:
        y = resp.outputs[resp.output_labels.index(k)][keep]
        batches = np.array([np.mean(b**2) for b in np.array_split(y, nbatch)])
        se = np.std(batches, ddof=1) / np.sqrt(nbatch)   # sampling error of the mean square
        ms = np.mean(y**2)
        assert abs(ms - exact[k] ** 2) < 4 * se, (k, ms, exact[k] ** 2, se)
        assert se < 0.1 * ms  # the check is not vacuous


def test_agrees_with_iso_simulation(models):
    road = ISORoad("B")
    resp = road_response(models["isd"], road, V, 200.0, seed=5)
    exact = stochastic_rms(models["isd"], road, V, band=(road.n_min, road.n_max))
    _batch_check(resp, exact, METRICS + ["theta"])
    full = stochastic_rms(models["isd"], road, V)
    # the band [0.011, 50] cycles/m holds all but the short-wavelength tire-load tail
    for k in METRICS:
        assert 0 < (full[k] - exact[k]) / full[k] < 3e-3


def test_agrees_with_white_noise_simulation(models):
    road = WhiteNoiseRoad(std=0.01, dt=0.01)
    resp = road_response(models["conventional"], road, V, 200.0, seed=2, warn=False)
    exact = stochastic_rms(models["conventional"], road, V)
    _batch_check(resp, exact, METRICS + ["zs", "theta"])


def test_sine_road_steady_state(models):
    road = Sine(amplitude=0.01, wavelength=4.0)  # 2.5 Hz; tau = 0.625 periods
    exact = stochastic_rms(models["isd"], road, 10.0, weighting="Wk")
    resp = road_response(models["isd"], road, 10.0, 40.0, dt=0.001)
    sim = rms(resp, skip=30.0)  # 10 s = 25 whole periods
    for k in METRICS + ["zs", "theta"]:
        np.testing.assert_allclose(sim[k], exact[k], rtol=2e-3, err_msg=k)
    np.testing.assert_allclose(exact["body_acc_wk"], exact["body_acc"] * wk_gain(2.5),
                               rtol=1e-12)


# ISO 2631-1:1997 Table 3, Wk (x 1000): the four values of the issue ...
WK_ISSUE = {0.5: 418, 1.0: 482, 6.3: 1054, 80.0: 132}
# ... and more points of the same table
WK_MORE = {0.1: 31.2, 2.0: 531, 4.0: 967, 8.0: 1036, 12.5: 902, 16.0: 768, 31.5: 405,
           100.0: 88.7}


def _unit(x):
    """One unit in the last (3rd significant) digit of a tabulated value."""
    return 10.0 ** (np.floor(np.log10(x)) - 2)


@pytest.mark.parametrize(("table", "units"), [(WK_ISSUE, 0.5), (WK_MORE, 1.0)])
def test_wk_against_iso_table(table, units):
    f = np.array(list(table))
    ref = np.array(list(table.values())) / 1000
    assert np.all(np.abs(wk_gain(f) - ref) <= units * _unit(ref)), wk_gain(f)
    W = wk_filter()
    resp = ct.frequency_response(W, 2 * np.pi * f)
    np.testing.assert_allclose(np.abs(resp.complex.ravel()), wk_gain(f), rtol=1e-9)
    assert W.input_labels == ["acc"] and W.output_labels == ["acc_wk"]


def test_weighted_body_acc(models):
    road = ISORoad("B")
    lyap = stochastic_rms(models["isd"], road, V, weighting="Wk")
    quad = stochastic_rms(models["isd"], road, V, weighting="Wk", method="quadrature")
    np.testing.assert_allclose(lyap["body_acc_wk"], quad["body_acc_wk"], rtol=1e-6)
    np.testing.assert_allclose(lyap["body_acc"], stochastic_rms(models["isd"], road, V)
                               ["body_acc"], rtol=1e-12)
    assert 0.3 * lyap["body_acc"] < lyap["body_acc_wk"] < 1.1 * lyap["body_acc"]


def test_bad_input(models):
    m = models["isd"]
    with pytest.raises(TypeError, match="needs a stationary road"):
        stochastic_rms(m, Bump(), V)
    with pytest.raises(ValueError, match="speed must be > 0 m/s; got -1"):
        stochastic_rms(m, ISORoad("B"), -1.0)
    with pytest.raises(ValueError, match="weighting must be None or 'Wk'"):
        stochastic_rms(m, ISORoad("B"), V, weighting="Wd")
    with pytest.raises(ValueError, match="method='lyapunov' needs"):
        stochastic_rms(m, ISORoad("B", waviness=3), V, method="lyapunov")
    unstable = ct.ss([[0.1]], [[1]], [[1]], 0, inputs=["zr"], outputs=["y"])
    with pytest.raises(ValueError, match="not asymptotically stable"):
        stochastic_rms(unstable, ISORoad("B"), V)
    with pytest.raises(ValueError, match="band must satisfy"):
        stochastic_rms(m, ISORoad("B"), V, band=(2.0, 1.0))


# --- tire damping: the road velocity reaches the tire load directly ---------------------

DAMPED = {"ct_f": 300.0, "ct_r": 150.0}


def _brute_force_variance(model, psd, v, segments):
    """Integral of |H_f + H_r e^{-jw tau}|^2 G(f) by the trapezoid rule on the direct
    M, C, K FRF (which keeps c_t d(zr)/dt exactly): independent of the state space.
    ``segments``: (f_start, f_stop, df) in Hz."""
    mck = model.matrices()
    tau = model.params.wheelbase / v
    total = np.zeros(len(mck.outputs))
    chunks = [(a, min(a + 500.0, b), df) for a0, b, df in segments
              for a in np.arange(a0, b, 500.0)]
    for f0, f1, df in chunks:
        f = np.linspace(f0, f1, round((f1 - f0) / df) + 1)
        w = 2 * np.pi * f
        H = mck.frf(w, inputs=["zr_f", "zr_r"])
        h = H[:, :, 0] + H[:, :, 1] * np.exp(-1j * w * tau)[:, None]
        total += scipy.integrate.trapezoid(np.abs(h) ** 2 * psd(f)[:, None], f, axis=0)
    return dict(zip(mck.outputs, np.sqrt(total), strict=True))


def test_damped_tires_on_white_noise_road_against_brute_force():
    model = hc.paper_model(**DAMPED)
    road = WhiteNoiseRoad(std=0.01, dt=0.01)
    v = 40 / 3.6
    exact = stochastic_rms(model, road, speed=v)
    # up to 30 kHz: the c_t * road-velocity tail decays only as 1/f
    ref = _brute_force_variance(model, road.psd_temporal, v,
                                [(0.0, 200.0, 0.005), (200.0, 30000.0, 0.05)])
    for name in ("body_acc", "pitch_acc", "defl_f", "tire_f", "tire_r"):
        assert exact[name] == pytest.approx(ref[name], rel=1e-4), name
    # and the damping term matters: without it the tire load would differ by percents
    undamped_term = stochastic_rms(model.system(), road, speed=v, wheelbase=2.5)
    assert abs(undamped_term["tire_f"] / exact["tire_f"] - 1) > 0.02


def test_damped_tires_on_iso_road_have_infinite_tire_load():
    exact = stochastic_rms(hc.paper_model(**DAMPED), ISORoad("B"), speed=20.0)
    assert exact["tire_f"] == np.inf and exact["tire_r"] == np.inf
    assert np.isfinite(exact["body_acc"]) and np.isfinite(exact["defl_f"])
    # body outputs are still exact: Lyapunov and quadrature agree
    quad = stochastic_rms(hc.paper_model(**DAMPED), ISORoad("B"), speed=20.0,
                          method="quadrature")
    assert quad["body_acc"] == pytest.approx(exact["body_acc"], rel=1e-6)


def test_damped_tires_sine_road_simulation_and_exact_match_mck():
    model = hc.paper_model(**DAMPED)
    v, road = 10.0, Sine(amplitude=0.01, wavelength=5.0)
    w0, tau = 2 * np.pi * v / road.wavelength, model.params.wheelbase / v
    H = model.matrices().frf([w0], inputs=["zr_f", "zr_r"])[0]
    ref = np.abs(H[:, 0] + H[:, 1] * np.exp(-1j * w0 * tau)) * road.amplitude / np.sqrt(2)
    ref = dict(zip(model.outputs, ref, strict=True))
    exact = stochastic_rms(model, road, speed=v)
    sim = rms(road_response(model, road, speed=v, duration=20.0), skip=10.0)
    for name in ("tire_f", "tire_r", "defl_f", "pitch_acc"):
        assert exact[name] == pytest.approx(ref[name], rel=1e-9), name
        assert sim[name] == pytest.approx(ref[name], rel=1e-3), name


# --- exact or a clear refusal: stiff tires, bands near n = 0, low speeds -------------------

STIFF = {"kt_f": 1e11, "kt_r": 1e11}


def test_stiff_tires_lyapunov_equals_quadrature_and_no_warnings():
    model = hc.paper_model(**STIFF)
    road = ISORoad("B")
    with warnings.catch_warnings():
        warnings.simplefilter("error")              # no LinAlgWarning / RuntimeWarning
        lyap = stochastic_rms(model, road, 10.0)
        quad = stochastic_rms(model, road, 10.0, method="quadrature")
    for k in METRICS + ["theta"]:
        np.testing.assert_allclose(lyap[k], quad[k], rtol=1e-9, err_msg=k)
    # the numbers of the issue (quadrature): 164, 138, 1.69e8; theta finite
    assert lyap["body_acc"] == pytest.approx(163.8633227, rel=1e-8)
    assert lyap["pitch_acc"] == pytest.approx(138.2609764, rel=1e-8)
    assert lyap["tire_f"] == pytest.approx(1.694448795e8, rel=1e-8)
    assert np.isfinite(lyap["theta"]) and lyap["zs"] == np.inf


def _zs_band_reference(model, road, v, n1, n2):
    """zs variance over a band by scipy.integrate.quad on log-spaced pieces of the direct
    M, C, K FRF (independent of the package's quadrature)."""
    mck = model.matrices()
    tau = model.params.wheelbase / v

    def integrand(f):
        w = 2 * np.pi * np.array([f])
        H = mck.frf(w, inputs=["zr_f", "zr_r"], outputs="zs")[0, 0]
        return abs(H[0] + H[1] * np.exp(-1j * w[0] * tau)) ** 2 * road.psd_temporal(f, v)

    edges = np.geomspace(n1 * v, n2 * v, 60)
    return sum(scipy.integrate.quad(integrand, a, b, epsrel=1e-12, limit=200)[0]
               for a, b in itertools.pairwise(edges))


def test_band_near_zero_is_exact_and_band_from_zero_is_inf(models):
    road = ISORoad("B")
    out = stochastic_rms(models["isd"], road, 10.0, band=(1e-6, 1.0))
    ref = _zs_band_reference(models["isd"], road, 10.0, 1e-6, 1.0)
    assert out["zs"] ** 2 == pytest.approx(ref, rel=1e-8)
    assert out["zs"] == pytest.approx(0.800, abs=1e-3)          # the issue's 0.800 m
    zero = stochastic_rms(models["isd"], road, 10.0, band=(0.0, 1.0))
    assert zero["zs"] == np.inf and zero["zu_f"] == np.inf      # 1/f^2 at 0: not integrable
    assert np.isfinite(zero["theta"]) and np.isfinite(zero["body_acc"])
    assert zero["body_acc"] == pytest.approx(out["body_acc"], rel=1e-9)


def test_low_speed_is_fast_and_exact(models):
    road = ISORoad("B")
    t0 = time.perf_counter()
    lyap = stochastic_rms(models["isd"], road, 1e-4)
    quad = stochastic_rms(models["isd"], road, 1e-4, method="quadrature")
    assert time.perf_counter() - t0 < 5.0          # the old quadrature ran out of memory
    for k in METRICS:
        np.testing.assert_allclose(quad[k], lyap[k], rtol=1e-8, err_msg=k)
    other = stochastic_rms(models["isd"], ISORoad("B", waviness=2.5), 1e-4)
    assert all(np.isfinite(other[k]) for k in METRICS + ["theta"])


def test_nearly_undamped_mode_is_exact_on_lyapunov_path_or_refused():
    # a soft main spring with the ISD branch: a mode with damping ratio 3e-9
    qc = hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(66.63) | (
        (hc.Spring(79710.0) | hc.Damper(1504.0)) + hc.Inerter(10.9)))
    # the model: too sensitive to the rounding of its state space for the Lyapunov path,
    # and too narrow a resonance for the quadrature -> a refusal naming the mode
    with pytest.raises(ValueError, match=r"damping ratio 3\.1e-09"):
        stochastic_rms(qc, ISORoad(Gd0=3e-4), 9.7)
    with pytest.raises(ValueError, match=r"damping ratio 3\.1e-09"):
        stochastic_rms(qc, ISORoad(Gd0=3e-4, waviness=3.8), 9.7)
    # (the variance is proportional to 1/damping: a relative change of 1e-14 in the
    # state-space entries moves it by 1e-4, which the rounding-sensitivity probe sees)


def test_unsupported_body_is_refused():
    with pytest.warns(RuntimeWarning, match="not statically supported"):
        qc = hc.QuarterCar(hc.QuarterCarParams(), hc.Damper(1000.0))
    with pytest.raises(ValueError, match=r"not asymptotically stable.*unsupported body"):
        stochastic_rms(qc, ISORoad("B"), 10.0)


def test_argument_checks(models):
    m, road = models["isd"], ISORoad("B")
    with pytest.raises(TypeError, match=r"speed must be a single real number in m/s; got "
                                        r"array\(\[10, 20\]\)"):
        stochastic_rms(m, road, np.array([10, 20]))
    for bad in (True, "10", None):
        with pytest.raises(TypeError, match="speed"):
            stochastic_rms(m, road, bad)
    for bad in (0.0, np.nan, np.inf):
        with pytest.raises(ValueError, match="speed"):
            stochastic_rms(m, road, bad)
    with pytest.raises(TypeError, match=r"band must be a pair \(n1, n2\) of spatial "
                                        r"frequencies in cycles/m; got 5"):
        stochastic_rms(m, road, V, band=5)
    with pytest.raises(ValueError, match=r"band must be a pair .* got 3 values"):
        stochastic_rms(m, road, V, band=(0, 1, 2))
    with pytest.raises(ValueError, match=r"band must satisfy 0 <= n1 < n2 \(cycles/m\)"):
        stochastic_rms(m, road, V, band=(1.0, 1.0))
    with pytest.raises(ValueError, match="band lower limit n1 must be >= 0 cycles/m; got -1"):
        stochastic_rms(m, road, V, band=(-1, 1))
    with pytest.raises(ValueError, match="band upper limit n2 must be finite"):
        stochastic_rms(m, road, V, band=(0, np.inf))
    for bad in (("a", 1), (True, 1), ([0.1], 1)):
        with pytest.raises(TypeError, match="band lower limit n1"):
            stochastic_rms(m, road, V, band=bad)
    with pytest.raises(TypeError, match="weighting must be None or 'Wk'; got 3"):
        stochastic_rms(m, road, V, weighting=3)
    with pytest.raises(TypeError, match="method must be 'auto', 'lyapunov' or 'quadrature'"):
        stochastic_rms(m, road, V, method=None)
    with pytest.raises(ValueError, match="method must be"):
        stochastic_rms(m, road, V, method="lyap")
    with pytest.raises(ValueError, match="wheelbase = 3 m contradicts the model's lf \\+ lr"):
        stochastic_rms(m, road, V, wheelbase=3.0)
    qc = hc.QuarterCar(hc.QuarterCarParams(), hc.paper_isd())
    with pytest.raises(ValueError, match="wheelbase applies only to systems with two road"):
        stochastic_rms(qc, road, V, wheelbase=2.5)
    grid = hc.paper_model(k1=np.array([2e4, 3e4]))
    with pytest.raises(ValueError, match="scalar parameters"):
        stochastic_rms(grid, road, V)


def test_sine_road_band():
    m = hc.paper_model()
    road = Sine(amplitude=0.01, wavelength=4.0)         # n0 = 0.25 cycles/m
    full = stochastic_rms(m, road, 10.0)
    assert stochastic_rms(m, road, 10.0, band=(0.2, 0.3)) == full
    assert stochastic_rms(m, road, 10.0, band=(0.3, 1.0))["body_acc"] == 0.0


# --- thread safety: no warning filters touched, no warnings emitted ---------------------


def test_threads_leave_warning_filters_and_model_warnings_alone():
    before = list(warnings.filters)
    models = [hc.paper_model(ct_f=300.0, ct_r=300.0, ms=700.0 + i) for i in range(4)]
    road = ISORoad("B")
    results, errors = [None] * 4, []

    def work(i):
        try:
            for _ in range(3):
                results[i] = stochastic_rms(models[i], road, 20.0, weighting="Wk")
        except Exception as exc:  # reported below
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert warnings.filters == before
    for i, r in enumerate(results):
        assert r == stochastic_rms(models[i], road, 20.0, weighting="Wk")
    fresh = hc.paper_model(ct_f=300.0, ct_r=301.0)
    with pytest.warns(UserWarning, match="tire damping makes the road velocity feed through"):
        fresh.system()


def test_library_code_never_touches_warning_filters():
    import inspect

    from halfcar_isd.analysis import (
        response,
        stochastic,
        stochastic_lowfreq,
        stochastic_lyapunov,
        stochastic_problem,
        stochastic_quadrature,
        stochastic_twotrack,
    )

    for mod in (response, stochastic, stochastic_lowfreq, stochastic_lyapunov,
                stochastic_problem, stochastic_quadrature, stochastic_twotrack):
        src = inspect.getsource(mod)
        for word in ("catch_warnings", "filterwarnings", "simplefilter"):
            assert word not in src, (mod.__name__, word)


def test_outputs_selects_a_subset_with_the_same_values():
    model = hc.paper_model()
    road = ISORoad("B")
    full = stochastic_rms(model, road, 11.0, weighting="Wk")
    some = stochastic_rms(model, road, 11.0, weighting="Wk", outputs=["body_acc_wk", "tire_r"])
    assert list(some) == ["body_acc_wk", "tire_r"]
    for k, v in some.items():
        assert v == pytest.approx(full[k], rel=1e-12)
    one = stochastic_rms(model, road, 11.0, outputs="theta", band=(0.01, 1.0))
    assert list(one) == ["theta"]
    assert one["theta"] == pytest.approx(
        stochastic_rms(model, road, 11.0, band=(0.01, 1.0))["theta"], rel=1e-10)


@pytest.mark.parametrize("bad, exc, match", [
    ("nope", ValueError, "unknown output 'nope'"),
    (["zs", "body_acc_wk"], ValueError, "unknown output 'body_acc_wk'"),
    (5, TypeError, "outputs must be an output name"),
    ([], ValueError, "outputs is empty"),
])
def test_outputs_validated(bad, exc, match):
    with pytest.raises(exc, match=match):
        stochastic_rms(hc.paper_model(), ISORoad("B"), 11.0, outputs=bad)


def test_lqr_closed_loop_velocity_dc_gain_is_classified_zero():
    """A closed loop's body velocity has a DC gain that is exactly zero in exact
    arithmetic; the refined solve leaves 2.6e-35 that neither a data perturbation nor the
    componentwise correction sees (the residual's own rounding hides it), and the call
    refused ("cannot decide"). The normwise floor of the solver error classifies it, and
    the result equals the control module's independent road-velocity evaluation."""
    import halfcar_isd.control as hcc

    w = {"body_acc": 1.0, "pitch_acc": 1.0, "defl_f": 1e3, "defl_r": 1e3, "tire_f": 1e-6,
         "tire_r": 1e-6, "Fa_f": 1e-8, "Fa_r": 1e-8}
    design = hcc.lqr(hc.paper_model("conventional"), weights=w, road=ISORoad("B"), speed=V)
    got = stochastic_rms(design.closed_loop, ISORoad("B"), V)
    for name, ref in design.rms.items():
        if np.isfinite(ref):
            assert got[name] == pytest.approx(ref, rel=1e-9), name
        else:
            assert got[name] == np.inf, name
