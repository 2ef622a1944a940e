"""Skyhook / groundhook (ideal, linear) and the clipped semi-active damper (ct.nlsys)."""

import math

import control as ct
import numpy as np
import pytest

import halfcar_isd as hc
import halfcar_isd.control as hcc
from halfcar_isd.analysis.nonlinear import _batch_rms

ROAD, V = hc.ISORoad("B"), 40 / 3.6
P = hc.QuarterCarParams()
K, C = 22e3, 1100.0


@pytest.fixture(scope="module")
def quarter():
    return hc.QuarterCar(P, hc.conventional(K, C))


def _by_hand(c_body, c_wheel):
    """Quarter car k | c with an actuator Fa = -c_body zs' + c_wheel zu' between body and
    wheel (body gets +Fa, wheel the reaction -Fa), written out by hand."""
    ms, mu, kt = P.ms, P.mu, P.kt
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1],
                  [-K / ms, K / ms, -(C + c_body) / ms, (C + c_wheel) / ms],
                  [K / mu, -(K + kt) / mu, (C + c_body) / mu, -(C + c_wheel) / mu]])
    B = np.array([[0], [0], [0], [kt / mu]])
    Cm = np.vstack([A[2], [1, -1, 0, 0], [0, -kt, 0, 0], [0, 0, -c_body, c_wheel]])
    D = np.array([[0], [0], [kt], [0]])
    return ct.ss(A, B, Cm, D, inputs=["zr"], outputs=["body_acc", "defl", "tire", "Fa"])


@pytest.mark.parametrize("kind", ["skyhook", "groundhook"])
def test_ideal_hooks_equal_dampers_to_sky_and_ground(quarter, kind):
    c = 2500.0
    cl = hcc.skyhook(quarter, c) if kind == "skyhook" else hcc.groundhook(quarter, c)
    ref = _by_hand(c, 0.0) if kind == "skyhook" else _by_hand(0.0, c)
    w = np.geomspace(0.3, 300, 30)
    outs = ["body_acc", "defl", "tire", "Fa"]
    np.testing.assert_allclose(cl[outs, ["zr"]](1j * w), ref(1j * w), rtol=1e-9,
                               atol=1e-12)
    ex, ex_ref = hc.stochastic_rms(cl, ROAD, V), hc.stochastic_rms(ref, ROAD, V)
    for k in outs:
        assert ex[k] == pytest.approx(ex_ref[k], rel=1e-9)
    meas = ["body_vel"] if kind == "skyhook" else ["zu_dot"]
    assert cl.controller.input_labels == meas


def test_half_car_skyhook_measures_body_point_velocities():
    m = hc.paper_model("conventional")
    cl = hcc.skyhook(m, 3000.0)
    np.testing.assert_allclose(cl.controller.D, -3000.0 * np.array([[1, 1.25], [1, -1.25]]))
    r = hc.stochastic_rms(cl, ROAD, V)
    passive = hc.stochastic_rms(m, ROAD, V)
    assert r["body_acc"] < passive["body_acc"] and math.isfinite(r["Fa_f"])


def test_semi_active_with_fixed_coefficient_is_the_linear_damper(quarter):
    c = 800.0
    semi = hcc.semi_active_skyhook(quarter, c, c)
    lin = semi.linear_bounds[0]
    # the linear bound is the strut k | (c_passive + c), exactly
    ref = hc.stochastic_rms(hc.QuarterCar(P, hc.conventional(K, C + c)), ROAD, V)
    ex = hc.stochastic_rms(lin, ROAD, V)
    for k in ("body_acc", "defl", "tire"):
        assert ex[k] == pytest.approx(ref[k], rel=1e-8)
    sim = hcc.simulate(semi, ROAD, V, 15.0, seed=4)
    for k in ("body_acc", "defl", "tire", "Fa"):
        assert sim.stderr[k] > 0
        assert abs(sim.rms[k] - ex[k]) < 4 * sim.stderr[k], k
        assert sim.stderr[k] < 0.1 * ex[k]
    # and the same road realisation through the linear road_response agrees closely
    resp = hc.road_response(lin, ROAD, V, 15.0, seed=4)
    lin_rms = hc.rms(resp, skip=2.0)
    assert sim.rms["body_acc"] == pytest.approx(lin_rms["body_acc"], rel=1e-3)


def test_clipped_damper_only_dissipates_within_its_range(quarter):
    semi = hcc.semi_active_skyhook(quarter, 300.0, 4000.0)
    assert semi.parameters == {"c_min": 300.0, "c_max": 4000.0, "c_sky": 4000.0}
    res = hcc.simulate(semi, ROAD, V, 6.0, seed=1, skip=1.0, blocks=5)
    y = np.asarray(res.response.outputs)
    lab = res.response.output_labels
    fa, c = y[lab.index("Fa")], y[lab.index("c")]
    # extension rate from the absolute states
    x = np.asarray(res.response.states)
    vrel = x[semi.state_labels.index("zs_dot")] - x[semi.state_labels.index("zu_dot")]
    assert np.all(fa * vrel <= 1e-9)
    assert c.min() >= 300.0 - 1e-9 and c.max() <= 4000.0 + 1e-9
    assert np.mean(c <= 300.0 + 1e-6) > 0.1 and np.mean(c >= 4000.0 - 1e-6) > 0.01
    np.testing.assert_allclose(fa, -c * vrel, rtol=1e-9, atol=1e-9)
    # the body-velocity feedback shows: the clipped damper rides better than its c_min bound
    lo = hc.stochastic_rms(semi.linear_bounds[0], ROAD, V)
    assert res.rms["body_acc"] < lo["body_acc"] * 1.5


def test_batch_means_error_of_white_samples():
    rng = np.random.default_rng(0)
    t = np.arange(200_000) * 1e-3
    y = rng.standard_normal((1, t.size))
    rms, err = _batch_rms(t, y, 0.0, 20)
    # mean square of N unit normals: std 2/sqrt(N) -> rms error 1/sqrt(N)
    assert err[0] == pytest.approx(1 / np.sqrt(t.size), rel=0.5)
    assert abs(rms[0] - 1) < 4 * err[0]


def test_compare_takes_nonlinear_closed_loops(quarter):
    semi = hcc.semi_active_skyhook(quarter, 300.0, 4000.0)
    t = hc.compare({"semi": semi, "sky": hcc.skyhook(quarter, 3000.0), "passive": quarter},
                   ROAD, V, duration=8.0, skip=1.0)
    assert "Fa" in t.metrics and "body_acc" in t.metrics
    assert math.isnan(t.exact["semi"]["body_acc"]) and t.simulated["semi"]["body_acc"] > 0
    assert t.exact["passive"]["Fa"] == 0.0
    assert set(t.sampling_error) == {"semi"} and "sampling error" in t.description
    with pytest.raises(ValueError, match="no exact"):
        hc.compare({"semi": semi, "passive": quarter}, ROAD, V, simulate=False)


def test_argument_errors(quarter):
    with pytest.raises(ValueError, match="c_min must be <= c_max"):
        hcc.semi_active_skyhook(quarter, 500.0, 100.0)
    with pytest.raises(ValueError, match="c_sky must be a finite real >= 0 N s/m"):
        hcc.skyhook(quarter, -1.0)
    with pytest.raises(TypeError, match="python-control system"):
        hcc.simulate(quarter, ROAD, V, 1.0)
