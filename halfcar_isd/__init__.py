"""halfcar_isd: inerter-spring-damper vehicle suspensions as python-control systems.

Compose struts from :class:`Spring`, :class:`Damper`, :class:`Inerter` and
:class:`Tire` with ``+`` (series) and ``|`` (parallel), mount them on a
:class:`HalfCar` or :class:`QuarterCar`, and get python-control systems with
named signals.
"""

from . import layouts
from .elements import Damper, Element, Inerter, Spring, Tire
from .layouts import conventional, conventional_rigid, paper_isd
from .mck import MCK
from .modes import Modes, modes
from .network import OnePort, Parallel, Series
from .params import HalfCarParams, QuarterCarParams
from .vehicle import HalfCar, QuarterCar, half_car, paper_model, quarter_car

__version__ = "0.1.0"

__all__ = [
    "MCK",
    "Damper",
    "Element",
    "HalfCar",
    "HalfCarParams",
    "Inerter",
    "Modes",
    "OnePort",
    "Parallel",
    "QuarterCar",
    "QuarterCarParams",
    "Series",
    "Spring",
    "Tire",
    "conventional",
    "conventional_rigid",
    "half_car",
    "layouts",
    "modes",
    "paper_isd",
    "paper_model",
    "quarter_car",
]
