"""Physical invariants of the models (docs/modelling.rst), plus property-based network checks."""

import numpy as np
import pytest
from helpers import assert_frf_close, frf_ss
from hypothesis import given, settings
from hypothesis import strategies as st

import halfcar_isd as hc
from halfcar_isd import Damper, Inerter, Spring

W = np.concatenate([[0.0], np.geomspace(0.1, 300.0, 80)])


def test_inerter_limits():
    k1, k2, c = 22e3, 10e3, 1100.0
    # b -> inf: the ISD strut becomes (k1 + k2) || c at every w > 0 (not at w = 0: the
    # inerter branch never carries static load). Deviation ~ k2 / (b w^2).
    w = np.geomspace(1.0, 300.0, 60)
    for b, rtol in ((1e7, 2e-3), (1e9, 2e-5)):
        big = hc.paper_model(b=b).matrices().frf(w, inputs=["zr_f", "F_s"])
        rigid = hc.paper_model("conventional_rigid", k1=k1, k2=k2, c=c).matrices().frf(
            w, inputs=["zr_f", "F_s"])
        assert_frf_close(big, rigid, rtol=rtol)
        Y = hc.paper_isd(b=b).admittance()(1j * w)
        Yr = hc.conventional_rigid().admittance()(1j * w)
        np.testing.assert_allclose(Y, Yr, rtol=rtol)
    static = hc.paper_model(b=1e9).matrices()
    np.testing.assert_allclose(static.frf([0.0], "F_s", "defl_f"), 0.5 / k1, rtol=1e-9)
    # b -> 0: k1 alone (the branch is open)
    tiny = hc.paper_model(b=1e-9).system()
    alone = hc.HalfCar(front=Spring(k1), rear=Spring(k1)).system()
    assert_frf_close(frf_ss(tiny, W)[..., :3], frf_ss(alone, W)[..., :3], rtol=1e-6)
    zero = hc.paper_model(b=0.0).system()
    assert zero.nstates == 8
    assert_frf_close(frf_ss(zero, W), frf_ss(alone, W), rtol=1e-12)


@pytest.mark.parametrize("suspension", ["isd", "conventional"])
def test_decoupling_into_two_quarter_cars(suspension):
    """With js = ms lf lr the body points move independently (two quarter cars)."""
    lf, lr, ms = 1.1, 1.4, 700.0
    model = hc.paper_model(suspension, ms=ms, js=ms * lf * lr, lf=lf, lr=lr)
    sys = model.system()
    H = frf_ss(sys, W)
    out, inp = sys.output_labels.index, sys.input_labels.index
    front_point = H[:, out("zs")] + lf * H[:, out("theta")]
    rear_point = H[:, out("zs")] - lr * H[:, out("theta")]
    qf = hc.QuarterCar(hc.QuarterCarParams(ms=ms * lr / (lf + lr), mu=50, kt=2e5), model.front)
    qr = hc.QuarterCar(hc.QuarterCarParams(ms=ms * lf / (lf + lr), mu=50, kt=2e5), model.rear)
    Hf, Hr = frf_ss(qf.system(), W), frf_ss(qr.system(), W)
    qo = qf.system().output_labels.index
    pairs = [(front_point[:, inp("zr_f")], Hf[:, qo("zs"), 0]),
             (rear_point[:, inp("zr_r")], Hr[:, qo("zs"), 0])]
    for name in ("defl", "tire", "zu"):
        pairs += [(H[:, out(f"{name}_f"), inp("zr_f")], Hf[:, qo(name), 0]),
                  (H[:, out(f"{name}_r"), inp("zr_r")], Hr[:, qo(name), 0])]
    for half, quarter in pairs:
        np.testing.assert_allclose(half, quarter, rtol=1e-9, atol=1e-12 * np.abs(quarter).max())
    scale = np.abs(front_point[:, inp("zr_f")]).max()
    assert np.abs(front_point[:, inp("zr_r")]).max() < 1e-12 * scale


def test_receptance_reciprocity_and_statics():
    mck = hc.paper_model(lf=1.0, lr=1.5, js=900.0).matrices()
    Zi = mck.admittance(W)
    np.testing.assert_allclose(Zi, np.swapaxes(Zi, -1, -2), rtol=1e-10, atol=1e-18)
    np.testing.assert_allclose(Zi[0], np.linalg.inv(mck.K), rtol=1e-10, atol=1e-18)


# --- random series-parallel networks -----------------------------------------------------

def _leaf():
    return st.one_of(
        st.floats(1e3, 1e5).map(Spring),
        st.floats(50.0, 3000.0).map(Damper),
        st.floats(5.0, 300.0).map(Inerter),
    )


networks = st.recursive(
    _leaf(),
    lambda kids: st.one_of(
        st.lists(kids, min_size=2, max_size=3).map(lambda c: hc.Series(*c)),
        st.lists(kids, min_size=2, max_size=3).map(lambda c: hc.Parallel(*c)),
    ),
    max_leaves=6,
)


#: a random network with a spring (static support: no rigid-body mode of the car) and,
#: for the front, a damper across it (no undamped vehicle mode)
supported = st.builds(lambda k, net: Spring(k) | net, st.floats(5e3, 5e4), networks)
damped = st.builds(lambda c, net: Damper(c) | net, st.floats(50.0, 3000.0), supported)


def _passive(net):
    """Re Y(jw) >= 0 for every series-parallel network of passive elements."""
    w = np.geomspace(1e-2, 1e3, 200)
    Y = net.admittance()(1j * w)
    scale = np.abs(Y).max()
    assert np.all(Y.real >= -1e-9 * scale)


@settings(max_examples=40)
@given(networks)
def test_random_network_passive(net):
    _passive(net)


@pytest.mark.slow
@settings(max_examples=1000)
@given(networks)
def test_random_network_passive_large(net):
    _passive(net)


@settings(max_examples=150)
@given(damped, supported)
def test_random_networks_interconnection_equals_mck(front, rear):
    _interconnection_equals_mck(front, rear)


@pytest.mark.slow
@settings(max_examples=1500)
@given(damped, supported)
def test_random_networks_interconnection_equals_mck_large(front, rear):
    _interconnection_equals_mck(front, rear)


def _interconnection_equals_mck(front, rear):
    model = hc.HalfCar(hc.HalfCarParams(lf=1.1, lr=1.4, js=1000.0), front, rear)
    sys = model.system()
    mck = model.matrices()
    w = np.geomspace(0.3, 200.0, 40)
    assert_frf_close(frf_ss(sys, w), mck.frf(w), rtol=1e-9)
    # minimal: states = rigid (8) + dynamic order of each strut's remainder
    order = sum(hc.networks.foster.foster_split(s).order for s in (front, rear))
    assert sys.nstates == 8 + order
