"""Roads and profiles as frozen values; validation of every argument; size limits."""

import copy
import math
import pickle
import re
import time

import numpy as np
import pytest

from halfcar_isd.roads import (
    MAX_HARMONICS,
    Bump,
    ISORoad,
    Pothole,
    Ramp,
    SampledProfile,
    Sine,
    WhiteNoiseRoad,
)

VALUES = {
    "iso class": lambda: ISORoad("B"),
    "iso Gd0": lambda: ISORoad(Gd0=1e-5, waviness=2.5, n_min=0.02, n_max=20.0),
    "white noise": lambda: WhiteNoiseRoad(std=0.01, dt=0.01),
    "bump": lambda: Bump(0.05, 0.5, 1.0),
    "pothole": lambda: Pothole(0.03, 0.4, 2.0),
    "ramp": lambda: Ramp(0.1, 2.0, 1.0),
    "sine": lambda: Sine(0.01, 4.0, 0.3),
    "sampled": lambda: SampledProfile([0.0, 1.0, 2.0], [0.0, 0.01, -0.02]),
    "iso profile": lambda: ISORoad("B").profile(50.0, seed=1, start=-1.0),
    "white-noise profile": lambda: WhiteNoiseRoad(0.01, 0.01).profile(5.0, seed=1, speed=10.0),
}


def heights(value):
    """What a value evaluates to: profile heights, or the PSD and a seeded profile."""
    if isinstance(value, (ISORoad, WhiteNoiseRoad)):
        n = np.array([0.05, 0.3, 2.0])
        psd = value.psd(n) if isinstance(value, ISORoad) else value.psd(n, 10.0)
        return np.concatenate([psd, value.profile(20.0, seed=3, speed=10.0).sample(0, 0.1, 200)])
    lo = max(value.x_min, -3.0)
    hi = min(value.x_max, 4.0)
    return value(np.linspace(lo, hi, 101))


@pytest.mark.parametrize("name", VALUES)
def test_values_are_immutable(name):
    value = VALUES[name]()
    cls = type(value).__name__
    for attr in [a for a in vars(value) if not a.startswith("_")] + ["x_min", "new_attr"]:
        with pytest.raises(AttributeError, match=f"{cls} is immutable"):
            setattr(value, attr, 1.0)
    for attr in [a for a in vars(value) if not a.startswith("_")]:
        with pytest.raises(AttributeError, match=f"{cls} is immutable"):
            delattr(value, attr)
    for attr, arr in vars(value).items():
        if isinstance(arr, np.ndarray):
            assert not arr.flags.writeable, attr
            with pytest.raises(ValueError, match="read-only"):
                arr[0] = 0


@pytest.mark.parametrize("name", VALUES)
def test_pickle_and_deepcopy_round_trips(name):
    value = VALUES[name]()
    before = heights(value)          # builds any cache (the interpolation grid)
    for other in (pickle.loads(pickle.dumps(value)), copy.deepcopy(value), copy.copy(value)):
        assert type(other) is type(value)
        assert other == value
        assert hash(other) == hash(value)
        assert repr(other) == repr(value)
        np.testing.assert_array_equal(heights(other), before)
    rebuilt = pickle.loads(pickle.dumps(value))
    assert "_cache_grid" not in vars(rebuilt)   # caches are rebuilt, never serialised


def test_public_attributes_stay_readable():
    road = ISORoad("B", waviness=2.5, n_min=0.02, n_max=20.0)
    assert (road.road_class, road.Gd0, road.waviness, road.n_min, road.n_max) == (
        "B", 64e-6, 2.5, 0.02, 20.0)
    wn = WhiteNoiseRoad(0.01, 0.005)
    assert (wn.std, wn.dt) == (0.01, 0.005)
    b = Bump(0.05, 0.5, 1.0)
    assert (b.height, b.length, b.start, b.x_min, b.x_max) == (0.05, 0.5, 1.0, -np.inf, np.inf)
    ph = Pothole(0.03, 0.4)
    assert (ph.depth, ph.height) == (0.03, -0.03)
    assert (Sine(0.01, 4.0, 0.3).amplitude, Sine(0.01, 4.0, 0.3).wavelength) == (0.01, 4.0)
    p = ISORoad("B").profile(10.0, seed=0, start=2.0)
    assert (p.x_min, p.x_max, p.length, p.harmonics) == (2.0, 12.0, 10.0, p.amp.size)
    assert p.rms == pytest.approx(np.sqrt(np.sum(p.amp**2) / 2))


