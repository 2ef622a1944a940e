"""Modes: repeated eigenvalues, dropped eigenvalues, real modes, state-space input, types.

References are built by hand here: quarter-car characteristic polynomials and mode
ratios, raw eigenvalue problems solved with numpy, drift directions read off K.
"""

import warnings

import control as ct
import numpy as np
import pytest
from helpers import assert_sets_close

import halfcar_isd as hc
from halfcar_isd.analysis.modal import REPEAT_RTOL, _localise

K1, C1, KT, MU, MS, LF = 22e3, 1100.0, 200e3, 50.0, 700.0, 1.25


def unsupported(model_factory):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # "not statically supported"
        return model_factory()


def qc_roots(ms, mu, k, c, kt):
    """Eigenvalues (Im > 0, ascending |lambda|) of a k|c quarter car, from its quartic
    det([[ms s^2 + cs + k, -(cs + k)], [-(cs + k), mu s^2 + cs + k + kt]]) = 0."""
    p = np.polysub(np.polymul([ms, c, k], [mu, c, k + kt]), np.polymul([c, k], [c, k]))
    r = np.roots(p)
    r = r[r.imag > 0]
    return r[np.argsort(np.abs(r))]


def residual(md, mck):
    """Relative residual ||(l^2 M + l C + K) phi|| / (scale ||phi||) of every mode."""
    nm, nc, nk = (np.linalg.norm(x, 2) for x in (mck.M, mck.C, mck.K))
    out = []
    for lam, phi in zip(md.eigenvalues, md.shapes.T, strict=True):
        q = (lam**2 * mck.M + lam * mck.C + mck.K) @ phi
        out.append(np.linalg.norm(q) / ((abs(lam) ** 2 * nm + abs(lam) * nc + nk)
                                        * np.linalg.norm(phi)))
    return np.array(out)


def cosine(u, v):
    return abs(np.vdot(u, v)) / (np.linalg.norm(u) * np.linalg.norm(v))


def normalised(v):
    v = np.asarray(v, dtype=complex)
    return v / v[np.argmax(np.abs(v))]


# ---------------------------------------------------------------- repeated eigenvalues

def test_split_car_frequencies_are_the_two_quarter_cars():
    md = hc.modes(hc.paper_model("conventional"))
    ref = qc_roots(MS / 2, MU, K1, C1, KT)              # front = rear quarter car
    np.testing.assert_allclose(md.eigenvalues, np.repeat(ref, 2), rtol=1e-9)
    assert md.repeated == ((0, 1), (2, 3))
    assert md.defective == ()


