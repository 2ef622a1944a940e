"""Parameter classes and paper_model: defaults, validation, keywords."""

import dataclasses

import numpy as np
import pytest

import halfcar_isd as hc
from halfcar_isd import HalfCarParams, QuarterCarParams


def test_table1_defaults():
    p = HalfCarParams()
    assert (p.ms, p.js, p.mu_f, p.mu_r) == (700.0, 1093.75, 50.0, 50.0)
    assert (p.kt_f, p.kt_r, p.ct_f, p.ct_r, p.lf, p.lr) == (2e5, 2e5, 0.0, 0.0, 1.25, 1.25)
    assert p.wheelbase == 2.5
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.ms = 1.0


FIELDS = [
    ("ms", "sprung mass ms must be > 0 kg"),
    ("js", r"pitch inertia js must be > 0 kg m\^2"),
    ("mu_f", "front unsprung mass mu_f must be > 0 kg"),
    ("mu_r", "rear unsprung mass mu_r must be > 0 kg"),
    ("kt_f", "front tire stiffness kt_f must be > 0 N/m"),
    ("kt_r", "rear tire stiffness kt_r must be > 0 N/m"),
    ("ct_f", "front tire damping ct_f must be >= 0 N s/m"),
    ("ct_r", "rear tire damping ct_r must be >= 0 N s/m"),
    ("lf", "front axle distance lf must be > 0 m"),
    ("lr", "rear axle distance lr must be > 0 m"),
]


@pytest.mark.parametrize(("name", "match"), FIELDS)
def test_every_halfcar_field_is_validated(name, match):
    with pytest.raises(ValueError, match=match + "; got -1"):
        HalfCarParams(**{name: -1.0})
    with pytest.raises(ValueError, match=rf"{name} must be finite"):
        HalfCarParams(**{name: np.nan})
    with pytest.raises(TypeError, match=rf"{name} must be a real number"):
        HalfCarParams(**{name: "heavy"})


@pytest.mark.parametrize(
    ("name", "match"),
    [("ms", "sprung mass ms must be > 0 kg"), ("mu", "unsprung mass mu must be > 0 kg"),
     ("kt", "tire stiffness kt must be > 0 N/m"), ("ct", "tire damping ct must be >= 0 N s/m")],
)
def test_every_quartercar_field_is_validated(name, match):
    with pytest.raises(ValueError, match=match):
        QuarterCarParams(**{name: -2.0})


def test_zero_mass_rejected_zero_tire_damping_allowed():
    with pytest.raises(ValueError, match="ms must be > 0 kg; got 0"):
        HalfCarParams(ms=0)
    assert HalfCarParams(ct_f=0).ct_f == 0.0


def test_unknown_fields():
    with pytest.raises(TypeError, match="unexpected keyword"):
        HalfCarParams(mass=3)
    with pytest.raises(TypeError, match="has no field 'mass'"):
        HalfCarParams().replace(mass=3)
    with pytest.raises(TypeError, match=r"paper_model\(\) got an unexpected keyword 'k3' for "
                                        r"suspension='isd'; allowed: b, c, ct_f"):
        hc.paper_model(k3=1.0)
    with pytest.raises(TypeError, match="unexpected keyword 'b'"):
        hc.paper_model("conventional", b=100.0)
    with pytest.raises(ValueError, match="unknown suspension 'active'"):
        hc.paper_model("active")


@pytest.mark.parametrize(("key", "match"), [
    ("k1", "main spring stiffness k1 must be >= 0 N/m; got -5"),
    ("k2", "secondary spring stiffness k2 must be >= 0 N/m; got -5"),
    ("c", "damping c must be >= 0 N s/m; got -5"),
    ("b", "inertance b must be >= 0 kg; got -5"),
])
def test_paper_model_errors_name_its_keywords(key, match):
    with pytest.raises(ValueError, match=match):
        hc.paper_model(**{key: -5.0})


def test_paper_model_keywords():
    m = hc.paper_model(k1=30e3, b=100, ms=800)
    assert m.params.ms == 800.0
    assert m.front == m.rear == hc.paper_isd(k1=30e3, b=100)
    conv = hc.paper_model(suspension="conventional", k1=25e3, c=900)
    assert conv.front == hc.Spring(25e3) | hc.Damper(900)
    rigid = hc.paper_model(suspension="conventional_rigid")
    assert rigid.front == hc.Spring(32e3) | hc.Damper(1100)


def test_model_type_checks():
    with pytest.raises(TypeError, match="params must be HalfCarParams"):
        hc.HalfCar(QuarterCarParams())
    with pytest.raises(TypeError, match="front strut must be a OnePort"):
        hc.HalfCar(front=22e3)
    with pytest.raises(ValueError, match="system\\(\\) needs scalar parameters"):
        hc.paper_model(k1=np.array([2e4, 3e4])).system()


def test_models_are_immutable_and_system_is_cached_copy():
    m = hc.paper_model()
    with pytest.raises(AttributeError, match="immutable"):
        m.front = hc.conventional()
    s1 = m.system()
    s1.A[0, 0] = 123.0                       # the caller's copy only
    s2 = m.system()
    assert s2.A[0, 0] != 123.0 and s2 is not s1
    np.testing.assert_array_equal(s2.A, hc.paper_model().system().A)