def test_iso_equality_by_defining_values():
    b = ISORoad("B")
    same = [ISORoad("b"), ISORoad(Gd0=6.4e-5), ISORoad(Gd0=ISO_B, waviness=2),
            ISORoad("B", n_min=0.011, n_max=50)]
    for other in same:
        assert other == b and hash(other) == hash(b)
        assert other.road_class == "B"          # the label is derived from Gd0
    assert len({b, *same}) == 1
    for other in [ISORoad("C"), ISORoad("B", waviness=2.5), ISORoad("B", n_min=0.02),
                  ISORoad("B", n_max=20.0), ISORoad(Gd0=6.5e-5)]:
        assert other != b
    assert ISORoad(Gd0=6.5e-5).road_class is None
    assert repr(ISORoad(Gd0=6.4e-5)) == repr(b)
    assert b != "B" and b != WhiteNoiseRoad(0.01, 0.01)


ISO_B = 16e-6 * 4


def test_equality_of_the_other_values():
    assert Bump(0.05, 0.5) == Bump(height=0.05, length=0.5, start=-0.0)
    assert hash(Bump(0.05, 0.5)) == hash(Bump(0.05, 0.5, -0.0))
    assert Bump(0.05, 0.5) != Bump(0.05, 0.5, 0.1)
    assert Bump(-0.05, 0.5) != Pothole(0.05, 0.5)     # same heights, different classes
    np.testing.assert_array_equal(Bump(-0.05, 0.5)([0.1, 0.25]), Pothole(0.05, 0.5)([0.1, 0.25]))
    assert Sine(1, 4) == Sine(1.0, 4.0) and hash(Sine(1, 4)) == hash(Sine(1.0, 4.0))
    assert Sine(0.01, 4.0, 0.0) == Sine(0.01, 4.0, -0.0)
    assert Ramp(0.1, 2.0) != Ramp(0.1, 2.5)
    assert WhiteNoiseRoad(0.01, 0.01) == WhiteNoiseRoad(std=0.01, dt=0.01)
    assert WhiteNoiseRoad(0.01, 0.01) != WhiteNoiseRoad(0.01, 0.02)
    assert SampledProfile([0, 1], [0, 1]) == SampledProfile(np.array([0.0, 1.0]), [0.0, 1.0])
    assert SampledProfile([0, 1], [0, 1]) != SampledProfile([0, 1], [0, 2])
    road = ISORoad("B")
    p1, p2 = road.profile(30.0, seed=7), road.profile(30.0, seed=7)
    assert p1 == p2 and hash(p1) == hash(p2) and p1 is not p2
    assert p1 != road.profile(30.0, seed=8)
    assert p1 != road.profile(30.0, seed=7, start=1.0)
    assert p1 != road.profile(31.0, seed=7)
    assert len({Bump(0.05, 0.5), Bump(0.05, 0.5), Pothole(0.05, 0.5), p1, p2}) == 3


def test_sampled_profile_does_not_alias_the_callers_arrays():
    x = np.array([0.0, 1.0, 2.0])
    z = np.array([0.0, 0.01, 0.0])
    p = SampledProfile(x, z)
    x[1], z[1] = 1.5, 9.0
    assert p.x[1] == 1.0 and p.z[1] == 0.01
    assert float(p(0.5)) == 0.005
    assert not np.shares_memory(p.x, x) and not np.shares_memory(p.z, z)


# ------------------------------------------------------------------------ validation


def test_road_class_type():
    with pytest.raises(TypeError, match=re.escape(
            "road_class must be one of 'A'..'H' (str); got ['A']")):
        ISORoad(["A"])
    with pytest.raises(TypeError, match=r"road_class must be one of 'A'..'H' \(str\); got 1"):
        ISORoad(1)
    with pytest.raises(TypeError, match="road_class must be one of"):
        ISORoad(b"A")
    with pytest.raises(ValueError, match="unknown ISO 8608 road class ''"):
        ISORoad("")


