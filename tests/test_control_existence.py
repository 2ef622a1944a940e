"""Control designs are stable or refused with their cause; each refusal checked as a claim.

Independent sides: exact rational arithmetic on the models' M, C, K (transmission zeros),
mpmath eigenvalues of the returned (or the refused) closed-loop matrices, the raw
scipy/python-control solvers that the old code trusted.
"""

import warnings
from fractions import Fraction

import control as ct
import mpmath
import numpy as np
import pytest
from helpers import fraction_det, poly_through_integers

import halfcar_isd as hc
import halfcar_isd.control as hcc
from halfcar_isd.control._linear_design import eigen_radii

ROAD, V = hc.ISORoad("B"), 40 / 3.6
QW = {"body_acc": 1.0, "defl": 1e4, "tire": 1e-5, "Fa": 1e-8}
HW = {"body_acc": 1.0, "pitch_acc": 1.0, "defl_f": 1e4, "defl_r": 1e4,
      "tire_f": 1e-5, "tire_r": 1e-5, "Fa_f": 1e-8, "Fa_r": 1e-8}



@pytest.fixture(scope="module")
def quarter():
    return hc.QuarterCar(hc.QuarterCarParams(), hc.conventional())


@pytest.fixture(scope="module")
def half():
    return hc.paper_model("conventional")


# ------------------------------------------------------------ exact helpers (tests) ----


def _zero_polynomial(model, outputs, actuators):
    r"""Exact polynomial whose roots are the finite transmission zeros of the square
    channel ``outputs`` (displacement rows) / ``actuators``: the bordered determinant
    :math:`\det\begin{bmatrix} Z(s) & F \\ P & 0 \end{bmatrix}`, Z = M s^2 + C s + K
    (exact rationals of the float model)."""
    mck = model.matrices()
    M, C, K = (np.asarray(x, float) for x in (mck.M, mck.C, mck.K))
    F = np.asarray(mck.Bk, float)[:, [list(mck.inputs).index(a) for a in actuators]]
    P = np.asarray(mck.Cd, float)[[list(mck.outputs).index(o) for o in outputs]]
    n, m = M.shape[0], len(actuators)
    vals = []
    for s in range(2 * n + 1):
        rows = [[Fraction(M[i, j]) * s * s + Fraction(C[i, j]) * s + Fraction(K[i, j])
                 for j in range(n)] + [Fraction(F[i, k]) for k in range(m)]
                for i in range(n)]
        rows += [[Fraction(P[i, j]) for j in range(n)] + [Fraction(0)] * m for i in range(m)]
        vals.append(fraction_det(rows))
    coeffs = poly_through_integers(vals)
    while coeffs and coeffs[-1] == 0:
        coeffs.pop()
    return coeffs


def _divides(p, d):
    """True if the polynomial d divides p exactly (lowest power first)."""
    p = list(p)
    while len(p) >= len(d):
        f = p[-1] / d[-1]
        for i, c in enumerate(d):
            p[len(p) - len(d) + i] -= f * c
        p.pop()
    return not any(p)


def _eig50(A, dps=50):
    mpmath.mp.dps = dps
    ev = mpmath.eig(mpmath.matrix(np.asarray(A, float).tolist()), left=False, right=False)
    return [complex(e) for e in ev], ev


# -------------------------------------------------------------------- LQR existence ----


def test_lqr_body_acceleration_alone_is_refused_and_the_cause_is_real(quarter):
    with pytest.raises(ValueError, match="imaginary axis") as err:
        hcc.lqr(quarter, {"body_acc": 1.0})
    assert "0, ±j63.25" in str(err.value) and "vanishes" in str(err.value)
    # body_acc / Fa = s^2 zs / Fa; the zeros of zs / Fa are the roots of
    # det [[Z, f], [e_zs', 0]], exactly (mu s^2 + kt) up to a constant: on the axis
    p = hc.QuarterCarParams()
    z = _zero_polynomial(quarter, ["zs"], ["Fa"])
    assert len(z) == 3 and z[1] == 0 and z[0] / z[2] == Fraction(p.kt) / Fraction(p.mu)
    # the old path: python-control's solver gives no stable loop (a pole at +5.09 with
    # one OpenBLAS kernel, a LinAlgError with others)
    plant = hcc.relative_plant(quarter)
    Cz, Dz, _ = plant.signal_rows(["body_acc"])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            Q = Cz.T @ Cz                       # symmetrised: ct.lqr's check is absolute
            K, _, _ = ct.lqr(plant.A, plant.Bu, (Q + Q.T) / 2, Dz.T @ Dz, Cz.T @ Dz)
    except np.linalg.LinAlgError:
        pass
    else:
        assert max(np.linalg.eigvals(plant.A - plant.Bu @ K).real) > 1.0


