"""optimize_layout: closed forms, bounds, constraints, verification, reproducibility."""

import numpy as np
import pytest

import halfcar_isd as hc
from halfcar_isd.design.optimize import VERIFY_RTOL, optimize_layout

VEH = hc.QuarterCarParams(ms=250, mu=35, kt=150e3)
ROAD = hc.ISORoad(Gd0=1e-4)
V = 25.0


def test_conventional_matches_closed_form_optimum():
    # c* = k sqrt((ms + mu) / kt) minimises the body-acceleration RMS (white velocity)
    for k in (20e3, 60e3):
        res = optimize_layout("conventional", VEH, ROAD, V, fixed={"k": k}, seed=1)
        c_star = k * np.sqrt((VEH.ms + VEH.mu) / VEH.kt)
        np.testing.assert_allclose(res.params["c"], c_star, rtol=1e-5)
        q = ROAD.velocity_intensity(V)
        j_star = np.sqrt(q * (c_star**2 * VEH.kt + k**2 * (VEH.ms + VEH.mu))
                         / (2 * c_star * VEH.ms**2))
        np.testing.assert_allclose(res.value, j_star, rtol=1e-10)
        assert res.feasible and res.verified and not res.on_bound


def test_active_deflection_constraint_is_honoured_exactly():
    # defl^2 = q (ms + mu) / (2 c): a bound below the unconstrained optimum's deflection
    # makes the constraint active at c = q (ms + mu) / (2 bound^2)
    q = ROAD.velocity_intensity(V)
    bound = 0.0045
    res = optimize_layout("conventional", VEH, ROAD, V, fixed={"k": 60e3},
                          constraints={"defl": bound}, seed=0)
    assert res.metrics["defl"] <= bound
    np.testing.assert_allclose(res.metrics["defl"], bound, rtol=1e-7)
    np.testing.assert_allclose(res.params["c"], q * (VEH.ms + VEH.mu) / (2 * bound**2),
                               rtol=1e-6)
    assert res.feasible


def test_issue_example_series_inerter_and_improvement():
    res = optimize_layout("series_inerter", vehicle=VEH, road=ROAD, speed=V,
                          objective="body_acc", fixed={"k": 60e3},
                          bounds={"c": (10, 1e5), "b": (0.1, 1000)},
                          constraints={"defl": 0.05}, seed=0)
    assert set(res.params) == {"k", "c", "b"} and res.params["k"] == 60e3
    assert 10 <= res.params["c"] <= 1e5 and 0.1 <= res.params["b"] <= 1000
    assert res.metrics["defl"] <= 0.05
    # never worse than its own start (best DE member) or its polish
    assert res.value <= res.de_value * (1 + 1e-12)
    assert res.value <= res.polish_value * (1 + 1e-12)
    assert res.verified
    imp = res.improvement_over("conventional")
    assert 0 < imp < 100
    base = res.baseline("conventional")
    assert base.params["k"] == 60e3
    np.testing.assert_allclose(imp, 100 * (base.value - res.value) / base.value)
    # the reported value is the exact RMS of the reported parameters
    ref = hc.stochastic_rms(res.model(), ROAD, V)
    np.testing.assert_allclose(res.value, ref["body_acc"], rtol=1e-9)


def test_verification_local_refinement_does_not_improve():
    res = optimize_layout("parallel_inerter", VEH, ROAD, V, fixed={"k": 40e3}, seed=2)
    from halfcar_isd.design.optimize import LayoutBuild, _compass, _problem

    prob = _problem(LayoutBuild(VEH, "parallel_inerter"), ROAD, V, "body_acc",
                    {"k": 40e3}, None, None, None)
    z = np.log10([res.params[n] for n in prob.names])
    _, f, _ = _compass(prob, z, res.value, steps=(3e-3, 3e-4, 3e-5))
    assert f >= res.value * (1 - VERIFY_RTOL)


def test_bound_reported_and_respected():
    # the parallel inerter wants more inertance than 1 kg: the upper bound is active
    res = optimize_layout("parallel_inerter", VEH, ROAD, V, fixed={"k": 40e3},
                          bounds={"b": (0.1, 1.0), "c": (100, 1e4)}, seed=0)
    assert res.params["b"] <= 1.0 and res.on_bound == {"b": "upper"}


