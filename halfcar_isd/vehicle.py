r"""Quarter-car and half-car vehicle models.

Half car (bounce and pitch), rigid coordinates ``zs`` (body bounce at the centre
of mass, m, up positive), ``theta`` (pitch, rad, nose up positive), ``zu_f``,
``zu_r`` (wheels, m). The front body point moves :math:`z_s + l_f\theta`, the
rear one :math:`z_s - l_r\theta`. Each axle has a strut (any
:class:`~halfcar_isd.network.OnePort`) from the body point to the wheel and a
tire (spring ``kt`` with damper ``ct``) from the wheel to the road.

Signals (SI units):

=========  =======================================================================
inputs     ``zr_f``, ``zr_r`` road displacement under each wheel (m); ``F_s``
           vertical force at the centre of mass (N); ``M_s`` pitch moment (N m);
           ``Fa_f``, ``Fa_r`` actuator force in parallel with each strut (N,
           positive extends it)
outputs    ``zs``, ``theta``, ``zu_f``, ``zu_r``; ``body_acc`` (m/s^2),
           ``pitch_acc`` (rad/s^2); ``defl_f``, ``defl_r`` body point minus wheel
           displacement (m); ``tire_f``, ``tire_r`` dynamic tire load
           :math:`k_t (z_r - z_u) + c_t (\dot z_r - \dot z_u)` (N, compression
           positive); ``body_vel`` :math:`\dot z_s` (m/s) and ``pitch_vel``
           :math:`\dot\theta` (rad/s), absolute velocities (skyhook control
           measures them)
=========  =======================================================================

A quarter car has inputs ``zr``, ``F_s``, ``Fa`` and outputs ``zs``, ``zu``,
``body_acc``, ``defl``, ``tire``, ``body_vel``.
"""

from __future__ import annotations

import copy
import warnings

import numpy as np

from ._frozen import Frozen
from ._validate import check_value, reject_unknown
from .assembly import interconnect_plant, rate_feedthrough
from .layouts import LAYOUTS
from .mck import assemble
from .network import OnePort
from .params import HalfCarParams, QuarterCarParams
from .plant import Axle, Plant

__all__ = ["HalfCar", "QuarterCar", "half_car", "paper_model", "quarter_car"]


def _check_strut(strut, which):
    if strut is not None and not isinstance(strut, OnePort):
        raise TypeError(f"{which} strut must be a OnePort (e.g. Spring(k) | Damper(c)) or None;"
                        f" got {strut!r}")
    return strut


def _check_name(name):
    if not isinstance(name, str):
        raise TypeError(f"model name must be a str; got {name!r}")
    return name


#: largest magnitude of a model value (parameter or element) in its SI unit: the
#: computation forms squares and products of a few of them (|H|^2, M^-1 K, norms of the
#: state matrix), which must stay inside the double range (1e308)
MAX_VALUE = 1e100
#: widest spread of the static stiffness matrix's eigenvalues that the rank decisions of
#: the frequency analysis (1e-12 of the largest, :data:`halfcar_isd.lowfreq.TOL`) resolve
MAX_STIFFNESS_SPREAD = 1e12


def _where(a):
    return {"": "the strut", "f": "the front strut", "r": "the rear strut"}.get(
        a.name, f"the strut of axle {a.name!r}")


def _check_magnitudes(plant, params=None):
    """Refuse parameter or element values beyond :data:`MAX_VALUE` (named, with unit)."""
    def bad(v):
        a = np.abs(np.asarray(v, dtype=float))
        return bool(np.any(a > MAX_VALUE))

    def refuse(what, v, unit):
        a = np.asarray(v, dtype=float)
        shown = f"{float(a.flat[np.argmax(np.abs(a))]):g}" if a.size else repr(v)
        raise ValueError(
            f"{what} = {shown} {unit} is too large to compute with: values beyond "
            f"{MAX_VALUE:g} (in SI units) overflow the frequency analysis, which forms "
            "squares and products of the model's values; use a rigid connection instead "
            "of a huge spring or damper")

    if params is not None:
        import dataclasses

        for f in dataclasses.fields(params):
            v = getattr(params, f.name)
            if bad(v):
                refuse(f"{f.metadata.get('label', 'parameter')} {f.name}", v,
                       f.metadata.get("unit", ""))
    for c in plant.connections:
        net = c.strut
        if net is None:
            continue
        where = _where(c) if isinstance(c, Axle) else f"the link {c.name!r}"
        for leaf in net.leaves():
            if bad(leaf.value):
                refuse(f"{leaf.label} {leaf.symbol} of {where}", leaf.value, leaf.unit)
    for a in plant.axles:
        for v, what, unit in ((a.kt, "tire stiffness kt", "N/m"),
                              (a.ct, "tire damping ct", "N s/m")):
            if bad(v):
                refuse(f"{what} of {_where(a)}", v, unit)
    if bad(plant.mass):
        refuse("a body mass or inertia", plant.mass, "kg (kg m^2)")


