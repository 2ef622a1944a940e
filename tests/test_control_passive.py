"""Positive-real test (exact, not sampled) and the best passive catalogue layout."""

import control as ct
import numpy as np
import pytest
import scipy.optimize

import halfcar_isd as hc
import halfcar_isd.control as hcc

s = ct.tf("s")

PR = {"spring": 10 / s, "damper": ct.tf([3.0], [1.0]), "inerter": 2 * s,
      "lag": (s + 1) / (s + 2), "lowpass": 1 / (s + 1),
      "foster": (s**2 + 1) / (s * (s**2 + 4)),           # 1/4 s^-1 + 3/4 s/(s^2 + 4)
      "inerter_and_damper": (2 * s**2 + 3 * s + 1) / (s + 1),
      "narrow_ok": (s**2 + 0.01 * s + 1) / (s**2 + 0.01 * s + 1.004)}
NOT_PR = {"rhp_pole": (1 / (s - 1), "right half plane"),
          "negative_inertance": (-s, "negative inertance"),
          "double_pole_at_zero": (1 / s**2, "more than one"),
          "double_axis_pole": ((s + 1) / (s**2 + 1) ** 2, "more than one"),
          "negative_axis_residue": ((s**2 + 4) / (s * (s**2 + 1)), "residue"),
          "allpass": ((s - 1) / (s + 1), "Re Y"),
          # Re Y(jw) < 0 only for 1 < w < 1.002: a 1000-point log grid misses it
          "narrow": ((s**2 + 0.001 * s + 1) / (s**2 + 0.001 * s + 1.004), "Re Y")}


@pytest.mark.parametrize("name", PR)
def test_known_positive_real(name):
    assert hcc.is_positive_real(PR[name])


@pytest.mark.parametrize("name", NOT_PR)
def test_known_not_positive_real(name):
    Y, why = NOT_PR[name]
    ok, text = hcc.is_positive_real(Y, explain=True)
    assert not ok and why in text


def test_narrow_violation_is_invisible_to_sampling():
    Y = NOT_PR["narrow"][0]
    w = np.geomspace(0.1, 100, 1000)
    assert np.real(Y(1j * w)).min() > 0          # sampling says "passive"
    w = np.linspace(1.0005, 1.0015, 11)
    assert np.real(Y(1j * w)).max() < 0          # but it is not


def test_every_catalogue_network_is_positive_real_and_shifts_decide():
    rng = np.random.default_rng(3)
    w = np.geomspace(1e-3, 1e4, 4000)
    for info in hc.layouts.catalogue():
        for _ in range(3):
            pars = {p: float(np.exp(rng.uniform(*np.log(info.bounds[p]))))
                    for p in info.parameters}
            net = info(**pars)
            Y = net.admittance()
            assert hcc.is_positive_real(Y), (info.name, pars)
            assert hcc.is_positive_real(net)
            re = np.real(Y(1j * w))
            i = int(np.argmin(re))
            if 0 < i < w.size - 1:                 # refine the interior minimum
                sol = scipy.optimize.minimize_scalar(
                    lambda x, Y=Y: float(np.real(Y(1j * np.exp(x)))),
                    bounds=(np.log(w[i - 1]), np.log(w[i + 1])), method="bounded",
                    options={"xatol": 1e-12})
                re[i] = min(re[i], sol.fun)
            m = re[i]
            if m <= 1e-6 * np.abs(re).max():       # lossless at some frequency: skip shifts
                continue
            d = 1e-3 * m
            assert not hcc.is_positive_real(Y - (m + d)), info.name   # negative at argmin
            if 0 < i < w.size - 1:                 # an interior minimum: the infimum
                assert hcc.is_positive_real(Y - (m - 10 * d)), info.name


def test_input_forms_and_errors():
    assert hcc.is_positive_real(([1.0, 2.0], [1.0, 1.0]))
    assert hcc.is_positive_real(ct.tf([0.0], [1.0]))
    with pytest.raises(TypeError, match="TransferFunction"):
        hcc.is_positive_real("s")
    with pytest.raises(ValueError, match="SISO"):
        hcc.is_positive_real(ct.tf([[[1.0]], [[1.0]]], [[[1.0, 1.0]], [[1.0, 2.0]]]))


def test_passive_fit_recovers_a_catalogue_layout():
    want = {"k1": 3e4, "k2": 1.5e4, "c": 1500.0, "b": 150.0}
    target = hc.layouts.paper_isd(**want)
    names = ["conventional", "parallel_inerter", "paper_isd"]
    fit = hcc.passive_fit(target, layouts=names, omega=np.geomspace(1, 100, 60), starts=3)
    assert fit.layout == "paper_isd" and fit.error < 1e-6
    for k, v in want.items():
        assert fit.params[k] == pytest.approx(v, rel=1e-4)
    assert fit.results[0]["layout"] == "paper_isd"
    assert fit.results[-1]["error"] > 1e-3
    w = 1j * fit.omega
    np.testing.assert_allclose(hcc.admittance_values(fit.strut, w),
                               np.ravel(fit.strut.admittance()(w)), rtol=1e-10)


def test_passive_fit_of_an_lqr_admittance():
    q = hc.QuarterCar(hc.QuarterCarParams(), hc.conventional())
    d = hcc.lqr(q, {"body_acc": 1.0, "defl": 1e4, "tire": 1e-5, "Fa": 1e-8})
    Y = d.equivalent_admittance()
    assert not hcc.is_positive_real(Y)
    fit = hcc.passive_fit(Y, layouts=["conventional", "paper_isd"], starts=2)
    assert fit.error > 0.01                      # a passive network cannot match it
    assert fit.layout in ("conventional", "paper_isd")
    with pytest.raises(ValueError, match="omega"):
        hcc.passive_fit(Y, omega=[1.0])