def test_split_isd_car_frequencies_are_the_two_quarter_cars():
    # ISD quarter car (zs, zu, zn) typed in by hand: k1 body-wheel, k2 | c body-node,
    # inerter b node-wheel
    ms, k2, b = MS / 2, 10e3, 220.0
    M = np.array([[ms, 0, 0], [0, MU + b, -b], [0, -b, b]])
    C = np.array([[C1, 0, -C1], [0, 0, 0], [-C1, 0, C1]])
    K = np.array([[K1 + k2, -K1, -k2], [-K1, K1 + KT, 0], [-k2, 0, k2]])
    A = np.block([[np.zeros((3, 3)), np.eye(3)],
                  [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    ref = np.linalg.eigvals(A)
    ref = ref[ref.imag > 0]
    ref = ref[np.argsort(np.abs(ref))]
    md = hc.modes(hc.paper_model("isd"))
    np.testing.assert_allclose(md.eigenvalues, np.repeat(ref, 2), rtol=1e-9)
    assert md.repeated == ((0, 1), (2, 3), (4, 5))
    assert md.dominant() == ["zs", "theta", "zs", "theta", "zu_f", "zu_r"]


def test_split_car_shapes_are_bounce_pitch_and_front_rear_hop():
    md = hc.modes(hc.paper_model("conventional"))
    assert md.dominant() == ["zs", "theta", "zu_f", "zu_r"]
    lb, lw = md.eigenvalues[0], md.eigenvalues[2]
    # quarter-car mode ratios: wheel per body point (body mode), body point per wheel
    w = (C1 * lb + K1) / (MU * lb**2 + C1 * lb + K1 + KT)
    v = (C1 * lw + K1) / (MS / 2 * lw**2 + C1 * lw + K1)
    L = 2 * LF
    expected = [[1, 0, w, w],                      # bounce: both body points move 1
                [0, 1, LF * w, -LF * w],           # pitch: front point +lf, rear -lr
                [v / 2, v / L, 1, 0],              # front hop: rear quarter car at rest
                [v / 2, -v / L, 0, 1]]             # rear hop
    for j, e in enumerate(expected):
        np.testing.assert_allclose(md.shapes[:, j], normalised(e), rtol=1e-8, atol=1e-12)


def test_asymmetric_split_car_follows_the_same_rule():
    """lf != lr, js = ms lf lr, rear axle a scaled copy (alpha = 2/3) of the front one:
    the two quarter cars have equal eigenvalues although the car is not symmetric."""
    lf, lr = 1.0, 1.5
    alpha = lf / lr
    p = hc.HalfCarParams(ms=MS, js=MS * lf * lr, lf=lf, lr=lr, mu_f=MU, mu_r=alpha * MU,
                         kt_f=KT, kt_r=alpha * KT)
    car = hc.HalfCar(p, hc.Spring(K1) | hc.Damper(C1),
                     hc.Spring(alpha * K1) | hc.Damper(alpha * C1))
    md = hc.modes(car)
    ms_f = MS * lr / (lf + lr)
    np.testing.assert_allclose(md.eigenvalues, np.repeat(qc_roots(ms_f, MU, K1, C1, KT), 2),
                               rtol=1e-9)
    assert md.repeated == ((0, 1), (2, 3))
    assert md.dominant() == ["zs", "theta", "zu_f", "zu_r"]
    lb, lw = md.eigenvalues[0], md.eigenvalues[2]
    w = (C1 * lb + K1) / (MU * lb**2 + C1 * lb + K1 + KT)
    v = (C1 * lw + K1) / (ms_f * lw**2 + C1 * lw + K1)
    L = lf + lr
    expected = [[1, 0, w, w], [0, 1, lf * w, -lr * w],
                [v * lr / L, v / L, 1, 0], [v * lf / L, -v / L, 0, 1]]
    for j, e in enumerate(expected):
        np.testing.assert_allclose(md.shapes[:, j], normalised(e), rtol=1e-8, atol=1e-12)
    assert residual(md, car.matrices()).max() <= 1e-9


@pytest.mark.parametrize("suspension", ["conventional", "isd"])
def test_repeated_shapes_are_exact_and_independent(suspension):
    model = hc.paper_model(suspension)
    md = hc.modes(model)
    assert residual(md, model.matrices()).max() <= 1e-9
    for group in md.repeated:
        labels = [md.dominant()[i] for i in group]
        assert len(set(labels)) == len(labels)
        for i in group:
            for j in group:
                if i < j:
                    assert cosine(md.shapes[:, i], md.shapes[:, j]) < 0.1
    # the label of each repeated shape is also the kinetic-energy argmax of its shape
    n = md.masses.size
    energy = md.masses[:, None] * np.abs(md.shapes[:n]) ** 2
    assert [md.dofs[i] for i in np.argmax(energy, axis=0)] == md.dominant()


@pytest.mark.parametrize("suspension", ["conventional", "isd"])
def test_tiny_perturbation_keeps_labels_and_shapes(suspension):
    a = hc.modes(hc.paper_model(suspension))
    b = hc.modes(hc.paper_model(suspension, js=1093.75 * (1 + 1e-9)))
    assert b.dominant() == a.dominant()
    assert b.repeated == a.repeated
    np.testing.assert_allclose(b.shapes, a.shapes, atol=1e-7)
    np.testing.assert_allclose(b.eigenvalues, a.eigenvalues, rtol=1e-8)
    # a numerical cluster: exact to about its spread (1e-9 here)
    assert residual(b, hc.paper_model(suspension, js=1093.75 * (1 + 1e-9)).matrices()).max() \
        <= 1e-8


@pytest.mark.parametrize("suspension", ["conventional", "isd"])
def test_coupled_car_is_the_plain_eigensolution(suspension):
    model = hc.paper_model(suspension, js=1500.0, lf=1.1, lr=1.4)
    mck = model.matrices()
    md = hc.modes(model)
    assert md.repeated == ()
    n = mck.ndof
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(mck.M, mck.K), -np.linalg.solve(mck.M, mck.C)]])
    lam, vec = np.linalg.eig(A)
    up = lam.imag > 0
    lam, vec = lam[up], vec[:n, up]
    order = np.argsort(np.abs(lam))
    np.testing.assert_allclose(md.eigenvalues, lam[order], rtol=1e-9)
    for j, k in enumerate(order):
        assert cosine(md.shapes[:, j], vec[:, k]) == pytest.approx(1.0, abs=1e-9)
        assert np.abs(md.shapes[:, j]).max() == pytest.approx(1.0)
    energy = md.masses[:, None] * np.abs(md.shapes[:md.masses.size]) ** 2
    assert md.dominant() == [md.dofs[i] for i in np.argmax(energy, axis=0)]