def _exact_rank(vectors):
    """Rank of a set of float vectors in exact rational arithmetic."""
    from fractions import Fraction

    rows = [[Fraction(float(x)) for x in v] for v in vectors]
    rank, ncol = 0, len(rows[0]) if rows else 0
    for c in range(ncol):
        piv = next((i for i in range(rank, len(rows)) if rows[i][c] != 0), None)
        if piv is None:
            continue
        rows[rank], rows[piv] = rows[piv], rows[rank]
        for i in range(rank + 1, len(rows)):
            if rows[i][c] != 0:
                f = rows[i][c] / rows[rank][c]
                rows[i] = [a - f * b for a, b in zip(rows[i], rows[rank], strict=True)]
        rank += 1
    return rank


def _static_support_warning(plant):
    r"""Warn when the struts' static stiffness leaves a rigid coordinate unsupported.

    The static stiffness matrix over the rigid coordinates is
    :math:`K_0 = \sum_a k_{0,a} d_a d_a^T + \sum_a k_{t,a} e_{w_a} e_{w_a}^T` with
    :math:`k_{0,a}` the strut's :meth:`~halfcar_isd.network.OnePort.static_stiffness`.
    If it is singular the body has no static equilibrium under a load: its static
    compliance (the FRF at :math:`\omega = 0` from a load to a displacement) is infinite.

    With positive weights, :math:`K_0` is singular exactly when the vectors :math:`d_a`
    (struts with :math:`k_{0,a} > 0`) and :math:`e_{w_a}` (tires with :math:`k_t > 0`) do
    not span the rigid coordinates: that rank is decided in exact rational arithmetic
    (a relative eigenvalue threshold took a 1e20 N/m strut on a 2e5 N/m tire, or a half
    track of 1e6 m, for an unsupported body). A supported body whose :math:`K_0` spans
    more than :data:`MAX_STIFFNESS_SPREAD` is refused with the stiffest and softest
    contributions: the frequency analysis could not tell it from an unsupported one.
    """
    n = plant.n_rigid
    K0 = np.zeros((n, n))
    soft, support, parts = [], [], []
    for a in plant.axles:
        k0 = 0.0 if a.strut is None else float(a.strut.static_stiffness())
        if k0 == 0.0:
            where = _where(a)
            soft.append(f"{where} {a.strut!r}" if a.strut is not None else f"{where} (none)")
        d = a.d_rigid(n)
        K0 += k0 * np.outer(d, d)
        K0[a.wheel, a.wheel] += float(a.kt)
        e = np.zeros(n)
        e[a.wheel] = 1.0
        if k0 > 0:
            support.append(d)
            parts.append((k0 * float(d @ d), f"{_where(a)} ({k0:g} N/m)"))
        if float(a.kt) > 0:
            support.append(e)
            parts.append((float(a.kt), f"the tire of {_where(a)[4:]} (kt = {float(a.kt):g} N/m)"))
    for lk in plant.links:
        k0 = 0.0 if lk.strut is None else float(lk.strut.static_stiffness())
        d = lk.d_rigid(n)
        K0 += k0 * np.outer(d, d)
        if k0 > 0 and np.any(d != 0):
            support.append(d)
            parts.append((k0 * float(d @ d), f"the link {lk.name!r} ({k0:g})"))
    if _exact_rank(support) < n:
        which = " and ".join(soft) if soft else "the struts"
        warnings.warn(
            f"the body is not statically supported: {which} carries no static force "
            "(no spring path from body to wheel; a damper or inerter in series creeps), so "
            "the body drifts under a constant load and static displacements are infinite",
            RuntimeWarning, stacklevel=4)
        return
    ev = np.linalg.eigvalsh(K0)
    if not ev[0] > ev[-1] / MAX_STIFFNESS_SPREAD:
        parts.sort()
        with np.errstate(all="ignore"):
            spread = ev[-1] / ev[0] if ev[0] > 0 else np.inf
        raise ValueError(
            f"the static stiffness of the model spans {spread:.3g} "
            f"(eigenvalues {ev[0]:.3g} to {ev[-1]:.3g}), more than {MAX_STIFFNESS_SPREAD:g}: "
            f"the frequency analysis cannot tell such a model from one without static "
            f"support (its rank decisions are relative to the largest stiffness); "
            f"stiffest: {parts[-1][1]}, softest: {parts[0][1]}")


