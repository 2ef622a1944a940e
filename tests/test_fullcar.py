"""Full car: hand-derived 7-DOF matrices, symmetry invariants, reciprocity, both paths."""

import pickle
import warnings

import numpy as np
import pytest
from helpers import assert_frf_close, frf_ss

import halfcar_isd as hc
from halfcar_isd import Damper, Inerter, Spring

W = np.concatenate([[0.0], np.geomspace(0.2, 300.0, 50)])
CORNERS = ("fl", "fr", "rl", "rr")


def _params(**kw):
    base = dict(ms=1320.0, jx=510.0, jy=2100.0, mu_fl=48.0, mu_fr=52.0, mu_rl=55.0,
                mu_rr=45.0, kt_fl=190e3, kt_fr=210e3, kt_rl=205e3, kt_rr=195e3,
                ct_fl=100.0, ct_fr=0.0, ct_rl=50.0, ct_rr=0.0, lf=1.1, lr=1.4, tf=0.78,
                tr=0.74)
    base.update(kw)
    return hc.FullCarParams(**base)


def test_matrices_against_hand_derived_7dof():
    """k | c at each corner, torsional anti-roll springs and dampers: M, C, K by hand."""
    p = _params()
    k = dict(fl=21e3, fr=23e3, rl=25e3, rr=24e3)
    c = dict(fl=1000.0, fr=1200.0, rl=900.0, rr=1100.0)
    Kf, Kr, Cf = 14e3, 9e3, 300.0                      # N m/rad, N m s/rad
    car = hc.FullCar(p, struts={x: Spring(k[x]) | Damper(c[x]) for x in CORNERS},
                     antiroll={"front": Spring(Kf) | Damper(Cf), "rear": Spring(Kr)})
    mck = car.matrices()
    assert mck.dofs == ("zs", "theta", "phi", "zu_fl", "zu_fr", "zu_rl", "zu_rr")
    xs = dict(fl=p.lf, fr=p.lf, rl=-p.lr, rr=-p.lr)            # lever arms, pitch
    ys = dict(fl=-p.tf, fr=p.tf, rl=-p.tr, rr=p.tr)            # lever arms, roll
    t = dict(fl=p.tf, fr=p.tf, rl=p.tr, rr=p.tr)

    def by_hand(v, bar_f, bar_r, tire):
        K = np.zeros((7, 7))
        s = [v[x] for x in CORNERS]
        X = [xs[x] for x in CORNERS]
        Y = [ys[x] for x in CORNERS]
        K[0, 0] = sum(s)
        K[0, 1] = K[1, 0] = sum(a * b for a, b in zip(s, X, strict=True))
        K[0, 2] = K[2, 0] = sum(a * b for a, b in zip(s, Y, strict=True))
        K[1, 1] = sum(a * b * b for a, b in zip(s, X, strict=True))
        K[1, 2] = K[2, 1] = sum(a * b * e for a, b, e in zip(s, X, Y, strict=True))
        K[2, 2] = sum(a * e * e for a, e in zip(s, Y, strict=True)) + bar_f + bar_r
        for i, x in enumerate(CORNERS):
            j = 3 + i
            K[0, j] = K[j, 0] = -v[x]
            K[1, j] = K[j, 1] = -v[x] * xs[x]
            K[2, j] = K[j, 2] = -v[x] * ys[x]
            K[j, j] = v[x] + tire[x]
        # bar twist psi = (x_l - x_r)/(2t), x = body point - wheel: d psi/d phi = -1,
        # d psi/d zu_l = -1/(2t), d psi/d zu_r = +1/(2t)
        for bar, (le, ri) in ((bar_f, ("fl", "fr")), (bar_r, ("rl", "rr"))):
            jl, jr, tt = 3 + CORNERS.index(le), 3 + CORNERS.index(ri), t[le]
            K[2, jl] += bar / (2 * tt)
            K[jl, 2] += bar / (2 * tt)
            K[2, jr] -= bar / (2 * tt)
            K[jr, 2] -= bar / (2 * tt)
            K[jl, jl] += bar / (4 * tt**2)
            K[jr, jr] += bar / (4 * tt**2)
            K[jl, jr] -= bar / (4 * tt**2)
            K[jr, jl] -= bar / (4 * tt**2)
        return K

    K = by_hand(k, Kf, Kr, {x: getattr(p, f"kt_{x}") for x in CORNERS})
    C = by_hand(c, Cf, 0.0, {x: getattr(p, f"ct_{x}") for x in CORNERS})
    M = np.diag([p.ms, p.jy, p.jx, p.mu_fl, p.mu_fr, p.mu_rl, p.mu_rr])
    np.testing.assert_allclose(mck.M, M, rtol=1e-14, atol=0)
    np.testing.assert_allclose(mck.K, K, rtol=1e-13, atol=1e-9)
    np.testing.assert_allclose(mck.C, C, rtol=1e-13, atol=1e-11)
    road = np.zeros((7, 4))
    for i, x in enumerate(CORNERS):
        road[3 + i, i] = getattr(p, f"kt_{x}")
    np.testing.assert_array_equal(mck.F_road, road)
    loads = mck.select(["F_s", "M_pitch", "M_roll"]).Bk
    np.testing.assert_array_equal(loads, np.eye(7)[:, :3])
    act = mck.select("Fa_fr").Bk[:, 0]            # extends the front-right strut
    np.testing.assert_allclose(act, [1, p.lf, p.tf, 0, -1, 0, 0])


