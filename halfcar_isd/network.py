r"""Mechanical one-port networks: series and parallel connections.

A *one-port* is a two-terminal mechanical element or network. Its
**admittance** is the force it transmits per unit relative velocity of its
terminals, :math:`Y(s) = F(s) / V(s)` (force-current analogy: force ~
current, velocity ~ voltage):

=============  ==================  ==============
element        law                 :math:`Y(s)`
=============  ==================  ==============
spring ``k``   :math:`F = k x`     :math:`k/s`
damper ``c``   :math:`F = c v`     :math:`c`
inerter ``b``  :math:`F = b a`     :math:`b s`
=============  ==================  ==============

Composition follows lcapy's one-port algebra:

* ``a + b`` -- **series**: the same force flows through both, impedances
  :math:`Z = 1/Y` add, :math:`Y = (Y_a^{-1} + Y_b^{-1})^{-1}`;
* ``a | b`` -- **parallel**: both see the same relative velocity,
  admittances add, :math:`Y = Y_a + Y_b`.

In a series chain the first child is attached to the *upper* terminal (the
body) and the last to the *lower* one (the wheel); each junction is an
internal node with its own coordinate in the direct ``M, C, K`` assembly.

A zero-valued element is an **open connection** (it transmits no force): a
network containing one behaves exactly as the network without it.
"""

from __future__ import annotations

import numpy as np

from ._frozen import Frozen

__all__ = ["OnePort", "Parallel", "Series"]


# --- rational functions in s as (num, den) coefficient arrays, highest power first ---------


def _trim(p):
    p = np.atleast_1d(np.asarray(p, dtype=float))
    nz = np.flatnonzero(p)
    return p[nz[0]:] if nz.size else np.zeros(1)


def _is_zero(p):
    return not np.any(p)


def _normalize(num, den):
    """Cancel common powers of s exactly and make ``den`` monic."""
    num, den = _trim(num), _trim(den)
    if _is_zero(num):
        return np.zeros(1), np.ones(1)
    while num.size > 1 and den.size > 1 and num[-1] == 0 and den[-1] == 0:
        num, den = num[:-1], den[:-1]
    lead = den[0]
    return num / lead, den / lead


def _same(p, q):
    return p.shape == q.shape and np.allclose(p, q, rtol=1e-13, atol=0.0)


def _group(parts, key):
    """Merge parts whose ``key`` polynomial (0: num, 1: den) is identical.

    Identical denominators in parallel (identical numerators in series) would
    otherwise create an exact pole/zero cancellation, i.e. a non-minimal state.
    """
    groups = []
    for n, d in parts:
        n, d = _trim(n), _trim(d)
        for g in groups:
            if key == 1 and _same(g[1], d):
                g[0] = np.polyadd(g[0], n)
                break
            if key == 0 and _same(g[0], n):
                g[1] = np.polyadd(g[1], d)
                break
        else:
            groups.append([n, d])
    return groups


def _rat_parallel(parts):
    num, den = np.zeros(1), np.ones(1)
    for n, d in _group(parts, key=1):
        num = np.polyadd(np.polymul(num, d), np.polymul(n, den))
        den = np.polymul(den, d)
        num, den = _normalize(num, den)
    return num, den


def _rat_series(parts):
    # Y = 1 / sum(D_i / N_i); an open (N_i = 0) child opens the chain.
    if any(_is_zero(n) for n, _ in parts):
        return np.zeros(1), np.ones(1)
    znum, zden = np.zeros(1), np.ones(1)  # impedance accumulator Z = znum / zden
    for n, d in _group(parts, key=0):
        znum = np.polyadd(np.polymul(znum, n), np.polymul(d, zden))
        zden = np.polymul(zden, n)
        zden, znum = _normalize(zden, znum)  # normalise the admittance zden / znum
    return _normalize(zden, znum)


def _cancel(num, den, rtol=1e-9):
    """Cancel pole/zero pairs that coincide to ``rtol`` (relative to their modulus).

    The tolerance is tight on purpose: distinct but close pairs are physical (a
    lightly coupled resonance) and must be kept; exact coincidences are already
    avoided structurally by :func:`_group`.
    """
    zeros, poles = list(np.roots(num)), list(np.roots(den))
    if not zeros or not poles:
        return num, den
    kept = []
    for z in zeros:
        dist = [abs(z - p) for p in poles]
        i = int(np.argmin(dist))
        if dist[i] <= rtol * max(abs(z), 1.0):
            poles.pop(i)
        else:
            kept.append(z)
    if len(kept) == len(zeros):
        return num, den
    gain = num[0] / den[0]
    return gain * np.real(np.poly(kept)), np.real(np.poly(poles))


