"""General vehicle builder: the issue's API, half/full car as builder instances, errors."""

import pickle

import numpy as np
import pytest
from helpers import assert_frf_close, frf_ss

import halfcar_isd as hc
from halfcar_isd import Damper, Inerter, Spring

W = np.geomspace(0.2, 300.0, 40)


def _mck_equal(a, b, cols=None):
    # Same arithmetic on the same inputs, so exact: the builder and HalfCar/FullCar both
    # hand a Plant to mck.assemble; its masses, strut objects and lever-arm vectors are the
    # same doubles (copied parameters; the builder's anti-roll vectors (g_l - e_l)/T, with
    # the track T = 2 t passed here, are FullCar's d_rigid/(2 t): the same subtraction and
    # division), stamped in the same order, element-wise only (no BLAS). If an assembly
    # path ever changes order, compare to 100 eps of each matrix's largest entry instead:
    # every entry is a sum of <= ~8 PSD rank-one stamps, each term bounded by the largest
    # diagonal.
    assert a.dofs == b.dofs
    for f in ("M", "C", "K"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))


def test_issue_api_block():
    veh = hc.Vehicle(bodies={"body": hc.RigidBody(mass=700, inertia={"theta": 1400})},
                     points={"front": ("body", {"zs": 1, "theta": 1.2}),
                             "rear": ("body", {"zs": 1, "theta": -1.5})},
                     wheels={"f": 40, "r": 45})
    veh.connect("front", "wheel_f", hc.paper_isd())
    veh.connect("rear", "wheel_r", hc.paper_isd())
    veh.tire("f", kt=150e3)
    veh.tire("r", kt=150e3)
    veh.connect("front", "rear", Inerter(30))
    model = veh.build()
    sys = model.system()
    assert sys.input_labels == ["zr_f", "zr_r", "F_s", "M_pitch", "Fa_f", "Fa_r"]
    assert "defl_link1" in sys.output_labels
    assert len(hc.modes(model)) == 6
    assert_frf_close(frf_ss(sys, W), model.matrices().frf(W), rtol=1e-9)
    # the inerter between the two body points adds b g g^T, g = (0, 2.7) over (zs, theta)
    plain = hc.Vehicle(bodies={"body": hc.RigidBody(700, {"theta": 1400})},
                       points={"front": ("body", {"zs": 1, "theta": 1.2}),
                               "rear": ("body", {"zs": 1, "theta": -1.5})},
                       wheels={"f": 40, "r": 45})
    plain.connect("front", "wheel_f", hc.paper_isd()).connect("rear", "wheel_r", hc.paper_isd())
    plain.tire("f", kt=150e3).tire("r", kt=150e3)
    dM = model.matrices().M - plain.build().matrices().M
    ref = np.zeros_like(dM)
    ref[1, 1] = 30 * 2.7**2
    np.testing.assert_allclose(dM, ref, atol=1e-12)
    # frozen value, picklable; the builder itself stays mutable
    again = pickle.loads(pickle.dumps(model))
    assert again == model and hash(again) == hash(model)
    with pytest.raises(AttributeError, match="immutable"):
        model.name = "x"
    veh.connect("front", "rear", Spring(1.0))
    assert veh.build() != model


def test_builder_half_car_equals_half_car():
    p = hc.HalfCarParams(ms=650.0, js=1000.0, mu_f=45.0, mu_r=55.0, kt_f=1.9e5, kt_r=2.1e5,
                         ct_f=120.0, lf=1.1, lr=1.3)
    front, rear = hc.paper_isd(), Spring(2e4) | (Damper(900.0) + Inerter(70.0))
    veh = hc.Vehicle(bodies={"body": hc.RigidBody(p.ms, {"theta": p.js})},
                     points={"pf": ("body", {"zs": 1, "theta": p.lf}),
                             "pr": ("body", {"z": 1, "theta": -p.lr})},
                     wheels={"f": p.mu_f, "r": p.mu_r})
    veh.connect("pf", "wheel_f", front).connect("wheel_r", "pr", rear)
    veh.tire("f", p.kt_f, p.ct_f).tire("r", p.kt_r, p.ct_r)
    built, half = veh.build().matrices(), hc.HalfCar(p, front, rear).matrices()
    _mck_equal(built, half)
    # every half-car signal exists with the same channel (M_s is called M_pitch here)
    ren = {"M_s": "M_pitch"}
    assert set(half.outputs) <= set(built.outputs)
    # Same matrices (bitwise, checked above), but the two selections may take other BLAS
    # paths, so the channels agree to the rounding of a backward-stable solve: per
    # frequency within 10 n eps cond(Z(w)) of the largest response there.
    Hb = built.frf(W, inputs=[ren.get(i, i) for i in half.inputs], outputs=list(half.outputs))
    Hh = half.frf(W)
    Z = half.K + 1j * W[:, None, None] * half.C - W[:, None, None] ** 2 * half.M
    bound = 10 * len(half.dofs) * np.finfo(float).eps * np.linalg.cond(Z)
    err = np.abs(Hb - Hh).max(axis=(1, 2)) / np.abs(Hh).max(axis=(1, 2))
    assert np.all(err <= bound), (err / bound).max()


