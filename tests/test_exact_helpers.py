"""The rational-arithmetic helpers of ``halfcar_isd._base.exact`` against independent sides
(numpy's float determinant, a polynomial given by its coefficients)."""

from fractions import Fraction

import numpy as np
import pytest

from halfcar_isd._base import exact


@pytest.mark.parametrize("seed", range(5))
def test_det_matches_float_determinant(seed):
    rng = np.random.default_rng(seed)
    A = rng.integers(-9, 10, (5, 5))
    got = exact.det([[Fraction(int(v)) for v in row] for row in A])
    assert got.denominator == 1
    assert float(got) == pytest.approx(np.linalg.det(A), abs=1e-6)


def test_det_of_a_singular_matrix_is_exactly_zero():
    A = [[Fraction(1), Fraction(2)], [Fraction(1, 3), Fraction(2, 3)]]
    assert exact.det(A) == 0
    # a zero pivot column is swapped, not divided by
    assert exact.det([[Fraction(0), Fraction(1)], [Fraction(1), Fraction(0)]]) == -1


def test_through_integers_recovers_the_polynomial():
    p = [Fraction(3), Fraction(0), Fraction(-1, 7), Fraction(5, 2)]     # 3 - s^2/7 + 5 s^3/2
    values = [exact.evaluate(p, k) for k in range(6)]                  # more nodes than needed
    assert exact.through_integers(values) == p
    assert exact.through_integers([0, 0, 0]) == []
    assert exact.lowest_power(exact.through_integers([0, 1, 8, 27])) == 3   # s^3
