"""Hypothesis strategies for strut networks, vehicle models, channels and frequency ranges.

Shared by the differential harnesses (FRF peaks, stochastic RMS, ...). Everything a
strategy draws can be printed as exact, copy-pasteable Python (:func:`net_code`,
:meth:`VehicleSpec.code`), so that a falsifying example is a reproducer.

Value ranges (SI) span more than six orders of magnitude around realistic values:

========  ====================  ===============
element   range                 realistic
========  ====================  ===============
spring    1e1 .. 1e8 N/m        1e4 .. 1e5
damper    1e0 .. 1e7 N s/m      1e3
inerter   1e-2 .. 1e5 kg        1e1 .. 1e2
========  ====================  ===============

Values are log-uniform, rounded to 4 significant digits (readable reproducers), exactly
zero now and then (an open element), and sometimes drawn from a small pool so that
identical branches (symmetric, hidden modes) occur.

Typical use::

    from strategies import vehicle_specs, channels, omega_ranges

    @given(spec=vehicle_specs(), data=st.data())
    def test_something(spec, data):
        model = spec.build()
        inp, out = data.draw(channels(model))
        wmin, wmax = data.draw(omega_ranges())
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np
from hypothesis import strategies as st

import halfcar_isd as hc

__all__ = [
    "RANGES",
    "VehicleSpec",
    "chains",
    "channels",
    "dampers",
    "element_value",
    "elements",
    "half_car_params",
    "half_car_specs",
    "inerters",
    "ladders",
    "leaf_count",
    "log_uniform",
    "net_code",
    "networks",
    "omega_ranges",
    "quarter_car_params",
    "quarter_car_specs",
    "rebuild",
    "springs",
    "struts",
    "symmetric_networks",
    "vehicle_channels",
    "vehicle_specs",
]

#: (low, high) of the log-uniform ranges of each element kind, SI units
RANGES = {"k": (1e1, 1e8), "c": (1e0, 1e7), "b": (1e-2, 1e5)}
_REALISTIC = {"k": (1e4, 1e5), "c": (3e2, 3e3), "b": (1e1, 3e2)}
_CLASS = {"k": hc.Spring, "c": hc.Damper, "b": hc.Inerter}
_POOL = {"k": (1e4, 22e3, 1e5), "c": (1100.0, 3e3), "b": (50.0, 220.0)}


def _round(v, digits=4):
    if v == 0 or not math.isfinite(v):
        return v
    return float(f"{v:.{digits - 1}e}")


def log_uniform(lo, hi, digits=4):
    """Log-uniform floats in ``[lo, hi]`` rounded to ``digits`` significant digits."""
    a, b = math.log10(lo), math.log10(hi)
    return st.floats(a, b, allow_nan=False, allow_infinity=False).map(
        lambda e: min(max(_round(10.0**e, digits), lo), hi))


def element_value(kind, zero=True, realistic_weight=1, pool=True):
    """Values of one element kind (``'k'``, ``'c'`` or ``'b'``).

    Mixture: the full range (weight 3), the realistic range (``realistic_weight``),
    a small pool of repeated values (for symmetric networks) and, if ``zero``, 0.
    """
    lo, hi = RANGES[kind]
    parts = [log_uniform(lo, hi)] * 3 + [log_uniform(*_REALISTIC[kind])] * realistic_weight
    if pool:
        parts.append(st.sampled_from(_POOL[kind]))
    if zero:
        parts.append(st.just(0.0))
    return st.one_of(*parts)


def springs(zero=True):
    return element_value("k", zero).map(hc.Spring)


def dampers(zero=True):
    return element_value("c", zero).map(hc.Damper)


def inerters(zero=True):
    return element_value("b", zero).map(hc.Inerter)


def elements(zero=True, kinds="kcb"):
    """Any primitive element of the given kinds."""
    return st.one_of(*[{"k": springs, "c": dampers, "b": inerters}[k](zero) for k in kinds])


def _combine(children):
    return st.tuples(st.sampled_from(["+", "|"]), st.lists(children, min_size=2, max_size=3)
                     ).map(lambda t: _fold(t[0], t[1]))


def _fold(op, kids):
    net = kids[0]
    for k in kids[1:]:
        net = (net + k) if op == "+" else (net | k)
    return net


def chains(max_len=40, zero=True):
    """Deep alternating chains ``((((a + b) | c) + d) | e) ...`` or pure series chains."""
    def build(args):
        kind, leaves = args
        net = leaves[0]
        for i, leaf in enumerate(leaves[1:]):
            if kind == "series" or (kind == "alt" and i % 2 == 0):
                net = net + leaf
            elif kind == "alt-left":
                net = leaf + net if i % 2 == 0 else leaf | net
            else:
                net = net | leaf
        return net

    return st.tuples(st.sampled_from(["alt", "alt-left", "series"]),
                     st.lists(elements(zero), min_size=2, max_size=max_len)).map(build)


def ladders(max_rungs=12, zero=True):
    """Ladder networks ``k0 | (c1 + (k1 | (b2 + (...))))``: deep nesting, many nodes."""
    def build(leaves):
        net = leaves[-1]
        for i, leaf in enumerate(reversed(leaves[:-1])):
            net = (leaf | net) if i % 2 else (leaf + net)
        return net

    return st.lists(elements(zero), min_size=2, max_size=2 * max_rungs).map(build)


def symmetric_networks(zero=False):
    """Two identical branches in parallel, e.g. ``(b + k) | (b + k)``.

    The antisymmetric mode of the two internal nodes is invisible from the terminals
    (residue exactly 0) and undamped when the branch has no damper: a hidden mode.
    """
    branch = st.lists(elements(zero), min_size=2, max_size=3).map(lambda ls: _fold("+", ls))
    return st.tuples(branch, st.one_of(st.none(), elements(zero))).map(
        lambda t: (t[0] | t[0]) if t[1] is None else (t[0] | t[0] | t[1]))


def networks(max_leaves=40, zero=True, kinds="kcb"):
    """Random series-parallel networks of up to ``max_leaves`` elements."""
    return st.recursive(elements(zero, kinds), _combine, max_leaves=max_leaves)


def struts(max_leaves=40, zero=True):
    """Strut networks: random trees, deep chains, ladders, symmetric ones, and the
    paper's ISD layout with random values; half of the random ones get a parallel main
    spring (a strut normally carries the static load; the others may leave the body
    unsupported, which analyses must also handle)."""
    paper = st.tuples(element_value("k", False), element_value("k", False),
                      element_value("c", False), element_value("b", False)).map(
        lambda v: hc.Spring(v[0]) | ((hc.Spring(v[1]) | hc.Damper(v[2])) + hc.Inerter(v[3])))
    raw = st.one_of(networks(max_leaves, zero), networks(max_leaves, zero),
                    chains(max_leaves, zero), ladders(max(2, max_leaves // 3), zero),
                    symmetric_networks())
    supported = st.tuples(raw, element_value("k", False)).map(lambda t: t[0] | hc.Spring(t[1]))
    return st.one_of(raw, supported, paper)


def leaf_count(net):
    """Number of primitive elements of a network."""
    return 0 if net is None else sum(1 for _ in net.leaves())


# ------------------------------------------------------------------------- code printing ---
def _num(v):
    v = float(v)
    return repr(int(v)) + ".0" if v.is_integer() and abs(v) < 1e16 else repr(v)


def net_code(net, prefix="hc."):
    """Exact Python source of a network, e.g. ``(hc.Spring(22000.0) | hc.Damper(1100.0))``."""
    if net is None:
        return "None"
    if isinstance(net, hc.Tire):
        return f"{prefix}Tire({_num(net.k)}, {_num(net.c)})"
    if net.is_element:
        if np.ndim(net.value):
            return f"{prefix}{type(net).__name__}(np.array({np.asarray(net.value).tolist()!r}))"
        return f"{prefix}{type(net).__name__}({_num(net.value)})"
    op = " + " if isinstance(net, hc.Series) else " | "
    parts = []
    for c in net.children:
        text = net_code(c, prefix)
        parts.append(text if c.is_element or isinstance(c, hc.Tire) else f"({text})")
    return op.join(parts)


def rebuild(net, values):
    """The same network topology with new leaf values (in :meth:`leaves` order).

    Values may be numpy arrays (grids): used to build broadcasting map builders.
    """
    it = iter(values)

    def walk(n):
        if isinstance(n, hc.Tire):
            return hc.Tire(next(it), next(it))
        if n.is_element:
            return type(n)(next(it))
        kids = [walk(c) for c in n.children]
        return (hc.Series if isinstance(n, hc.Series) else hc.Parallel)(*kids)

    out = walk(net)
    return out


# ---------------------------------------------------------------------- vehicle params ---
def quarter_car_params(realistic=False):
    """Keyword dicts for :class:`halfcar_isd.QuarterCarParams`."""
    if realistic:
        ms, mu, kt = log_uniform(200, 600), log_uniform(25, 80), log_uniform(1e5, 4e5)
    else:
        ms, mu, kt = log_uniform(1e1, 1e4), log_uniform(1e0, 1e3), log_uniform(1e4, 1e7)
    ct = st.one_of(st.just(0.0), st.just(0.0), log_uniform(1e0, 1e4))
    return st.fixed_dictionaries({"ms": ms, "mu": mu, "kt": kt, "ct": ct})


def half_car_params(kind=None):
    """Keyword dicts for :class:`halfcar_isd.HalfCarParams`.

    ``kind``: ``'paper'`` (``js = ms lf lr``: two independent quarter cars, repeated
    eigenvalues when symmetric), ``'coupled'`` (independent ``js``), ``'default'``
    (Table 1) or ``None`` (any of them).
    """
    if kind is None:
        return st.one_of(half_car_params("paper"), half_car_params("coupled"),
                         half_car_params("default"))
    if kind == "default":
        return st.just({})
    ct = st.one_of(st.just(0.0), st.just(0.0), log_uniform(1e0, 1e4))
    base = st.fixed_dictionaries({
        "ms": log_uniform(1e2, 5e3), "mu_f": log_uniform(5.0, 500.0),
        "mu_r": st.one_of(st.just(None), log_uniform(5.0, 500.0)),
        "kt_f": log_uniform(3e4, 3e6), "kt_r": st.one_of(st.just(None), log_uniform(3e4, 3e6)),
        "ct_f": ct, "ct_r": ct, "lf": log_uniform(0.3, 3.0),
        "lr": st.one_of(st.just(None), log_uniform(0.3, 3.0)),
        "js_factor": log_uniform(0.2, 5.0)})

    def finish(d):
        d = dict(d)
        for k, ref in (("mu_r", "mu_f"), ("kt_r", "kt_f"), ("lr", "lf")):
            if d[k] is None:
                d[k] = d[ref]                       # symmetric car
        f = d.pop("js_factor")
        js = d["ms"] * d["lf"] * d["lr"]
        d["js"] = js if kind == "paper" else _round(js * f)
        return d

    return base.map(finish)


# -------------------------------------------------------------------------- vehicles ---
@dataclass(frozen=True)
class VehicleSpec:
    """A vehicle model description whose ``repr`` is exact Python source.

    Attributes
    ----------
    kind : {'quarter', 'half'}
    params : dict
        Keywords of ``QuarterCarParams`` / ``HalfCarParams``.
    struts : tuple
        ``(strut,)`` or ``(front, rear)`` one-ports (``None``: no strut).
    """

    kind: str
    params: dict = field(hash=False)
    struts: tuple

    def build(self, quiet=True):
        """The model (``quiet`` silences construction warnings, e.g. unsupported body)."""
        with warnings.catch_warnings():
            if quiet:
                warnings.simplefilter("ignore")
            if self.kind == "quarter":
                return hc.QuarterCar(hc.QuarterCarParams(**self.params), self.struts[0])
            return hc.HalfCar(hc.HalfCarParams(**self.params), *self.struts)

    def code(self):
        """Source that builds the model (``import halfcar_isd as hc`` assumed)."""
        args = ", ".join(f"{k}={_num(v)}" for k, v in self.params.items())
        if self.kind == "quarter":
            return f"hc.QuarterCar(hc.QuarterCarParams({args}), {net_code(self.struts[0])})"
        f, r = self.struts
        rear = "front" if r is f or r == f else net_code(r)
        if rear == "front":
            return (f"(lambda front: hc.HalfCar(hc.HalfCarParams({args}), front, front))"
                    f"({net_code(f)})")
        return f"hc.HalfCar(hc.HalfCarParams({args}), {net_code(f)}, {rear})"

    def __repr__(self):
        return self.code()

    @property
    def n_leaves(self):
        return sum(leaf_count(s) for s in self.struts)


def quarter_car_specs(strut=None, params=None):
    """:class:`VehicleSpec` of quarter cars (random struts and parameters by default)."""
    strut = struts() if strut is None else strut
    params = st.one_of(quarter_car_params(), quarter_car_params(True), st.just({})) \
        if params is None else params
    return st.tuples(params, strut).map(lambda t: VehicleSpec("quarter", t[0], (t[1],)))


def half_car_specs(strut=None, params=None, max_leaves=20):
    """:class:`VehicleSpec` of half cars: the same strut on both axles, or two."""
    strut = struts(max_leaves) if strut is None else strut
    params = half_car_params() if params is None else params
    pair = st.one_of(strut.map(lambda s: (s, s)), st.tuples(strut, strut))
    return st.tuples(params, pair).map(lambda t: VehicleSpec("half", t[0], t[1]))


def vehicle_specs(max_leaves=40):
    """Quarter and half cars (half cars with at most ``max_leaves // 2`` per strut)."""
    return st.one_of(quarter_car_specs(struts(max_leaves)),
                     half_car_specs(max_leaves=max(2, max_leaves // 2)))


# ------------------------------------------------------------------ channels, omega ---
def channels(model):
    """``(input, output)`` pairs of a model (every channel of ``model.inputs/outputs``)."""
    return st.tuples(st.sampled_from(tuple(model.inputs)), st.sampled_from(tuple(model.outputs)))


def vehicle_channels(specs=None):
    """``(spec, input, output)`` triples."""
    specs = vehicle_specs() if specs is None else specs

    @st.composite
    def make(draw):
        spec = draw(specs)
        inp, out = draw(channels(spec.build()))
        return spec, inp, out

    return make()


def omega_ranges(lo=1.0, hi=1e9, zero_min=0.5):
    """``(omega_min, omega_max)``: ``omega_max`` log-uniform in ``[lo, hi]`` rad/s,
    ``omega_min`` 0 (about ``zero_min`` of the draws) or a log-uniform fraction
    1e-4 .. 0.9 of ``omega_max``."""
    wmax = log_uniform(lo, hi, digits=3)
    frac = st.one_of(st.just(0.0), log_uniform(1e-4, 0.9, digits=2))
    if zero_min >= 0.5:
        frac = st.one_of(st.just(0.0), frac)
    return st.tuples(wmax, frac).map(lambda t: (_round(t[0] * t[1], 3), t[0]))
