"""Admittance matrix and exact FRF peaks, each against an independent path."""

import math
import warnings
from fractions import Fraction

import control as ct
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import halfcar_isd as hc
import halfcar_isd.analysis.peakdirect as pdir
import halfcar_isd.analysis.peaks as pk
from halfcar_isd.analysis.frequency import Admittance, admittance_matrix, frf_peak
from halfcar_isd.networks.elements import Damper, Spring
from halfcar_isd.vehicles.cars import HalfCar, paper_model
from halfcar_isd.vehicles.mck import MCK
from halfcar_isd.vehicles.params import HalfCarParams


def sdof(m=1.0, c=0.1, k=1.0):
    """Single-DOF oscillator m x'' + c x' + k x = F as an MCK."""
    a = lambda v: np.array([[float(v)]])  # noqa: E731
    return MCK(M=a(m), C=a(c), K=a(k), Bk=a(1), Bc=a(0), Cd=a(1), Cv=a(0), Ca=a(0),
               Dd=a(0), Dv=a(0), dofs=("x",), inputs=("F",), outputs=("x",))


def dense_peak(h, wmin, wmax, n=40001):
    """Reference: dense grid, then bounded Brent around the best sample."""
    w = np.linspace(wmin, wmax, n)
    g = np.abs(h(w))
    k = int(np.argmax(g))
    lo, hi = w[max(k - 1, 0)], w[min(k + 1, n - 1)]
    res = minimize_scalar(lambda x: -abs(h(np.array([x]))[0]), bounds=(lo, hi),
                          method="bounded", options={"xatol": 1e-13 * max(hi, 1.0)})
    return (-res.fun, res.x) if -res.fun >= g[k] else (g[k], w[k])


def mck_h(mck, inp, out):
    return lambda w: mck.frf(np.asarray(w), inp, out)[..., 0, 0]


# ------------------------------------------------------------------------- admittance ---
def test_admittance_matches_python_control_frequency_response():
    model = paper_model(k1=30e3, b=120.0, c=900.0, lf=1.1, lr=1.4, js=1200.0)  # coupled
    w = np.concatenate([[0.0], np.geomspace(0.1, 200.0, 60)])
    Zi = admittance_matrix(model, w)
    assert isinstance(Zi, Admittance) and Zi.shape == (len(w), 6, 6)
    assert Zi.dofs == ("zs", "theta", "zu_f", "zu_r", "zn_f1", "zn_r1")
    sys = model.system()
    fr = ct.frequency_response(sys, w, squeeze=False).complex   # (p, m, nw)
    o, i = sys.output_labels, sys.input_labels
    # F_s and M_s are unit generalized forces on zs and theta
    scale = np.abs(np.asarray(Zi)[:, :4, :2]).max()
    for row in ("zs", "theta", "zu_f", "zu_r"):
        for col, inp in (("zs", "F_s"), ("theta", "M_s")):
            ref = fr[o.index(row), i.index(inp)]
            np.testing.assert_allclose(Zi[row, col], ref, rtol=1e-7, atol=1e-9 * scale)


def test_admittance_invariants():
    mck = paper_model().matrices()
    Zi = admittance_matrix(mck, [0.0, 3.0, 40.0])
    Kinv = np.linalg.inv(mck.K)
    np.testing.assert_allclose(np.asarray(Zi[0]), Kinv, rtol=1e-10, atol=1e-12 * abs(Kinv).max())
    np.testing.assert_allclose(np.asarray(Zi), np.swapaxes(np.asarray(Zi), -1, -2),
                               rtol=1e-10, atol=1e-16)       # reciprocity
    assert type(Zi[0]) is Admittance and type(Zi[:, 0, 0]) is np.ndarray
    assert Zi["zs", "zs"].shape == (3,)
    with pytest.raises(ValueError, match="unknown DOF 'zz'"):
        Zi["zz", "zs"]