def test_localised_basis_does_not_depend_on_the_input_basis():
    rng = np.random.default_rng(1)
    B = np.linalg.qr(rng.normal(size=(6, 2)) + 1j * rng.normal(size=(6, 2)))[0]
    R = np.linalg.qr(rng.normal(size=(2, 2)) + 1j * rng.normal(size=(2, 2)))[0]
    w = np.array([3.0, 1.0, 2.0, 0.5, 1.0, 1.0])
    P1, s1 = _localise(B, w, 4)
    P2, s2 = _localise(B @ R, w, 4)
    np.testing.assert_array_equal(s1, s2)
    np.testing.assert_allclose(P1, P2, atol=1e-12)
    # each vector is 1 on its own (weighted) coordinate, 0 on the other chosen one, and
    # no rigid coordinate has a larger weighted amplitude (maximum volume)
    U = w[:4, None] * P1[:4]
    np.testing.assert_allclose(U[s1], np.eye(2), atol=1e-12)
    assert np.abs(U).max() <= 1 + 1e-12


def test_grouping_tolerance():
    """Two uncoupled oscillators: grouped within REPEAT_RTOL, not beyond, same shapes."""
    def pair(delta):
        w1, w2, z = 10.0, 10.0 * (1 + delta), 0.05
        blk = [np.array([[0, 1], [-w**2, -2 * z * w]]) for w in (w1, w2)]
        A = np.block([[blk[0], np.zeros((2, 2))], [np.zeros((2, 2)), blk[1]]])
        return hc.modes(ct.ss(A, np.eye(4)[:, :1], np.eye(4)[:1], 0))

    def by_hand(delta):      # eigenvector [1, lambda] of each block, largest entry 1
        lam = [w * (-0.05 + 1j * np.sqrt(1 - 0.05**2)) for w in (10.0, 10.0 * (1 + delta))]
        return np.array([[1 / lam[0], 0], [1, 0], [0, 1 / lam[1]], [0, 1]])

    near, far = pair(0.1 * REPEAT_RTOL), pair(100 * REPEAT_RTOL)
    assert near.repeated == ((0, 1),) and far.repeated == ()
    np.testing.assert_allclose(far.shapes, by_hand(100 * REPEAT_RTOL), atol=1e-12)
    np.testing.assert_allclose(near.shapes, by_hand(0.1 * REPEAT_RTOL), atol=1e-7)
    assert near.dominant() == far.dominant() == ["x[1]", "x[3]"]


def test_defective_eigenvalue_is_reported():
    k, m = 2e4, 350.0
    c = 2 * np.sqrt(k * m)                                   # critical damping: Jordan block
    md = hc.modes(ct.ss([[0, 1], [-k / m, -c / m]], [[0], [1]], [[1, 0]], 0))
    assert len(md) == 2 and md.real.all()
    np.testing.assert_allclose(md.eigenvalues, -np.sqrt(k / m), rtol=1e-6)
    assert md.damping == pytest.approx([1, 1])
    assert md.defective == ((0, 1),)
    text = " ".join(repr(md).split())
    assert "defective eigenvalue" in text and "only 1 independent shape" in text


