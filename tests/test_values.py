"""Immutable values: elements, networks, parameter sets and models.

Frozen (no attribute can be set or deleted), equal and hashed by value, picklable and
deep-copyable at any time (also after ``system()`` has cached a python-control system),
and arrays that cannot be changed behind the value's back.
"""

import copy
import pickle

import numpy as np
import pytest

import halfcar_isd as hc

VALUES = [
    hc.Spring(22e3), hc.Damper(1100), hc.Inerter(220), hc.Tire(2e5, 30.0),
    hc.paper_isd(), hc.Spring(1e4) + hc.Inerter(50), hc.Spring(np.array([1e4, 2e4])),
    hc.HalfCarParams(), hc.QuarterCarParams(ms=300.0), hc.HalfCarParams(ms=np.array([600., 700.])),
    hc.paper_model(), hc.QuarterCar(hc.QuarterCarParams(), hc.conventional()),
]


@pytest.mark.parametrize("value", VALUES, ids=lambda v: type(v).__name__)
def test_pickle_and_deepcopy_round_trip(value):
    for back in (pickle.loads(pickle.dumps(value)), copy.deepcopy(value), copy.copy(value)):
        assert back == value
        assert hash(back) == hash(value)


@pytest.mark.parametrize("model", [hc.paper_model(), hc.paper_model("conventional", ct_f=200.0),
                                   hc.QuarterCar(hc.QuarterCarParams(), hc.paper_isd())])
def test_models_pickle_after_system(model):
    with pytest.warns(UserWarning) if np.any(model.rate_feedthrough()) else _nullctx():
        sys = model.system()
    back = pickle.loads(pickle.dumps(model))
    assert back == model
    np.testing.assert_array_equal(back._proper_system().A, sys.A)
    assert copy.deepcopy(model) == model


class _nullctx:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


@pytest.mark.parametrize("obj, attr, value", [
    (hc.Spring(22e3), "value", 80e3),
    (hc.Spring(22e3), "value", -5),
    (hc.Tire(2e5), "k", 1.0),
    (hc.paper_isd(), "children", ()),
    (hc.paper_model(), "front", None),
    (hc.paper_model(), "params", hc.HalfCarParams()),
    (hc.QuarterCar(hc.QuarterCarParams(), hc.conventional()), "strut", None),
    (hc.HalfCarParams(), "ms", 1.0),
])
def test_values_are_frozen(obj, attr, value):
    with pytest.raises(AttributeError):
        setattr(obj, attr, value)
    with pytest.raises(AttributeError):
        delattr(obj, attr)


def test_a_kept_strut_cannot_make_system_and_matrices_disagree():
    k = hc.Spring(22e3)
    car = hc.QuarterCar(hc.QuarterCarParams(), k | hc.Damper(1100))
    before = hc.frf_peak(car.system())
    with pytest.raises(AttributeError):
        k.value = 80e3
    assert hc.frf_peak(car.system()) == before
    assert hc.frf_peak(car)[0] == pytest.approx(before[0], rel=1e-9)


def test_arrays_are_read_only_copies():
    a = np.array([1e4, 2e4])
    s = hc.Spring(a)
    a[0] = 9.0
    assert s.value[0] == 1e4
    with pytest.raises(ValueError):
        s.value[0] = 5.0
    ms = np.array([600.0, 700.0])
    p = hc.HalfCarParams(ms=ms)
    ms[0] = 1.0
    assert p.ms[0] == 600.0
    with pytest.raises(ValueError):
        p.ms[0] = 5.0
    back = pickle.loads(pickle.dumps(p))
    with pytest.raises(ValueError):
        back.ms[0] = 5.0


def test_value_equality_and_hash():
    assert hc.Spring(0.0) == hc.Spring(-0.0)
    assert hash(hc.Spring(0.0)) == hash(hc.Spring(-0.0))
    assert hc.Spring(1.0) != hc.Damper(1.0)
    assert hc.Spring(1.0) != hc.Spring(2.0)
    assert hc.Tire(2e5) != hc.Spring(2e5) | hc.Damper(0.0)      # a Tire is its own kind
    p1 = hc.HalfCarParams(ms=np.array([600., 700.]))
    p2 = hc.HalfCarParams(ms=np.array([600., 700.]))
    assert p1 == p2 and hash(p1) == hash(p2)
    assert p1 != hc.HalfCarParams(ms=np.array([600., 701.]))
    assert hc.HalfCarParams(ms=np.array([600., 700.])) != hc.HalfCarParams(ms=600.0)
    assert hc.paper_model() == hc.paper_model()
    assert hc.paper_model() != hc.paper_model(b=100.0)
    assert len({hc.paper_model(), hc.paper_model(), hc.paper_model("conventional")}) == 2
    S, D, In = hc.Spring, hc.Damper, hc.Inerter
    assert hc.paper_isd() == S(22e3) | ((S(10e3) | D(1100)) + In(220))


def test_network_module_does_not_import_elements():
    import ast
    import inspect

    import halfcar_isd.networks.oneport as net

    tree = ast.parse(inspect.getsource(net))
    imported = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert "elements" not in imported and not any("elements" in (m or "") for m in imported)