class OnePort(Frozen):
    """Base class of every two-terminal mechanical element and network.

    Subclasses are :class:`~halfcar_isd.Spring`, :class:`~halfcar_isd.Damper`,
    :class:`~halfcar_isd.Inerter`, :class:`~halfcar_isd.Tire`,
    :class:`Series` and :class:`Parallel`.

    One-ports are immutable values (:mod:`halfcar_isd._frozen`): validated once, equal
    and hashed by value, picklable.

    Examples
    --------
    >>> from halfcar_isd import Spring, Damper
    >>> Spring(1e3) | Damper(10) == Spring(1e3) | Damper(10)
    True
    >>> Spring(1e3).value = 5
    Traceback (most recent call last):
    ...
    AttributeError: Spring is immutable (cannot set 'value'); build a new one instead
    """

    __slots__ = ()
    #: True for the primitive elements (spring, damper, inerter)
    is_element = False
    #: True for networks printed without parentheses (a Tire)
    _atomic = False

    # -- algebra -----------------------------------------------------------------------------
    def __add__(self, other):
        if not isinstance(other, OnePort):
            return NotImplemented
        return Series(self, other)

    def __or__(self, other):
        if not isinstance(other, OnePort):
            return NotImplemented
        return Parallel(self, other)

    # -- structure ---------------------------------------------------------------------------
    def leaves(self):
        """Iterate over the primitive elements (springs, dampers, inerters)."""
        raise NotImplementedError

    @property
    def is_scalar(self):
        """True when every element value is a scalar (needed for state-space systems)."""
        return all(np.ndim(e.value) == 0 for e in self.leaves())

    def simplify(self):
        """Return an equivalent, reduced network, or ``None`` for an open connection.

        Zero-valued elements are removed (an open element opens its series chain and
        vanishes from a parallel group); springs, dampers and inerters of one kind that
        sit directly in parallel are summed, those directly in series are combined
        harmonically (:math:`1/k = 1/k_1 + 1/k_2`). Requires scalar values.

        Examples
        --------
        >>> from halfcar_isd import Spring, Damper, Inerter
        >>> (Spring(1e3) | Spring(2e3) | Damper(0)).simplify()
        Spring(k=3000)
        >>> print(((Spring(10e3) | Damper(1100)) + Inerter(0)).simplify())
        None
        """
        raise NotImplementedError

    def _rational(self):
        raise NotImplementedError

    def static_stiffness(self):
        r"""Static stiffness :math:`k_0 = \lim_{s \to 0} s\,Y(s)`, N/m.

        Exact by the network's structure: a spring gives ``k``, a damper or an inerter
        0; parallel branches add; a series chain is 0 as soon as one of its links is
        (a damper creeps, an inerter has no stiffness), else the harmonic sum. A strut
        with ``k0 = 0`` carries no static load: mounted alone between a body and a
        wheel, it leaves the body unsupported.

        Examples
        --------
        >>> from halfcar_isd import Spring, Damper, Inerter
        >>> float((Spring(2e4) | Damper(1e3)).static_stiffness())
        20000.0
        >>> float(((Spring(2e4) | Damper(1e3)) + Inerter(50)).static_stiffness())
        0.0
        >>> float((Spring(2e4) + Spring(2e4)).static_stiffness())
        10000.0
        """
        raise NotImplementedError

    def admittance(self, name=None):
        r"""Admittance :math:`Y(s) = F(s)/V(s)` as a :class:`control.TransferFunction`.

        Force transmitted per unit relative velocity of the terminals (N s/m), with
        named signals: input ``'v'`` (relative velocity, m/s), output ``'F'`` (force,
        N); ``name`` names the system (default: python-control's ``sys[k]``). The
        result may be improper (a parallel inerter gives a pole at infinity,
        :math:`Y \to b_\infty s`). Exact common factors of :math:`s` are cancelled,
        identical sub-denominators are merged, and pole/zero pairs that coincide to
        1e-9 are cancelled, so that the realisation is minimal.

        Examples
        --------
        >>> from halfcar_isd import Spring, Damper, Inerter
        >>> Y = (Spring(2e4) | Damper(1e3)).admittance()
        >>> Y.num_array[0, 0], Y.den_array[0, 0]
        (array([ 1000., 20000.]), array([1., 0.]))
        >>> Y.input_labels, Y.output_labels
        (['v'], ['F'])
        """
        import control as ct

        self._require_scalar("admittance()")
        reduced = self.simplify()
        labels = dict(inputs="v", outputs="F")
        if name is not None:
            labels["name"] = name
        if reduced is None:
            return ct.tf([0.0], [1.0], **labels)
        num, den = _cancel(*reduced._rational())
        return ct.tf(num, den, **labels)

    def _require_scalar(self, what):
        if not self.is_scalar:
            raise ValueError(
                f"{what} needs scalar element values; this network holds arrays "
                "(use the direct M, C, K path for grids)"
            )

    # -- presentation ------------------------------------------------------------------------
    def _repr_child(self, child):
        text = repr(child)
        return f"({text})" if isinstance(child, (Series, Parallel)) and not _is_atomic(
            child) else text

    def __str__(self):
        return repr(self)