class _Vehicle(Frozen):
    """Common behaviour of the vehicle models (immutable values, see :mod:`._frozen`)."""

    def plant(self):
        raise NotImplementedError

    def matrices(self):
        r"""Direct :math:`M, C, K` model (the paper's eq. 2-7), see :class:`~halfcar_isd.mck.MCK`.

        Array-valued parameters give stacked matrices of shape ``(*grid, n, n)``.

        Examples
        --------
        >>> import halfcar_isd as hc
        >>> mck = hc.paper_model().matrices()
        >>> mck.dofs
        ('zs', 'theta', 'zu_f', 'zu_r', 'zn_f1', 'zn_r1')
        >>> float(mck.M[2, 2]), float(mck.M[2, 4])      # m_uf + b_f, -b_f (eq. 5)
        (270.0, -220.0)
        """
        return assemble(self.plant())

    def system(self):
        """The vehicle as a named :class:`control.StateSpace`, by block interconnection.

        See :mod:`halfcar_isd.assembly` (Foster split of each strut, ``ct.interconnect``).
        Models are immutable, so the interconnection runs once per model; each call
        returns a fresh copy that the caller may modify.

        Examples
        --------
        >>> import halfcar_isd as hc
        >>> sys = hc.paper_model().system()
        >>> sys.nstates, sys.ninputs, sys.noutputs
        (12, 6, 12)
        """
        sys = self._proper_system()
        E = self.rate_feedthrough()
        if np.any(E):
            bad = [o for o, row in zip(self.outputs, E, strict=True) if np.any(row)]
            warnings.warn(
                f"tire damping makes the road velocity feed through to {', '.join(bad)}; that "
                "improper term s*E*zr has no state-space form and is omitted from the system "
                "(model.rate_feedthrough() gives E; road_response and stochastic_rms add it)",
                stacklevel=2,
            )
        return sys

    def _proper_system(self):
        """A copy of the cached interconnected system, without any warning."""
        if not self.is_scalar:
            raise ValueError("system() needs scalar parameters; this model holds arrays "
                             "(use matrices() for grids)")
        cached = self.__dict__.get("_system")
        if cached is None:
            cached = interconnect_plant(self.plant(), name=self.name)
            object.__setattr__(self, "_system", cached)
        return copy.deepcopy(cached)

    def rate_feedthrough(self):
        r"""Improper road-velocity term :math:`E` omitted from :meth:`system`.

        The true outputs are :math:`y = G(s)u + sEu` with :math:`G` = ``system()``;
        :math:`E \ne 0` only with tire damping (see
        :func:`halfcar_isd.assembly.rate_feedthrough`). Rows are outputs, columns inputs.

        Examples
        --------
        >>> import halfcar_isd as hc
        >>> bool(hc.paper_model().rate_feedthrough().any())
        False
        """
        if not self.is_scalar:
            raise ValueError("rate_feedthrough() needs scalar parameters")
        cached = self.__dict__.get("_E")
        if cached is None:
            cached = rate_feedthrough(self.plant())
            cached.flags.writeable = False
            object.__setattr__(self, "_E", cached)
        return cached.copy()

    @property
    def is_scalar(self):
        """True when no parameter or element value is an array."""
        p = self.params
        vals = [getattr(p, f) for f in p.field_names()]
        struts = [s for s in self.struts if s is not None]
        return all(np.ndim(v) == 0 for v in vals) and all(s.is_scalar for s in struts)

    @property
    def inputs(self):
        """Input signal names."""
        return self.plant().inputs

    @property
    def outputs(self):
        """Output signal names."""
        return self.plant().outputs


