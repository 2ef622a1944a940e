"""Full cars and built vehicles as first-class models for control design."""

import mpmath
import numpy as np
import pytest
import scipy.integrate
import scipy.special

import halfcar_isd as hc
import halfcar_isd.control as hcc

ROAD, V = hc.ISORoad("B"), 40 / 3.6
W = np.array([0.7, 3.0, 9.0, 40.0])



@pytest.fixture(scope="module")
def full():
    return hc.FullCar(hc.FullCarParams(), struts=hc.conventional())


@pytest.fixture(scope="module")
def built():
    veh = hc.Vehicle(bodies={"body": hc.RigidBody(700.0, {"theta": 1400.0})},
                     points={"front": ("body", {"zs": 1, "theta": 1.2}),
                             "rear": ("body", {"zs": 1, "theta": -1.5})},
                     wheels={"f": 40.0, "r": 45.0})
    veh.connect("front", "wheel_f", hc.paper_isd()).connect("rear", "wheel_r",
                                                            hc.paper_isd())
    veh.tire("f", kt=150e3).tire("r", kt=150e3)
    return veh.build()


def _stable50(A):
    mpmath.mp.dps = 30
    ev = mpmath.eig(mpmath.matrix(np.asarray(A, float).tolist()), left=False, right=False)
    return max(float(mpmath.re(e)) for e in ev) < 0


def _frf(sys, out, inp, w):
    return np.array([complex(sys[out, inp](1j * x)) for x in w])


def test_skyhook_on_the_full_car_is_the_damper_to_the_sky_at_each_corner(full):
    # was ControlDimension: the corners' body-point velocities
    sky = hcc.skyhook(full, 3000.0)
    assert sky.controller.input_labels == ["body_vel", "pitch_vel", "roll_vel"]
    assert _stable50(sky.A)
    for c in ("fl", "fr", "rl", "rr"):            # F_a = -c v_b, the model's point_vel
        for road in ("zr_fl", "zr_rr"):
            np.testing.assert_allclose(_frf(sky, f"Fa_{c}", road, W),
                                       -3000.0 * _frf(sky, f"point_vel_{c}", road, W),
                                       rtol=1e-9)
    gh = hcc.groundhook(full, 1000.0)
    assert gh.controller.input_labels == ["zu_fl_dot", "zu_fr_dot", "zu_rl_dot", "zu_rr_dot"]
    assert _stable50(gh.A)
    np.testing.assert_allclose(_frf(gh, "Fa_rl", "zr_fl", W),
                               1000.0 * 1j * W * _frf(gh, "zu_rl", "zr_fl", W), rtol=1e-8)
    # an exact RMS on a two-track road through the closed loop's road_layout()
    road = hc.TwoTrackRoad(ROAD, track_width=1.5)
    r = hc.stochastic_rms(sky, road, V, outputs=["body_acc", "roll_acc"])
    assert 0 < r["roll_acc"] < np.inf


def test_semi_active_skyhook_on_the_full_car(full):
    # was "unknown signal 'defl_f_dot'"
    semi = hcc.semi_active_skyhook(full, 300.0, 4000.0)
    assert semi.output_labels[-8:] == ["Fa_fl", "Fa_fr", "Fa_rl", "Fa_rr",
                                       "c_fl", "c_fr", "c_rl", "c_rr"]
    road = hc.TwoTrackRoad(ROAD, track_width=1.5)
    res = hcc.simulate(semi, road, V, 1.5, seed=2, skip=0.3, blocks=4)
    c = np.asarray(res.response.outputs)[semi.output_labels.index("c_fl")]
    assert 300.0 <= c.min() and c.max() <= 4000.0
    for b in semi.linear_bounds:
        assert _stable50(b.A)