def test_seed_reproducible():
    a = optimize_layout("series_inerter", VEH, ROAD, V, fixed={"k": 30e3}, seed=5)
    b = optimize_layout("series_inerter", VEH, ROAD, V, fixed={"k": 30e3}, seed=5)
    assert a.params == b.params and a.value == b.value


def test_half_car_and_separate_front_rear_layouts():
    veh = hc.HalfCarParams(js=1300.0)
    road = hc.ISORoad("B")
    res = optimize_layout("conventional", veh, road, 40 / 3.6, fixed={"k": 22e3}, seed=0,
                          objective={"body_acc": 1.0, "pitch_acc": 0.5})
    assert {"body_acc", "pitch_acc", "defl", "tire"} <= set(res.metrics)
    ref = hc.stochastic_rms(res.model(), road, 40 / 3.6)
    np.testing.assert_allclose(res.metrics["defl"], max(ref["defl_f"], ref["defl_r"]),
                               rtol=1e-9)
    np.testing.assert_allclose(res.value, ref["body_acc"] + 0.5 * ref["pitch_acc"],
                               rtol=1e-9)
    two = optimize_layout(("conventional", "series_inerter"), veh, road, 40 / 3.6,
                          fixed={"k_f": 22e3, "k_r": 22e3, "b_r": 50.0}, seed=0, maxiter=60)
    assert set(two.params) == {"k_f", "c_f", "k_r", "c_r", "b_r"}


def test_wk_objective():
    res = optimize_layout("conventional", VEH, ROAD, V, objective="body_acc_wk",
                          fixed={"k": 60e3}, seed=0)
    ref = hc.stochastic_rms(res.model(), ROAD, V, weighting="Wk")
    np.testing.assert_allclose(res.value, ref["body_acc_wk"], rtol=1e-9)


def test_argument_errors():
    with pytest.raises(ValueError, match="unknown parameter 'x'"):
        optimize_layout("conventional", VEH, ROAD, V, fixed={"x": 1.0})
    with pytest.raises(ValueError, match="0 < low < high"):
        optimize_layout("conventional", VEH, ROAD, V, bounds={"c": (-1, 10)})
    with pytest.raises(ValueError, match="nothing to optimise"):
        optimize_layout("conventional", VEH, ROAD, V, fixed={"k": 1e4, "c": 1e3})
    with pytest.raises(ValueError, match="unknown metric"):
        optimize_layout("conventional", VEH, ROAD, V, objective="nope")
    with pytest.raises(ValueError, match="unknown layout"):
        optimize_layout("nope", VEH, ROAD, V)
    with pytest.raises(ValueError, match="constraint bound"):
        optimize_layout("conventional", VEH, ROAD, V, constraints={"defl": -1})


def test_layout_build_and_study_tasks_pickle():
    import pickle

    from halfcar_isd.design.optimize import LayoutBuild
    from halfcar_isd.design.study import _study_task

    b = pickle.loads(pickle.dumps(LayoutBuild(hc.HalfCarParams(), "paper_isd",
                                              "conventional")))
    assert b.parameters == ("k1_f", "k2_f", "c_f", "b_f", "k_r", "c_r")
    desc = dict(layout="conventional", vehicle=VEH, road=ROAD, speed=V, objective="body_acc",
                fixed={"k": 60e3}, bounds=None, constraints=None, options={"seed": 0})
    out = _study_task(pickle.loads(pickle.dumps(desc)))
    np.testing.assert_allclose(out["params"]["c"], 60e3 * np.sqrt(285 / 150e3), rtol=1e-5)


# ----------------------------------------------------------- issue 16: input checks


@pytest.mark.parametrize("speed, match", [(0.0, "speed must be > 0 m/s; got 0"),
                                          (-3.0, "speed must be > 0 m/s; got -3"),
                                          (np.nan, "speed must be finite"),
                                          ("25", "speed must be a single real number")])
def test_speed_is_checked_first(speed, match):
    """Speed 0 ended in scipy's "map-like callable" RuntimeError; stochastic_rms, the
    reference of every objective, refuses the same speeds."""
    err = TypeError if isinstance(speed, str) else ValueError
    with pytest.raises(err, match=match):
        optimize_layout("conventional", VEH, ROAD, speed, fixed={"k": 60e3}, seed=0)
    with pytest.raises(err, match=match):
        hc.stochastic_rms(hc.QuarterCar(VEH, hc.conventional()), ROAD, speed)


