"""H2 / LQG output feedback: Riccati pair, exact cost, limits, optional h2syn cross-check."""

import importlib.util

import control as ct
import numpy as np
import pytest
import scipy.linalg

import halfcar_isd as hc
import halfcar_isd.control as hcc

ROAD, V = hc.ISORoad("B"), 40 / 3.6
HW = {"body_acc": 1.0, "pitch_acc": 1.0, "defl_f": 1e4, "defl_r": 1e4,
      "tire_f": 1e-5, "tire_r": 1e-5, "Fa_f": 1e-8, "Fa_r": 1e-8}
QW = {"body_acc": 1.0, "defl": 1e4, "tire": 1e-5, "Fa": 1e-8}
MEAS = ("defl_f", "defl_r", "body_acc")


@pytest.fixture(scope="module")
def model():
    return hc.paper_model("conventional")


@pytest.fixture(scope="module")
def design(model):
    return hcc.h2(model, HW, measurements=MEAS, noise=1e-4, road=ROAD, speed=V)


def test_riccati_pair_and_stability(design):
    A, Cm = design.plant.A, design.plant.signal_rows(list(MEAS))[0]
    Bw, W, V_, S = design.plant.Bw, design.W, design.V, design.S
    res = A @ S + S @ A.T - S @ Cm.T @ np.linalg.solve(V_, Cm @ S) + Bw @ W @ Bw.T
    assert np.abs(res).max() < 1e-9 * np.abs(A @ S).max()
    np.testing.assert_allclose(design.L, S @ Cm.T @ np.linalg.inv(V_))
    assert max(design.poles.real) < 0
    assert max(np.linalg.eigvals(A - design.L @ Cm).real) < 0
    assert design.controller.input_labels == list(MEAS)
    assert design.closed_loop.input_labels[-3:] == [f"noise_{m}" for m in MEAS]


def test_exact_cost_equals_separation_formula(design):
    cl = design.closed_loop
    parts = [hc.stochastic_rms(cl[:, [r]], ROAD, V) for r in ("zr_f", "zr_r")]
    n = design.rms_noise
    J = sum(w * (parts[0][k] ** 2 + parts[1][k] ** 2 + n[k] ** 2) for k, w in HW.items())
    assert abs(J / design.h2_cost - 1) < 1e-8
    # rms = road (delay exact) and noise, independent
    for k in ("body_acc", "defl_f", "Fa_f"):
        assert design.rms[k] == pytest.approx(np.hypot(design.rms_road[k], n[k]))
    # noise part by an independent Lyapunov solve on the noise channels
    cols = [cl.input_labels.index(f"noise_{m}") for m in MEAS]
    P = scipy.linalg.solve_continuous_lyapunov(cl.A, -cl.B[:, cols] @ design.V @ cl.B[:, cols].T)
    i = cl.output_labels.index("body_acc")
    assert n["body_acc"] == pytest.approx(np.sqrt(cl.C[i] @ P @ cl.C[i]), rel=1e-10)


def test_output_feedback_costs_more_than_full_state_and_tends_to_it():
    q = hc.QuarterCar(hc.QuarterCarParams(), hc.conventional())
    lqr = hcc.lqr(q, QW, road=ROAD, speed=V)
    some = hcc.h2(q, QW, ("defl", "body_acc"), {"defl": 1e-8, "body_acc": 1e-4}, ROAD, V)
    assert some.h2_cost > lqr.riccati_cost
    states = lqr.plant.states
    costs = [hcc.h2(q, QW, states, v, ROAD, V).h2_cost for v in (1e-9, 1e-11, 1e-13)]
    assert costs[0] > costs[1] > costs[2] > lqr.riccati_cost
    assert costs[2] == pytest.approx(lqr.riccati_cost, rel=1e-3)
    # the quarter car: one road input, so the exact cost is the separation formula
    assert abs(some.cost / some.h2_cost - 1) < 1e-8


@pytest.mark.skipif(importlib.util.find_spec("slycot") is None,
                    reason="ct.h2syn needs slycot (optional cross-check)")
def test_h2syn_cross_check():   # pragma: no cover - slycot is not installed here
    q = hc.QuarterCar(hc.QuarterCarParams(), hc.conventional())
    meas = ["defl", "body_vel"]                       # no actuator feedthrough: D22 = 0
    d = hcc.h2(q, QW, meas, {"defl": 1e-8, "body_vel": 1e-6}, ROAD, V)
    p = d.plant
    names = [k for k in QW if k != "Fa"]
    Cz, Dz, _ = p.signal_rows(names)
    Wh = np.sqrt(np.diag([QW[k] for k in names]))
    Rh = np.sqrt(np.diag([QW["Fa"]]))
    Cm, _, _ = p.signal_rows(meas)
    Vh = np.sqrt(d.V)
    Bw = p.Bw * np.sqrt(d.W[0, 0])
    n, nw, nv, nu = p.A.shape[0], Bw.shape[1], Vh.shape[0], 1
    B = np.hstack([Bw, np.zeros((n, nv)), p.Bu])
    C = np.vstack([Wh @ Cz, np.zeros((nu, n)), Cm])
    D = np.block([[np.zeros((len(names), nw + nv)), Wh @ Dz],
                  [np.zeros((nu, nw + nv)), Rh],
                  [np.zeros((nv, nw)), Vh, np.zeros((nv, nu))]])
    G = ct.ss(p.A, B, C, D)
    cl = G.lft(ct.h2syn(G, nv, nu))
    P = scipy.linalg.solve_continuous_lyapunov(cl.A, -cl.B @ cl.B.T)
    assert np.trace(cl.C @ P @ cl.C.T) == pytest.approx(d.h2_cost, rel=1e-6)


def test_argument_errors(model):
    with pytest.raises(ValueError, match="waviness 2"):
        hcc.h2(model, HW, MEAS, 1e-4, hc.ISORoad("B", waviness=2.5), V)
    with pytest.raises(ValueError, match="noise intensity of 'defl_f' must be"):
        hcc.h2(model, HW, MEAS, 0.0, ROAD, V)
    with pytest.raises(ValueError, match="missing"):
        hcc.h2(model, HW, MEAS, {"defl_f": 1e-4}, ROAD, V)
    with pytest.raises(ValueError, match="follows the road"):
        hcc.h2(model, HW, ("zs",), 1e-4, ROAD, V)
    with pytest.raises(TypeError, match="non-empty sequence"):
        hcc.h2(model, HW, "defl_f", 1e-4, ROAD, V)
