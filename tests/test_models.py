"""Vehicle models: signals, state counts, block interconnection vs direct M, C, K."""

import control as ct
import numpy as np
import pytest
from helpers import assert_frf_close, assert_sets_close, frf_ss

import halfcar_isd as hc

W = np.concatenate([[0.0], np.geomspace(0.05, 500.0, 120)])
HALF_IN = ["zr_f", "zr_r", "F_s", "M_s", "Fa_f", "Fa_r"]
HALF_OUT = ["zs", "theta", "zu_f", "zu_r", "body_acc", "pitch_acc", "defl_f", "defl_r",
            "tire_f", "tire_r", "body_vel", "pitch_vel"]


def paper_matrices(ms=700.0, js=1093.75, muf=50.0, mur=50.0, k1=22e3, k2=10e3, c=1100.0,
                   b=220.0, kt=200e3, a=1.25, bb=1.25):
    """Eq. (5)-(7) of the paper, typed in by hand (``bb`` is the paper's axle distance b)."""
    ksf1 = ksr1 = k1
    ksf2 = ksr2 = k2
    csf = csr = c
    bf = br = b
    M = np.array([[ms, 0, 0, 0, 0, 0], [0, js, 0, 0, 0, 0], [0, 0, muf + bf, 0, -bf, 0],
                  [0, 0, 0, mur + br, 0, -br], [0, 0, -bf, 0, bf, 0], [0, 0, 0, -br, 0, br]])
    C = np.array([
        [csf + csr, csf * a - csr * bb, 0, 0, -csf, -csr],
        [csf * a - csr * bb, csf * a**2 + csr * bb**2, 0, 0, -csf * a, csr * bb],
        [0] * 6, [0] * 6,
        [-csf, -csf * a, 0, 0, csf, 0],
        [-csr, csr * bb, 0, 0, 0, csr]])
    K = np.array([
        [ksf1 + ksf2 + ksr1 + ksr2, ksf1 * a + ksf2 * a - ksr1 * bb - ksr2 * bb,
         -ksf1, -ksr1, -ksf2, -ksr2],
        [ksf1 * a + ksf2 * a - ksr1 * bb - ksr2 * bb,
         ksf1 * a**2 + ksf2 * a**2 + ksr1 * bb**2 + ksr2 * bb**2,
         -ksf1 * a, ksr1 * bb, -ksf2 * a, ksr2 * bb],
        [-ksf1, -ksf1 * a, ksf1 + kt, 0, 0, 0],
        [-ksr1, ksr1 * bb, 0, ksr1 + kt, 0, 0],
        [-ksf2, -ksf2 * a, 0, 0, ksf2, 0],
        [-ksr2, ksr2 * bb, 0, 0, 0, ksr2]])
    return M, C, K


@pytest.mark.parametrize("lf,lr,k1,c,b", [(1.25, 1.25, 22e3, 1100, 220),
                                          (1.1, 1.45, 60e3, 300, 35)])
def test_mck_equals_paper_equations(lf, lr, k1, c, b):
    mck = hc.paper_model(k1=k1, c=c, b=b, lf=lf, lr=lr).matrices()
    M, C, K = paper_matrices(k1=k1, c=c, b=b, a=lf, bb=lr)
    np.testing.assert_allclose(mck.M, M)
    np.testing.assert_allclose(mck.C, C)
    np.testing.assert_allclose(mck.K, K)
    assert mck.dofs == ("zs", "theta", "zu_f", "zu_r", "zn_f1", "zn_r1")
    # eq. (4): F = [0, 0, ktf zrf, ktr zrr, 0, 0]
    np.testing.assert_allclose(mck.Bk[:, :2], [[0, 0], [0, 0], [2e5, 0], [0, 2e5], [0, 0], [0, 0]])


