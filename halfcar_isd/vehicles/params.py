"""Vehicle parameter sets (SI units, validated, frozen).

Defaults are Table 1 of the source paper. Every field may be a numpy array so
that parameter grids broadcast through :func:`halfcar_isd.vehicles.mck.assemble`;
state-space systems need scalars.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar, TypeVar

from .._base.frozen import readonly, value_key
from .._base.types import Value
from .._base.validate import check_value

_P = TypeVar("_P", bound="_Params")

__all__ = ["FullCarParams", "HalfCarParams", "QuarterCarParams"]


def _field(default, label, unit, positive=True):
    return field(default=default, metadata={"label": label, "unit": unit, "positive": positive})


def _rebuild(cls, fields):
    return cls(**fields)


class _Params:
    """Validated, frozen parameter set: equal and hashed by value, picklable.

    Array-valued fields are stored as read-only copies, so neither the caller's array
    nor the stored one can change the parameters afterwards.
    """

    if TYPE_CHECKING:       # every subclass is a dataclass
        __dataclass_fields__: ClassVar[dict[str, dataclasses.Field[Any]]]

    def __post_init__(self):
        for f in dataclasses.fields(self):
            md = f.metadata
            value = check_value(f"{md['label']} {f.name}", getattr(self, f.name), md["unit"],
                                positive=md["positive"])
            object.__setattr__(self, f.name, readonly(value))

    def _values(self):
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def __eq__(self, other):
        if type(self) is not type(other):
            return NotImplemented
        return value_key(self._values()) == value_key(other._values())

    def __hash__(self):
        return hash((type(self).__name__, value_key(self._values())))

    def __reduce__(self):
        return (_rebuild, (type(self), self._values()))

    def replace(self: _P, **changes: Any) -> _P:
        """Return a copy with some fields changed (validated again).

        Examples
        --------
        >>> HalfCarParams().replace(ms=800).ms
        800.0
        """
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(changes) - names)
        if unknown:
            raise TypeError(
                f"{type(self).__name__} has no field {', '.join(map(repr, unknown))}; "
                f"fields: {', '.join(sorted(names))}"
            )
        return dataclasses.replace(self, **changes)

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """Names of the fields, in order."""
        return tuple(f.name for f in dataclasses.fields(cls))


@dataclass(frozen=True, eq=False)
class HalfCarParams(_Params):
    """Half-car (bounce and pitch) vehicle parameters, SI units.

    Parameters
    ----------
    ms : float
        Sprung (body) mass, kg. Default 700.
    js : float
        Body pitch moment of inertia about the centre of mass, kg m^2. Default 1093.75.
    mu_f, mu_r : float
        Front / rear unsprung mass, kg. Default 50 each.
    kt_f, kt_r : float
        Front / rear tire stiffness, N/m. Default 200e3 each.
    ct_f, ct_r : float
        Front / rear tire damping, N s/m. Default 0.
    lf, lr : float
        Distance of the front / rear axle from the centre of mass, m (the paper's
        ``a`` and ``b``; ``b`` is the inertance here). Default 1.25 each.

    Examples
    --------
    >>> p = HalfCarParams()
    >>> p.ms, p.js, p.wheelbase
    (700.0, 1093.75, 2.5)
    >>> HalfCarParams(ms=-1)
    Traceback (most recent call last):
    ...
    ValueError: sprung mass ms must be > 0 kg; got -1
    """

    ms: Value = _field(700.0, "sprung mass", "kg")
    js: Value = _field(1093.75, "pitch inertia", "kg m^2")
    mu_f: Value = _field(50.0, "front unsprung mass", "kg")
    mu_r: Value = _field(50.0, "rear unsprung mass", "kg")
    kt_f: Value = _field(200e3, "front tire stiffness", "N/m")
    kt_r: Value = _field(200e3, "rear tire stiffness", "N/m")
    ct_f: Value = _field(0.0, "front tire damping", "N s/m", positive=False)
    ct_r: Value = _field(0.0, "rear tire damping", "N s/m", positive=False)
    lf: Value = _field(1.25, "front axle distance", "m")
    lr: Value = _field(1.25, "rear axle distance", "m")

    @property
    def wheelbase(self) -> Value:
        """Wheelbase ``lf + lr``, m."""
        return self.lf + self.lr


@dataclass(frozen=True, eq=False)
class QuarterCarParams(_Params):
    """Quarter-car parameters, SI units. Defaults: one axle of the paper's car.

    Parameters
    ----------
    ms : float
        Sprung mass carried by the corner, kg. Default 350.
    mu : float
        Unsprung mass, kg. Default 50.
    kt : float
        Tire stiffness, N/m. Default 200e3.
    ct : float
        Tire damping, N s/m. Default 0.

    Examples
    --------
    >>> QuarterCarParams(ms=350, mu=50, kt=200e3)
    QuarterCarParams(ms=350.0, mu=50.0, kt=200000.0, ct=0.0)
    """

    ms: Value = _field(350.0, "sprung mass", "kg")
    mu: Value = _field(50.0, "unsprung mass", "kg")
    kt: Value = _field(200e3, "tire stiffness", "N/m")
    ct: Value = _field(0.0, "tire damping", "N s/m", positive=False)


@dataclass(frozen=True, eq=False)
class FullCarParams(_Params):
    """Full-car (bounce, pitch, roll, four wheels) parameters, SI units.

    Defaults: two of the paper's half cars side by side (Table 1: each corner carries
    350 kg of body over a 50 kg wheel on a 200 kN/m tire, ``jy = ms lf lr``), on tracks
    of 1.5 m. The roll inertia is not in the paper: 550 kg m^2 is a typical value for a
    1400 kg passenger car (an assumption; pass your own).

    Parameters
    ----------
    ms : float
        Sprung (body) mass, kg. Default 1400.
    jx : float
        Body roll moment of inertia about the centre of mass, kg m^2. Default 550.
    jy : float
        Body pitch moment of inertia about the centre of mass, kg m^2. Default 2187.5.
    mu_fl, mu_fr, mu_rl, mu_rr : float
        Unsprung mass of each corner (front-left, front-right, rear-left, rear-right),
        kg. Default 50 each.
    kt_fl, kt_fr, kt_rl, kt_rr : float
        Tire stiffness of each corner, N/m. Default 200e3 each.
    ct_fl, ct_fr, ct_rl, ct_rr : float
        Tire damping of each corner, N s/m. Default 0.
    lf, lr : float
        Distance of the front / rear axle from the centre of mass, m. Default 1.25 each.
    tf, tr : float
        Front / rear half track (centre of mass to a wheel, sideways), m. Default 0.75
        each (tracks of 1.5 m).

    Examples
    --------
    >>> p = FullCarParams()
    >>> p.ms, p.jx, p.jy, p.wheelbase, p.track_front
    (1400.0, 550.0, 2187.5, 2.5, 1.5)
    >>> FullCarParams(tf=0)
    Traceback (most recent call last):
    ...
    ValueError: front half track tf must be > 0 m; got 0
    """

    ms: Value = _field(1400.0, "sprung mass", "kg")
    jx: Value = _field(550.0, "roll inertia", "kg m^2")
    jy: Value = _field(2187.5, "pitch inertia", "kg m^2")
    mu_fl: Value = _field(50.0, "front-left unsprung mass", "kg")
    mu_fr: Value = _field(50.0, "front-right unsprung mass", "kg")
    mu_rl: Value = _field(50.0, "rear-left unsprung mass", "kg")
    mu_rr: Value = _field(50.0, "rear-right unsprung mass", "kg")
    kt_fl: Value = _field(200e3, "front-left tire stiffness", "N/m")
    kt_fr: Value = _field(200e3, "front-right tire stiffness", "N/m")
    kt_rl: Value = _field(200e3, "rear-left tire stiffness", "N/m")
    kt_rr: Value = _field(200e3, "rear-right tire stiffness", "N/m")
    ct_fl: Value = _field(0.0, "front-left tire damping", "N s/m", positive=False)
    ct_fr: Value = _field(0.0, "front-right tire damping", "N s/m", positive=False)
    ct_rl: Value = _field(0.0, "rear-left tire damping", "N s/m", positive=False)
    ct_rr: Value = _field(0.0, "rear-right tire damping", "N s/m", positive=False)
    lf: Value = _field(1.25, "front axle distance", "m")
    lr: Value = _field(1.25, "rear axle distance", "m")
    tf: Value = _field(0.75, "front half track", "m")
    tr: Value = _field(0.75, "rear half track", "m")

    @property
    def wheelbase(self) -> Value:
        """Wheelbase ``lf + lr``, m."""
        return self.lf + self.lr

    #: largest ratio of a lever arm (lf, lr, tf, tr) to the radius of gyration about the
    #: same axis, and of the radius of gyration to it: the rotation's stiffness per unit
    #: inertia then stays within 1e6 of the bounce's, which the rank decisions of the
    #: frequency analysis (1e-12 of the largest stiffness) resolve
    MAX_ARM_RATIO = 1e3

    def __post_init__(self):
        super().__post_init__()
        import numpy as np

        ms = np.asarray(self.ms, float)
        for arm, inertia, axis in (("lf", "jy", "pitch"), ("lr", "jy", "pitch"),
                                   ("tf", "jx", "roll"), ("tr", "jx", "roll")):
            rho = np.sqrt(np.asarray(getattr(self, inertia), float) / ms)
            ratio = np.asarray(getattr(self, arm), float) / rho
            bad = ~((ratio <= self.MAX_ARM_RATIO) & (ratio >= 1 / self.MAX_ARM_RATIO))
            if np.any(bad):
                k = np.flatnonzero(np.broadcast_to(bad, np.broadcast(bad, rho).shape))[0]
                r = float(np.broadcast_to(ratio, bad.shape).flat[k])
                rr = float(np.broadcast_to(rho, bad.shape).flat[k])
                v = float(np.broadcast_to(np.asarray(getattr(self, arm), float),
                                          bad.shape).flat[k])
                label = dataclasses.fields(self)[[f.name for f in dataclasses.fields(self)]
                                                 .index(arm)].metadata["label"]
                raise ValueError(
                    f"{label} {arm} = {v:g} m is {r:.3g} times the {axis} radius of gyration "
                    f"sqrt({inertia}/ms) = {rr:.3g} m: beyond {self.MAX_ARM_RATIO:g} times "
                    f"(or below 1/{self.MAX_ARM_RATIO:g}) the {axis} stiffness per unit "
                    "inertia differs from the bounce stiffness by more than 1e6, which the "
                    "frequency analysis cannot resolve together (its rank decisions are "
                    "relative to the largest stiffness); use the car's physical dimensions")

    @property
    def track_front(self) -> Value:
        """Front track ``2 tf``, m."""
        return 2 * self.tf

    @property
    def track_rear(self) -> Value:
        """Rear track ``2 tr``, m."""
        return 2 * self.tr