def test_built_vehicle_skyhook_groundhook_lqr(built):
    # was AttributeError 'VehicleModel' object has no attribute 'params'
    sky = hcc.skyhook(built, 2000.0)
    assert sky.controller.input_labels == ["body_vel", "pitch_vel"]
    assert sky.wheelbase == pytest.approx(2.7)
    # F_a = -c d/dt(z_front): the model's point_acc_front is its second derivative
    np.testing.assert_allclose(_frf(sky, "Fa_f", "zr_f", W),
                               -2000.0 * _frf(sky, "point_acc_front", "zr_f", W) / (1j * W),
                               rtol=1e-8)
    assert _stable50(sky.A)
    assert _stable50(hcc.groundhook(built, 500.0).A)
    w = {"body_acc": 1.0, "pitch_acc": 1.0, "defl_f": 1e4, "defl_r": 1e4, "tire_f": 1e-5,
         "tire_r": 1e-5, "Fa_f": 1e-8, "Fa_r": 1e-8}
    d = hcc.lqr(built, w, road=ROAD, speed=V)
    assert _stable50(d.closed_loop.A)
    # the vehicle's road inputs are placed by its road_layout (rear 2.7 m behind): the
    # exact cost equals the quadrature of stochastic_rms on the same loop
    r = hc.stochastic_rms(d.closed_loop, ROAD, V)
    assert d.cost == pytest.approx(sum(v * r[k] ** 2 for k, v in w.items()), rel=1e-8)
    # the same car as a HalfCar gives the same design
    p = hc.HalfCarParams(ms=700.0, js=1400.0, mu_f=40.0, mu_r=45.0, kt_f=150e3, kt_r=150e3,
                         lf=1.2, lr=1.5)
    dh = hcc.lqr(hc.HalfCar(p, hc.paper_isd(), hc.paper_isd()), w, road=ROAD, speed=V)
    assert d.cost == pytest.approx(dh.cost, rel=1e-8)
    Y = d.equivalent_admittance("front")
    Yh = dh.equivalent_admittance("front")
    np.testing.assert_allclose(np.ravel(Y(1j * W)), np.ravel(Yh(1j * W)), rtol=1e-6)
    semi = hcc.semi_active_skyhook(built, 300.0, 3000.0)
    res = hcc.simulate(semi, ROAD, V, 2.0, seed=1, skip=0.5, blocks=4)
    assert np.isfinite(res.rms["body_acc"])