def test_signals_and_state_counts():
    isd = hc.paper_model().system()
    conv = hc.paper_model("conventional").system()
    assert isinstance(isd, ct.StateSpace) and isinstance(conv, ct.StateSpace)
    assert isd.nstates == 12 and conv.nstates == 8
    assert isd.input_labels == HALF_IN and isd.output_labels == HALF_OUT
    assert isd.state_labels[:8] == ["zs_dot", "theta_dot", "zu_f_dot", "zu_r_dot",
                                    "zs", "theta", "zu_f", "zu_r"]
    q = hc.quarter_car(hc.QuarterCarParams(ms=350, mu=50, kt=200e3), hc.paper_isd())
    assert q.input_labels == ["zr", "F_s", "Fa"]
    assert q.output_labels == ["zs", "zu", "body_acc", "defl", "tire", "body_vel"]
    assert q.nstates == 6
    # python-control accepts it everywhere and keeps names through indexing
    sub = isd[["body_acc"], ["zr_f"]]
    assert sub.output_labels == ["body_acc"] and sub.input_labels == ["zr_f"]


def _pbh_minimal(sys):
    """Popov-Belevitch-Hautus test with scaled tolerance (all eigenvalues distinct here)."""
    _, V = np.linalg.eig(sys.A)
    W = np.linalg.inv(V)  # rows are left eigenvectors
    ctr = np.linalg.norm(W @ sys.B, axis=1) / (np.linalg.norm(W, axis=1) * np.linalg.norm(sys.B))
    obs = np.linalg.norm(sys.C @ V, axis=0) / (np.linalg.norm(V, axis=0) * np.linalg.norm(sys.C))
    return ctr.min() > 1e-8 and obs.min() > 1e-8


@pytest.mark.parametrize("suspension", ["isd", "conventional", "conventional_rigid"])
def test_realisation_is_minimal(suspension):
    assert _pbh_minimal(hc.paper_model(suspension).system())


@pytest.mark.parametrize("suspension", ["isd", "conventional", "conventional_rigid"])
def test_interconnection_equals_direct_mck(suspension):
    model = hc.paper_model(suspension)
    H_ic = frf_ss(model.system(), W)
    H_mck = model.matrices().frf(W)
    assert_frf_close(H_ic, H_mck, rtol=1e-9)
    # the M, C, K state space (eq. 10) is a third path
    assert_frf_close(frf_ss(model.matrices().state_space(), W), H_mck, rtol=1e-9)


def test_quarter_car_paths_agree():
    for strut in (hc.paper_isd(b=80), hc.conventional(), hc.Spring(2e4) | hc.Inerter(30)):
        model = hc.QuarterCar(hc.QuarterCarParams(), strut)
        assert_frf_close(frf_ss(model.system(), W), model.matrices().frf(W))


def test_static_equilibrium_and_signs():
    """Static responses follow from statics, independent of both assemblies."""
    model = hc.paper_model()
    dc = ct.dcgain(model.system())
    out, inp = HALF_OUT.index, HALF_IN.index
    # road lifted under both wheels lifts everything; no deflection, no tire load
    both = dc[:, inp("zr_f")] + dc[:, inp("zr_r")]
    np.testing.assert_allclose(both[[out("zs"), out("zu_f"), out("zu_r")]], 1.0, rtol=1e-9)
    np.testing.assert_allclose(both[[out("defl_f"), out("tire_f")]], 0.0, atol=1e-9)
    # a vertical force F at the centre of mass: each tire carries F/2 (symmetric car),
    # each suspension (k1 only statically) deflects by F/(2 k1)
    k1 = 22e3
    np.testing.assert_allclose(dc[out("tire_f"), inp("F_s")], -0.5, rtol=1e-9)
    np.testing.assert_allclose(dc[out("defl_f"), inp("F_s")], 0.5 / k1, rtol=1e-9)
    np.testing.assert_allclose(dc[out("zs"), inp("F_s")], 0.5 / k1 + 0.5 / 2e5, rtol=1e-9)
    # an actuator force extends its strut and pushes its tire into the road
    assert dc[out("defl_f"), inp("Fa_f")] > 0
    np.testing.assert_allclose(dc[out("tire_f"), inp("Fa_f")], 0.0, atol=1e-9)
    # a nose-up pitch moment M: front tire unloads by M/(lf+lr)
    np.testing.assert_allclose(dc[out("tire_f"), inp("M_s")], -1 / 2.5, rtol=1e-9)
    np.testing.assert_allclose(dc[out("tire_r"), inp("M_s")], 1 / 2.5, rtol=1e-9)


