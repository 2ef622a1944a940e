"""The ``halfcar-isd`` command (also ``python -m halfcar_isd``).

``halfcar-isd reproduce [--out DIR]`` reproduces the source paper on default settings:
modal summary of the paper's vehicle, FRF summary, and the paper's figures and tables
where available. ``halfcar-isd modes`` prints the modes of the ISD and conventional cars.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

__all__ = ["main"]


def _print_modes(out):
    from .modes import modes
    from .vehicle import paper_model

    for suspension in ("isd", "conventional"):
        print(f"\nModes of paper_model({suspension!r}):", file=out)
        print(modes(paper_model(suspension)), file=out)


def _frf_summary(out):
    from .vehicle import paper_model

    w = np.linspace(0.0, 50.0, 5001)
    print("\nBody displacement receptance |[Z(w)^-1]_00| (F_s -> zs), 0-50 rad/s:", file=out)
    for suspension in ("isd", "conventional"):
        H = np.abs(paper_model(suspension).matrices().frf(w, "F_s", "zs")[:, 0, 0])
        i = int(np.argmax(H))
        print(f"  {suspension:>12}: peak {H[i]:.4e} m/N at {w[i]:.2f} rad/s "
              f"(static {H[0]:.4e} m/N; 0.01 rad/s grid)", file=out)


def reproduce(out_dir, stream=None):
    """Run the paper reproduction and write its artefacts into ``out_dir``."""
    stream = sys.stdout if stream is None else stream
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    print("halfcar_isd: reproducing 'Use of the inerter device in automotive suspensions: "
          "parametric study'", file=stream)
    _print_modes(stream)
    _frf_summary(stream)
    _figure2(out_dir, stream)
    _table2_and_figure3(out_dir, stream)
    print(f"\nWrote the artefacts to {out_dir}/", file=stream)
    return 0


def _figure2(out_dir, out, n=101):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .paper_fig2 import paper_figure2, paper_figure2_maps

    maps = paper_figure2_maps(n=n)
    for i, m in enumerate(maps, start=1):
        m.to_csv(out_dir / f"figure2_map{i}.csv")
        j, k = np.unravel_index(np.argmin(m.peak), m.peak.shape)
        print(f"\nFig. 2 map {i} ({m.x_name} x {m.y_name}, {n}x{n}, exact peaks over "
              f"0-50 rad/s): peak {m.peak.min():.4g} .. {m.peak.max():.4g} m/N; "
              f"minimum at {m.x_name} = {m.x[k]:.4g}, {m.y_name} = {m.y[j]:.4g}", file=out)
    for kind in ("surface", "contour"):
        fig = paper_figure2(maps=maps, kind=kind, log=kind == "contour")
        name = "figure2.png" if kind == "surface" else "figure2_log_contour.png"
        fig.savefig(out_dir / name, dpi=120)
        plt.close(fig)
        print(f"Fig. 2 ({kind}) -> {out_dir / name}", file=out)


def _table2_and_figure3(out_dir, out):
    import matplotlib

    matplotlib.use("Agg")  # files only; the CLI never opens a window
    import matplotlib.pyplot as plt

    from .paper_fig3 import paper_figure3, paper_table2

    table = paper_table2()
    (out_dir / "table2.md").write_text(table.to_markdown() + "\n")
    print("\nTable 2 (ours beside the paper's; the paper's road and conventional suspension "
          "are unspecified, see docs/road_responses.rst):\n", file=out)
    print(table.to_markdown(), file=out)
    fig = paper_figure3()
    fig.savefig(out_dir / "figure3.png", dpi=120)
    plt.close(fig)
    print(f"Fig. 3 -> {out_dir / 'figure3.png'}", file=out)


def main(argv=None):
    """Entry point of the ``halfcar-isd`` command."""
    parser = argparse.ArgumentParser(
        prog="halfcar-isd",
        description="Inerter-spring-damper half-car toolbox: reproduce the source paper "
                    "(Fig. 2 maps, Table 2, Fig. 3) or print the vehicles' modes.")
    sub = parser.add_subparsers(dest="command")
    rep = sub.add_parser("reproduce", help="reproduce the paper (default)")
    rep.add_argument("--out", default="results", help="output folder (default: results)")
    sub.add_parser("modes", help="print the modes of the paper's vehicles")
    args = parser.parse_args(argv)
    if args.command == "modes":
        _print_modes(sys.stdout)
        return 0
    return reproduce(getattr(args, "out", "results"))