class HalfCar(_Vehicle):
    """Half-car model: parameters plus a front and a rear strut.

    Parameters
    ----------
    params : HalfCarParams
    front, rear : OnePort or None
        Strut networks (``None``: no strut).
    name : str, optional

    Examples
    --------
    >>> from halfcar_isd import HalfCarParams, paper_isd
    >>> car = HalfCar(HalfCarParams(), paper_isd(), paper_isd())
    >>> car.system().nstates
    12
    """

    def __init__(self, params=None, front=None, rear=None, name="half_car"):
        params = HalfCarParams() if params is None else params
        if not isinstance(params, HalfCarParams):
            raise TypeError(f"params must be HalfCarParams; got {type(params).__name__}")
        self._set(params=params, front=_check_strut(front, "front"),
                  rear=_check_strut(rear, "rear"), name=_check_name(name))
        _check_magnitudes(self.plant(), params)
        if self.is_scalar:
            _static_support_warning(self.plant())

    def _args(self):
        return (self.params, self.front, self.rear, self.name)

    @property
    def struts(self):
        return (self.front, self.rear)

    def plant(self):
        p = self.params
        ms, js = np.asarray(p.ms, float), np.asarray(p.js, float)
        shape = np.broadcast_shapes(ms.shape, js.shape, np.shape(p.mu_f), np.shape(p.mu_r))
        mass = np.zeros(shape + (4, 4))
        mass[..., 0, 0], mass[..., 1, 1] = ms, js
        mass[..., 2, 2], mass[..., 3, 3] = p.mu_f, p.mu_r
        lf, lr = np.asarray(p.lf, float), np.asarray(p.lr, float)
        g_f = np.stack(np.broadcast_arrays(1.0, lf, 0.0, 0.0), -1)
        g_r = np.stack(np.broadcast_arrays(1.0, -lr, 0.0, 0.0), -1)
        axles = (Axle("f", self.front, g_f, 2, p.kt_f, p.ct_f),
                 Axle("r", self.rear, g_r, 3, p.kt_r, p.ct_r))
        return Plant(
            dofs=("zs", "theta", "zu_f", "zu_r"), mass=mass, axles=axles,
            loads=(("F_s", np.array([1.0, 0, 0, 0])), ("M_s", np.array([0, 1.0, 0, 0]))),
            disp_outputs=(("zs", 0), ("theta", 1), ("zu_f", 2), ("zu_r", 3)),
            acc_outputs=(("body_acc", 0), ("pitch_acc", 1)),
            vel_outputs=(("body_vel", 0), ("pitch_vel", 1)),
        )

    def __repr__(self):
        return f"HalfCar({self.params!r}, front={self.front!r}, rear={self.rear!r})"


class QuarterCar(_Vehicle):
    """Quarter-car model: parameters plus one strut.

    Examples
    --------
    >>> from halfcar_isd import QuarterCarParams, conventional
    >>> QuarterCar(QuarterCarParams(), conventional()).system().nstates
    4
    """

    def __init__(self, params=None, strut=None, name="quarter_car"):
        params = QuarterCarParams() if params is None else params
        if not isinstance(params, QuarterCarParams):
            raise TypeError(f"params must be QuarterCarParams; got {type(params).__name__}")
        self._set(params=params, strut=_check_strut(strut, "quarter-car"),
                  name=_check_name(name))
        _check_magnitudes(self.plant(), params)
        if self.is_scalar:
            _static_support_warning(self.plant())

    def _args(self):
        return (self.params, self.strut, self.name)

    @property
    def struts(self):
        return (self.strut,)

    def plant(self):
        p = self.params
        shape = np.broadcast_shapes(np.shape(p.ms), np.shape(p.mu))
        mass = np.zeros(shape + (2, 2))
        mass[..., 0, 0], mass[..., 1, 1] = p.ms, p.mu
        return Plant(
            dofs=("zs", "zu"), mass=mass,
            axles=(Axle("", self.strut, np.array([1.0, 0.0]), 1, p.kt, p.ct),),
            loads=(("F_s", np.array([1.0, 0.0])),),
            disp_outputs=(("zs", 0), ("zu", 1)), acc_outputs=(("body_acc", 0),),
            vel_outputs=(("body_vel", 0),),
        )

    def __repr__(self):
        return f"QuarterCar({self.params!r}, strut={self.strut!r})"