def test_lqr_half_car_accelerations_alone_is_refused_and_the_cause_is_real(half):
    with pytest.raises(ValueError, match="imaginary axis") as err:
        hcc.lqr(half, {"body_acc": 1.0, "pitch_acc": 1.0})
    assert "±j63.25" in str(err.value)
    # zeros of [body_acc, pitch_acc] / [Fa_f, Fa_r]: the bordered determinant holds the
    # wheel-hop factors mu s^2 + kt of both axles exactly
    p = half.params
    z = _zero_polynomial(half, ["zs", "theta"], ["Fa_f", "Fa_r"])
    for mu, kt in ((p.mu_f, p.kt_f), (p.mu_r, p.kt_r)):
        assert _divides(z, [Fraction(kt), Fraction(0), Fraction(mu)])


def test_accepted_lqr_designs_are_stable_at_50_digits(quarter, half):
    cases = [(quarter, QW), (half, HW),
             # a tiny but nonzero force weight: accepted, a barely damped wheel hop
             (quarter, {"body_acc": 1.0, "Fa": 1e-14})]
    for model, w in cases:
        d = hcc.lqr(model, w)
        poles, _ = _eig50(d.closed_loop.A)
        assert max(p.real for p in poles) < 0, w
    # the wheel-hop damping goes like the square root of the force weight (1e-10: the
    # slowest pole at -0.0404), so the Hamiltonian's eigenvalues leave the axis
    slow = [max(p.real for p in _eig50(hcc.lqr(quarter, {"body_acc": 1.0, "Fa": r})
                                       .closed_loop.A)[0]) for r in (1e-10, 1e-14)]
    assert slow[1] / slow[0] == pytest.approx(1e-2, rel=1e-3)
    d = hcc.lqr(quarter, {"body_acc": 1.0, "Fa": 1e-14})
    lam, rad = eigen_radii(d.closed_loop.A)
    assert np.all(lam.real + rad < 0)                          # certified, with margin


def test_weights_are_scaled_and_extreme_spans_refused_by_name(half):
    d0 = hcc.lqr(half, HW)
    for f in (1e150, 1e-300):
        d = hcc.lqr(half, {k: v * f for k, v in HW.items()})
        # the gain does not depend on a common factor (to the Riccati conditioning)
        assert np.abs(d.K - d0.K).max() <= 1e-8 * np.abs(d0.K).max()
        assert max(_eig50(d.closed_loop.A, 30)[0], key=lambda p: p.real).real < 0
    np.testing.assert_allclose(hcc.lqr(half, {k: v * 1e150 for k, v in HW.items()}).X,
                               1e150 * d0.X, rtol=1e-7, atol=1e-7 * 1e150 * np.abs(d0.X).max())
    d = hcc.lqr(half, {k: 1e300 for k in HW})                 # all equal, huge: fine
    assert max(d.poles.real) < 0
    for key in ("body_acc", "Fa_f"):
        w = dict(HW, **{key: 1e300})
        with pytest.raises(ValueError, match=f"weights span.*'{key}': 1e\\+300"):
            hcc.lqr(half, w)


def test_a_mode_no_actuator_reaches_is_refused():
    # two identical drivers on identical spring seats: their antisymmetric mode leaves
    # the body at rest, is undamped and no strut actuator reaches it
    veh = hc.Vehicle(bodies={"body": hc.RigidBody(350.0), "d1": hc.RigidBody(75.0),
                             "d2": hc.RigidBody(75.0)},
                     points={"seat": ("body", {"zs": 1.0})}, wheels={"w": 50.0})
    veh.connect("body", "wheel_w", hc.conventional()).tire("w", kt=200e3)
    veh.connect("seat", "d1", hc.Spring(3e4), name="s1")
    veh.connect("seat", "d2", hc.Spring(3e4), name="s2")
    model = veh.build()
    with pytest.raises(ValueError, match="cannot reach it"):
        hcc.lqr(model, {"body_acc": 1.0, "defl_w": 1e4, "Fa_w": 1e-8})
    with pytest.raises(ValueError, match="cannot be certified stable"):
        hcc.skyhook(model, 1000.0)
    # the claim, exactly: e = (0, 1, -1, 0) is a mode (K e = w^2 M e, C e = 0) and the
    # actuator's generalised force is orthogonal to it
    mck = model.matrices()
    i1, i2 = mck.dofs.index("z_d1"), mck.dofs.index("z_d2")
    e = np.zeros(len(mck.dofs))
    e[i1], e[i2] = 1.0, -1.0
    assert np.all(mck.C @ e == 0)
    Ke, Me = mck.K @ e, mck.M @ e
    assert np.all(Ke * Me[i1] == Me * Ke[i1])                    # K e parallel to M e
    assert mck.Bk[:, list(mck.inputs).index("Fa_w")] @ e == 0


# ------------------------------------------------------------- skyhook / groundhook ----


