r"""The paper's time-domain comparison: Table 2 and Fig. 3.

The paper compares the ISD half car (``k1 = 22 kN/m``, ``k2 = 10 kN/m``,
``c = 1100 N s/m``, ``b = 220 kg``, Table 1 otherwise) with a "conventional" one at
40 km/h on a "white Gaussian noise" road, by the RMS of body acceleration, pitch
acceleration, front suspension deflection and front dynamic tire load. It does not
say what the conventional suspension is, nor the road intensity, sample time or
duration, so the model is evaluated for explicit, documented choices:

* conventional suspension: ``'conventional'`` = ``k1 | c`` (same static stiffness,
  the default) and ``'conventional_rigid'`` = ``(k1 + k2) | c`` (inerter made rigid);
* roads: the paper's literal white-noise *displacement* road
  (:class:`~halfcar_isd.road.WhiteNoiseRoad`, ``std = 0.01 m``, a round number -- all RMS
  values scale linearly with it and the percentages do not depend on it -- with sample
  times 0.01 s and 0.001 s) and ISO 8608 roads of classes B and C.

Nothing is tuned to match the paper: the values are what the model gives.
"""

from __future__ import annotations

from .compare import compare
from .road import ISORoad, WhiteNoiseRoad

__all__ = ["PAPER_TABLE2", "PaperTable2", "paper_figure3", "paper_table2"]

#: The paper's Table 2 (SI units; tire load in N).
PAPER_TABLE2 = {
    "ISD": {"body_acc": 0.3669, "pitch_acc": 0.3625, "defl_f": 0.0027, "tire_f": 2030.5},
    "conventional": {"body_acc": 0.3771, "pitch_acc": 0.3844, "defl_f": 0.0028,
                     "tire_f": 2093.1},
    "reduction_pct": {"body_acc": 2.7, "pitch_acc": 5.7, "defl_f": 3.6, "tire_f": 3.0},
}
PAPER_SPEED = 40 / 3.6  #: m/s
_METRICS = ("body_acc", "pitch_acc", "defl_f", "tire_f")
_LABELS = {"body_acc": "body acceleration (m/s^2)", "pitch_acc": "pitch acceleration (rad/s^2)",
           "defl_f": "front suspension deflection (m)", "tire_f": "front dynamic tire load (kN)"}
_SCALE = {"body_acc": 1.0, "pitch_acc": 1.0, "defl_f": 1.0, "tire_f": 1e-3}


def _default_roads():
    return (WhiteNoiseRoad(std=0.01, dt=0.01), WhiteNoiseRoad(std=0.01, dt=0.001),
            ISORoad("B"), ISORoad("C"))


def _models(k1=22e3, k2=10e3, c=1100.0, b=220.0):
    from .vehicle import paper_model

    return {
        "ISD": paper_model("isd", k1=k1, k2=k2, c=c, b=b),
        "conventional": paper_model("conventional", k1=k1, c=c),
        "conventional_rigid": paper_model("conventional_rigid", k1=k1, k2=k2, c=c),
    }


class PaperTable2:
    """Our Table 2 next to the paper's, for several roads and both conventional layouts.

    Attributes
    ----------
    tables : dict
        ``{(road_repr, conventional_name): ComparisonTable}`` (baseline: the
        conventional model).
    roads : list
        The roads evaluated.
    """

    def __init__(self, tables, roads, speed, duration, seed):
        self.tables, self.roads = tables, list(roads)
        self.speed, self.duration, self.seed = speed, duration, seed

    def reduction(self, road, conventional="conventional", kind="exact"):
        """``{metric: % reduction of the ISD vs conventional}`` (positive: ISD better)."""
        t = self.tables[(repr(road), conventional)]
        return {m: -x for m, x in t.change("ISD", kind).items()}

    def values(self, road, conventional="conventional", kind="exact"):
        """``{'ISD': {...}, conventional: {...}}`` RMS values (SI, tire load in N)."""
        t = self.tables[(repr(road), conventional)]
        data = t.exact if kind == "exact" else t.simulated
        return {n: {m: data[n][m] for m in _METRICS} for n in ("ISD", conventional)}

    def to_markdown(self):
        """One markdown table per road: the paper's values, then ours (str)."""
        out = []
        for road in self.roads:
            out.append(f"**{road!r}**, v = {self.speed * 3.6:g} km/h"
                       + (f"; simulated {self.duration:g} s, seed {self.seed}"
                          if self._has_sim(road) else "") + "\n")
            head = ["metric", "paper ISD", "paper conv.", "paper red. %"]
            for conv in ("conventional", "conventional_rigid"):
                head += ["ISD", f"{conv}", "red. % exact"]
                if self._has_sim(road):
                    head += ["red. % sim."]
            lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
            for m in _METRICS:
                sc = _SCALE[m]
                cells = [_LABELS[m], f"{PAPER_TABLE2['ISD'][m] * sc:.4g}",
                         f"{PAPER_TABLE2['conventional'][m] * sc:.4g}",
                         f"{PAPER_TABLE2['reduction_pct'][m]:.1f}"]
                for conv in ("conventional", "conventional_rigid"):
                    val = self.values(road, conv)
                    cells += [f"{val['ISD'][m] * sc:.4g}", f"{val[conv][m] * sc:.4g}",
                              f"{self.reduction(road, conv)[m]:.1f}"]
                    if self._has_sim(road):
                        cells.append(f"{self.reduction(road, conv, 'simulated')[m]:.1f}")
                lines.append("| " + " | ".join(cells) + " |")
            out.append("\n".join(lines) + "\n")
        return "\n".join(out)

    def _has_sim(self, road):
        return self.tables[(repr(road), "conventional")].simulated is not None

    def __repr__(self):
        return "PaperTable2 (ours beside the paper's Table 2)\n\n" + self.to_markdown()

    def _repr_markdown_(self):
        return self.to_markdown()