def half_car(params=None, front=None, rear=None, name="half_car"):
    """Half-car :class:`control.StateSpace` from parameters and two struts.

    Equivalent to ``HalfCar(params, front, rear, name=name).system()``; ``name`` is the
    system's name (legends, python-control messages).

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> sys = hc.half_car(hc.HalfCarParams(), hc.conventional(), hc.conventional())
    >>> sys.nstates, sys.input_labels[:2], sys.output_labels[-4:]
    (8, ['zr_f', 'zr_r'], ['tire_f', 'tire_r', 'body_vel', 'pitch_vel'])
    """
    return HalfCar(params, front, rear, name=name).system()


def quarter_car(params=None, strut=None, name="quarter_car"):
    """Quarter-car :class:`control.StateSpace` from parameters and a strut.

    Equivalent to ``QuarterCar(params, strut, name=name).system()``.

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> q = hc.quarter_car(hc.QuarterCarParams(ms=350, mu=50, kt=200e3), hc.paper_isd())
    >>> q.nstates, q.output_labels
    (6, ['zs', 'zu', 'body_acc', 'defl', 'tire', 'body_vel'])
    """
    return QuarterCar(params, strut, name=name).system()


_SUSPENSION_KEYS = {"isd": ("k1", "k2", "c", "b"), "conventional": ("k1", "c"),
                    "conventional_rigid": ("k1", "k2", "c")}
_STRUT_KEYS = {"k1": ("main spring stiffness", "N/m"), "k2": ("secondary spring stiffness", "N/m"),
               "c": ("damping", "N s/m"), "b": ("inertance", "kg")}


def paper_model(suspension="isd", *, name=None, **kwargs):
    """The paper's half car (Table 1) with the same strut on both axles.

    Parameters
    ----------
    suspension : {'isd', 'conventional', 'conventional_rigid'}
        ``'isd'``: ``k1 | ((k2 | c) + b)`` (:func:`~halfcar_isd.layouts.paper_isd`);
        ``'conventional'``: ``k1 | c`` (same static stiffness);
        ``'conventional_rigid'``: ``(k1 + k2) | c`` (inerter made rigid).
    k1, k2, c, b : float or array_like
        Strut values (N/m, N/m, N s/m, kg), both axles; defaults are the paper's
        time-domain study: 22e3, 10e3, 1100, 220. Only the keys the layout uses are
        accepted.
    name : str, optional
        Model name (plots, legends, the system's name); default ``'paper_<suspension>'``.
    **kwargs
        Any :class:`HalfCarParams` field (``ms``, ``js``, ``lf``, ...).

    Returns
    -------
    HalfCar

    Examples
    --------
    >>> m = paper_model(k1=30e3, b=100, ms=800)
    >>> m.params.ms, m.front
    (800.0, Spring(k=30000) | ((Spring(k=10000) | Damper(c=1100)) + Inerter(b=100)))
    >>> paper_model('conventional').system().nstates
    8
    """
    if not isinstance(suspension, str) or suspension not in LAYOUTS:
        raise ValueError(f"unknown suspension {suspension!r}; choose from {', '.join(LAYOUTS)}")
    keys = _SUSPENSION_KEYS[suspension]
    fields = HalfCarParams.field_names()
    reject_unknown("paper_model", kwargs, keys + fields, f" for suspension={suspension!r}")
    strut_kw = {k: check_value(f"{_STRUT_KEYS[k][0]} {k}", kwargs.pop(k), _STRUT_KEYS[k][1])
                for k in keys if k in kwargs}
    params = HalfCarParams(**kwargs)
    strut = LAYOUTS[suspension](**strut_kw)
    return HalfCar(params, strut, strut,
                   name=f"paper_{suspension}" if name is None else name)