def test_admittance_grid_shape():
    Zi = admittance_matrix(paper_model(b=np.array([20.0, 100.0, 220.0])), np.linspace(0, 50, 4))
    assert Zi.shape == (3, 4, 6, 6)


@pytest.mark.parametrize("omega, match", [([], "empty"), ([1.0, np.nan], "finite"),
                                          (np.ones((2, 2)), "1-D")])
def test_admittance_bad_omega(omega, match):
    with pytest.raises(ValueError, match=match):
        admittance_matrix(paper_model(), omega)


# ---------------------------------------------------------------------- analytic peaks ---
@pytest.mark.parametrize("zeta", [0.0005, 0.001, 0.004, 0.02, 0.1, 0.5, 0.7])
def test_sdof_resonance_peak(zeta):
    m, k = 2.0, 800.0
    wn = np.sqrt(k / m)
    c = 2 * zeta * np.sqrt(k * m)
    peak, w = frf_peak(sdof(m, c, k), "F", "x", omega_max=3 * wn)
    ref = 1.0 / (2 * zeta * np.sqrt(1 - zeta**2) * k)
    assert abs(peak - ref) <= 1e-9 * ref
    assert w == pytest.approx(wn * np.sqrt(1 - 2 * zeta**2), rel=1e-6)
    # a 1001-point grid misses the lightly damped peaks by far: the test is not trivial
    grid = np.abs(1.0 / (k - m * np.linspace(0, 3 * wn, 1001) ** 2
                         + 1j * c * np.linspace(0, 3 * wn, 1001))).max()
    if zeta <= 0.001:
        assert grid < 0.9 * ref


def test_sdof_peak_at_zero_and_at_ends():
    m, k = 1.0, 100.0
    # zeta > 1/sqrt(2): no resonance, the peak is the static compliance at w = 0
    peak, w = frf_peak(sdof(m, 2 * 0.9 * 10.0, k), "F", "x", omega_max=50.0)
    assert peak == pytest.approx(1 / k, rel=1e-12) and w == 0.0
    # interval below the resonance: peak at omega_max
    c = 0.2
    peak, w = frf_peak(sdof(m, c, k), "F", "x", omega_max=8.0)
    assert w == 8.0 and peak == pytest.approx(1 / abs(k - 64 + 8j * c), rel=1e-12)
    # interval above it: peak at omega_min
    peak, w = frf_peak(sdof(m, c, k), "F", "x", omega_min=12.0, omega_max=40.0)
    assert w == 12.0 and peak == pytest.approx(1 / abs(k - 144 + 12j * c), rel=1e-12)


@pytest.mark.parametrize("c", [10.5, 18.0, 14.15, 30.0, 200.0, 2e4])
def test_static_maximum_is_reported_at_exactly_zero(c):
    """Issue 16: a static maximum came back at w = 4.4e-16 (the rounding of the modal
    residues makes g'(0) a tiny positive number; g = |H|^2 is even, g'(0) = 0 exactly)."""
    m, k = 1.0, 100.0
    if c * c < 2 * k * m:          # zeta < 1/sqrt(2): a resonance, not a static maximum
        w_exact = math.sqrt(k / m - c * c / (2 * m * m))
        peak, w = frf_peak(sdof(m, c, k), "F", "x", omega_max=50.0)
        assert w == pytest.approx(w_exact, rel=1e-9)
        return
    peak, w = frf_peak(sdof(m, c, k), "F", "x", omega_max=50.0)
    assert w == 0.0 and peak == pytest.approx(1 / k, rel=1e-14)


