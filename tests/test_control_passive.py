"""Positive-real test (exact, not sampled) and the best passive catalogue layout."""

from fractions import Fraction

import control as ct
import mpmath
import numpy as np
import pytest
import scipy.optimize

import halfcar_isd as hc
import halfcar_isd.control as hcc
from halfcar_isd.networks.oneport import exact_admittance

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


def _exact_pair(net, shift=0):
    """``(num, den)`` of ``Y - shift`` with Fraction coefficients, highest power first."""
    num, den = exact_admittance(net)
    num = [Fraction(c) for c in num] + [Fraction(0)] * max(0, len(den) - len(num))
    num = [a - Fraction(shift) * b for a, b in zip(num, list(den) + [0] * len(num),
                                                    strict=False)]
    return num[::-1], [Fraction(c) for c in den][::-1]


def test_every_catalogue_network_is_positive_real_and_shifts_decide():
    rng = np.random.default_rng(3)
    w = np.geomspace(1e-3, 1e4, 4000)
    for info in hc.layouts.catalogue():
        for _ in range(3):
            pars = {p: float(np.exp(rng.uniform(*np.log(info.bounds[p]))))
                    for p in info.parameters}
            net = info(**pars)
            Y = net.admittance()
            assert hcc.is_positive_real(Y), (info.name, pars)      # by construction
            assert hcc.is_positive_real(net)
            assert hcc.is_positive_real(_exact_pair(net)), (info.name, pars)   # exactly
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
            # shifts of the exact function (a rounded transfer function with a lossless
            # branch has complex axis residues at the rounding level: not positive real)
            assert not hcc.is_positive_real(_exact_pair(net, m + d)), info.name
            if 0 < i < w.size - 1:                 # an interior minimum: the infimum
                assert hcc.is_positive_real(_exact_pair(net, m - 10 * d)), info.name


def _random_network(rng, depth=0):
    r = rng.uniform()
    if depth >= 3 or r < 0.45:
        cls = (hc.Spring, hc.Damper, hc.Inerter)[rng.integers(3)]
        lo, hi = {hc.Spring: (1e1, 1e7), hc.Damper: (1e0, 1e6), hc.Inerter: (1e-2, 1e5)}[cls]
        return cls(float(f"{np.exp(rng.uniform(np.log(lo), np.log(hi))):.6g}"))
    kids = [_random_network(rng, depth + 1) for _ in range(int(rng.integers(2, 4)))]
    return hc.Series(*kids) if r < 0.72 else hc.Parallel(*kids)


ISSUE_NETWORKS = [
    hc.paper_isd(b=1e-3),                     # was "Re Y(jw) < 0 for w in (0, 9.091)"
    hc.paper_isd(c=1e6),
    # was "Re Y(0) < 0"; min Re Y(jw) is about +3.6e-16 at 50 digits
    (hc.Inerter(4.36311) + (hc.Damper(19684.6) | hc.Spring(716.838)))
    | (hc.Damper(516.158) + hc.Inerter(43.1026)),
    # was "pole on the imaginary axis with residue not real positive"
    (hc.Spring(9.97699e6) | hc.Inerter(2.89928)) + hc.Inerter(12.3114) + hc.Spring(58.2092)
    + hc.Damper(1409.81),
]


@pytest.mark.parametrize("k", range(len(ISSUE_NETWORKS)))
def test_issue_networks_are_positive_real(k):
    net = ISSUE_NETWORKS[k]
    ok, why = hcc.is_positive_real(net, explain=True)
    assert ok and "by construction" in why
    assert hcc.is_positive_real(net.admittance())
    # the independent side: the exact rational admittance passes the exact test
    assert hcc.is_positive_real(_exact_pair(net), explain=True) == (True, "positive real")


def test_issue_network_real_part_is_positive_at_50_digits():
    # the third network: min Re Y(jw) > 0 though tiny; the exact polynomial P(x) agrees
    mpmath.mp.dps = 50
    num, den = _exact_pair(ISSUE_NETWORKS[2])

    def mp(c):                 # exact Fraction -> mpf (mpmath < 1.4 takes no Fraction)
        return mpmath.mpf(c.numerator) / c.denominator

    def re_y(w):
        s = mpmath.mpc(0, w)
        n = sum(mp(c) * s ** k for k, c in enumerate(reversed(num)))
        d = sum(mp(c) * s ** k for k, c in enumerate(reversed(den)))
        return (n / d).real

    vals = [re_y(w) for w in np.geomspace(1e-4, 1e5, 400)]
    assert min(vals) > 0


