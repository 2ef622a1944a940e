"""Regenerate the figures and tables of docs/choosing_layout.rst.

Writes docs/_static/layout_study.png, layout_study_halfcar.png, pareto_front.png,
rms_map_series_inerter.png and prints the tables (Smith & Wang quarter car; the paper's
half car at 40 km/h on ISO B; the Pareto front; the network search's top ten).

Run from the repository root:
    OPENBLAS_NUM_THREADS=1 MPLBACKEND=Agg python docs/scripts/make_layout_figures.py [--search]
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import halfcar_isd as hc

out = Path(__file__).resolve().parents[1] / "_static"
out.mkdir(exist_ok=True)
veh = hc.QuarterCarParams(ms=250, mu=35, kt=150e3)
road = hc.ISORoad(Gd0=1e-4)
layouts = ["conventional", "parallel_inerter", "series_inerter", "paper_isd"]

study = hc.layout_study(layouts, np.linspace(10e3, 120e3, 12), veh, road, 25.0,
                        objective="body_acc")
print(f"Smith & Wang quarter car ({study.time:.1f} s)")
print(study.table())
print(study.table(values=True))
fig, ax = plt.subplots(figsize=(6.4, 4.2))
study.plot(ax=ax)
ax.set_title("Smith & Wang quarter car, 25 m/s, kappa = 5e-7 m^3/cycle")
fig.tight_layout()
fig.savefig(out / "layout_study.png", dpi=80)
plt.close(fig)

half = hc.layout_study(layouts, np.linspace(20e3, 100e3, 5), hc.HalfCarParams(),
                       hc.ISORoad("B"), 40 / 3.6, objective="body_acc")
print(f"\nPaper half car, ISO B, 40 km/h ({half.time:.1f} s)")
print(half.table())
print(half.table(values=True))
fig, ax = plt.subplots(figsize=(6.4, 4.2))
half.plot(ax=ax)
ax.set_title("paper's half car, ISO B, 40 km/h")
fig.tight_layout()
fig.savefig(out / "layout_study_halfcar.png", dpi=80)
plt.close(fig)

fig, ax = plt.subplots(figsize=(6.0, 4.4))
for name, fixed in (("conventional", {"k": 60e3}), ("series_inerter", {"k": 60e3}),
                    ("paper_isd", {"k1": 60e3})):
    front = hc.pareto_front(name, veh, road, 25.0, objectives=("body_acc", "defl"),
                            fixed=fixed, n=12)
    front.plot(ax=ax)
    print(f"\nPareto front {name} (body_acc vs defl), k = 60 kN/m")
    print(front.table())
ax.set_title("comfort vs rattle space, static stiffness 60 kN/m")
fig.tight_layout()
fig.savefig(out / "pareto_front.png", dpi=80)
plt.close(fig)

rm = hc.rms_map(lambda c, b: hc.QuarterCar(veh, hc.layouts.series_inerter(60e3, c, b)),
                x=("c", np.geomspace(3e2, 3e4, 61)), y=("b", np.geomspace(3, 3e3, 61)),
                road=road, speed=25.0, outputs=("body_acc",))
ax = rm["body_acc"].plot(kind="contour", log=True)
ax.figure.savefig(out / "rms_map_series_inerter.png", dpi=80)
plt.close(ax.figure)
print(f"\nrms_map 61 x 61: {rm.n_fallback} points computed by stochastic_rms")

if "--search" in sys.argv:
    best = hc.search_layouts(5, vehicle=veh, road=road, speed=25.0, static_stiffness=60e3)
    print(f"\nNetwork search up to 5 elements: {best.time:.0f} s")
    print(best.counts_table())
    print(best.table(10))