def test_api_block_and_signals():
    p = hc.FullCarParams()
    car = hc.FullCar(p, struts={"fl": hc.paper_isd(), "fr": hc.paper_isd(),
                                "rl": hc.conventional(), "rr": hc.conventional()},
                     antiroll={"front": Spring(15e3), "rear": Spring(8e3) | Inerter(50)})
    sys = car.system()
    ref = hc.full_car(p, struts=car.corner_struts, antiroll=car.antiroll)
    np.testing.assert_array_equal(sys.A, ref.A)
    assert sys.input_labels == ["zr_fl", "zr_fr", "zr_rl", "zr_rr", "F_s", "M_pitch",
                                "M_roll", "Fa_fl", "Fa_fr", "Fa_rl", "Fa_rr"]
    outs = sys.output_labels
    assert outs[:10] == ["zs", "theta", "phi", "zu_fl", "zu_fr", "zu_rl", "zu_rr",
                         "body_acc", "pitch_acc", "roll_acc"]
    for x in CORNERS:
        for name in ("defl", "tire", "point_acc", "point_vel"):
            assert f"{name}_{x}" in outs
    assert {"body_vel", "pitch_vel", "roll_vel"} <= set(outs)
    assert sys.nstates == 14 + 2 * 2           # two ISD struts, one node each
    modes = hc.modes(car)
    assert len(modes) == 9
    peak, w_peak = hc.frf_peak(car, input="M_roll", output="phi")
    assert np.isfinite(peak) and peak > 0 and w_peak > 0
    # value semantics
    again = pickle.loads(pickle.dumps(car))
    assert again == car and hash(again) == hash(car)
    with pytest.raises(AttributeError, match="immutable"):
        car.name = "x"
    with pytest.raises(ValueError, match="unknown struts key"):
        hc.FullCar(p, struts={"front_left": hc.conventional()})
    with pytest.raises(TypeError, match="antiroll"):
        hc.FullCar(p, antiroll={"front": 15e3})
    with pytest.raises(TypeError, match="FullCarParams"):
        hc.FullCar(hc.HalfCarParams())