def test_random_networks_are_positive_real_exactly():
    # 900 random series-parallel networks (a 900-network survey found 3 that the old
    # tolerance test rejected): by construction, and by the exact test of their exact
    # rational admittance
    rng = np.random.default_rng(16)
    for _ in range(900):
        net = _random_network(rng)
        assert hcc.is_positive_real(net)
        assert hcc.is_positive_real(_exact_pair(net)), net


def test_no_false_positive_for_a_right_half_plane_pole():
    # (s + 5e-8)/(s - 5e-8): the old 1e-7 cancellation merged the pole at +5e-8 away
    ok, why = hcc.is_positive_real(([1, 5e-8], [1, -5e-8]), explain=True)
    assert not ok and "right half plane" in why
    assert not hcc.is_positive_real(ct.tf([1.0, 5e-8], [1.0, -5e-8]))
    assert not hcc.is_positive_real(([1.0], [1.0, -1e-300]))    # pole at +1e-300
    assert hcc.is_positive_real(([1.0], [1.0, 1e-300]))         # pole at -1e-300
    # a pole pair just right of the axis: (s + 1) / (s^2 - 2e-9 s + 1)
    ok, why = hcc.is_positive_real(([1.0, 1.0], [1.0, -2e-9, 1.0]), explain=True)
    assert not ok and "right half plane" in why
    # p and -p both poles (symmetric pair off the axis)
    ok, why = hcc.is_positive_real(([1.0, 3.0, 1.0], [1.0, 0.0, -1.0]), explain=True)
    assert not ok and "right half plane" in why


def test_exact_coefficients_and_axis_residues():
    F = Fraction
    # 1/4 s^-1 + 3/4 s/(s^2 + 4) exactly, and with the residue 3/4 turned negative
    assert hcc.is_positive_real(([F(1), F(0), F(1)], [F(1), F(0), F(4), F(0)]))
    ok, why = hcc.is_positive_real(([F(-1, 2), F(0), F(1)], [F(1), F(0), F(4), F(0)]),
                                   explain=True)
    assert not ok and "residue" in why
    # a complex residue: 1/(s - j) + 1/(s + j) + 1e-9 j-ish imbalance = (2s + 1e-9)/(s^2+1)
    ok, why = hcc.is_positive_real(([2.0, 1e-9], [1.0, 0.0, 1.0]), explain=True)
    assert not ok and "residue" in why
    with pytest.warns(DeprecationWarning, match="rtol"):
        assert hcc.is_positive_real(([1.0, 2.0], [1.0, 1.0]), rtol=1e-9)


def test_exact_decision_agrees_with_numerics_where_the_margins_are_clear():
    # random rational functions of degree <= 4: poles by numpy.roots and Re Y on a dense
    # grid decide wherever no pole is within 1e-3 of the axis, no zero within 1e-3 of a
    # pole and min Re Y is not within 1e-6 of 0
    rng = np.random.default_rng(1)
    w = np.concatenate([[0.0], np.geomspace(1e-4, 1e4, 20000)])
    counts = {True: 0, False: 0}
    for _ in range(500):
        dd = int(rng.integers(0, 5))
        dn = dd + int(rng.integers(-1, 2))
        if dn < 0:
            continue
        num = rng.normal(size=dn + 1) + (rng.uniform() < 0.7) * 2.0
        den = rng.normal(size=dd + 1) + (rng.uniform() < 0.7) * 2.0
        if abs(num[0]) < 0.1 or abs(den[0]) < 0.1:
            continue
        p = np.roots(den) if dd else np.zeros(0)
        z = np.roots(num) if dn else np.zeros(0)
        if p.size and np.min(np.abs(p.real)) < 1e-3:
            continue
        if p.size and z.size and np.min(np.abs(p[:, None] - z[None, :])) < 1e-3:
            continue
        Y = np.polyval(num, 1j * w) / np.polyval(den, 1j * w)
        if abs(Y.real.min()) < 1e-6 * np.abs(Y).max():
            continue
        numeric = (not (p.size and p.real.max() > 0)
                   and not (dn == dd + 1 and num[0] / den[0] <= 0) and Y.real.min() > 0)
        assert hcc.is_positive_real((num, den)) == numeric, (num, den)
        counts[numeric] += 1
    assert counts[True] >= 60 and counts[False] >= 200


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