def test_builder_full_car_equals_full_car():
    p = hc.FullCarParams(ms=1300.0, jx=480.0, jy=2000.0, mu_fr=55.0, lf=1.2, lr=1.35,
                         tf=0.77, tr=0.73, kt_rl=2.2e5)
    struts = {"fl": hc.paper_isd(), "fr": hc.paper_isd(b=150.0), "rl": hc.conventional(),
              "rr": Spring(2.3e4) | Damper(1e3)}
    bars = {"front": Spring(1.5e4) | Inerter(40.0), "rear": Spring(8e3)}
    car = hc.FullCar(p, struts=struts, antiroll=bars)
    ys = {"fl": (p.lf, -p.tf), "fr": (p.lf, p.tf), "rl": (-p.lr, -p.tr), "rr": (-p.lr, p.tr)}
    veh = hc.Vehicle(bodies={"body": hc.RigidBody(p.ms, {"theta": p.jy, "phi": p.jx})},
                     points={c: ("body", {"zs": 1, "theta": x, "phi": y})
                             for c, (x, y) in ys.items()},
                     wheels={c: getattr(p, f"mu_{c}") for c in ys})
    for c in ys:
        veh.connect(c, f"wheel_{c}", struts[c]).tire(c, getattr(p, f"kt_{c}"))
    veh.antiroll("arb_front", ("fl", "wheel_fl"), ("fr", "wheel_fr"), bars["front"], 2 * p.tf)
    veh.antiroll("arb_rear", ("rl", "wheel_rl"), ("rr", "wheel_rr"), bars["rear"], 2 * p.tr)
    built = veh.build()
    _mck_equal(built.matrices(), car.matrices())
    assert built.inputs[:7] == car.inputs[:7]
    assert_frf_close(frf_ss(built.system(), W), built.matrices().frf(W), rtol=1e-9)


def test_seat_with_driver_and_trailer():
    veh = hc.Vehicle(bodies={"body": hc.RigidBody(350.0), "driver": hc.RigidBody(75.0),
                             "trailer": hc.RigidBody(200.0, {"theta": 150.0})},
                     points={"seat": ("body", {"zs": 1}),
                             "hitch": ("trailer", {"z": 1, "theta": 1.5}),
                             "axle": ("trailer", {"z": 1, "theta": -0.5})},
                     wheels={"w": 50.0, "t": 30.0})
    veh.connect("body", "wheel_w", hc.conventional()).tire("w", 200e3)
    veh.connect("seat", "driver", Spring(3e4) | Damper(800.0), name="seat")
    veh.connect("axle", "wheel_t", Spring(3e4) | Damper(1.5e3)).tire("t", 150e3)
    veh.connect("body", "hitch", Spring(1e6) | Damper(5e3), name="hitch")
    veh.load("F_hitch", "hitch").actuator("F_seat", "seat", "driver")
    model = veh.build()
    mck = model.matrices()
    assert mck.dofs[:6] == ("zs", "z_driver", "z_trailer", "theta_trailer", "zu_w", "zu_t")
    assert {"F_driver", "F_trailer", "M_theta_trailer", "F_hitch", "F_seat"} <= set(
        model.inputs)
    assert {"z_driver_acc", "defl_seat", "defl_hitch", "point_acc_hitch"} <= set(model.outputs)
    np.testing.assert_allclose(mck.select("F_hitch").Bk[:4, 0], [0, 0, 1, 1.5])
    np.testing.assert_allclose(mck.select("F_seat").Bk[:2, 0], [1, -1])
    # seat deflection = body - driver, the seat spring's K block
    assert mck.K[0, 1] == pytest.approx(-3e4 - 0.0)
    assert_frf_close(frf_ss(model.system(), W), mck.frf(W), rtol=1e-9)


def test_seat_quarter_car_rms_against_closed_form_limit():
    """A very stiff seat makes the driver part of the body: the quarter car's RMS."""
    veh = hc.Vehicle(bodies={"body": hc.RigidBody(275.0), "driver": hc.RigidBody(75.0)},
                     points={"seat": ("body", {"zs": 1})}, wheels={"w": 50.0})
    veh.connect("body", "wheel_w", hc.conventional()).tire("w", 200e3)
    veh.connect("seat", "driver", Spring(1e10) | Damper(1e5), name="seat")
    rms = hc.stochastic_rms(veh.build(), hc.ISORoad("B"), speed=20.0)
    ref = hc.stochastic_rms(hc.QuarterCar(hc.QuarterCarParams(ms=350.0), hc.conventional()),
                            hc.ISORoad("B"), speed=20.0)
    assert rms["defl_w"] == pytest.approx(ref["defl"], rel=1e-5)
    assert rms["z_driver_acc"] == pytest.approx(ref["body_acc"], rel=1e-4)


