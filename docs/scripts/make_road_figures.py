"""Regenerate docs/_static/road_fig3.png and print the Table 2 comparison (markdown).

Run from the repository root:  MPLBACKEND=Agg python docs/scripts/make_road_figures.py
"""

from pathlib import Path

from halfcar_isd.paper.fig3 import paper_figure3, paper_table2

out = Path(__file__).resolve().parents[1] / "_static"
out.mkdir(exist_ok=True)
fig = paper_figure3(duration=10.0, seed=1)
fig.savefig(out / "road_fig3.png", dpi=80)
print(paper_table2().to_markdown())