def test_point_outputs_follow_kinematics():
    car = hc.FullCar(_params(), struts=hc.paper_isd(), antiroll={"front": Spring(1e4)})
    g = car.matrices().frf(W[1:], inputs=["zr_fl", "zr_rr", "M_roll"])
    sel = car.matrices()
    o = list(sel.outputs)
    p = car.params
    H = {n: g[:, o.index(n)] for n in o}
    np.testing.assert_allclose(H["point_acc_fl"], H["body_acc"] + p.lf * H["pitch_acc"]
                               - p.tf * H["roll_acc"], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(H["point_vel_rr"], H["body_vel"] - p.lr * H["pitch_vel"]
                               + p.tr * H["roll_vel"], rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(H["roll_vel"], 1j * W[1:, None] * H["phi"], rtol=1e-10,
                               atol=1e-16)


def _symmetric(rng):
    ms = rng.uniform(900, 1600)
    p = hc.FullCarParams(ms=ms, jx=rng.uniform(300, 700), jy=rng.uniform(1500, 2800),
                         mu_fl=45.0, mu_fr=45.0, mu_rl=55.0, mu_rr=55.0, kt_fl=2e5,
                         kt_fr=2e5, kt_rl=2.3e5, kt_rr=2.3e5, ct_fl=80.0, ct_fr=80.0,
                         lf=1.1, lr=1.5, tf=0.76, tr=0.72)
    front = hc.paper_isd(k1=2.1e4, b=150.0)
    rear = Spring(2.6e4) | Damper(1300.0) | (Spring(5e3) + Inerter(40.0))
    return p, front, rear


def _combine(cols, a, b, sign=1.0):
    return cols[..., a] + sign * cols[..., b]


def test_symmetric_car_equals_half_car_and_roll_stays_zero():
    p, front, rear = _symmetric(np.random.default_rng(3))
    bars = {"front": Spring(12e3) | Inerter(30.0), "rear": Spring(6e3) | Damper(200.0)}
    car = hc.FullCar(p, struts={"fl": front, "fr": front, "rl": rear, "rr": rear},
                     antiroll=bars)
    H = car.matrices().frf(W)
    outs = list(car.outputs)
    ins = list(car.inputs)
    sym_f = H[..., ins.index("zr_fl")] + H[..., ins.index("zr_fr")]
    sym_r = H[..., ins.index("zr_rl")] + H[..., ins.index("zr_rr")]
    anti_f = H[..., ins.index("zr_fl")] - H[..., ins.index("zr_fr")]
    scale = np.abs(H).max(axis=(0, 2))                  # per output
    antisym_outputs = ["phi", "roll_acc", "roll_vel"]
    for name in antisym_outputs:
        r = outs.index(name)
        assert np.abs(sym_f[:, r]).max() <= 1e-13 * scale[r]
        assert np.abs(sym_r[:, r]).max() <= 1e-13 * scale[r]
    for a, b in (("defl_fl", "defl_fr"), ("zu_rl", "zu_rr"), ("point_acc_fl", "point_acc_fr"),
                 ("tire_rl", "tire_rr")):
        ra, rb = outs.index(a), outs.index(b)
        tol = 1e-12 * max(scale[ra], scale[rb])
        assert np.abs(sym_f[:, ra] - sym_f[:, rb]).max() <= tol
        assert np.abs(sym_r[:, ra] - sym_r[:, rb]).max() <= tol
    # antisymmetric road inputs excite no bounce or pitch
    for name in ("zs", "theta", "body_acc", "pitch_acc", "body_vel"):
        r = outs.index(name)
        assert np.abs(anti_f[:, r]).max() <= 1e-13 * scale[r]
    # the half car with the two corners of each axle combined
    hp = hc.HalfCarParams(ms=p.ms, js=p.jy, mu_f=2 * p.mu_fl, mu_r=2 * p.mu_rl,
                          kt_f=2 * p.kt_fl, kt_r=2 * p.kt_rl, ct_f=2 * p.ct_fl,
                          ct_r=2 * p.ct_rl, lf=p.lf, lr=p.lr)
    half = hc.HalfCar(hp, front | front, rear | rear)
    Hh = half.matrices().frf(W, inputs=["zr_f", "zr_r"])
    ho = list(half.outputs)
    pairs = [("zs", "zs", 1), ("theta", "theta", 1), ("body_acc", "body_acc", 1),
             ("pitch_acc", "pitch_acc", 1), ("zu_fl", "zu_f", 1), ("zu_rr", "zu_r", 1),
             ("defl_fr", "defl_f", 1), ("tire_fl", "tire_f", 0.5), ("pitch_vel", "pitch_vel", 1)]
    full = np.stack([sym_f, sym_r], axis=-1)
    for fo, hoo, factor in pairs:
        assert_frf_close(full[:, [outs.index(fo)]] / factor, Hh[:, [ho.index(hoo)]],
                         rtol=1e-10)


def test_antiroll_bar_changes_only_antisymmetric_responses():
    p, front, rear = _symmetric(np.random.default_rng(5))
    struts = {"fl": front, "fr": front, "rl": rear, "rr": rear}
    plain = hc.FullCar(p, struts=struts).matrices().frf(W)
    bar = hc.FullCar(p, struts=struts, antiroll={"front": Spring(2e4) | Inerter(60.0),
                                                 "rear": Spring(1e4)}).matrices().frf(W)
    car = hc.FullCar(p, struts=struts)
    ins = list(car.inputs)
    for a, b in (("zr_fl", "zr_fr"), ("zr_rl", "zr_rr")):
        s0 = plain[..., ins.index(a)] + plain[..., ins.index(b)]
        s1 = bar[..., ins.index(a)] + bar[..., ins.index(b)]
        scale = np.abs(plain).max(axis=(0, 2))          # per output, over all inputs
        assert np.all(np.abs(s1 - s0).max(axis=0) <= 1e-11 * scale)
        d0 = plain[..., ins.index(a)] - plain[..., ins.index(b)]
        d1 = bar[..., ins.index(a)] - bar[..., ins.index(b)]
        r = list(car.outputs).index("phi")
        assert np.abs(d1[1:, r] - d0[1:, r]).max() > 1e-3 * np.abs(d0[:, r]).max()
    # the bar's torsional stiffness adds to the body roll stiffness exactly
    k_roll = hc.FullCar(p, struts=struts, antiroll={"front": Spring(2e4)}).matrices().K[2, 2]
    assert k_roll - car.matrices().K[2, 2] == pytest.approx(2e4, rel=1e-12)


def test_reciprocity():
    car = hc.FullCar(_params(), struts={"fl": hc.paper_isd(), "fr": hc.conventional(),
                                        "rl": Spring(2e4) | (Damper(900.0) + Inerter(80.0)),
                                        "rr": hc.paper_isd(b=100.0)},
                     antiroll={"front": Spring(1e4) | Inerter(40.0)})
    Zi = car.matrices().admittance(W[1:])
    np.testing.assert_allclose(Zi, np.swapaxes(Zi, -1, -2), rtol=1e-9,
                               atol=1e-12 * np.abs(Zi).max())
    # load at the front-left body point -> right-rear point displacement, and back
    F = car.matrices().frf(W[1:], inputs=["Fa_fl", "Fa_rr"], outputs=["defl_fl", "defl_rr"])
    np.testing.assert_allclose(F[:, 0, 1], F[:, 1, 0], rtol=1e-9)


def _random_net(rng, depth=0):
    kind = rng.integers(0, 5 if depth < 2 else 3)
    if kind == 0:
        return Spring(float(rng.uniform(5e3, 4e4)))
    if kind == 1:
        return Damper(float(rng.uniform(200, 3000)))
    if kind == 2:
        return Inerter(float(rng.uniform(5, 300)))
    kids = [_random_net(rng, depth + 1) for _ in range(rng.integers(2, 4))]
    out = kids[0]
    for kid in kids[1:]:
        out = (out + kid) if kind == 3 else (out | kid)
    return out


@pytest.mark.parametrize("seed", range(4))
def test_two_assembly_paths_agree_on_random_layouts(seed):
    rng = np.random.default_rng(100 + seed)
    struts = {x: Spring(float(rng.uniform(1.5e4, 3e4))) | Damper(float(rng.uniform(500, 2e3)))
              | _random_net(rng) for x in CORNERS}
    bars = {"front": Spring(float(rng.uniform(5e3, 2e4))) | _random_net(rng),
            "rear": _random_net(rng) if seed % 2 else None}
    car = hc.FullCar(_params(ct_fl=0.0, ct_rl=0.0), struts=struts, antiroll=bars)
    w = W[1:]
    H_block = frf_ss(car.system(), w)
    H_mck = car.matrices().frf(w)
    assert_frf_close(H_block, H_mck, rtol=1e-9)


def test_batched_parameters_and_response_map():
    def build(k1, jx):
        return hc.FullCar(hc.FullCarParams(jx=jx), struts=hc.paper_isd(k1=k1),
                          antiroll={"front": Spring(1e4)})

    k1 = np.array([2e4, 3e4, 4e4])
    jx = np.array([400.0, 600.0])
    mck = build(k1[None, :], jx[:, None]).matrices()
    assert mck.shape == (2, 3)
    for i in range(2):
        for j in range(3):
            one = build(float(k1[j]), float(jx[i])).matrices()
            np.testing.assert_allclose(mck.K[i, j], one.K, rtol=1e-15)
            np.testing.assert_allclose(mck.M[i, j], one.M, rtol=1e-15)
    rmap = hc.response_map(build, ("k1", k1), ("jx", jx), input="M_roll", output="phi",
                           progress=False)
    for i in range(2):
        for j in range(3):
            ref, _ = hc.frf_peak(build(float(k1[j]), float(jx[i])), input="M_roll",
                                 output="phi")
            assert rmap.peak[i, j] == pytest.approx(ref, rel=1e-8)


def test_two_paths_with_damped_tires_and_rate_feedthrough():
    """y = G(s) u + s E u: the block system plus the improper term equals the direct FRF."""
    car = hc.FullCar(_params(), struts={"fl": hc.paper_isd(), "fr": Spring(2e4) | Inerter(30.0)
                                        | Damper(900.0), "rl": hc.conventional(),
                                        "rr": hc.paper_isd(b=90.0)},
                     antiroll={"rear": Spring(8e3) | Inerter(20.0)})
    w = W[1:]
    with pytest.warns(UserWarning, match="tire damping"):
        sys = car.system()
    E = car.rate_feedthrough()
    assert E[list(car.outputs).index("tire_fl"), 0] == car.params.ct_fl
    assert np.any(E[list(car.outputs).index("point_acc_fr")])       # coupled mass matrix
    H = frf_ss(sys, w) + 1j * w[:, None, None] * E
    assert_frf_close(H, car.matrices().frf(w), rtol=1e-9)


@pytest.mark.parametrize("kw, name", [({"tf": 1e6}, "tf"), ({"tf": 1e6, "tr": 1e6}, "tf"),
                                      ({"tr": 1e-4}, "tr"), ({"lf": 5e3}, "lf")])
def test_numerically_meaningless_geometry_is_refused(kw, name):
    """Issue 16: FullCar(FullCarParams(tf=1e6)) gave the static 1.26e-5 at 0 rad/s for
    F_s -> zs without a word (the bounce resonance is 3.77e-5 at 7.35 rad/s); tf = tr =
    1e6 gave inf and "not statically supported". Such geometry is refused with its cause."""
    with pytest.raises(ValueError, match=rf"{name} = [\d.e+-]+ m is [\d.e+-]+ times the "
                                          r"(roll|pitch) radius of gyration"):
        hc.FullCarParams(**kw)


@pytest.mark.parametrize("kw", [{}, {"tf": 600.0}, {"tf": 600.0, "tr": 600.0},
                                {"tf": 7e-4, "tr": 7e-4}, {"lf": 1200.0}])
def test_accepted_geometry_gives_the_right_peak(kw):
    """Any accepted geometry (up to 1000 times the radius of gyration either way): the
    peak equals a dense direct-solve grid refined by Brent, and exact rational arithmetic
    at the reported frequency; no warning."""
    from fractions import Fraction as F

    from scipy.optimize import minimize_scalar

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        car = hc.FullCar(hc.FullCarParams(**kw), struts=hc.conventional())
        peak, w = hc.frf_peak(car, "F_s", "zs", omega_max=100.0)
    m = car.matrices()
    ws = np.linspace(0.0, 100.0, 100001)
    g = np.abs(m.frf(ws, "F_s", "zs")[:, 0, 0])
    k = int(np.argmax(g))
    r = minimize_scalar(lambda x: -abs(m.frf([x], "F_s", "zs")[0, 0, 0]),
                        bounds=(ws[max(k - 1, 0)], ws[min(k + 1, ws.size - 1)]),
                        method="bounded", options={"xatol": 1e-10})
    assert peak == pytest.approx(max(g[k], -r.fun), rel=1e-9)
    # exact: |x_zs| of Z(w) x = e_zs in rational arithmetic (Cramer's rule via Gauss)
    n, wf = m.ndof, F(float(w))
    Zr = [[F(float(m.K[i, j])) - wf * wf * F(float(m.M[i, j])) for j in range(n)]
          for i in range(n)]
    Zi = [[wf * F(float(m.C[i, j])) for j in range(n)] for i in range(n)]
    A = [[(Zr[i][j], Zi[i][j]) for j in range(n)] + [(F(int(i == 0)), F(0))]
         for i in range(n)]

    def mul(a, b):
        return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])

    def div(a, b):
        d = b[0] * b[0] + b[1] * b[1]
        return ((a[0] * b[0] + a[1] * b[1]) / d, (a[1] * b[0] - a[0] * b[1]) / d)

    for c in range(n):
        piv = next(i for i in range(c, n) if A[i][c] != (0, 0))
        A[c], A[piv] = A[piv], A[c]
        for i in range(n):
            if i != c and A[i][c] != (0, 0):
                f = div(A[i][c], A[c][c])
                A[i] = [(a[0] - mul(f, b)[0], a[1] - mul(f, b)[1])
                        for a, b in zip(A[i], A[c], strict=True)]
    x0 = div(A[0][n], A[0][0])
    exact = float(x0[0] ** 2 + x0[1] ** 2) ** 0.5
    assert peak == pytest.approx(exact, rel=1e-12)