def test_builder_errors():
    body = {"body": hc.RigidBody(700.0, {"theta": 1000.0})}
    with pytest.raises(ValueError, match="no coordinate 'phi'"):
        hc.Vehicle(bodies=body, points={"p": ("body", {"phi": 1.0})})
    with pytest.raises(ValueError, match="unknown body"):
        hc.Vehicle(bodies=body, points={"p": ("car", {"zs": 1.0})})
    with pytest.raises(ValueError, match="must be > 0 kg"):
        hc.RigidBody(-1.0)
    veh = hc.Vehicle(bodies=body, wheels={"f": 40.0})
    with pytest.raises(ValueError, match="unknown point 'front'"):
        veh.connect("front", "wheel_f", Spring(1.0))
    with pytest.raises(TypeError, match="OnePort"):
        veh.connect("body", "wheel_f", 1e4)
    with pytest.raises(ValueError, match="unknown wheel"):
        veh.tire("r", 1e5)
    veh.tire("f", 1e5)
    with pytest.raises(ValueError, match="has a tire but no connection"):
        veh.build()
    with pytest.raises(ValueError, match="must be > 0 N/m"):
        veh.tire("f", 0.0)
    veh.connect("body", "wheel_f", Spring(2e4))
    veh.connect("body", "wheel_f", Spring(1e3), name="f")       # defl_f twice
    with pytest.raises(ValueError, match="output names collide: defl_f"):
        veh.build()


def _builder_half(p, front, rear):
    veh = hc.Vehicle(bodies={"body": hc.RigidBody(p.ms, {"theta": p.js})},
                     points={"pf": ("body", {"zs": 1, "theta": p.lf}),
                             "pr": ("body", {"zs": 1, "theta": -p.lr})},
                     wheels={"f": p.mu_f, "r": p.mu_r})
    veh.connect("pf", "wheel_f", front).connect("pr", "wheel_r", rear)
    return veh.tire("f", p.kt_f).tire("r", p.kt_r)


def test_road_positions_and_rms_of_built_vehicles():
    p = hc.HalfCarParams(lf=1.1, lr=1.4)
    model = _builder_half(p, hc.paper_isd(), hc.conventional()).build()
    assert model.road_layout() == (("zr_f", 0.0, None), ("zr_r", 2.5, None))
    road = hc.ISORoad("B")
    a = hc.stochastic_rms(model, road, speed=15.0)
    b = hc.stochastic_rms(hc.HalfCar(p, hc.paper_isd(), hc.conventional()), road, speed=15.0)
    for k in ("body_acc", "pitch_acc", "theta", "defl_r", "tire_f"):
        assert a[k] == pytest.approx(b[k], rel=1e-9)
    # the builder's full car on a two-track road is the FullCar
    fp = hc.FullCarParams()
    arms = {"fl": (fp.lf, -fp.tf, "left"), "fr": (fp.lf, fp.tf, "right"),
            "rl": (-fp.lr, -fp.tr, "left"), "rr": (-fp.lr, fp.tr, "right")}
    veh = hc.Vehicle(bodies={"body": hc.RigidBody(fp.ms, {"theta": fp.jy, "phi": fp.jx})},
                     points={c: ("body", {"zs": 1, "theta": x, "phi": y})
                             for c, (x, y, _) in arms.items()},
                     wheels={c: 50.0 for c in arms})
    for c, (_, _, side) in arms.items():
        veh.connect(c, f"wheel_{c}", hc.paper_isd()).tire(c, 200e3, side=side)
    two = hc.TwoTrackRoad(road, 1.5, coherence=0.5)
    a = hc.stochastic_rms(veh.build(), two, speed=20.0)
    b = hc.stochastic_rms(hc.FullCar(fp, struts=hc.paper_isd()), two, speed=20.0)
    for k in ("body_acc", "roll_acc", "defl_fl", "tire_rr"):
        assert a[k] == pytest.approx(b[k], rel=1e-9)


