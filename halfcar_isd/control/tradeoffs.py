r"""Sweeps of a design parameter, and comfort / rattle-space / road-holding trade-offs.

:func:`design_sweep` is the response-map idea for closed loops: ``build(value)`` makes a
design, closed loop or vehicle for each value of one design parameter (a weight, a
skyhook gain), and every point is evaluated exactly (:func:`halfcar_isd.stochastic_rms`,
optionally :func:`halfcar_isd.frf_peak`).

:func:`tradeoff` sweeps the deflection (or tire-load) weight :math:`w` of the LQR cost

.. math:: J = E[\ddot z_s^2 + \ddot\theta^2 + w\,\Delta^2 + w_t F_t^2 + r F_a^2]

and draws body acceleration against front deflection (or tire load) for the LQR family,
beside the points of passive catalogue layouts on the same vehicle and, optionally,
their optimised Pareto fronts (:func:`halfcar_isd.pareto_front`). Every LQR
point is Pareto-optimal among linear state feedbacks for its weights; a passive layout
is a particular (dynamic, passive) feedback of the relative velocity, so its points lie
on or above the LQR curve only where the LQR's own weights match its trade-off — the
gap between them is what an actuator buys, and the distance a passive inerter layout
closes relative to the conventional strut is the part of that benefit it recovers.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._linear_design import check_road

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from ..design.pareto import ParetoFront
    from ..networks.layouts import LayoutInfo
    from ..roads import Road
    from ..vehicles.cars import HalfCar, QuarterCar

__all__ = ["DesignSweep", "TradeOff", "design_sweep", "tradeoff"]


@dataclass
class DesignSweep:
    """Result of :func:`design_sweep`.

    Attributes
    ----------
    values : ndarray
        The swept parameter values.
    rms : dict
        Output -> ndarray of exact RMS over the values.
    peaks : dict
        ``(input, output)`` -> ndarray of FRF peaks (with ``peaks=``).
    systems : list
        The evaluated closed loops / models.
    """

    values: NDArray[np.float64]
    rms: dict[str, NDArray[np.float64]]
    peaks: dict[tuple[str, str], NDArray[np.float64]]
    systems: list[Any]


def _model_of(obj):
    inner = getattr(obj, "closed_loop", None)
    return inner if inner is not None else obj


def design_sweep(build: Callable[[float], Any], values: ArrayLike, road: Road, speed: float,
                 peaks: Sequence[tuple[str, str]] = (), omega_max: float = 100.0
                 ) -> DesignSweep:
    """Exact RMS (and FRF peaks) of closed loops over one design parameter.

    Parameters
    ----------
    build : callable
        ``build(value)`` -> a design (with ``closed_loop``), a closed-loop
        ``StateSpace`` or a vehicle model.
    values : array_like
        Parameter values.
    road : Road
        Stationary road.
    speed : float
        m/s.
    peaks : sequence of (str, str)
        ``(input, output)`` pairs whose :func:`~halfcar_isd.frf_peak` up to
        ``omega_max`` (rad/s) is also recorded.

    Returns
    -------
    DesignSweep

    Examples
    --------
    >>> import halfcar_isd as hc, halfcar_isd.control as hcc
    >>> q = hc.QuarterCar(hc.QuarterCarParams(), hc.conventional())
    >>> sw = hcc.design_sweep(lambda c: hcc.skyhook(q, c), [0.0, 2000.0, 4000.0],
    ...                       hc.ISORoad('B'), 40 / 3.6, peaks=[('zr', 'body_acc')])
    >>> bool(sw.rms['body_acc'][2] < sw.rms['body_acc'][0])
    True
    """
    from ..analysis.frequency import frf_peak
    from .relative import closed_loop_rms

    road, speed = check_road(road, speed)
    values = np.asarray(values, float).ravel()
    if values.size == 0:
        raise ValueError("values must hold at least one parameter value")
    pk: dict[Any, list[Any]] = {tuple(p): [] for p in peaks}
    systems, rows = [], []
    for v in values:
        sys = _model_of(build(float(v)))
        systems.append(sys)
        rows.append(closed_loop_rms(sys, road, speed))
        for i, o in pk:
            pk[(i, o)].append(frf_peak(sys, i, o, omega_max=omega_max)[0])
    names = [k for k in rows[0] if all(k in r for r in rows)]
    rms = {k: np.array([r[k] for r in rows]) for k in names}
    return DesignSweep(values, rms, {k: np.array(v) for k, v in pk.items()}, systems)


@dataclass
class TradeOff:
    """Result of :func:`tradeoff`; :meth:`plot` draws it.

    Attributes
    ----------
    x, y : str
        Metrics on the axes (``defl_f``/``defl`` or ``tire_f``/``tire``; ``body_acc``).
    weights : ndarray
        Swept LQR weights.
    lqr : DesignSweep
        The LQR family.
    passive : dict
        Layout name -> exact RMS dict of the passive vehicle.
    fronts : dict
        Layout name -> :class:`~halfcar_isd.ParetoFront` (with ``fronts=``).
    """

    x: str
    y: str
    weights: NDArray[np.float64]
    lqr: DesignSweep
    passive: dict[str, dict[str, float]]
    fronts: dict[str, ParetoFront] = field(default_factory=dict)

    @property
    def other(self) -> str:
        """The third metric (tire load for a deflection sweep, and vice versa)."""
        return ("tire" if self.x.startswith("defl") else "defl") + self.x[len(
            "defl" if self.x.startswith("defl") else "tire"):]

    def plot(self, axes: Sequence[Axes] | None = None) -> Sequence[Axes]:
        """Body acceleration against the swept metric and against the third one.

        Returns the two matplotlib ``Axes`` (created side by side when not given).
        """
        import matplotlib.pyplot as plt

        if axes is None:
            _, axes = plt.subplots(1, 2, figsize=(10, 4.2), sharey=True)
        for ax, x in zip(axes, (self.x, self.other), strict=True):
            ax.plot(self.lqr.rms[x], self.lqr.rms[self.y], "-", color="k", lw=2,
                    label="LQR (active), weight swept")
            if x == self.x:
                for name, front in self.fronts.items():
                    ax.plot(front.values[:, 1], front.values[:, 0], "--",
                            label=f"{name} (optimised front)")
            for i, (name, r) in enumerate(self.passive.items()):
                ax.plot(r[x], r[self.y], "os^vD<>ph*"[i % 10], label=name)
            ax.set_xlabel(f"{x} RMS")
            ax.grid(True, alpha=0.3)
        axes[0].set_ylabel(f"{self.y} RMS")
        axes[0].legend(fontsize="x-small")
        return axes


def tradeoff(model: QuarterCar | HalfCar, road: Road, speed: float,
             sweep: Literal["defl", "tire"] = "defl", n: int = 30,
             values: ArrayLike | None = None,
             layouts: Sequence[LayoutInfo | str] | None = None, fronts: Sequence[str] = (),
             base: dict[str, float] | None = None, front_points: int = 8) -> TradeOff:
    r"""Comfort against rattle space (or road holding): LQR family vs passive layouts.

    Parameters
    ----------
    model : HalfCar or QuarterCar
        The vehicle (its strut stays in parallel with the actuator for the LQR family).
    road : Road
    speed : float
        m/s.
    sweep : {'defl', 'tire'}
        The weight swept: suspension deflection (default) or tire load.
    n : int
        Number of LQR points.
    values : array_like, optional
        The swept weights (default ``geomspace(1e2, 1e7, n)`` for ``'defl'`` (1/m^2),
        ``geomspace(1e-8, 1e-3, n)`` for ``'tire'`` (1/N^2)).
    layouts : sequence, optional
        Passive layouts (catalogue entries or names) evaluated with their default
        parameters on the same vehicle; default the whole catalogue.
    fronts : sequence of str
        Layouts whose optimised Pareto front is also traced (slow: an optimisation per
        point; quarter car only).
    base : dict, optional
        The other weights (default: ``body_acc`` (and ``pitch_acc``) 1, tire loads
        1e-6 or deflections 1e4, actuators 1e-8).
    front_points : int
        Points per Pareto front.

    Returns
    -------
    TradeOff

    Examples
    --------
    >>> import halfcar_isd as hc, halfcar_isd.control as hcc
    >>> q = hc.QuarterCar(hc.QuarterCarParams(), hc.conventional())
    >>> t = hcc.tradeoff(q, hc.ISORoad('B'), 40 / 3.6, n=5, layouts=['paper_isd'])
    >>> t.x, t.y, len(t.weights), list(t.passive)
    ('defl', 'body_acc', 5, ['quarter_car', 'paper_isd'])
    """
    from ..analysis.stochastic import stochastic_rms
    from ..networks import layouts as L
    from ..vehicles.cars import HalfCar, QuarterCar
    from .lqr_design import lqr

    road, speed = check_road(road, speed)
    if not isinstance(model, (QuarterCar, HalfCar)):
        raise TypeError(
            f"tradeoff takes a QuarterCar or HalfCar (it rebuilds the car with each "
            f"catalogue layout and sweeps the weights of its strut deflections or tire "
            f"loads); got {type(model).__name__}. For a full car (whose deflections and "
            "tire loads follow a warped road and cannot be weighted) or a built vehicle, "
            "use design_sweep with your own build function")
    if sweep not in ("defl", "tire"):
        raise ValueError(f"sweep must be 'defl' or 'tire'; got {sweep!r}")
    quarter = isinstance(model, QuarterCar)
    axles = [""] if quarter else ["_f", "_r"]
    if values is None:
        values = np.geomspace(1e2, 1e7, n) if sweep == "defl" else np.geomspace(1e-8, 1e-3, n)
    values = np.asarray(values, float)
    other = "tire" if sweep == "defl" else "defl"
    if base is None:
        base = {"body_acc": 1.0}
        if not quarter:
            base["pitch_acc"] = 1.0
        for a in axles:
            base[other + a] = 1e-6 if other == "tire" else 1e4
            base["Fa" + a] = 1e-8

    def build(w):
        return lqr(model, {**base, **{sweep + a: w for a in axles}})

    fam = design_sweep(build, values, road, speed)
    passive = {model.name: stochastic_rms(model, road, speed)}
    infos = [L.get(x) for x in (L.catalogue() if layouts is None else layouts)]
    for info in infos:
        strut = info()
        # model.params is a QuarterCarParams exactly when quarter (not seen by the checker)
        car = (QuarterCar(model.params, strut, name=info.name)  # type: ignore[arg-type]
               if quarter else
               HalfCar(model.params, strut, strut, name=info.name))  # type: ignore[arg-type]
        passive[info.name] = stochastic_rms(car, road, speed)
    fr = {}
    if fronts:
        if not quarter:
            raise ValueError("fronts= is available for quarter cars only")
        from ..design.pareto import pareto_front

        for name in fronts:
            fr[name] = pareto_front(name, model.params, road, speed,
                                    objectives=("body_acc", sweep), n=front_points)
    return TradeOff(sweep + axles[0], "body_acc", values, fam, passive, fr)
