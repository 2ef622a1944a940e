"""Network enumeration (against an independent count) and the layout search."""

import numpy as np
import pytest

import halfcar_isd as hc
from halfcar_isd.design.netsearch import (
    NetworkBuild,
    count_networks,
    enumerate_networks,
    network_expression,
    search_layouts,
)
from halfcar_isd.design.optimize import optimize_layout

VEH = hc.QuarterCarParams(ms=250, mu=35, kt=150e3)
ROAD = hc.ISORoad(Gd0=1e-4)


def test_unlabelled_counts_are_oeis_a000084():
    # series-parallel networks with n unlabelled edges: 1, 2, 4, 10, 24, 66 (A000084)
    got = [len(enumerate_networks(n, ("spring",))) for n in range(1, 7)]
    assert got == [1, 2, 4, 10, 24, 66]


@pytest.mark.parametrize("kinds", [("spring", "damper"), ("spring", "damper", "inerter")])
def test_enumeration_count_matches_generating_function(kinds):
    for n in range(1, 6):
        nets = enumerate_networks(n, kinds)
        assert len(nets) == count_networks(n, len(kinds))
        assert len({network_expression(x) for x in nets}) == len(nets)     # distinct


def test_small_counts_by_hand():
    # two kinds, two elements: series or parallel of {kk, kc, cc}
    assert len(enumerate_networks(2, ("spring", "damper"))) == 6
    # three elements of one kind: k+k+k, k|k|k, (k|k)+k, (k+k)|k
    exprs = sorted(network_expression(x) for x in enumerate_networks(3, ("spring",)))
    assert exprs == ["(k + k) | k", "(k | k) + k", "k + k + k", "k | k | k"]


def test_network_build_static_stiffness_and_values():
    net = ("P", ("k", ("S", ("c", "k"))))          # k | (c + k): static = first spring
    b = NetworkBuild(net, VEH, 50e3)
    assert b.parameters == ("c1", "k2")
    strut = b.strut(c1=1e3, k2=2e4)
    # no rounding happens on this path, so equality is exact in IEEE arithmetic: the
    # static network is k1 | (open branch) = k1 + 0.0, scale = 50e3/50e3 = 1.0, k1 = 50e3*1.0
    assert strut.static_stiffness() == 50e3
    net2 = ("S", (("P", ("c", "k")), "k"))         # (c | k) + k: static = series springs
    b2 = NetworkBuild(net2, VEH, 40e3)
    vals = b2.values(c1=np.array([1e3, 2e3]), k2=np.array([1e5, 3e5]))
    k1, k2 = vals[1], vals[2]
    # scaling (1/k1 + 1/k2, its reciprocal, target/that, two products) and the check's
    # k1 k2/(k1 + k2): ~10 roundings of sums and products of positive numbers (condition
    # 1 each, no cancellation), so <= 10 u = 5 eps; checked at 16 eps. A wrong scale (the
    # parallel instead of the series formula) is off by O(1).
    np.testing.assert_allclose(k1 * k2 / (k1 + k2), 40e3, rtol=16 * np.finfo(float).eps)
    with pytest.raises(ValueError, match="no static stiffness"):
        NetworkBuild(("P", ("b", "c")), VEH, 1e4)


def test_search_ranks_known_layouts_and_counts():
    best = search_layouts(3, vehicle=VEH, road=ROAD, speed=25.0, static_stiffness=60e3,
                          progress=False)
    exprs = [r["expression"] for r in best.ranking]
    # size 3 with a damper and static stiffness, not reducible: (b + c) | k, b | c | k,
    # (c + k) | k, (c | k) + k, and the conventional c | k
    assert set(exprs) == {"c | k", "(b + c) | k", "b | c | k", "(c + k) | k", "(c | k) + k"}
    assert best.counts[3] == {"distinct": 56, "reducible": 36, "no_static": 14,
                              "undamped": 2, "optimised": 4, "no_rms": 0}
    values = [r["value"] for r in best.ranking]
    assert values == sorted(values)
    # the series inerter at 60 kN/m agrees with optimize_layout of the named layout
    si = next(r for r in best.ranking if r["expression"] == "(b + c) | k")
    ref = optimize_layout("series_inerter", VEH, ROAD, 25.0, fixed={"k": 60e3}, seed=0)
    np.testing.assert_allclose(si["value"], ref.value, rtol=1e-6)
    conv = next(r for r in best.ranking if r["expression"] == "c | k")
    assert conv["improvement"] == 0 and si["improvement"] > 0
    assert "(b + c) | k" in best.table(3)