def test_flat_maximum_just_above_zero_is_found():
    """Just below zeta = 1/sqrt(2) the resonance sits at w* = sqrt((2k - c^2)/2) (m = 1),
    here 0.005 rad/s, below the first sample above 0: g''(0) > 0 says that the static
    point is a minimum and the maximum is searched for (it used to depend on the sign of
    rounding in g'(0), and main returned the static 0.01 at 0)."""
    k = 100.0
    c = math.sqrt(200.0 - 5e-5)
    peak, w = frf_peak(sdof(1.0, c, k), "F", "x", omega_max=50.0)
    # exact rational sup of 1/|k - w^2 + i c w| over w: 1/g_min with g = k^2 - d w^2 + w^4
    d = 2 * Fraction(k) - Fraction(c) ** 2
    g_min = Fraction(k) ** 2 - d * d / 4
    # the bump is 6.2e-14 above the static value (280 eps); the peak is a few eps off
    assert abs(float(Fraction(peak) ** 2 * g_min - 1)) <= 2e-15
    assert float(Fraction(1.0 / k) ** 2 * g_min - 1) < -5e-14     # static misses it
    # the maximum is flat: relative location accuracy sqrt(eps / 6e-14) ~ 0.04
    assert w == pytest.approx(math.sqrt(float(d) / 2), rel=0.05)


def test_sdof_statespace_input():
    sys = ct.ss([[0, 1], [-400.0, -0.4]], [[0], [1]], [[1, 0]], 0, inputs="F", outputs="x")
    peak, _ = frf_peak(sys, "F", "x", omega_max=50.0)
    zeta = 0.4 / (2 * 20)
    assert peak == pytest.approx(1 / (2 * zeta * np.sqrt(1 - zeta**2) * 400), rel=1e-9)
    peak_tf, _ = frf_peak(ct.tf([1], [1, 0.4, 400.0], inputs="F", outputs="x"), "F", "x")
    assert peak_tf == pytest.approx(peak, rel=1e-9)


def test_undamped_mode_is_infinite_and_named():
    with pytest.warns(RuntimeWarning, match=r"undamped mode at 10 rad/s .*'x'"):
        peak, w = frf_peak(sdof(1.0, 0.0, 100.0), "F", "x", omega_max=50.0)
    assert peak == np.inf and w == pytest.approx(10.0)
    # outside the interval it is just a finite end value
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        peak, w = frf_peak(sdof(1.0, 0.0, 100.0), "F", "x", omega_max=5.0)
    assert w == 5.0 and peak == pytest.approx(1 / 75.0)


def test_undamped_half_car():
    pattern = r"undamped mode at [\d.]+ rad/s \([\d.]+ Hz, dominant DOF '\w+'\)"
    with pytest.warns(RuntimeWarning, match=pattern):
        peak, _ = frf_peak(paper_model(c=0.0), "F_s", "zs")
    assert peak == np.inf


# ------------------------------------------------------------ half car vs dense search ---
@pytest.mark.parametrize("kw, inp, out", [
    ({}, "F_s", "zs"),
    ({"k1": 60e3, "b": 20.0}, "F_s", "zs"),
    ({"c": 15.0, "b": 220.0}, "F_s", "zs"),            # lightly damped modes
    ({"c": 600.0}, "zr_f", "body_acc"),
    ({"c": 600.0}, "zr_f", "tire_f"),
    ({"lf": 1.1, "lr": 1.4, "js": 1200.0}, "M_s", "pitch_acc"),
    ({"ct_f": 300.0, "ct_r": 300.0}, "zr_f", "tire_f"),  # road-velocity feedthrough
])
def test_half_car_peak_vs_dense_search(kw, inp, out):
    model = paper_model(**kw)
    peak, w = frf_peak(model, inp, out, omega_max=50.0)
    ref, wref = dense_peak(mck_h(model.matrices(), inp, out), 0.0, 50.0)
    assert abs(peak - ref) <= 1e-7 * ref
    assert peak >= ref * (1 - 1e-12)           # never below a sampled value
    assert abs(w - wref) <= 1e-3 * max(wref, 1.0)


def test_lightly_damped_half_car_is_really_lightly_damped():
    from halfcar_isd.analysis.modal import modes

    assert modes(paper_model(c=15.0)).damping.min() < 0.005


