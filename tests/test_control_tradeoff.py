"""Design-parameter sweeps of closed loops and the LQR-versus-passive trade-off."""

import matplotlib
import numpy as np
import pytest

import halfcar_isd as hc
import halfcar_isd.control as hcc

matplotlib.use("Agg")
ROAD, V = hc.ISORoad("B"), 40 / 3.6


@pytest.fixture(scope="module")
def quarter():
    return hc.QuarterCar(hc.QuarterCarParams(), hc.conventional())


def test_design_sweep_equals_pointwise_evaluation(quarter):
    cs = [0.0, 1500.0, 4000.0]
    sw = hcc.design_sweep(lambda c: hcc.skyhook(quarter, c), cs, ROAD, V,
                          peaks=[("zr", "body_acc")])
    for i, c in enumerate(cs):
        cl = hcc.skyhook(quarter, c)
        assert sw.rms["body_acc"][i] == pytest.approx(hc.stochastic_rms(cl, ROAD, V)["body_acc"])
        assert sw.peaks[("zr", "body_acc")][i] == pytest.approx(
            hc.frf_peak(cl, "zr", "body_acc", omega_max=100.0)[0])
    assert sw.rms["Fa"][0] == 0.0 and sw.rms["Fa"][2] > sw.rms["Fa"][1]
    with pytest.raises(ValueError, match="at least one"):
        hcc.design_sweep(lambda c: hcc.skyhook(quarter, c), [], ROAD, V)


def test_every_lqr_point_beats_every_passive_layout_on_its_own_cost(quarter):
    t = hcc.tradeoff(quarter, ROAD, V, n=6, fronts=("conventional",), front_points=2)
    assert t.x == "defl" and t.other == "tire"
    d = t.lqr.rms["defl"]
    assert np.all(np.diff(d) < 0)                  # more weight, less deflection
    for i, w in enumerate(t.weights):
        J = t.lqr.rms["body_acc"][i] ** 2 + w * d[i] ** 2 + 1e-6 * t.lqr.rms["tire"][i] ** 2 \
            + 1e-8 * t.lqr.rms["Fa"][i] ** 2
        for name, r in t.passive.items():
            Jp = r["body_acc"] ** 2 + w * r["defl"] ** 2 + 1e-6 * r["tire"] ** 2
            assert J < Jp, (w, name)
    axes = t.plot()
    assert len(axes) == 2 and axes[0].get_xlabel() == "defl RMS"
    assert set(t.fronts) == {"conventional"}
    import matplotlib.pyplot as plt

    plt.close(axes[0].figure)


def test_half_car_tradeoff_and_errors():
    t = hcc.tradeoff(hc.paper_model("conventional"), ROAD, V, sweep="tire", n=3,
                     layouts=["paper_isd"])
    assert t.x == "tire_f" and t.other == "defl_f"
    assert list(t.passive) == ["paper_conventional", "paper_isd"]
    with pytest.raises(ValueError, match="sweep must be"):
        hcc.tradeoff(hc.paper_model("conventional"), ROAD, V, sweep="pitch")
    with pytest.raises(ValueError, match="quarter cars only"):
        hcc.tradeoff(hc.paper_model("conventional"), ROAD, V, n=2, layouts=[],
                     fronts=("conventional",))
    # a full car is refused with what is unsupported and why (it was "unknown signal
    # 'tire_f'" from the half-car default weights); design_sweep takes it
    full = hc.FullCar(hc.FullCarParams(), struts=hc.conventional())
    with pytest.raises(TypeError, match=r"QuarterCar or HalfCar.*design_sweep"):
        hcc.tradeoff(full, ROAD, V, n=2)