def test_groundhook_that_destabilises_is_refused(quarter, half):
    for model in (quarter, half):
        with pytest.raises(ValueError, match=r"unstable: closed-loop pole\(s\) 0.1157"):
            hcc.groundhook(model, 1e9)
    # the claim at 50 digits on the loop the old code returned
    plant = hcc.relative_plant(quarter)
    ctrl = ct.ss([], [], [], [[1e9]], inputs=["zu_dot"], outputs=["Fa"])
    cl = hcc.close_loop(plant, ctrl)
    poles, _ = _eig50(cl.A)
    worst = max(poles, key=lambda p: p.real)
    assert abs(worst.real - 0.1157) < 1e-3 and abs(abs(worst.imag) - 0.2021) < 1e-3
    assert max(np.linalg.eigvals(hcc.groundhook(quarter, 1000.0).A).real) < 0


def test_skyhook_beyond_floating_point_is_refused(quarter):
    with pytest.raises(ValueError, match="cannot be certified stable"):
        hcc.skyhook(quarter, 1e300)
    # the claim: the loop's slowest pole is about -k/c_sky ~ -1e-296 (stable, as skyhook
    # is dissipative), far inside the rounding radius of its float eigenvalues
    plant = hcc.relative_plant(quarter)
    ctrl = ct.ss([], [], [], [[-1e300]], inputs=["body_vel"], outputs=["Fa"])
    A = hcc.close_loop(plant, ctrl).A
    mpmath.mp.dps = 700
    ev = mpmath.eig(mpmath.matrix(A.tolist()), left=False, right=False)
    slow = min(ev, key=lambda e: abs(e))
    assert slow.real < 0 and abs(slow) < 1e-290
    lam, rad = eigen_radii(A)
    assert rad[np.argmin(np.abs(lam))] > 1e10 * float(abs(slow))
    mpmath.mp.dps = 15
    # a large but resolvable gain is accepted and stable at 50 digits
    sky = hcc.skyhook(quarter, 1e8)
    assert max(p.real for p in _eig50(sky.A)[0]) < 0


# ---------------------------------------------------------------------------- H2 ----


def test_h2_repeated_measurements_are_refused(half):
    with pytest.raises(ValueError, match=r"distinct signals; repeated: \['defl_f'\]"):
        hcc.h2(half, HW, ["defl_f", "defl_f"], 1e-8, ROAD, V)


def test_h2_tiny_noise_is_refused_by_name_and_the_cause_is_real(half):
    meas = ["defl_f", "defl_r", "body_acc"]
    for noise in (1e-300, {"defl_f": 1e-300, "defl_r": 1e-8, "body_acc": 1e-4}):
        with pytest.raises(ValueError, match="'defl_f': 1e-300") as err:
            hcc.h2(half, HW, meas, noise, ROAD, V)
        assert "imaginary axis" in str(err.value)
    # the claim: the estimator's slowest pole goes to s = 0 like sqrt(noise); accepted
    # designs are stable at 50 digits
    slow = []
    for v in (1e-8, 1e-9, 1e-10):
        d = hcc.h2(half, HW, meas, v, ROAD, V)
        poles = _eig50(d.closed_loop.A, 30)[0]
        assert max(p.real for p in poles) < 0
        slow.append(-max(p.real for p in poles))
    assert slow[0] / slow[1] == pytest.approx(np.sqrt(10), rel=0.02)
    assert slow[1] / slow[2] == pytest.approx(np.sqrt(10), rel=0.02)
    # so at 1e-300 it would sit near 1e-148 rad/s: below any rounding radius of a loop
    # whose fastest pole is ~1e3 rad/s
    assert slow[2] * 10 ** (-145) < 1e-16 * 1e3
    # huge noise is fine: the estimator follows the model
    assert max(hcc.h2(half, HW, meas, 1e300, ROAD, V).poles.real) < 0


def test_h2_extreme_weights_scale(half):
    meas = ["defl_f", "defl_r", "body_acc"]
    d0 = hcc.h2(half, HW, meas, 1e-8, ROAD, V)
    d1 = hcc.h2(half, {k: v * 1e150 for k, v in HW.items()}, meas, 1e-8, ROAD, V)
    assert np.abs(d1.K - d0.K).max() <= 1e-8 * np.abs(d0.K).max()
    assert max(p.real for p in _eig50(d1.closed_loop.A, 30)[0]) < 0


def test_cost_with_state_weights_equals_the_riccati_cost(quarter):
    # a relative state (the wheel velocity) weighted: the exact cost still evaluates and
    # equals q tr(Bw' X Bw) on the single road input
    w = dict(QW, zu_dot=10.0)
    d = hcc.lqr(quarter, w, road=ROAD, speed=V)
    assert abs(d.cost / d.riccati_cost - 1) < 1e-8
