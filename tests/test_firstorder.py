"""First-order form of any second-order model against direct solves of Z(w).

``first_order`` must reproduce ``H(jw) = (Cd + jw Cv - w^2 Ca) Z(w)^-1 (Bk + jw Bc) + Dd
+ jw Dv`` exactly (to rounding) for every legal strut network, singular mass matrices
(massless damped or elastic nodes) and drifting nodes included.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import halfcar_isd as hc
from halfcar_isd.vehicles.firstorder import first_order
from halfcar_isd.vehicles.mck import MCK

S, D, In = hc.Spring, hc.Damper, hc.Inerter
W = np.array([1e-3, 0.1, 1.0, 5.0, 20.0, 80.0, 400.0, 3e3])


def state_frf(g, w, k=0):
    A, B, C, Dm, E = g.A[k], g.B[k], g.C[k], g.D[k], g.E[k]
    eye = np.eye(A.shape[0])
    return np.array([C @ np.linalg.solve(1j * wk * eye - A, B) + Dm + 1j * wk * E for wk in w])


def check(model, w=W, rtol=1e-9):
    mck = model.matrices()
    ref = mck.frf(w)
    groups = first_order(mck)
    assert len(groups) == 1 and groups[0].index.tolist() == [0]
    H = state_frf(groups[0], w)
    scale = np.abs(ref).max(axis=0, keepdims=True)          # per channel
    row = scale.max(axis=-1, keepdims=True)
    scale = np.where(scale < 1e-8 * row, row, scale)
    assert np.all(np.abs(H - ref) <= rtol * scale), np.max(np.abs(H - ref) / scale)
    return groups[0]


CASES = {
    "paper": (hc.paper_isd(), (6, 0, 0, 0)),
    "issue 7 reproducer": ((S(22e3) | D(1100)) | (In(100) + D(800) + S(1e4)), (3, 1, 0, 1)),
    "Maxwell branch": (S(2e4) | (D(1e3) + S(1e4)), (2, 1, 0, 0)),
    "elastic massless node": (S(2e4) | (S(1e4) + (D(1e3) | S(3e3))), (2, 1, 0, 0)),
    "stiffness-less node": (S(2e4) | (D(1e3) + In(50)), (3, 0, 0, 1)),
    "deep chain": (S(2e4) | (In(10) + S(5e3) + In(20) + D(300) + S(1e3)), (4, 1, 1, 2)),
}


@pytest.mark.parametrize("name", CASES)
@pytest.mark.parametrize("car", ["quarter", "half"])
def test_first_order_matches_direct_solves(name, car):
    strut, (nr, nd, na, nq) = CASES[name]
    if car == "quarter":
        model = hc.QuarterCar(hc.QuarterCarParams(ct=150.0), strut)
        g = check(model)
        if name != "paper":
            assert (g.n_inertial, g.n_damped, g.n_algebraic, g.n_drift) == (nr, nd, na, nq)
    else:
        model = hc.HalfCar(hc.HalfCarParams(js=1250.0, lf=1.1, lr=1.4, ct_r=80.0), strut,
                           hc.paper_isd())
        check(model)


def test_regular_points_are_the_paper_state_space():
    mck = hc.paper_model(k1=np.array([2e4, 4e4])).matrices()
    (g,) = first_order(mck)
    assert g.regular
    A, _, C, _ = mck.state_matrices()
    # the same products, possibly summed in another order: each side is within
    # gamma_n |Mi| |C| of the exact product (gamma_n = n eps, n terms, standard bound),
    # so the two are within twice that; the output rows chain one product more
    M, Cm, K = (np.asarray(x) for x in (mck.M, mck.C, mck.K))
    n = mck.ndof
    Mi = np.abs(np.linalg.inv(M))
    eye, zero = np.broadcast_to(np.eye(n), M.shape), np.zeros(M.shape)
    gam = 2 * 2 * n * np.finfo(float).eps
    bound_A = gam * np.concatenate([np.concatenate([Mi @ np.abs(Cm), Mi @ np.abs(K)], -1),
                                    np.concatenate([eye, zero], -1)], -2)
    assert np.all(np.abs(g.A - A) <= bound_A)
    Ca = np.abs(np.asarray(mck.Ca))
    bound_C = 2 * gam * np.concatenate([np.abs(mck.Cv) + Ca @ Mi @ np.abs(Cm),
                                        np.abs(mck.Cd) + Ca @ Mi @ np.abs(K)], -1)
    assert np.all(np.abs(g.C - C) <= bound_C)


def test_mixed_grid_is_grouped_by_structure():
    # b = 0 leaves the inerter node massless at that point only (arrays are not simplified)
    mck = hc.paper_model(b=np.array([0.0, 50.0, 220.0, 0.0])).matrices()
    groups = first_order(mck.take(np.arange(4)))
    idx = sorted(i for g in groups for i in g.index.tolist())
    assert idx == [0, 1, 2, 3] and len(groups) == 2
    for g in groups:
        for k, flat in enumerate(g.index):
            one = hc.paper_model(b=float(mck.M[flat, 4, 4])).matrices()
            w = W[1:]
            ref = one.frf(w)
            H = state_frf(g, w, k)
            assert np.abs(H - ref).max() <= 1e-9 * np.abs(ref).max()


def _two_dof(load_on_node):
    z = np.zeros((2, 2))
    M = np.diag([1.0, 0.0])
    K = np.diag([1.0, 0.0])
    Bk = np.array([[1.0], [1.0 if load_on_node else 0.0]])
    return MCK(M=M, C=z + np.diag([0.1, 0.0]), K=K, Bk=Bk, Bc=np.zeros((2, 1)),
               Cd=np.array([[1.0, 0.0]]), Cv=np.zeros((1, 2)), Ca=np.zeros((1, 2)),
               Dd=np.zeros((1, 1)), Dv=np.zeros((1, 1)), dofs=("x", "n"), inputs=("F",),
               outputs=("x",))


def test_a_loaded_node_held_by_nothing_is_refused():
    with pytest.raises(ValueError, match="neither mass, damping nor stiffness"):
        first_order(_two_dof(load_on_node=True))


def test_a_decoupled_empty_node_is_condensed_away():
    # an open branch of a grid point (Spring(0) + Spring(0) is not simplified in arrays)
    (g,) = first_order(_two_dof(load_on_node=False))
    H = state_frf(g, W)[:, 0, 0]
    ref = 1.0 / (1.0 - W**2 + 0.1j * W)
    np.testing.assert_allclose(H, ref, rtol=1e-12)


def test_grid_with_open_series_springs():
    k = np.array([0.0, 1e4])
    model = hc.QuarterCar(hc.QuarterCarParams(), (S(k) + S(k)) | S(2e4) | D(1e3))
    groups = first_order(model.matrices().take(np.arange(2)))
    for g in groups:
        for row, flat in enumerate(g.index):
            one = hc.QuarterCar(hc.QuarterCarParams(),
                                (S(float(k[flat])) + S(float(k[flat]))) | S(2e4) | D(1e3))
            ref = one.matrices().frf(W)
            H = state_frf(g, W, row)
            assert np.abs(H - ref).max() <= 1e-9 * np.abs(ref).max()


def _leaf():
    val = st.floats(1.0, 6.0).map(lambda e: float(f"{10 ** e:.3g}"))
    return st.one_of(val.map(S), val.map(D), val.map(lambda v: In(v / 100.0)))


NETS = st.recursive(_leaf(), lambda kids: st.lists(kids, min_size=2, max_size=4).flatmap(
    lambda xs: st.sampled_from([hc.Series(*xs), hc.Parallel(*xs)])), max_leaves=14)


@settings(max_examples=60)
@given(strut=NETS)
def test_random_networks_on_a_quarter_car(strut):
    _random_network_on_a_quarter_car(strut)


@pytest.mark.slow
@settings(max_examples=1000)
@given(strut=NETS)
def test_random_networks_on_a_quarter_car_large(strut):
    _random_network_on_a_quarter_car(strut)


def _random_network_on_a_quarter_car(strut):
    if strut.static_stiffness() == 0:
        strut = strut | S(2e4)          # keep the body supported (the warning is tested apart)
    model = hc.QuarterCar(hc.QuarterCarParams(ct=50.0), strut)
    try:
        first_order(model.matrices())
    except ValueError as err:        # only the documented refusal is acceptable
        assert "neither mass, damping nor stiffness" in str(err)
        return
    check(model, rtol=1e-7)