def test_grid_model_returns_arrays_equal_to_pointwise():
    b = np.array([20.0, 90.0, 220.0])
    k1 = np.array([20e3, 50e3])
    peaks, ws = frf_peak(paper_model(k1=k1[None, :], b=b[:, None]))
    assert peaks.shape == ws.shape == (3, 2)
    for i, bi in enumerate(b):
        for j, kj in enumerate(k1):
            p, _ = frf_peak(paper_model(k1=kj, b=bi))
            assert peaks[i, j] == pytest.approx(p, rel=1e-10)


# ------------------------------------------------------------------------- fallbacks ---
def test_singular_mass_matrix_fallback():
    """A spring-damper series branch has a massless node: direct Z solves are used."""
    strut = Spring(22e3) | (Spring(10e3) + Damper(1500.0))
    model = HalfCar(HalfCarParams(), strut, strut)
    mck = model.matrices()
    assert np.linalg.matrix_rank(mck.M) < mck.ndof
    with pytest.raises(ValueError):
        mck.state_matrices()
    peak, _ = frf_peak(model, "F_s", "zs")
    ref, _ = dense_peak(mck_h(mck, "F_s", "zs"), 0.0, 50.0)
    assert abs(peak - ref) <= 1e-7 * ref


def test_mixed_grid_with_massless_points_and_undamped_body():
    # b = 0 disconnects the damper: the body rides on k1 alone, undamped
    with pytest.warns(RuntimeWarning, match="undamped mode"):
        peaks, _ = frf_peak(paper_model(b=np.array([0.0, 50.0, 220.0])))
    assert peaks[0] == np.inf
    assert peaks[2] == pytest.approx(frf_peak(paper_model(b=220.0))[0], rel=1e-10)


def test_direct_fallback_agrees_with_modal_path(monkeypatch):
    b = np.array([20.0, 60.0, 220.0])
    fast, wf = frf_peak(paper_model(b=b, c=300.0), "zr_f", "body_acc")
    monkeypatch.setattr(pk, "PEAK_COND_MAX", 0.0)         # every point "near-defective"
    monkeypatch.setattr(pdir, "PEAK_COND_MAX", 0.0)
    slow, ws = frf_peak(paper_model(b=b, c=300.0), "zr_f", "body_acc")
    np.testing.assert_allclose(slow, fast, rtol=1e-8)
    np.testing.assert_allclose(ws, wf, rtol=1e-4)


# ---------------------------------------------------------------------------- errors ---
@pytest.mark.parametrize("kw, exc, match", [
    ({"omega_max": 0.0}, ValueError, "omega_max must be > 0"),
    ({"omega_max": -5.0}, ValueError, "omega_max must be > 0"),
    ({"omega_max": np.inf}, ValueError, "omega_max must be finite"),
    ({"omega_min": 60.0}, ValueError, "omega_min must be < omega_max"),
    ({"omega_min": -1.0}, ValueError, "omega_min must be >= 0"),
    ({"input": "F_x"}, ValueError, "unknown input 'F_x'; available: zr_f"),
    ({"output": "zz"}, ValueError, "unknown output 'zz'"),
    ({"output": 3}, TypeError, "output must be a signal name"),
])
def test_frf_peak_errors(kw, exc, match):
    with pytest.raises(exc, match=match):
        frf_peak(paper_model(), **kw)


def test_frf_peak_rejects_non_models():
    with pytest.raises(TypeError, match="HalfCar, QuarterCar or MCK"):
        frf_peak(np.eye(3))