def test_argument_errors():
    with pytest.raises(ValueError, match="max_elements"):
        search_layouts(0, vehicle=VEH, road=ROAD, speed=25.0)
    with pytest.raises(ValueError, match="kinds"):
        enumerate_networks(2, ("spring", "mass"))
    with pytest.raises(TypeError, match="needs vehicle"):
        search_layouts(2)


def test_half_car_search_and_picklable_tasks():
    import pickle

    veh = hc.HalfCarParams(js=1300.0)
    road = hc.ISORoad("B")
    best = search_layouts(2, vehicle=veh, road=road, speed=40 / 3.6, static_stiffness=22e3,
                          progress=False)
    assert [r["expression"] for r in best.ranking] == ["c | k"]
    ref = optimize_layout("conventional", veh, road, 40 / 3.6, fixed={"k": 22e3}, seed=0)
    np.testing.assert_allclose(best.ranking[0]["value"], ref.value, rtol=1e-6)
    b = NetworkBuild(("P", ("b", ("S", ("c", "k")), "k")), veh, 22e3)
    b2 = pickle.loads(pickle.dumps(b))
    assert b2.parameters == b.parameters
    assert b2(b1=10.0, c1=1e3, k1=5e4).front == b(b1=10.0, c1=1e3, k1=5e4).front


@pytest.mark.parametrize("k, err, match", [
    (0.0, ValueError, "static_stiffness must be > 0 N/m; got 0"),
    (-6e4, ValueError, "static_stiffness must be > 0 N/m; got -60000"),
    (np.inf, ValueError, r"static_stiffness must be finite \(N/m\)"),
    ([6e4], TypeError, "static_stiffness must be a single real number in N/m"),
])
def test_static_stiffness_and_settings_are_checked_before_any_task(k, err, match):
    """static_stiffness=0 failed deep inside the first task with "stiffness k must be
    finite; got nan" (the springs scaled by 0/0)."""
    with pytest.raises(err, match=match):
        search_layouts(2, vehicle=VEH, road=ROAD, speed=25.0, static_stiffness=k,
                       progress=False)
    with pytest.raises(err, match=match):
        NetworkBuild(("P", ("c", "k")), VEH, k)


def test_search_settings_are_checked_before_any_task():
    with pytest.raises(ValueError, match="speed must be > 0 m/s; got 0"):
        search_layouts(2, vehicle=VEH, road=ROAD, speed=0.0, progress=False)
    with pytest.raises(ValueError, match="popsize must be an integer >= 1"):
        search_layouts(2, vehicle=VEH, road=ROAD, speed=25.0, popsize=0, progress=False)
    with pytest.raises(TypeError, match="vehicle must be QuarterCarParams or HalfCarParams"):
        search_layouts(2, vehicle="car", road=ROAD, speed=25.0, progress=False)


def test_an_infinite_objective_is_refused_up_front_and_a_network_task_counts_it():
    from halfcar_isd.design.netsearch import _search_task

    with pytest.raises(ValueError, match=r"objective 'zs': the RMS of 'zs' is infinite"):
        search_layouts(2, vehicle=VEH, road=ROAD, speed=25.0, objective="zs", progress=False)
    # a task whose network has no finite objective is counted (no RMS), not an error
    out = _search_task(dict(net=("P", ("c", "k")), vehicle=VEH, road=ROAD, speed=25.0,
                            objective="zs", static_stiffness=60e3, constraints=None,
                            options={"seed": 0}))
    assert out["value"] == np.inf and "is infinite" in out["note"]