BAD_ARGUMENTS = [
    # (constructor, keywords, exception, message)
    (ISORoad, {"Gd0": True}, TypeError, r"displacement PSD Gd0 must be a real number in m\^3; "
                                        "got True"),
    (ISORoad, {"Gd0": "1e-5"}, TypeError, r"Gd0 must be a real number in m\^3; got '1e-5'"),
    (ISORoad, {"Gd0": [1e-5]}, TypeError, r"Gd0 must be a single real number in m\^3; got"),
    (ISORoad, {"Gd0": np.nan}, ValueError, r"Gd0 must be finite \(m\^3\)"),
    (ISORoad, {"Gd0": np.inf}, ValueError, r"Gd0 must be finite \(m\^3\)"),
    (ISORoad, {"Gd0": 0.0}, ValueError, r"Gd0 must be > 0 m\^3; got 0"),
    (ISORoad, {"road_class": "B", "waviness": True}, TypeError,
     r"waviness w must be a real number in \(dimensionless\); got True"),
    (ISORoad, {"road_class": "B", "waviness": "2"}, TypeError, "waviness w must be a real"),
    (ISORoad, {"road_class": "B", "waviness": np.array([2.0, 3.0])}, TypeError,
     "waviness w must be a single real number"),
    (ISORoad, {"road_class": "B", "waviness": -2}, ValueError, "waviness w must be > 0"),
    (ISORoad, {"road_class": "B", "n_min": -1}, ValueError,
     "lowest spatial frequency n_min must be > 0 cycles/m; got -1"),
    (ISORoad, {"road_class": "B", "n_min": False}, TypeError, "n_min must be a real number in "
                                                             "cycles/m; got False"),
    (ISORoad, {"road_class": "B", "n_max": None}, TypeError,
     "highest spatial frequency n_max must be a real number in cycles/m; got None"),
    (ISORoad, {"road_class": "B", "n_max": [50.0]}, TypeError, "n_max must be a single real"),
    (ISORoad, {"road_class": "B", "n_max": np.inf}, ValueError, "n_max must be finite"),
    (WhiteNoiseRoad, {"std": True, "dt": 0.01}, TypeError,
     "white-noise road std must be a real number in m; got True"),
    (WhiteNoiseRoad, {"std": "0.01", "dt": 0.01}, TypeError, "std must be a real number in m"),
    (WhiteNoiseRoad, {"std": [0.01], "dt": 0.01}, TypeError, "std must be a single real"),
    (WhiteNoiseRoad, {"std": 0.01, "dt": -1}, ValueError,
     "white-noise road sample time dt must be > 0 s; got -1"),
    (WhiteNoiseRoad, {"std": 0.01, "dt": np.inf}, ValueError, r"dt must be finite \(s\)"),
    (Bump, {"height": True}, TypeError, "bump height must be a real number in m; got True"),
    (Bump, {"height": [0.05]}, TypeError, "bump height must be a single real number in m"),
    (Bump, {"height": np.nan}, ValueError, r"bump height must be finite \(m\)"),
    (Bump, {"length": False}, TypeError, "bump length must be a real number in m; got False"),
    (Bump, {"length": -1}, ValueError, "bump length must be > 0 m; got -1"),
    (Bump, {"start": "0"}, TypeError, "bump start must be a real number in m; got '0'"),
    (Bump, {"start": np.inf}, ValueError, r"bump start must be finite \(m\)"),
    (Pothole, {"depth": True}, TypeError, "pothole depth must be a real number in m; got True"),
    (Pothole, {"depth": 0}, ValueError, "pothole depth must be > 0 m; got 0"),
    (Pothole, {"length": "x"}, TypeError, "pothole length must be a real number in m"),
    (Pothole, {"start": [1.0, 2.0]}, TypeError, "pothole start must be a single real number"),
    (Ramp, {"height": None}, TypeError, "ramp height must be a real number in m; got None"),
    (Ramp, {"length": [1.0]}, TypeError, "ramp length must be a single real number in m"),
    (Ramp, {"start": True}, TypeError, "ramp start must be a real number in m; got True"),
    (Sine, {"amplitude": True}, TypeError, "sine amplitude must be a real number in m; got True"),
    (Sine, {"amplitude": 0}, ValueError, "sine amplitude must be > 0 m; got 0"),
    (Sine, {"wavelength": [5.0]}, TypeError, "sine wavelength must be a single real number"),
    (Sine, {"wavelength": -5}, ValueError, "sine wavelength must be > 0 m; got -5"),
    (Sine, {"phase": "0"}, TypeError, "sine phase must be a real number in rad; got '0'"),
    (Sine, {"phase": 1j}, TypeError, "sine phase must be a real number in rad"),
    (SampledProfile, {"x": [True, False], "z": [0.0, 0.0]}, TypeError,
     "profile distances x must be a real number in m"),
    (SampledProfile, {"x": [0.0, 1.0], "z": ["a", "b"]}, TypeError,
     "profile heights z must be a real number in m"),
    (SampledProfile, {"x": [0.0, 1.0], "z": [0.0, 1j]}, TypeError, "profile heights z must be"),
    (SampledProfile, {"x": [0.0, np.nan], "z": [0.0, 0.0]}, ValueError,
     r"profile distances x must be finite \(m\)"),
    (SampledProfile, {"x": [0.0, 1.0], "z": [0.0, np.inf]}, ValueError,
     r"profile heights z must be finite \(m\)"),
    (SampledProfile, {"x": 1.0, "z": 1.0}, ValueError, "1-D arrays of the same length >= 2"),
]


@pytest.mark.parametrize(("cls", "kwargs", "exc", "match"), BAD_ARGUMENTS,
                         ids=[f"{c.__name__}-{sorted(k)}-{i}"
                              for i, (c, k, _, _) in enumerate(BAD_ARGUMENTS)])
