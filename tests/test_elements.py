"""Elements, one-port algebra, validation messages."""

import numpy as np
import pytest

import halfcar_isd as hc
from halfcar_isd import Damper, Inerter, Parallel, Series, Spring, Tire


def _Y(net, s):
    """Evaluate an admittance at complex s via the python-control transfer function."""
    tf = net.admittance()
    return complex(tf(s))


def test_paper_strut_repr():
    strut = Spring(22e3) | ((Spring(10e3) | Damper(1100)) + Inerter(220))
    assert repr(strut) == (
        "Spring(k=22000) | ((Spring(k=10000) | Damper(c=1100)) + Inerter(b=220))"
    )
    assert repr(hc.layouts.paper_isd(k1=22e3, k2=10e3, c=1100, b=220)) == repr(strut)
    assert repr(hc.layouts.conventional(k=22e3, c=1100)) == "Spring(k=22000) | Damper(c=1100)"


@pytest.mark.parametrize(
    ("element", "expected"),
    [(Spring(3e4), lambda s: 3e4 / s), (Damper(800), lambda s: 800.0),
     (Inerter(120), lambda s: 120 * s), (Tire(2e5, 50), lambda s: 2e5 / s + 50)],
)
def test_element_admittance(element, expected):
    for s in (0.3j, 2.0 + 5j, 40j):
        assert _Y(element, s) == pytest.approx(expected(s), rel=1e-12)


def test_series_parallel_algebra_against_hand_formula():
    k1, k2, c, b = 22e3, 10e3, 1100.0, 220.0
    strut = Spring(k1) | ((Spring(k2) | Damper(c)) + Inerter(b))
    for s in (0.5j, 3j, 1 + 7j, 30j):
        branch = 1.0 / (1.0 / (k2 / s + c) + 1.0 / (b * s))
        assert _Y(strut, s) == pytest.approx(k1 / s + branch, rel=1e-10)


def test_operators_build_flat_connections():
    a, b_, c = Spring(1.0), Damper(2.0), Inerter(3.0)
    assert isinstance(a + b_, Series) and isinstance(a | b_, Parallel)
    assert (a | b_ | c).children == (a, b_, c)
    assert (a + b_ + c).children == (a, b_, c)
    assert ((a | b_) + c).children[0] == (a | b_)


def test_open_elements_vanish():
    k1 = 22e3
    strut = Spring(k1) | ((Spring(10e3) | Damper(1100)) + Inerter(0))
    assert strut.simplify() == Spring(k1)
    tf = strut.admittance()
    np.testing.assert_allclose(tf.num_array[0, 0], [k1])
    np.testing.assert_allclose(tf.den_array[0, 0], [1.0, 0.0])
    assert (Spring(1.0) + Damper(0)).simplify() is None
    assert (Damper(0) | Damper(0)).simplify() is None
    assert (Spring(1e3) | Spring(2e3)).simplify() == Spring(3e3)
    assert (Damper(1e3) + Damper(1e3)).simplify() == Damper(500.0)


def test_zero_element_gives_same_system_without_extra_states():
    with_open = hc.HalfCar(front=Spring(22e3) | ((Spring(1e4) | Damper(1100)) + Inerter(0)),
                           rear=Spring(22e3) | Damper(0)).system()
    plain = hc.HalfCar(front=Spring(22e3), rear=Spring(22e3)).system()
    assert with_open.nstates == plain.nstates == 8
    for M in ("A", "B", "C", "D"):
        np.testing.assert_allclose(getattr(with_open, M), getattr(plain, M), atol=1e-6)
    mck = hc.HalfCar(front=Spring(22e3) | (Damper(1100) + Inerter(0)),
                     rear=Spring(22e3)).matrices()
    assert mck.dofs == ("zs", "theta", "zu_f", "zu_r")


@pytest.mark.parametrize(
    ("factory", "match"),
    [
        (lambda: Spring(-1), r"stiffness k must be >= 0 N/m; got -1"),
        (lambda: Damper(-1), r"damping c must be >= 0 N s/m; got -1"),
        (lambda: Inerter(-5), r"inertance b must be >= 0 kg; got -5"),
        (lambda: Spring(np.nan), r"stiffness k must be finite \(N/m\); got nan"),
        (lambda: Damper(np.inf), r"damping c must be finite \(N s/m\); got inf"),
        (lambda: Inerter([1.0, -2.0]), r"inertance b must be >= 0 kg; got \[ 1. -2.\]"),
        (lambda: Tire(-1), r"stiffness k must be >= 0 N/m"),
        (lambda: Tire(1e5, c=-3), r"damping c must be >= 0 N s/m; got -3"),
    ],
)
def test_element_value_errors(factory, match):
    with pytest.raises(ValueError, match=match):
        factory()


@pytest.mark.parametrize("bad", ["10", None, True, 1 + 2j, [1, "a"]])
def test_element_type_errors(bad):
    with pytest.raises(TypeError, match=r"stiffness k must be a real number in N/m"):
        Spring(bad)


def test_unknown_keyword_and_bad_operands():
    with pytest.raises(TypeError, match="unexpected keyword"):
        Spring(kk=1.0)
    with pytest.raises(TypeError):
        Spring(1.0) + 3.0
    with pytest.raises(TypeError, match="connects OnePort objects"):
        Series(Spring(1.0), "damper")
    with pytest.raises(TypeError, match="at least two"):
        Parallel(Spring(1.0))


def test_array_values_broadcast_but_admittance_needs_scalars():
    s = Spring(np.array([1e3, 2e3])) | Damper(10.0)
    assert not s.is_scalar
    with pytest.raises(ValueError, match="scalar element values"):
        s.admittance()


def test_tire_is_spring_parallel_damper():
    t = Tire(2e5, 100)
    assert repr(t) == "Tire(k=200000, c=100)"
    assert t.k == 2e5 and t.c == 100
    assert repr(Spring(1.0) | Tire(2.0)) == "Spring(k=1) | Tire(k=2, c=0)"
    assert _Y(t, 3j) == pytest.approx(_Y(Spring(2e5) | Damper(100), 3j))