def test_broadcast_grid_equals_pointwise():
    ks = np.array([20e3, 50e3, 90e3])
    bs = np.array([0.0, 40.0, 220.0])
    grid = hc.paper_model(k1=ks[None, :], b=bs[:, None], lf=1.1, lr=1.4).matrices()
    assert grid.shape == (3, 3)
    H = grid.frf(W[:20], inputs="F_s", outputs=["zs", "tire_r"])
    for i, b in enumerate(bs):
        for j, k in enumerate(ks):
            # a scalar b = 0 is pruned (no inerter node); the grid keeps the node: same FRF
            ref = hc.paper_model(k1=k, b=b, lf=1.1, lr=1.4).matrices().frf(
                W[:20], inputs="F_s", outputs=["zs", "tire_r"])
            assert_frf_close(H[i, j], ref)
    A, _, _, D = hc.paper_model(k1=ks, b=220.0).matrices().state_matrices()
    assert A.shape == (3, 12, 12) and D.shape == (3, 12, 6)


@pytest.mark.parametrize("strut", [hc.paper_isd(),
                                   hc.Spring(2e4) | hc.Damper(1e3) | hc.Inerter(40.0)])
def test_tire_damping_improper_term_is_exactly_the_rate_feedthrough(strut):
    """system() + jw E equals the direct M, C, K FRF, which keeps c_t d(zr)/dt exactly."""
    model = hc.HalfCar(hc.HalfCarParams(ct_f=300.0, ct_r=150.0), strut, strut)
    with pytest.warns(UserWarning, match="improper term"):
        sys = model.system()
    E = model.rate_feedthrough()
    out = HALF_OUT.index
    assert E[out("tire_f"), 0] == 300.0 and E[out("tire_r"), 1] == 150.0
    # a parallel inerter couples body and wheel masses: the road velocity reaches body_acc
    assert np.any(E[out("body_acc")]) == (strut.simplify() != hc.paper_isd().simplify())
    H_ss = frf_ss(sys, W) + 1j * W[:, None, None] * E
    mck = model.matrices()
    assert_frf_close(H_ss, mck.frf(W))
    with pytest.warns(UserWarning, match="tire_f, tire_r"):
        ss2 = mck.state_space()
    assert_frf_close(frf_ss(ss2, W) + 1j * W[:, None, None] * E, mck.frf(W))


def test_parallel_inerter_goes_into_mass_matrix():
    strut = hc.Spring(2e4) | hc.Damper(1e3) | hc.Inerter(40.0)
    model = hc.HalfCar(front=strut, rear=hc.conventional())
    sys = model.system()
    assert sys.nstates == 8
    assert_frf_close(frf_ss(sys, W), model.matrices().frf(W))


def test_massless_series_nodes():
    # spring in series with a damper (Maxwell): massless node, first-order dynamics
    strut = hc.Spring(2e4) | (hc.Spring(1e4) + hc.Damper(800))
    model = hc.HalfCar(front=strut, rear=strut)
    sys = model.system()
    assert sys.nstates == 10
    assert_frf_close(frf_ss(sys, W[1:]), model.matrices().frf(W[1:]))
    with pytest.raises(ValueError, match="mass matrix is singular"):
        model.matrices().state_matrices()


