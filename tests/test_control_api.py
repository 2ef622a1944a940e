"""The issue's API block (halfcar_isd.control), and every public object has an example."""

import inspect

import matplotlib
import numpy as np
import pytest

import halfcar_isd as hc
import halfcar_isd.control as hcc

matplotlib.use("Agg")


def test_api_block_runs():
    model = hc.paper_model("conventional")
    road, v = hc.ISORoad("B"), 40 / 3.6
    design = hcc.lqr(model, weights={"body_acc": 1.0, "pitch_acc": 1.0, "defl_f": 1e4,
                                     "defl_r": 1e4, "tire_f": 1e-5, "tire_r": 1e-5,
                                     "Fa_f": 1e-8, "Fa_r": 1e-8}, road=road, speed=v)
    for sys in (design.gain, design.controller, design.closed_loop):
        assert sys.input_labels and sys.output_labels
    assert design.cost > 0 and np.isfinite(design.rms["Fa_f"])
    h2 = hcc.h2(model, weights=design.weights, measurements=("defl_f", "defl_r", "body_acc"),
                noise=1e-4, road=road, speed=v)
    sky = hcc.skyhook(model, c_sky=3000.0)
    semi = hcc.semi_active_skyhook(model, c_min=300.0, c_max=4000.0)
    gh = hcc.groundhook(model, c_gnd=1000.0)
    table = hc.compare({"passive conventional": model, "passive ISD": hc.paper_model("isd"),
                        "LQR": design.closed_loop, "H2": h2.closed_loop, "skyhook": sky,
                        "semi-active skyhook": semi, "groundhook": gh}, road, speed=v,
                       duration=6.0, skip=1.0)
    for m in ("body_acc", "pitch_acc", "defl_f", "tire_f", "Fa_f"):
        assert m in table.metrics
    assert table.exact["LQR"]["body_acc"] == pytest.approx(design.rms["body_acc"])
    assert table.exact["H2"]["defl_f"] == pytest.approx(h2.rms_road["defl_f"])
    axes = hcc.tradeoff(model, road=road, speed=v, sweep="defl", n=4, layouts=[]).plot()
    import matplotlib.pyplot as plt

    plt.close(axes[0].figure)
    Y = design.equivalent_admittance("front")
    assert hcc.is_positive_real(Y) is False
    fit = hcc.passive_fit(Y, layouts=hc.layouts.catalogue()[:3],
                          omega=np.geomspace(1, 60, 30), starts=1)
    assert fit.layout in {x.name for x in hc.layouts.catalogue()[:3]}


@pytest.mark.parametrize("name", hcc.__all__)
def test_public_object_documented_with_example(name):
    obj = getattr(hcc, name)
    doc = inspect.getdoc(obj) or ""
    assert len(doc.splitlines()) >= 3, name
    if inspect.isfunction(obj):
        assert "Examples" in doc and ">>>" in doc, name