# ------------------------------------------------------------------ dropped eigenvalues

def test_body_without_static_support_drift_is_recorded():
    strut = (hc.Spring(2e4) | hc.Damper(1e3)) + hc.Inerter(100)
    q = unsupported(lambda: hc.QuarterCar(hc.QuarterCarParams(), strut))
    md = hc.modes(q)
    assert len(md) == 2 and md.dofs == ("zs", "zu", "zn1")
    (d,) = md.dropped
    assert d is md.drift[0]
    assert d.kind == "drift" and d.coordinates == ("zs",)
    # K [1, 0, 1] = 0: the body and the node move together, nothing damps it (lambda = 0
    # is a double root: 2 modes x 2 + 2 = 6 eigenvalues of the 3-DOF pencil)
    assert d.count == 2
    np.testing.assert_allclose(d.shapes[:, 0], [1, 0, 1], atol=1e-12)
    text = " ".join(repr(md).split())
    assert "note: 1 rigid-body drift mode (lambda = 0, a double root" in text
    assert "'zs' left out" in text and "not statically supported" in text


def test_damped_drift_is_a_single_zero_eigenvalue():
    q = unsupported(lambda: hc.QuarterCar(hc.QuarterCarParams(), hc.Damper(1e3)))
    md = hc.modes(q)
    (d,) = md.dropped
    assert d.count == 1 and d.coordinates == ("zs",)
    assert "note: 1 rigid-body drift mode (lambda = 0) of 'zs' left out" in \
        " ".join(repr(md).split())
    assert len(md) == 1 + 0.5 * np.count_nonzero(~md.real) + 0.5 * np.count_nonzero(md.real)


def test_stiffnessless_nodes_drift_is_recorded():
    strut = hc.Spring(22e3) | (hc.Damper(1100) + hc.Inerter(220))
    model = hc.HalfCar(front=strut, rear=strut)
    md = hc.modes(model)
    (d,) = md.dropped
    assert d.coordinates == ("zn_f1", "zn_r1") and d.count == 2
    np.testing.assert_allclose(d.shapes[:4], 0, atol=1e-12)      # the nodes alone
    np.testing.assert_allclose(np.abs(d.shapes[4:]), np.eye(2), atol=1e-12)
    assert "2 drift modes (lambda = 0) of strut nodes 'zn_f1', 'zn_r1' left out" in \
        " ".join(repr(md).split())
    # every eigenvalue of the 12-eigenvalue pencil is accounted for
    assert 2 * np.count_nonzero(~md.real) + np.count_nonzero(md.real) + d.count == 12
    poles = ct.poles(model.system())
    lam = np.concatenate([md.eigenvalues, md.eigenvalues[~md.real].conj()])
    assert_sets_close(lam, poles, rtol=1e-8)


def test_massless_nodes_infinite_eigenvalues_are_recorded_and_real_modes_marked():
    strut = hc.Spring(2e4) | (hc.Spring(1e4) + hc.Damper(800))       # Maxwell branch
    model = hc.HalfCar(front=strut, rear=strut)
    md = hc.modes(model)
    (d,) = md.dropped
    assert d.kind == "infinite" and d.count == 2 and d.coordinates == ("zn_f1", "zn_r1")
    assert d.shapes is None
    text = repr(md)
    rows = text.splitlines()[1:1 + len(md)]
    text = " ".join(text.split())
    assert "note: 2 infinite eigenvalues left out: the massless strut nodes 'zn_f1', " \
           "'zn_r1'" in text
    assert md.real.sum() == 2
    np.testing.assert_array_equal(md.damping[md.real], 1.0)
    assert [r.endswith("(real)") for r in rows] == md.real.tolist()
    assert "note: (real) marks real eigenvalues" in text
    # the real modes are the first-order relaxation of the Maxwell branch: the poles
    poles = ct.poles(model.system())
    lam = np.concatenate([md.eigenvalues, md.eigenvalues[~md.real].conj()])
    assert_sets_close(lam, poles, rtol=1e-8)
    assert 2 * np.count_nonzero(~md.real) + md.real.sum() + d.count == 2 * 6