def test_constructors_reject_bad_arguments(cls, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        cls(**kwargs)


BAD_PROFILE_ARGUMENTS = [
    ({"length": True}, TypeError, "road length must be a real number in m; got True"),
    ({"length": "100"}, TypeError, "road length must be a real number in m; got '100'"),
    ({"length": [100.0]}, TypeError, "road length must be a single real number in m"),
    ({"length": 0}, ValueError, "road length must be > 0 m; got 0"),
    ({"length": np.inf}, ValueError, r"road length must be finite \(m\)"),
    ({"length": 10.0, "start": True}, TypeError, "road start must be a real number in m"),
    ({"length": 10.0, "start": np.nan}, ValueError, r"road start must be finite \(m\)"),
    ({"length": 10.0, "seed": True}, TypeError, "seed must be None, a non-negative integer or"),
    ({"length": 10.0, "seed": 1.5}, TypeError, "seed must be None, a non-negative integer"),
    ({"length": 10.0, "seed": "1"}, TypeError, "seed must be None, a non-negative integer"),
    ({"length": 10.0, "seed": -1}, ValueError, "seed must be a non-negative integer; got -1"),
    ({"length": 10.0, "speed": True}, TypeError, "speed must be a real number in m/s; got True"),
    ({"length": 10.0, "speed": -1.0}, ValueError, "speed must be > 0 m/s; got -1"),
    ({"length": 10.0, "speed": [10.0]}, TypeError, "speed must be a single real number in m/s"),
]


@pytest.mark.parametrize("road", [ISORoad("B"), WhiteNoiseRoad(0.01, 0.01), Bump(), Sine()],
                         ids=lambda r: type(r).__name__)
@pytest.mark.parametrize(("kwargs", "exc", "match"), BAD_PROFILE_ARGUMENTS)
def test_profile_rejects_bad_arguments(road, kwargs, exc, match):
    kwargs = dict(kwargs)
    if isinstance(road, WhiteNoiseRoad):
        kwargs.setdefault("speed", 10.0)
    with pytest.raises(exc, match=match):
        road.profile(**kwargs)


def test_seeds_that_numpy_accepts_still_work():
    road = ISORoad("B")
    a = road.profile(10.0, seed=np.int64(3))
    assert a == road.profile(10.0, seed=3)
    assert a == road.profile(10.0, seed=np.random.default_rng(3))
    assert a == road.profile(10.0, seed=np.random.SeedSequence(3))
    assert road.profile(10.0) != road.profile(10.0)       # fresh entropy


# ----------------------------------------------------------------------- size limits


def test_iso_profile_refuses_absurd_lengths_before_allocating():
    road = ISORoad("B")
    t = time.perf_counter()
    with pytest.raises(ValueError) as info:
        road.profile(1e9)
    assert time.perf_counter() - t < 5.0   # refused up front, not after a MemoryError
    msg = str(info.value)
    count = math.floor(50.0 * 1e9 + 0.5) - math.ceil(0.011 * 1e9 - 0.5) + 1
    assert f"road length 1e+09 m needs {count} harmonics over [0.011, 50] cycles/m" in msg
    assert "shorter run" in msg and "lower n_max" in msg and "GiB" in msg
    assert f"{MAX_HARMONICS:.0e} harmonics" in msg
    # the suggested length is accepted by the same rule
    longest = float(re.search(r"<= ([0-9.e+]+) m", msg).group(1))
    k0, k1 = math.ceil(0.011 * longest - 0.5), math.floor(50.0 * longest + 0.5)
    road._check_size(longest, k1 - k0 + 1, k1)
    with pytest.raises(ValueError, match="needs"):
        road._check_size(1.05 * longest, k1 - k0 + 1 + int(0.05 * 50 * longest),
                         int(1.05 * k1))


def test_iso_profile_refuses_a_grid_above_the_memory_limit():
    # few harmonics (4e6 <= 5e6) but a highest harmonic index of 2e8: the grid needs GiBs
    road = ISORoad("B", n_min=49.0, n_max=50.0)
    with pytest.raises(ValueError, match=r"road length 4e\+06 m needs 4000001 harmonics over "
                                         r"\[49, 50\] cycles/m \(about [0-9.]+ GiB"):
        road.profile(4e6)


def test_white_noise_profile_refuses_absurd_lengths():
    road = WhiteNoiseRoad(0.01, 0.001)
    with pytest.raises(ValueError, match=r"road length 1e\+06 m needs 1000000001 white-noise "
                                         r"samples 0\.001 m apart .*shorter run .*longer "
                                         "sample time dt"):
        road.profile(1e6, speed=1.0)
    assert road.profile(10.0, speed=1.0, seed=0).x.size == 10001
