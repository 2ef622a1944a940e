"""halfcar_isd: inerter-spring-damper vehicle suspensions as python-control systems.

Compose struts from :class:`Spring`, :class:`Damper`, :class:`Inerter` and
:class:`Tire` with ``+`` (series) and ``|`` (parallel), mount them on a
:class:`HalfCar` or :class:`QuarterCar`, and get python-control systems with
named signals.
"""

from . import layouts
from .builder import RigidBody, Vehicle, VehicleModel
from .compare import ComparisonTable, compare
from .elements import Damper, Element, Inerter, Spring, Tire
from .frequency import Admittance, admittance_matrix, frf_peak
from .fullcar import FullCar, full_car
from .layouts import conventional, conventional_rigid, paper_isd
from .mck import MCK
from .modes import Modes, modes
from .netsearch import SearchResult, search_layouts
from .network import OnePort, Parallel, Series
from .optimize import OptimizeResult, optimize_layout
from .paper_fig2 import paper_figure2, paper_figure2_maps
from .paper_fig3 import PAPER_TABLE2, PaperTable2, paper_figure3, paper_table2
from .paramfile import CarSetup, load_params, parse_strut
from .params import FullCarParams, HalfCarParams, QuarterCarParams
from .pareto import ParetoFront, pareto_front
from .plot import plot_frf, plot_modes, plot_response_map
from .response import default_dt, rms, road_response
from .rmsmap import RMSMap, rms_map
from .road import (
    ISO_CLASSES,
    Bump,
    ISORoad,
    Pothole,
    Profile,
    Ramp,
    Road,
    SampledProfile,
    Sine,
    WhiteNoiseRoad,
)
from .stochastic import stochastic_rms
from .study import LayoutStudy, layout_study
from .sweep import ResponseMap, response_map
from .twotrack import TwoTrackProfile, TwoTrackRoad, isotropic_coherence
from .vehicle import HalfCar, QuarterCar, half_car, paper_model, quarter_car
from .weighting import wk_filter, wk_gain

__version__ = "0.1.0"

__all__ = [
    "ISO_CLASSES",
    "MCK",
    "PAPER_TABLE2",
    "Admittance",
    "Bump",
    "CarSetup",
    "ComparisonTable",
    "Damper",
    "Element",
    "FullCar",
    "FullCarParams",
    "HalfCar",
    "HalfCarParams",
    "ISORoad",
    "Inerter",
    "LayoutStudy",
    "Modes",
    "OnePort",
    "OptimizeResult",
    "PaperTable2",
    "Parallel",
    "ParetoFront",
    "Pothole",
    "Profile",
    "QuarterCar",
    "QuarterCarParams",
    "RMSMap",
    "Ramp",
    "ResponseMap",
    "RigidBody",
    "Road",
    "SampledProfile",
    "SearchResult",
    "Series",
    "Sine",
    "Spring",
    "Tire",
    "TwoTrackProfile",
    "TwoTrackRoad",
    "Vehicle",
    "VehicleModel",
    "WhiteNoiseRoad",
    "admittance_matrix",
    "compare",
    "conventional",
    "conventional_rigid",
    "default_dt",
    "frf_peak",
    "full_car",
    "half_car",
    "isotropic_coherence",
    "layout_study",
    "layouts",
    "load_params",
    "modes",
    "optimize_layout",
    "paper_figure2",
    "paper_figure2_maps",
    "paper_figure3",
    "paper_isd",
    "paper_model",
    "paper_table2",
    "pareto_front",
    "parse_strut",
    "plot_frf",
    "plot_modes",
    "plot_response_map",
    "quarter_car",
    "response_map",
    "rms",
    "rms_map",
    "road_response",
    "search_layouts",
    "stochastic_rms",
    "wk_filter",
    "wk_gain",
]
