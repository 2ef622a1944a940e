r"""Exact polynomial arithmetic over the rationals (private helpers).

Floating-point numbers are rationals (``float.as_integer_ratio``), so a rational
function with float coefficients, or built from float element values, can be handled
without rounding. Two representations:

* integer polynomials (lists of ``int``, lowest power first) for the admittance of a
  network (:meth:`halfcar_isd.networks.oneport.OnePort.admittance`): products and sums stay
  integral, a common factor is found by a modular test (one Euclid run modulo a large
  prime proves that two polynomials are coprime) and, where that test cannot prove it,
  removed by an exact primitive remainder sequence;
* polynomials with :class:`fractions.Fraction` coefficients for the decisions of
  :func:`halfcar_isd.control.is_positive_real`: Euclid, square-free parts, Sturm
  sequences and Tarski queries (signs of a polynomial at the real roots of another),
  the Routh array.

The zero polynomial is the empty list.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

# ----------------------------------------------------------------------- common ---------


def trim(p):
    """Drop zero coefficients of the highest powers (a new list)."""
    p = list(p)
    while p and p[-1] == 0:
        p.pop()
    return p


def degree(p):
    """Degree (-1 for the zero polynomial)."""
    return len(trim(p)) - 1


def add(p, q):
    n = max(len(p), len(q))
    return trim([(p[i] if i < len(p) else 0) + (q[i] if i < len(q) else 0) for i in range(n)])


def sub(p, q):
    return add(p, [-c for c in q])


def mul(p, q):
    if not p or not q:
        return []
    out = [0] * (len(p) + len(q) - 1)
    for i, a in enumerate(p):
        if a:
            for j, b in enumerate(q):
                out[i + j] += a * b
    return trim(out)


def scale(p, c):
    return trim([c * a for a in p])


def deriv(p):
    return trim([i * p[i] for i in range(1, len(p))])


def reflect(p):
    """Coefficients of :math:`p(-s)`."""
    return [-c if i % 2 else c for i, c in enumerate(p)]


def evaluate(p, x):
    v = 0
    for c in reversed(p):
        v = v * x + c
    return v


def lowest_power(p):
    """Multiplicity of the root :math:`s = 0` (0 for ``p(0) != 0``)."""
    for i, c in enumerate(p):
        if c != 0:
            return i
    return 0


def from_floats(coeffs):
    """Exact :class:`~fractions.Fraction` coefficients, lowest power first, from a
    sequence given highest power first (floats, ints or rationals)."""
    return trim([Fraction(c) for c in reversed(list(coeffs))])


def det(A):
    """Determinant of a square matrix of rationals (lists of rows; exact elimination)."""
    A = [list(row) for row in A]
    n, d = len(A), Fraction(1)
    for c in range(n):
        piv = next((i for i in range(c, n) if A[i][c] != 0), None)
        if piv is None:
            return Fraction(0)
        if piv != c:
            A[c], A[piv], d = A[piv], A[c], -d
        d *= A[c][c]
        for i in range(c + 1, n):
            f = A[i][c] / A[c][c]
            if f:
                A[i] = [x - f * y for x, y in zip(A[i], A[c], strict=True)]
    return d


def through_integers(values):
    """The polynomial of degree ``< len(values)`` taking ``values[k]`` at ``s = k``
    (Newton's divided differences, exact; lowest power first, trimmed)."""
    n = len(values)
    coef = [Fraction(v) for v in values]
    for j in range(1, n):
        for i in range(n - 1, j - 1, -1):
            coef[i] = (coef[i] - coef[i - 1]) / j
    out, basis = [Fraction(0)] * n, [Fraction(1)]
    for j in range(n):
        for k, b in enumerate(basis):
            out[k] += coef[j] * b
        basis = [Fraction(0)] + basis                # basis * (s - j)
        for k in range(len(basis) - 1):
            basis[k] -= j * basis[k + 1]
    return trim(out)


# ----------------------------------------------------------- integer polynomials --------


def content(p):
    g = 0
    for c in p:
        g = math.gcd(g, c)
        if g == 1:
            break
    return g


def primitive(p):
    """Primitive part with a positive leading coefficient."""
    p = trim(p)
    if not p:
        return []
    g = content(p)
    if p[-1] < 0:
        g = -g
    return [c // g for c in p]


def _prem(a, b):
    """Pseudo-remainder of integer polynomials: ``lc(b)^(da-db+1) a mod b``."""
    a, db, lb = list(a), len(b) - 1, b[-1]
    while len(a) - 1 >= db and a:
        k, la = len(a) - 1 - db, a[-1]
        a = [lb * c for c in a]
        for i, c in enumerate(b):
            a[i + k] -= la * c
        a = trim(a)
    return a


def gcd_int(a, b):
    """Greatest common divisor of two integer polynomials (primitive, positive leading
    coefficient), by the primitive remainder sequence (exact)."""
    a, b = primitive(a), primitive(b)
    if len(a) < len(b):
        a, b = b, a
    while b:
        a, b = b, primitive(_prem(a, b))
    return a


def divexact_int(a, b):
    """``a / b`` for integer polynomials where ``b`` divides ``a`` exactly and is
    primitive (the quotient is then integral, Gauss's lemma)."""
    a = list(a)
    db, lb = len(b) - 1, b[-1]
    q = [0] * max(len(a) - db, 0)
    for k in range(len(a) - 1 - db, -1, -1):
        c, r = divmod(a[k + db], lb)
        if r:
            raise ArithmeticError("inexact polynomial division")
        q[k] = c
        if c:
            for i, bc in enumerate(b):
                a[i + k] -= c * bc
    if any(a[:db]):
        raise ArithmeticError("inexact polynomial division")
    return trim(q)


_PRIMES = (2**61 - 1, 2**89 - 1, 2**107 - 1, 2**127 - 1)


def _degree_gcd_mod(a, b, prime):
    """Degree of ``gcd(a, b)`` modulo ``prime``, or ``None`` when the prime divides a
    leading coefficient (then it says nothing about the rational gcd)."""
    if a[-1] % prime == 0 or b[-1] % prime == 0:
        return None
    a, b = [c % prime for c in a], [c % prime for c in b]
    if len(a) < len(b):
        a, b = b, a
    while True:
        b = trim(b)
        if not b:
            return len(a) - 1
        if len(b) == 1:
            return 0
        inv = pow(b[-1], -1, prime)
        a = trim(a)
        while len(a) >= len(b):
            f, k = a[-1] * inv % prime, len(a) - len(b)
            for i, c in enumerate(b):
                a[i + k] = (a[i + k] - f * c) % prime
            a = trim(a)
        a, b = b, a


def coprime(a, b):
    """True if two nonzero integer polynomials have no common factor of positive degree.

    A gcd of degree 0 modulo a prime that does not divide the leading coefficients proves
    coprimality over the rationals; otherwise the exact gcd decides.
    """
    a, b = trim(a), trim(b)
    if len(a) == 1 or len(b) == 1:
        return True
    if a[0] == 0 and b[0] == 0:
        return False
    for prime in _PRIMES:
        d = _degree_gcd_mod(a, b, prime)
        if d == 0:
            return True
        if d is not None:
            break
    return len(gcd_int(a, b)) == 1


def reduce_int(num, den):
    """Cancel every common factor of an integer rational function ``num / den``.

    Returns ``(num, den)`` in lowest terms: no common polynomial factor, no common
    integer content, positive leading coefficient of ``den``; ``([], [1])`` for zero.
    """
    num, den = trim(num), trim(den)
    if not den:
        raise ZeroDivisionError("zero denominator")
    if not num:
        return [], [1]
    k = min(lowest_power(num), lowest_power(den))     # common powers of s, exactly
    num, den = num[k:], den[k:]
    if not coprime(num, den):
        g = gcd_int(num, den)
        num, den = divexact_int(num, g), divexact_int(den, g)
    c = math.gcd(content(num), content(den))
    if den[-1] < 0:
        c = -c
    return [x // c for x in num], [x // c for x in den]


# ------------------------------------------------------ rational-coefficient polys ------


def monic(p):
    p = trim(p)
    return [c / p[-1] for c in p] if p else []


def divmod_q(a, b):
    """Quotient and remainder over the rationals (``b`` nonzero)."""
    a, b = [Fraction(c) for c in trim(a)], trim(b)
    db, lb = len(b) - 1, Fraction(b[-1])
    q = [Fraction(0)] * max(len(a) - db, 0)
    while len(a) - 1 >= db and a:
        k = len(a) - 1 - db
        f = a[-1] / lb
        q[k] = f
        for i, c in enumerate(b):
            a[i + k] -= f * c
        a = trim(a)
    return trim(q), a


def gcd_q(a, b):
    """Monic greatest common divisor over the rationals (Euclid)."""
    a, b = monic(a), monic(b)
    while b:
        a, b = b, monic(divmod_q(a, b)[1])
    return a


def inverse_mod(a, m):
    """``u`` with ``u a = 1 (mod m)`` for coprime ``a``, ``m`` (extended Euclid)."""
    r0, r1 = trim(m), divmod_q(a, m)[1]
    u0, u1 = [], [Fraction(1)]
    while len(r1) > 1:
        q, r = divmod_q(r0, r1)
        r0, r1 = r1, r
        u0, u1 = u1, sub(u0, mul(q, u1))
    if not r1:
        raise ZeroDivisionError("not coprime")
    return divmod_q(scale(u1, 1 / Fraction(r1[0])), m)[1]


def squarefree(p):
    """The product of the distinct irreducible factors of ``p`` (monic)."""
    g = gcd_q(p, deriv(p))
    return monic(divmod_q(p, g)[0]) if len(g) > 1 else monic(p)


def odd_multiplicity_part(p):
    """Monic product of the factors of ``p`` of odd multiplicity (Yun's decomposition):
    the real roots where ``p`` changes sign."""
    p = monic(p)
    if len(p) <= 1:
        return [Fraction(1)]
    out = [Fraction(1)]
    a = gcd_q(p, deriv(p))
    b = divmod_q(p, a)[0]
    c = divmod_q(deriv(p), a)[0]
    d = sub(c, deriv(b))
    i = 1
    while len(b) > 1:
        g = gcd_q(b, d)
        if i % 2 == 1 and len(g) > 1:
            out = mul(out, g)
        b = divmod_q(b, g)[0]
        c = divmod_q(d, g)[0]
        d = sub(c, deriv(b))
        i += 1
    return monic(out)


def _sign(x):
    return (x > 0) - (x < 0)


def _sign_at(p, x):
    """Sign of ``p`` at ``x`` (a rational, or ``+-inf`` as float)."""
    p = trim(p)
    if not p:
        return 0
    if x == math.inf:
        return _sign(p[-1])
    if x == -math.inf:
        return _sign(p[-1]) * (-1) ** (len(p) - 1)
    return _sign(evaluate(p, x))


def signed_remainders(a, b):
    """Signed remainder sequence :math:`a, b, -\\mathrm{rem}(a, b), \\dots` (each term
    scaled by a positive number)."""
    seq = [trim(a)]
    b = trim(b)
    while b:
        seq.append(b)
        r = divmod_q(seq[-2], b)[1]
        if r:
            lc = abs(r[-1])
            r = [-c / lc for c in r]
        b = r
    return seq


def _variations(seq, x):
    signs = [s for s in (_sign_at(p, x) for p in seq) if s != 0]
    return sum(1 for u, v in itertools.pairwise(signs) if u != v)


def count_real_roots(p, lo=-math.inf, hi=math.inf):
    """Number of distinct real roots of ``p`` in ``(lo, hi]`` (Sturm; ``p`` nonzero)."""
    seq = signed_remainders(p, deriv(p))
    return _variations(seq, lo) - _variations(seq, hi)


def tarski_query(q, p):
    r""":math:`\#\{x: p(x) = 0, q(x) > 0\} - \#\{x: p(x) = 0, q(x) < 0\}` over the real
    roots of ``p`` (Sturm-Tarski: the sign variations of the signed remainder sequence
    of :math:`p, p'q` between :math:`-\infty` and :math:`+\infty`)."""
    seq = signed_remainders(p, mul(deriv(p), q))
    return _variations(seq, -math.inf) - _variations(seq, math.inf)


def is_hurwitz(p):
    """True if every root of ``p`` lies in the open left half plane (exact Routh array:
    every first-column entry nonzero and of one sign)."""
    p = trim(p)
    n = len(p) - 1
    if n <= 0:
        return True
    desc = [Fraction(c) for c in reversed(p)]
    r0, r1 = desc[0::2], desc[1::2]
    s = _sign(desc[0])
    for _ in range(n):
        if not r1 or r1[0] == 0 or _sign(r1[0]) != s:
            return False
        nxt = []
        for i in range(len(r0) - 1):
            b = r1[i + 1] if i + 1 < len(r1) else 0
            nxt.append(r0[i + 1] - r0[0] * b / r1[0])
        r0, r1 = r1, nxt
    return True


def root_bound(p):
    """Cauchy bound: every root of ``p`` has modulus below it (a rational)."""
    p = trim(p)
    lc = abs(Fraction(p[-1]))
    return 1 + max((abs(Fraction(c)) / lc for c in p[:-1]), default=Fraction(0))


def positive_root_intervals(p, rel=Fraction(1, 10**6)):
    """Disjoint intervals ``[(lo, hi), ...]``, each holding one distinct root of ``p`` in
    ``(0, inf)``, narrowed to ``hi - lo <= rel * hi`` (exact bisection on Sturm counts)."""
    p = trim(p)
    if len(p) <= 1:
        return []
    seq = signed_remainders(p, deriv(p))

    def count(a, b):
        return _variations(seq, a) - _variations(seq, b)

    out, todo = [], [(Fraction(0), root_bound(p))]
    while todo:
        a, b = todo.pop()
        n = count(a, b)
        if n == 0:
            continue
        if n == 1 and b - a <= rel * b:
            out.append((a, b))
            continue
        m = (a + b) / 2
        todo += [(m, b), (a, m)]
    return sorted(out)


def jw_parts(p):
    """Real and imaginary parts of :math:`p(j\\omega)` as polynomials in :math:`\\omega`."""
    re, im = [0] * len(p), [0] * len(p)
    for k, c in enumerate(p):
        sgn = 1 if k % 4 in (0, 1) else -1
        (re if k % 2 == 0 else im)[k] = sgn * c
    return trim(re), trim(im)
