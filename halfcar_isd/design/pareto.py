r"""Pareto fronts of two RMS objectives (comfort against road holding or rattle space).

:func:`pareto_front` traces the trade-off between two objectives :math:`J_1, J_2` of
one layout by the :math:`\varepsilon`-constraint method: both single-objective optima
give the ends of the front, and for :math:`n` levels :math:`\varepsilon` of
:math:`J_2` between them

.. math:: \min_p J_1(p) \quad\text{s.t.}\quad J_2(p) \le \varepsilon

is solved by :func:`~halfcar_isd.optimize_layout` (global search, polish,
exact constraint). Unlike weighted sums this also finds non-convex parts of the front.
Dominated points (possible when a level is not active) are removed.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .optimize import Layout, OptimizeResult, optimize_layout

if TYPE_CHECKING:
    import pandas
    from matplotlib.axes import Axes

    from ..roads import Road
    from ..vehicles.params import HalfCarParams, QuarterCarParams

__all__ = ["ParetoFront", "pareto_front"]


@dataclass(frozen=True)
class ParetoFront:
    """Result of :func:`pareto_front`.

    Attributes
    ----------
    layout : str
    objectives : (str, str)
    values : ndarray, shape (n, 2)
        Objective values along the front (sorted by the second objective).
    points : list of OptimizeResult
        The optimum behind each row.

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> front = hc.pareto_front('conventional', hc.QuarterCarParams(ms=250, mu=35, kt=150e3),
    ...                         hc.ISORoad(Gd0=1e-4), 25.0, objectives=('body_acc', 'defl'),
    ...                         fixed={'k': 40e3}, n=3)
    >>> len(front), front.objectives
    (3, ('body_acc', 'defl'))
    """

    layout: str
    objectives: tuple[str, str]
    values: np.ndarray
    points: list[OptimizeResult]

    def __len__(self) -> int:
        return len(self.points)

    def to_pandas(self) -> pandas.DataFrame:
        """One row per front point: objectives, parameters, RMS metrics; needs pandas."""
        import pandas as pd

        rows = []
        for v, r in zip(self.values, self.points, strict=True):
            rows.append({self.objectives[0]: v[0], self.objectives[1]: v[1],
                         **{f"param_{p}": x for p, x in r.params.items()},
                         **{f"rms_{m}": x for m, x in r.metrics.items()},
                         "on_bound": ",".join(r.on_bound)})
        return pd.DataFrame(rows)

    def table(self) -> str:
        """Plain-text table of the front."""
        names = list(self.points[0].params) if self.points else []
        head = "".join(f"{h:>14}" for h in list(self.objectives) + names)
        lines = [head]
        for v, r in zip(self.values, self.points, strict=True):
            lines.append("".join(f"{x:14.5g}" for x in [*v, *r.params.values()]))
        return "\n".join(lines)

    def plot(self, ax: Axes | None = None, label: str | None = None, **kwargs: Any) -> Axes:
        """Plot the front, second objective against the first.

        Returns
        -------
        matplotlib.axes.Axes
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(5.6, 4.2))
        ax.plot(self.values[:, 0], self.values[:, 1], marker="o", ms=3,
                label=self.layout if label is None else label, **kwargs)
        ax.set_xlabel(f"RMS {self.objectives[0]}")
        ax.set_ylabel(f"RMS {self.objectives[1]}")
        ax.grid(True, alpha=0.3)
        ax.legend()
        return ax


def pareto_front(layout: Layout, vehicle: QuarterCarParams | HalfCarParams, road: Road,
                 speed: float, objectives: tuple[str, str] = ("body_acc", "tire"),
                 fixed: Mapping[str, float] | None = None,
                 bounds: Mapping[str, tuple[float, float]] | None = None, n: int = 30,
                 constraints: Mapping[str, float] | None = None, seed: int | None = 0,
                 **options: Any) -> ParetoFront:
    r"""Pareto front of two RMS objectives of one layout (:math:`\varepsilon`-constraint).

    Parameters
    ----------
    layout, vehicle, road, speed, fixed, bounds, constraints, seed
        As for :func:`~halfcar_isd.optimize_layout`.
    objectives : (str, str)
        Two metric names, e.g. ``('body_acc', 'tire')`` (comfort against road holding)
        or ``('body_acc', 'defl')`` (against rattle space).
    n : int
        Number of front points (>= 2), the two single-objective optima included.
    **options
        Further keywords of :func:`~halfcar_isd.optimize_layout`.

    Returns
    -------
    ParetoFront

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> front = pareto_front('conventional', hc.QuarterCarParams(ms=250, mu=35, kt=150e3),
    ...                      hc.ISORoad(Gd0=1e-4), 25.0, fixed={'k': 60e3}, n=4)
    >>> bool((front.values[1:, 0] >= front.values[:-1, 0]).all())   # comfort worsens ...
    True
    >>> bool((front.values[1:, 1] <= front.values[:-1, 1]).all())   # ... road holding improves
    True
    """
    if not (isinstance(objectives, (tuple, list)) and len(objectives) == 2
            and all(isinstance(o, str) for o in objectives) and objectives[0] != objectives[1]):
        raise ValueError(f"objectives must be two different metric names; got {objectives!r}")
    if not (isinstance(n, (int, np.integer)) and n >= 2):
        raise ValueError(f"n must be an integer >= 2; got {n!r}")
    a, b = objectives
    cons = {} if constraints is None else dict(constraints)
    common = dict(vehicle=vehicle, road=road, speed=speed, fixed=fixed, bounds=bounds,
                  seed=seed, **options)
    ra = optimize_layout(layout, objective=a, constraints=cons or None, **common)
    rb = optimize_layout(layout, objective=b, constraints=cons or None, **common)
    hi, lo = ra.metrics[b], rb.metrics[b]
    points = [ra]
    if hi > lo:
        for eps in np.geomspace(hi, lo, n)[1:-1]:
            c = dict(cons)
            c[b] = min(eps, cons.get(b, np.inf))
            points.append(optimize_layout(layout, objective=a, constraints=c, **common))
    points.append(rb)
    vals = np.array([[p.metrics[a], p.metrics[b]] for p in points])
    keep = [i for i in range(len(points))
            if not np.any(np.all(vals <= vals[i], axis=1) & np.any(vals < vals[i], axis=1))]
    order = sorted(keep, key=lambda i: (vals[i, 0], -vals[i, 1]))
    return ParetoFront(points[0].layout, (a, b), vals[order], [points[i] for i in order])