def test_lqr_and_h2_on_the_full_car(full):
    # a full car is statically indeterminate (warp): its deflections and tire loads
    # follow a warped road, so only accelerations, velocities and states are weighted
    w = {"body_acc": 1.0, "pitch_acc": 1.0, "roll_acc": 1.0,
         **{f"zu_{c}_dot": 10.0 for c in ("fl", "fr", "rl", "rr")},
         **{f"Fa_{c}": 1e-8 for c in ("fl", "fr", "rl", "rr")}}
    with pytest.raises(ValueError, match="follows the road"):
        hcc.lqr(full, dict(w, defl_fl=1e4))
    road = hc.TwoTrackRoad(ROAD, track_width=1.5, coherence=0.3)
    d = hcc.lqr(full, w, road=road, speed=V)
    assert _stable50(d.closed_loop.A)
    A, B = d.plant.A, d.plant.Bu
    res = A.T @ d.X + d.X @ A - (d.X @ B + d.N) @ np.linalg.solve(d.R, B.T @ d.X + d.N.T) + d.Q
    assert np.abs(res).max() < 1e-8 * np.abs(d.Q).max()
    # exact two-track RMS (sum and difference channels, Lyapunov) against an independent
    # quadrature of the spectral density: left/right road velocities white, of intensity
    # q and coherence 0.3, the rear ones delayed by L/v
    names = ["body_acc", "roll_acc", "Fa_fl", "Fa_rr"]
    mine = hcc.relative.closed_loop_rms(d.closed_loop, road, V, outputs=names)
    cl = d.closed_loop
    q = ROAD.velocity_intensity(V)
    tau = 2.5 / V
    cols = [cl.input_labels.index(n) for n in ("zr_fl", "zr_fr", "zr_rl", "zr_rr")]
    A, C = np.asarray(cl.A), np.asarray(cl.C)[[cl.output_labels.index(n) for n in names]]
    Bv = cl.road_velocity_input                      # columns zr_fl, zr_fr, zr_rl, zr_rr
    assert [cl.input_labels[c] for c in cols] == ["zr_fl", "zr_fr", "zr_rl", "zr_rr"]
    S = q * np.array([[1.0, 0.3], [0.3, 1.0]])      # left/right spectral matrix
    lam, X = np.linalg.eig(A)                        # G(jw) = C X diag(1/(jw - lam)) X^-1 Bv
    CX, XB = C @ X, np.linalg.solve(X, Bv)

    def density(w):                                  # w: 1-D array; returns (len(w), p)
        G = np.einsum("pn,wn,nr->wpr", CX, 1.0 / (1j * w[:, None] - lam[None, :]), XB)
        e = np.exp(-1j * w * tau)[:, None]
        H = np.stack([G[..., 0] + G[..., 2] * e, G[..., 1] + G[..., 3] * e], -1)
        return np.real(np.einsum("wia,ab,wib->wi", H, S, H.conj())) / np.pi

    def integral(nodes, edges):
        x, wt = np.polynomial.legendre.leggauss(nodes)
        total = np.zeros(len(names))
        for lo, hi in zip(edges[:-1:2000], list(edges[2000::2000]) + [edges[-1]],
                          strict=True):
            sub = edges[(edges >= lo) & (edges <= hi)]
            mid, half_w = (sub[1:] + sub[:-1]) / 2, (sub[1:] - sub[:-1]) / 2
            pts = (mid[:, None] + half_w[:, None] * x[None, :]).ravel()
            f = density(pts).reshape(len(mid), nodes, -1)
            total += np.einsum("mk,k,mki->i", half_w[:, None] * np.ones(nodes), wt, f)
        return total

    # past W the density is (s + o cos(w tau)) / (pi w^2) + O(w^-4) (same-axle terms s,
    # front/rear cross terms o; the O(w^-3) products are imaginary), integrated exactly:
    # int_W^inf cos(a w)/w^2 dw = cos(aW)/W - a (pi/2 - Si(aW)); the rest is O(W^-3)
    cb = C @ Bv
    fl, fr, rl, rr = (cb[:, i] for i in range(4))
    same = S[0, 0] * (fl**2 + rl**2) + S[1, 1] * (fr**2 + rr**2) + 2 * S[0, 1] * (fl * fr
                                                                                + rl * rr)
    osc = 2 * S[0, 0] * fl * rl + 2 * S[1, 1] * fr * rr + 2 * S[0, 1] * (fl * rr + rl * fr)
    top = 2e5
    si = scipy.special.sici(tau * top)[0]
    tail = (same / top + osc * (np.cos(tau * top) / top - tau * (np.pi / 2 - si))) / np.pi
    edges = np.concatenate([np.linspace(0.0, 1e3, 2001), np.arange(1e3 + 10, top + 1, 10.0)])
    v16, v8 = integral(16, edges) + tail, integral(8, edges) + tail
    assert np.all(np.abs(v16 - v8) < 1e-11 * v16)               # the quadrature converged
    for k, name in enumerate(names):
        assert mine[name] == pytest.approx(np.sqrt(v16[k]), rel=1e-8), name
    assert np.isfinite(d.cost) and d.cost > 0
    h = hcc.h2(full, w, ["body_acc", "pitch_acc", "roll_acc", "point_vel_fl",
                         "point_vel_fr", "point_vel_rl", "point_vel_rr"], 1e-8, road, V)
    assert _stable50(h.closed_loop.A)
    Y = d.equivalent_admittance("fl")
    assert Y.input_labels == ["v"]
    with pytest.raises(ValueError, match="axle must be one of"):
        d.equivalent_admittance("front")
