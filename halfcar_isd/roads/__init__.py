"""Road inputs (layer 1): profiles, random roads, deterministic roads, two-track roads.

:mod:`.profiles` (the base classes :class:`Road` and :class:`Profile`, sampled and
harmonic profiles), :mod:`.random_roads` (:class:`ISORoad`, :class:`WhiteNoiseRoad`),
:mod:`.deterministic` (:class:`Bump`, :class:`Pothole`, :class:`Ramp`, :class:`Sine`)
and :mod:`.twotrack` (left and right tracks with a coherence). The public classes are
importable from here. Independent of the networks: imports only
:mod:`halfcar_isd._base`.
"""

from .deterministic import Bump, Pothole, Ramp, Sine
from .profiles import Profile, Road, SampledProfile
from .random_roads import ISO_CLASSES, MAX_HARMONICS, ISORoad, WhiteNoiseRoad
from .twotrack import TwoTrackProfile, TwoTrackRoad, isotropic_coherence

__all__ = [
    "ISO_CLASSES",
    "MAX_HARMONICS",
    "Bump",
    "ISORoad",
    "Pothole",
    "Profile",
    "Ramp",
    "Road",
    "SampledProfile",
    "Sine",
    "TwoTrackProfile",
    "TwoTrackRoad",
    "WhiteNoiseRoad",
    "isotropic_coherence",
]
