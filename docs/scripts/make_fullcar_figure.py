"""Regenerate docs/_static/full_car_conventions.png (full-car sign conventions).

Run from the repository root:  MPLBACKEND=Agg python docs/scripts/make_fullcar_figure.py
"""

from pathlib import Path

import matplotlib.pyplot as plt
from matplotlib.patches import FancyArrowPatch, Rectangle

out = Path(__file__).resolve().parents[1] / "_static"
out.mkdir(exist_ok=True)
fig, (top, rear) = plt.subplots(1, 2, figsize=(9, 4), gridspec_kw={"width_ratios": [1.3, 1]})

# plan view: x forward (right), left side up
lf, lr, tf, tr = 1.25, 1.25, 0.75, 0.75
top.add_patch(Rectangle((-lr - 0.4, -0.9), lf + lr + 0.8, 1.8, fill=False, lw=1.5))
for name, x, y in (("fl", lf, tf), ("fr", lf, -tf), ("rl", -lr, tr), ("rr", -lr, -tr)):
    top.add_patch(Rectangle((x - 0.25, y - 0.1), 0.5, 0.2, color="0.3"))
    top.annotate(name, (x, y), xytext=(x, y + (0.25 if y > 0 else -0.35)), ha="center")
top.plot(0, 0, "ko")
top.annotate("c.o.m.\n(zs, theta, phi)", (0, 0), xytext=(-0.15, 0.15), ha="right", fontsize=8)
for (x0, x1, y, label) in ((0, lf, -1.15, "lf"), (-lr, 0, -1.15, "lr")):
    top.add_patch(FancyArrowPatch((x0, y), (x1, y), arrowstyle="<->", mutation_scale=10))
    top.text((x0 + x1) / 2, y - 0.2, label, ha="center")
top.add_patch(FancyArrowPatch((lf + 0.55, 0), (lf + 0.55, tf), arrowstyle="<->",
                              mutation_scale=10))
top.text(lf + 0.62, tf / 2, "tf", va="center")
top.add_patch(FancyArrowPatch((-lr - 0.6, 0), (-lr - 0.6, -tr), arrowstyle="<->",
                              mutation_scale=10))
top.text(-lr - 0.85, -tr / 2, "tr", va="center")
top.add_patch(FancyArrowPatch((0.3, 0.0), (1.0, 0.0), arrowstyle="->", mutation_scale=12,
                              color="C0"))
top.text(1.0, 0.08, "forward", color="C0", fontsize=8)
top.set_title("plan view (left side up)")
top.set_xlim(-2.2, 2.3)
top.set_ylim(-1.6, 1.3)
top.set_aspect("equal")
top.axis("off")
top.text(-2.1, -1.55, "front-left point: zs + lf theta - tf phi   (theta > 0: nose up)",
         fontsize=8)

# rear view: left wheel on the left, phi > 0 lifts the right side
rear.add_patch(Rectangle((-0.9, 0.5), 1.8, 0.5, fill=False, lw=1.5))
rear.plot([-0.9, 0.9], [0.55, 0.95], "C3--", lw=1)
rear.text(0.95, 0.95, "phi > 0", color="C3", fontsize=8)
for x, name in ((-0.75, "left (l)"), (0.75, "right (r)")):
    rear.add_patch(Rectangle((x - 0.1, 0.0), 0.2, 0.35, color="0.3"))
    rear.text(x, -0.15, name, ha="center", fontsize=8)
    rear.plot([x, x], [0.35, 0.5], "k-", lw=1)
rear.plot(0, 0.75, "ko")
rear.text(-0.85, 1.15, "z_l = zs - t phi", fontsize=8)
rear.text(0.2, 1.15, "z_r = zs + t phi", fontsize=8)
rear.annotate("anti-roll bar: twist (x_l - x_r)/(2t)", (0, 0.42), xytext=(-0.9, -0.45),
              fontsize=8)
rear.set_title("seen from behind")
rear.set_xlim(-1.2, 1.4)
rear.set_ylim(-0.6, 1.4)
rear.set_aspect("equal")
rear.axis("off")
fig.tight_layout()
fig.savefig(out / "full_car_conventions.png", dpi=90)
