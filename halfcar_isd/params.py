"""Vehicle parameter sets (SI units, validated, frozen).

Defaults are Table 1 of the source paper. Every field may be a numpy array so
that parameter grids broadcast through :func:`halfcar_isd.mck.assemble`;
state-space systems need scalars.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from ._frozen import readonly, value_key
from ._validate import check_value

__all__ = ["HalfCarParams", "QuarterCarParams"]


def _field(default, label, unit, positive=True):
    return field(default=default, metadata={"label": label, "unit": unit, "positive": positive})


def _rebuild(cls, fields):
    return cls(**fields)


class _Params:
    """Validated, frozen parameter set: equal and hashed by value, picklable.

    Array-valued fields are stored as read-only copies, so neither the caller's array
    nor the stored one can change the parameters afterwards.
    """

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

    def replace(self, **changes):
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
    def field_names(cls):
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

    ms: float = _field(700.0, "sprung mass", "kg")
    js: float = _field(1093.75, "pitch inertia", "kg m^2")
    mu_f: float = _field(50.0, "front unsprung mass", "kg")
    mu_r: float = _field(50.0, "rear unsprung mass", "kg")
    kt_f: float = _field(200e3, "front tire stiffness", "N/m")
    kt_r: float = _field(200e3, "rear tire stiffness", "N/m")
    ct_f: float = _field(0.0, "front tire damping", "N s/m", positive=False)
    ct_r: float = _field(0.0, "rear tire damping", "N s/m", positive=False)
    lf: float = _field(1.25, "front axle distance", "m")
    lr: float = _field(1.25, "rear axle distance", "m")

    @property
    def wheelbase(self):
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

    ms: float = _field(350.0, "sprung mass", "kg")
    mu: float = _field(50.0, "unsprung mass", "kg")
    kt: float = _field(200e3, "tire stiffness", "N/m")
    ct: float = _field(0.0, "tire damping", "N s/m", positive=False)