def test_no_notes_when_nothing_is_dropped():
    md = hc.modes(hc.paper_model("isd", js=1500.0, lf=1.1, lr=1.4))
    assert md.dropped == () and md.drift == ()
    assert "note" not in repr(md) and "(real)" not in repr(md)


# --------------------------------------------------------------------- state-space input

@pytest.mark.parametrize("suspension", ["conventional", "isd"])
def test_statespace_modes_are_those_of_A(suspension):
    model = hc.paper_model(suspension)
    sys = model.system()
    md = hc.modes(sys)
    assert md.dofs == tuple(sys.state_labels) and md.shapes.shape == (sys.nstates, len(md))
    np.testing.assert_allclose(md.eigenvalues, hc.modes(model).eigenvalues, rtol=1e-8)
    poles = ct.poles(sys)
    lam = np.concatenate([md.eigenvalues, md.eigenvalues[~md.real].conj()])
    assert_sets_close(lam, poles, rtol=1e-9)
    A = sys.A
    for lam, phi in zip(md.eigenvalues, md.shapes.T, strict=True):
        err = np.linalg.norm(A @ phi - lam * phi)
        assert err <= 1e-9 * (np.linalg.norm(A, 2) + abs(lam)) * np.linalg.norm(phi)
    assert md.repeated == hc.modes(model).repeated
    for group in md.repeated:
        assert len({md.dominant()[i] for i in group}) == len(group)
        assert cosine(md.shapes[:, group[0]], md.shapes[:, group[1]]) < 0.1
    np.testing.assert_array_equal(md.masses, 1.0)


def test_statespace_integrator_is_dropped_with_a_note():
    sys = ct.ss([[0, 1], [0, -2.0]], [[0], [1]], [[1, 0]], 0, states=["x", "v"])
    md = hc.modes(sys)
    assert len(md) == 1 and md.eigenvalues[0] == pytest.approx(-2.0)
    assert md.dominant() == ["v"] and md.real.all()
    (d,) = md.dropped
    assert d.coordinates == ("x",) and d.count == 1
    assert "1 zero eigenvalue (lambda = 0) of state 'x' left out" in " ".join(repr(md).split())


def test_statespace_discrete_time_is_refused():
    with pytest.raises(ValueError, match="continuous-time"):
        hc.modes(ct.ss([[0.5]], [[1]], [[1]], 0, dt=0.1))


# --------------------------------------------------------------------------- validation

@pytest.mark.parametrize("bad, name", [(None, "NoneType"), (3.0, "float"), ("isd", "str"),
                                       ([[1.0]], "list")])
def test_other_types_raise_typeerror(bad, name):
    with pytest.raises(TypeError, match=r"vehicle model \(HalfCar, QuarterCar\), an MCK or "
                                        rf"a control\.StateSpace; got {name}$"):
        hc.modes(bad)


def test_transfer_function_gets_a_hint():
    with pytest.raises(TypeError, match=r"got TransferFunction \(convert it with control.ss\)"):
        hc.modes(ct.tf([1], [1, 1]))


def test_grid_model_still_refused():
    with pytest.raises(ValueError, match="single model"):
        hc.modes(hc.paper_model(k1=np.array([2e4, 3e4])))
    with pytest.raises(ValueError, match="single model"):
        hc.modes(hc.paper_model(k1=np.array([2e4, 3e4])).matrices())


def test_mck_and_vehicle_give_the_same_modes():
    model = hc.paper_model()
    a, b = hc.modes(model), hc.modes(model.matrices())
    np.testing.assert_array_equal(a.eigenvalues, b.eigenvalues)
    np.testing.assert_array_equal(a.shapes, b.shapes)
    assert a.dominant() == b.dominant()