@pytest.mark.parametrize("strut, match", [
    ("Spring(1e200) | Damper(1e200)", r"stiffness k of the strut = 1e\+200 N/m is too large"),
    ("Spring(22e3) | Damper(1e150)", r"damping c of the strut = 1e\+150 N s/m is too large"),
    ("Spring(1e20) | Damper(1e20)", r"static stiffness of the model spans 2\.0\de\+15.*stiffest: "
                                    r"the strut \(1e\+20 N/m\), softest: the tire"),
])
def test_values_beyond_the_computation_are_refused(strut, match):
    """Issue 16: QuarterCar(..., Spring(1e200) | Damper(1e200)) gave frf_peak (0.0, 0.0)
    with numpy overflow warnings only. The model refuses such values with the parameter
    named, for struts written in Python, parsed (parse_strut) or read from files."""
    from halfcar_isd.vehicles.paramfile import parse_strut

    net = parse_strut(strut)
    with pytest.raises(ValueError, match=match):
        hc.QuarterCar(hc.QuarterCarParams(), net)
    with pytest.raises(ValueError, match=r"mass ms = 1e\+120 kg is too large"):
        hc.QuarterCar(hc.QuarterCarParams(ms=1e120), hc.Spring(2e4))


def test_stiff_strut_is_statically_supported():
    """The static support is decided exactly (rank of the supporting springs' geometry):
    a strut 5e6 times stiffer than the tire is no unsupported body (the relative
    eigenvalue threshold used to say so from a spread of 1e12 on)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        car = hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(1e12) | hc.Damper(1e3))
    assert car.matrices().K.shape == (2, 2)


def _chain(n, seed):
    r = np.random.default_rng(seed)
    kinds = [lambda: hc.Spring(float(f"{10 ** r.uniform(3, 6):.3e}")),
             lambda: hc.Damper(float(f"{10 ** r.uniform(2, 4):.3e}")),
             lambda: hc.Inerter(float(f"{10 ** r.uniform(0, 2):.3e}"))]
    net = kinds[0]()
    for i in range(n - 1):
        e = kinds[r.integers(3)]()
        net = (net + e) if i % 2 == 0 else (net | e)
    return net | hc.Spring(2e4)


def test_balancing_is_exact_for_a_huge_dynamic_range():
    """Issue 16: LAPACK's balancing of the 120-state interconnection of a 200-element strut
    (entries 1e-44 .. 2e45) returned invalid scale factors ("invalid value encountered in
    cast"); the state-space peak came out as 0. The Osborne iteration with integer
    exponents is an exact similarity: S^-1 A S equals the result entry by entry."""
    r = np.random.default_rng(3)
    n = 40
    A = np.diag(10.0 ** r.uniform(-40, 40, n - 1), 1)
    A[-1, :] = -(10.0 ** r.uniform(-44, 45, n))                 # a companion-like matrix
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Ab, s = pk.balance(A)
    assert np.all(np.isfinite(s)) and np.all(s > 0)
    assert np.array_equal(np.log2(s), np.round(np.log2(s)))          # powers of 2
    assert np.array_equal(Ab, (A / s[:, None]) * s[None, :])          # exact similarity
    # balanced: off-diagonal row and column sums within a factor 4 of each other
    off = ~np.eye(n, dtype=bool)
    rr = np.where(off, np.abs(Ab), 0).sum(axis=1)
    cc = np.where(off, np.abs(Ab), 0).sum(axis=0)
    nz = (rr > 0) & (cc > 0)
    assert np.all(np.abs(np.log2(rr[nz] / cc[nz])) <= 2.0)


@pytest.mark.slow
def test_state_space_path_of_a_200_element_strut():
    """Issue 16: frf_peak(car.system()) of a 200-element strut gave 0.0 (and numpy's "invalid
    value encountered in cast") where the M, C, K path gives 1.3137e-3 at 7.0749 rad/s;
    now equal to it to the system's own accuracy (or with the sensitivity warning)."""
    car = hc.QuarterCar(hc.QuarterCarParams(), _chain(200, 1))
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        sys_ = car.system()
        peak, w = frf_peak(sys_, "F_s", "zs")
    assert not any("invalid value" in str(x.message) for x in rec)
    ref, w_ref = frf_peak(car, "F_s", "zs")
    sens = [x for x in rec if "sensitive to the accuracy" in str(x.message)]
    assert abs(peak - ref) <= (1e-3 if sens else 1e-8) * ref and w == pytest.approx(w_ref, rel=1e-6)