def test_trailer_road_response_samples_every_axle_at_its_distance():
    veh = _builder_half(hc.HalfCarParams(), hc.conventional(), hc.conventional())
    veh.add_body("trailer", hc.RigidBody(300.0)).add_wheel("t", 30.0)
    veh.connect("trailer", "wheel_t", hc.conventional()).tire("t", 1.5e5, x=4.0)
    veh.connect("pr", "trailer", Spring(2e5) | Damper(3e3), name="hitch")
    model = veh.build()
    assert model.road_layout()[2] == ("zr_t", 4.0, None)
    resp = hc.road_response(model, hc.Bump(0.05, 0.5), speed=10.0, duration=1.0, dt=0.005)
    u = resp.inputs
    # the bump reaches the rear axle 0.25 s and the trailer 0.4 s after the front one
    first = [int(np.argmax(np.abs(u[i]) > 1e-9)) for i in range(3)]
    assert first[1] - first[0] == 50 and first[2] - first[0] == 80
    assert np.abs(resp.outputs[list(resp.output_labels).index("defl_hitch")]).max() > 0


def test_built_vehicles_broadcast_over_grids():
    def build(k, m):
        veh = hc.Vehicle(bodies={"body": hc.RigidBody(350.0), "driver": hc.RigidBody(m)},
                         points={"seat": ("body", {"zs": 1})}, wheels={"w": 50.0})
        veh.connect("body", "wheel_w", hc.conventional()).tire("w", 200e3)
        veh.connect("seat", "driver", Spring(k) | Damper(800.0), name="seat")
        return veh.build()

    k = np.array([2e4, 4e4, 8e4])
    m = np.array([60.0, 90.0])
    rmap = hc.response_map(build, ("k", k), ("m", m), input="zr_w", output="z_driver_acc",
                           omega_max=100.0, progress=False)
    for i in range(2):
        for j in range(3):
            ref, _ = hc.frf_peak(build(float(k[j]), float(m[i])), input="zr_w",
                                 output="z_driver_acc", omega_max=100.0)
            assert rmap.peak[i, j] == pytest.approx(ref, rel=1e-8)


def test_a_second_tire_on_a_wheel_is_refused_and_the_first_kept():
    """Issue 16: ``tire()`` twice on one wheel replaced the first tire without a word (the
    F_s -> zs peak moved); it is refused like a duplicate connection name or point."""
    def quarter():
        veh = hc.Vehicle(bodies={"body": hc.RigidBody(350.0)}, wheels={"w": 45.0})
        return veh.connect("body", "wheel_w", hc.conventional(2e4, 1e3)).tire("w", 2e5)

    veh = quarter()
    with pytest.raises(ValueError, match=r"wheel 'w' has a tire already \(kt = 200000 N/m, "
                                         r"ct = 0 N s/m\)"):
        veh.tire("w", 1e5, ct=10.0)
    with pytest.raises(ValueError, match="has a tire already"):
        veh.tire("w", 2e5)                      # the same tire again is a duplicate too
    model = veh.build()
    assert model == quarter().build()           # the first tire is the one kept
    assert dict(model.tires)["w"][:2] == (2e5, 0.0)
    # the peak is the one tire's: the same as a quarter car with those values
    ref = hc.QuarterCar(hc.QuarterCarParams(ms=350.0, mu=45.0, kt=2e5),
                        hc.conventional(2e4, 1e3))
    peak, _ = hc.frf_peak(model, "F_s", "zs", omega_max=100.0)
    peak_ref, _ = hc.frf_peak(ref, "F_s", "zs", omega_max=100.0)
    np.testing.assert_allclose(peak, peak_ref, rtol=1e-12)


@pytest.mark.parametrize("wheels", [None, {"w": 40.0}])
def test_free_bodies_without_connections_have_a_system(wheels):
    """Issue 16: a vehicle of one body and no wheels (or a wheel without strut or tire)
    raised IndexError in system(). Its model is meaningful (a free mass: the same
    physics as bodies joined only by links, which already built with the "not
    statically supported" warning): zs/F_s = -1/(m w^2), the M, C, K path's answer."""
    from fractions import Fraction

    with pytest.warns(RuntimeWarning, match="not statically supported"):
        model = hc.Vehicle(bodies={"body": hc.RigidBody(700.0)}, wheels=wheels).build()
    sys = model.system()
    assert sys.input_labels == ["F_s"]
    assert sys.output_labels[:1] == ["zs"] and "body_acc" in sys.output_labels
    w = np.array([0.5, 2.0, 30.0])
    g = frf_ss(sys, w)
    zs, acc = sys.output_labels.index("zs"), sys.output_labels.index("body_acc")
    exact = np.array([float(Fraction(-1, 700) / Fraction(x) ** 2) for x in w])
    # one product and one division of exact binary values per entry: a few ulps
    np.testing.assert_allclose(g[:, zs, 0], exact, rtol=8 * np.finfo(float).eps, atol=0)
    np.testing.assert_allclose(g[:, acc, 0], 1 / 700, rtol=8 * np.finfo(float).eps, atol=0)
    # the wheel's row is exactly zero on both paths (a diagonal mass matrix)
    np.testing.assert_allclose(g, model.matrices().frf(w), rtol=1e-12, atol=0)