def paper_table2(roads=None, *, speed=PAPER_SPEED, duration=20.0, seed=1, simulate=True):
    r"""The paper's Table 2 comparison, computed by the model, beside the paper's values.

    For every road and both conventional definitions (``k1 | c`` and
    ``(k1 + k2) | c``) the exact expected RMS (:func:`~halfcar_isd.stochastic.stochastic_rms`)
    and, with ``simulate=True``, the RMS of one ``duration``-second
    :func:`~halfcar_isd.response.road_response` run, and the ISD reduction
    :math:`100 (y_{conv} - y_{ISD}) / y_{conv}` %.

    Parameters
    ----------
    roads : sequence of Road, optional
        Default: ``WhiteNoiseRoad(0.01, 0.01)``, ``WhiteNoiseRoad(0.01, 0.001)``,
        ``ISORoad('B')``, ``ISORoad('C')``.
    speed : float
        m/s, default 40 km/h.
    duration : float
        Simulated time, s (the paper does not say; default 20 s).
    seed : int
        Road realisation of the simulations.
    simulate : bool
        Also run the simulations.

    Returns
    -------
    PaperTable2

    Examples
    --------
    >>> from halfcar_isd.road import ISORoad
    >>> t = paper_table2([ISORoad('B')], simulate=False)
    >>> sorted(t.reduction(ISORoad('B')))
    ['body_acc', 'defl_f', 'pitch_acc', 'tire_f']
    """
    roads = _default_roads() if roads is None else tuple(roads)
    models = _models()
    tables = {}
    for road in roads:
        for conv in ("conventional", "conventional_rigid"):
            tables[(repr(road), conv)] = compare(
                {"ISD": models["ISD"], conv: models[conv]}, road, speed,
                metrics=list(_METRICS), duration=duration, seed=seed, simulate=simulate)
    return PaperTable2(tables, roads, speed, duration, seed)


def paper_figure3(road=None, *, conventional="conventional", speed=PAPER_SPEED, duration=10.0,
                  seed=1, skip=0.0):
    """Fig. 3 of the paper: ISD vs conventional time histories, four panels.

    Body acceleration, pitch acceleration, front suspension deflection and front dynamic
    tire load of the ISD and the conventional half car on the same road realisation.

    Parameters
    ----------
    road : Road, optional
        Default: the paper's literal white-noise road ``WhiteNoiseRoad(0.01, 0.01)``.
    conventional : {'conventional', 'conventional_rigid'}
        Which conventional suspension (``k1 | c`` or ``(k1 + k2) | c``).
    speed : float
        m/s, default 40 km/h.
    duration : float
        s, default 10 s.
    seed : int
        Road realisation.
    skip : float
        Start time of the plotted window, s.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> fig = paper_figure3(duration=2.0)
    >>> len(fig.axes)
    4
    """
    import matplotlib.pyplot as plt

    from .response import rms, road_response

    if conventional not in ("conventional", "conventional_rigid"):
        raise ValueError(
            f"conventional must be 'conventional' or 'conventional_rigid'; got {conventional!r}"
        )
    road = WhiteNoiseRoad(std=0.01, dt=0.01) if road is None else road
    models = _models()
    fig, axes = plt.subplots(4, 1, figsize=(8, 9), sharex=True, layout="constrained")
    for name, style in (("ISD", dict(color="C0", lw=1.0)),
                        (conventional, dict(color="C3", lw=0.8, alpha=0.8))):
        resp = road_response(models[name], road, speed, duration, seed=seed, warn=False)
        r = rms(resp, skip=skip)
        labels = list(resp.output_labels)
        t = resp.time
        keep = t >= skip
        for ax, m in zip(axes, _METRICS, strict=True):
            y = resp.outputs[labels.index(m)] * _SCALE[m]
            ax.plot(t[keep], y[keep], label=f"{name} (RMS {r[m] * _SCALE[m]:.4g})", **style)
    for ax, m in zip(axes, _METRICS, strict=True):
        ax.set_ylabel(_LABELS[m].replace(" (", "\n("))
        ax.legend(loc="upper right", fontsize="small")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(f"ISD vs {conventional}: {road!r}, {speed * 3.6:g} km/h")
    return fig
