"""Static stiffness of networks and the unsupported-body warning."""

import warnings

import numpy as np
import pytest

import halfcar_isd as hc

S, D, In = hc.Spring, hc.Damper, hc.Inerter


@pytest.mark.parametrize("net, k0", [
    (S(2e4), 2e4), (D(1e3), 0.0), (In(50), 0.0),
    (S(2e4) | D(1e3) | In(50), 2e4),
    (S(2e4) + S(2e4), 1e4),
    (S(2e4) + D(1e3), 0.0),
    ((S(2e4) | D(1e3)) + In(50), 0.0),
    (S(3e4) | ((S(1e4) | D(1e3)) + In(200)), 3e4),           # the paper's inerter branch
    (S(3e4) + (S(6e4) | D(5.0)), 2e4),
])
def test_static_stiffness_equals_the_limit_of_s_times_admittance(net, k0):
    assert net.static_stiffness() == pytest.approx(k0, rel=1e-12)
    Y = net.admittance()
    s = 1e-7j
    limit = complex(s * Y(s)).real
    assert limit == pytest.approx(k0, rel=1e-5, abs=1e-3)


def test_static_stiffness_broadcasts():
    k = np.array([1e4, 0.0, 3e4])
    np.testing.assert_allclose((S(k) + S(2e4)).static_stiffness(), [2e4 / 3, 0.0, 1.2e4])


@pytest.mark.parametrize("build", [
    lambda st: hc.QuarterCar(hc.QuarterCarParams(), st),
    lambda st: hc.HalfCar(hc.HalfCarParams(), st, hc.paper_isd()),
    lambda st: hc.HalfCar(hc.HalfCarParams(), hc.paper_isd(), st),
    lambda st: hc.HalfCar(hc.HalfCarParams(), None, hc.paper_isd()),
])
def test_unsupported_body_warns_at_construction(build):
    with pytest.warns(RuntimeWarning, match="not statically supported"):
        build((S(2e4) | D(1e3)) + In(100))


def test_supported_layouts_do_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hc.paper_model()
        hc.paper_model("conventional")
        hc.QuarterCar(hc.QuarterCarParams(), S(2e4) | ((D(1e3) | S(1e4)) + In(50)))
        hc.paper_model(k1=np.array([0.0, 2e4]))      # grids are not checked point by point


def test_unsupported_body_has_an_infinite_static_response():
    with pytest.warns(RuntimeWarning, match="not statically supported"):
        car = hc.QuarterCar(hc.QuarterCarParams(), (S(2e4) | D(1e3)) + In(100))
    with pytest.warns(RuntimeWarning, match="static response .* is infinite"):
        peak, w = hc.frf_peak(car, "F_s", "zs")
    assert peak == np.inf and w == 0.0
    # away from w = 0 the response is finite and matches a direct solve
    peak, w = hc.frf_peak(car, "F_s", "zs", omega_min=1.0)
    ref = np.abs(car.matrices().frf(np.linspace(1.0, 50.0, 20001), "F_s", "zs")[:, 0, 0]).max()
    assert peak == pytest.approx(ref, rel=1e-6)