def _is_atomic(obj):
    return obj._atomic


class _Connection(OnePort):
    __slots__ = ("children",)
    _symbol = "?"

    def __init__(self, *children):
        if len(children) < 2:
            raise TypeError(f"{type(self).__name__} needs at least two one-ports")
        flat = []
        for child in children:
            if not isinstance(child, OnePort):
                raise TypeError(
                    f"{type(self).__name__} connects OnePort objects; got {child!r}"
                )
            if type(child) is type(self):
                flat.extend(child.children)
            else:
                flat.append(child)
        self._set(children=tuple(flat))

    def _args(self):
        return self.children

    def leaves(self):
        for child in self.children:
            yield from child.leaves()

    def __repr__(self):
        return f" {self._symbol} ".join(self._repr_child(c) for c in self.children)

    def _simplified_children(self):
        self._require_scalar("simplify()")
        return [c.simplify() for c in self.children]


class Series(_Connection):
    """Series connection: the same force through every child, impedances add.

    ``Series(a, b)`` is ``a + b``. The first child touches the upper terminal.

    Examples
    --------
    >>> from halfcar_isd import Spring, Inerter
    >>> Spring(1e4) + Inerter(100)
    Spring(k=10000) + Inerter(b=100)
    """

    __slots__ = ()
    _symbol = "+"

    def simplify(self):
        kids = self._simplified_children()
        if any(k is None for k in kids):
            return None
        merged = []
        for k in kids:
            prev = merged[-1] if merged else None
            if (k.is_element and prev is not None and prev.is_element
                    and type(k) is type(prev)):
                merged[-1] = type(k)(prev.value * k.value / (prev.value + k.value))
            else:
                merged.append(k)
        return merged[0] if len(merged) == 1 else Series(*merged)

    def _rational(self):
        return _rat_series([c._rational() for c in self.children])

    def static_stiffness(self):
        ks = np.broadcast_arrays(*(np.asarray(c.static_stiffness(), dtype=float)
                                   for c in self.children))
        zero = np.any([k == 0 for k in ks], axis=0)
        with np.errstate(divide="ignore"):
            inv = sum(1.0 / k for k in ks)
            k0 = np.where(zero, 0.0, 1.0 / np.where(zero, 1.0, inv))
        return float(k0) if np.ndim(k0) == 0 else k0


class Parallel(_Connection):
    """Parallel connection: the same relative velocity across every child, admittances add.

    ``Parallel(a, b)`` is ``a | b``.

    Examples
    --------
    >>> from halfcar_isd import Spring, Damper
    >>> Spring(2.2e4) | Damper(1100)
    Spring(k=22000) | Damper(c=1100)
    """

    __slots__ = ()
    _symbol = "|"

    def simplify(self):
        kids = [k for k in self._simplified_children() if k is not None]
        sums, others = {}, []
        for k in kids:
            if type(k) in (Parallel,):
                others.extend(k.children)
            elif k.is_element:
                sums[type(k)] = sums.get(type(k), 0.0) + k.value
            else:
                others.append(k)
        merged = [cls(v) for cls, v in sums.items()] + others
        if not merged:
            return None
        return merged[0] if len(merged) == 1 else Parallel(*merged)

    def _rational(self):
        return _rat_parallel([c._rational() for c in self.children])

    def static_stiffness(self):
        return sum(c.static_stiffness() for c in self.children)