@pytest.mark.parametrize("kw, match", [
    ({"popsize": 0}, r"popsize must be an integer >= 1 \(population members per free "
                     r"parameter\); got 0"),
    ({"popsize": 2.5}, "popsize must be an integer >= 1"),
    ({"popsize": True}, "popsize must be an integer >= 1"),
    ({"maxiter": 0}, r"maxiter must be an integer >= 1 \(generations"),
    ({"maxiter": -5}, "maxiter must be an integer >= 1"),
    ({"tol": -1}, r"tol must be a finite number >= 0 \(relative convergence tolerance"),
    ({"tol": np.inf}, "tol must be a finite number >= 0"),
])
def test_differential_evolution_settings_are_checked(kw, match):
    """popsize=0, maxiter=0 and tol=-1 were accepted (scipy silently used 5 members,
    no generation, a criterion that never holds)."""
    with pytest.raises(ValueError, match=match):
        optimize_layout("conventional", VEH, ROAD, V, fixed={"k": 60e3}, seed=0, **kw)


def test_an_objective_with_infinite_rms_is_refused_with_its_cause():
    """objective='zs' returned value=inf at an arbitrary point. A displacement follows
    the road statically (DC gain 1) and the ISO road's displacement variance diverges
    at low frequency: the RMS is infinite everywhere; the refusal says so."""
    with pytest.raises(ValueError, match=r"objective 'zs': the RMS of 'zs' is infinite on "
                                         r"ISORoad.*c=1000, k=60000.*nothing to minimise"):
        optimize_layout("conventional", VEH, ROAD, V, objective="zs", fixed={"k": 60e3},
                        seed=0)
    with pytest.raises(ValueError, match=r"constraint 'zu': the RMS of 'zu' is infinite"):
        optimize_layout("conventional", VEH, ROAD, V, constraints={"zu": 0.1},
                        fixed={"k": 60e3}, seed=0)
    # the claim, checked independently: the static gain zs/zr is exactly 1 for every
    # statically supported car (exact rational solve of K x = F at w = 0), and
    # stochastic_rms gives inf anywhere in the box, not only at its centre
    from fractions import Fraction

    for c in (10.0, 1e3, 1e5):
        model = hc.QuarterCar(VEH, hc.conventional(60e3, c))
        mck = model.matrices()
        (a, b), (d, e) = ([Fraction(v) for v in row] for row in mck.K)
        f, g = (Fraction(v) for v in mck.F_road[:, 0])
        zs = (f * e - b * g) / (a * e - b * d)             # Cramer's rule, exact
        assert mck.dofs[0] == "zs" and zs == 1
        assert hc.stochastic_rms(model, ROAD, V)["zs"] == np.inf


def test_layout_study_needs_a_layout():
    """layout_study(layouts=[]) died of a broadcast error (or returned empty tables)."""
    with pytest.raises(ValueError, match=r"layouts must name at least one layout .*got an "
                                         r"empty sequence \(layouts: conventional, "):
        hc.layout_study([], [40e3, 60e3], VEH, ROAD, V, progress=False)
    with pytest.raises(ValueError, match="speed must be > 0 m/s"):
        hc.layout_study(["series_inerter"], [60e3], VEH, ROAD, 0.0, progress=False)
    with pytest.raises(ValueError, match="maxiter must be an integer >= 1"):
        hc.layout_study(["series_inerter"], [60e3], VEH, ROAD, V, maxiter=0,
                        progress=False)
    # one name is one layout (not its characters)
    one = hc.layout_study("parallel_inerter", [60e3], VEH, ROAD, V, progress=False)
    two = hc.layout_study(["parallel_inerter"], [60e3], VEH, ROAD, V, progress=False)
    assert one.layouts == two.layouts == ("parallel_inerter",)
    np.testing.assert_array_equal(one.values, two.values)


def test_studies_refuse_an_infinite_objective_before_any_task():
    with pytest.raises(ValueError, match=r"objective 'zs': the RMS of 'zs' is infinite"):
        hc.layout_study(["series_inerter"], [60e3], VEH, ROAD, V, objective="zs",
                        progress=False)
    with pytest.raises(ValueError, match="unknown metric 'nope'"):
        hc.layout_study(["series_inerter"], [60e3], VEH, ROAD, V, objective="nope",
                        progress=False)