def test_modes_of_single_dof_and_half_car():
    # a quarter car with a rigid wheel limit is hard to build; use the MCK of a simple case:
    k, m, c = 2e4, 350.0, 600.0
    q = hc.QuarterCar(hc.QuarterCarParams(ms=m, mu=1e-3, kt=1e12), hc.Spring(k) | hc.Damper(c))
    md = hc.modes(q)
    wn = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    assert md.frequency[0] == pytest.approx(wn / (2 * np.pi), rel=1e-6)
    assert md.damping[0] == pytest.approx(zeta, rel=1e-6)
    assert md.dominant()[0] == "zs"
    conv = hc.modes(hc.paper_model("conventional"))
    assert len(conv) == 4
    assert "mode" in repr(conv)
    # symmetric car (js = ms lf lr): bounce and pitch have the same frequency
    assert conv.frequency[0] == pytest.approx(conv.frequency[1], rel=1e-9)
    # eigenvalues are the poles of the interconnected system
    # (matched as sets: the repeated pairs of the symmetric car sort in an order decided
    # by the last bits of their real parts)
    poles = ct.poles(hc.paper_model("isd").system())
    lam = hc.modes(hc.paper_model("isd")).eigenvalues
    assert_sets_close(np.concatenate([lam, lam.conj()]), poles, rtol=1e-9)


def test_modes_skip_free_node_drift():
    # the node between c and b has no stiffness: a zero eigenvalue, not a mode
    strut = hc.Spring(22e3) | (hc.Damper(1100) + hc.Inerter(220))
    model = hc.HalfCar(front=strut, rear=strut)
    md = hc.modes(model)
    assert np.all(md.frequency > 0.1)
    poles = ct.poles(model.system())
    assert model.system().nstates == 10
    lam = np.concatenate([md.eigenvalues, md.eigenvalues[md.eigenvalues.imag > 0].conj()])
    assert_sets_close(lam, poles, rtol=1e-8)


def test_singular_impedance_at_zero_frequency_gives_the_limit():
    """k1 | (c + b): the node between c and b has no stiffness, Z(0) is singular."""
    model = hc.paper_model(k2=0.0)
    with pytest.warns(UserWarning, match=r"singular at w = 0 rad/s"):
        H0 = model.matrices().frf([0.0], "F_s", ["zs", "defl_f", "tire_f"])[0]
        Zi0 = hc.admittance_matrix(model, [0.0, 1.0])[0]
    near = model.matrices().frf([1e-7], "F_s", ["zs", "defl_f", "tire_f"])[0]
    np.testing.assert_allclose(H0, near, rtol=1e-9)
    Kr_inv = np.linalg.inv(model.matrices().K[:4, :4])   # rigid block: the node decouples
    np.testing.assert_allclose(Zi0[:4, :4], Kr_inv, rtol=1e-9, atol=1e-12 * np.abs(Kr_inv).max())


@pytest.mark.parametrize("model", [
    hc.paper_model("isd", ct_f=300.0, ct_r=150.0),
    hc.QuarterCar(hc.QuarterCarParams(ct=400.0), hc.paper_isd()),
], ids=["half", "quarter"])
def test_velocity_outputs_are_derivatives(model):
    """``body_vel`` is j w times ``zs`` and ``body_acc`` is j w times ``body_vel``, on
    both assembly paths, from every input (road inputs with tire damping included)."""
    w = np.array([0.3, 2.0, 9.0, 40.0])
    pairs = [("zs", "body_vel"), ("body_vel", "body_acc")]
    if "theta" in model.outputs:
        pairs += [("theta", "pitch_vel"), ("pitch_vel", "pitch_acc")]
    sys = model.system()
    E = model.rate_feedthrough()
    mck = model.matrices()
    for u in model.inputs:
        j = model.inputs.index(u)
        for lo, hi in pairs:
            a, b = model.outputs.index(lo), model.outputs.index(hi)
            H = np.asarray(ct.frequency_response(sys, w).complex)[:, j, :]
            H = H + 1j * w * E[:, j, None]                # the road-velocity feedthrough
            np.testing.assert_allclose(H[b], 1j * w * H[a], rtol=1e-9,
                                       atol=1e-12 * np.abs(H[b]).max())
            G = mck.frf(w, u, [lo, hi])[:, :, 0]
            np.testing.assert_allclose(G[:, 1], 1j * w * G[:, 0], rtol=1e-10,
                                       atol=1e-13 * np.abs(G[:, 1]).max())
