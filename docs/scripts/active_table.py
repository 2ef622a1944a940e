"""Comparison table of the active/semi-active designs on ISO B at 40 km/h (docs).

Run from the repository root:  python docs/scripts/active_table.py
Writes docs/active_table.inc (an rst list-table included by active_suspensions.rst) and
prints it; about a minute on one core (the semi-active damper is simulated for 120 s).
"""

import pathlib

import numpy as np

import halfcar_isd as hc
import halfcar_isd.control as hcc

OUT = pathlib.Path(__file__).resolve().parents[1] / "active_table.inc"
road, v, T = hc.ISORoad("B"), 40 / 3.6, 120.0
model = hc.paper_model("conventional")
W = {"body_acc": 1.0, "pitch_acc": 1.0, "defl_f": 1e4, "defl_r": 1e4, "tire_f": 1e-5,
     "tire_r": 1e-5, "Fa_f": 1e-8, "Fa_r": 1e-8}
Wc = {**W, "defl_f": 1e3, "defl_r": 1e3, "tire_f": 1e-6, "tire_r": 1e-6}
meas = ("defl_f", "defl_r", "body_acc")
models = {
    "passive conventional": model,
    "passive ISD (paper)": hc.paper_model("isd"),
    "LQR (API weights)": hcc.lqr(model, W, road=road, speed=v),
    "LQR (comfort weights)": hcc.lqr(model, Wc, road=road, speed=v),
    "H2 (API weights, noise 1e-4)": hcc.h2(model, W, meas, 1e-4, road, v),
    "H2 (comfort weights)": hcc.h2(model, Wc, meas, {"defl_f": 1e-9, "defl_r": 1e-9,
                                                     "body_acc": 1e-4}, road, v),
    "skyhook c_sky = 3000": hcc.skyhook(model, 3000.0),
    "semi-active skyhook 300..4000": hcc.semi_active_skyhook(model, 300.0, 4000.0),
    "groundhook c_gnd = 1000": hcc.groundhook(model, 1000.0),
}
table = hc.compare(models, road, v, duration=T, seed=0, baseline="passive conventional")
cols = [("body_acc", 1.0), ("pitch_acc", 1.0), ("defl_f", 1e3), ("tire_f", 1.0),
        ("Fa_f", 1.0)]
lines = [".. list-table::", "   :header-rows: 1", "",
         "   * - design", "     - body_acc (m/s^2)", "     - pitch_acc (rad/s^2)",
         "     - defl_f (mm)", "     - tire_f (N)", "     - Fa_f (N)",
         "     - peak abs(Fa_f) (N)"]
for name in table.models:
    ex, sim = table.exact[name], table.simulated[name]
    m = getattr(models[name], "closed_loop", models[name])
    if name.startswith("semi"):
        res = hcc.simulate(m, road, v, T, seed=0)
        r = res.response
    elif "Fa_f" in getattr(m, "output_labels", ()):
        r = hc.road_response(m, road, v, T, seed=0, warn=False)
    else:
        r = None
    peak = 0.0 if r is None else float(np.abs(np.asarray(r.outputs)[
        list(r.output_labels).index("Fa_f")][r.time >= 2.0]).max())
    cells = []
    for k, sc in cols:
        if np.isfinite(ex[k]):
            cells.append(f"{sc * ex[k]:.4g}")
        else:
            cells.append(f"{sc * sim[k]:.4g} ± {sc * table.sampling_error[name][k]:.2g}")
    lines.append(f"   * - {name}")
    lines += [f"     - {c}" for c in cells] + [f"     - {peak:.0f}"]
text = "\n".join(lines) + "\n"
OUT.write_text(text, encoding="utf-8")
print(text)
print(table.description)
