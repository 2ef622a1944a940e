r"""General vehicle builder: rigid bodies, points, wheels, tires and networks between points.

A vehicle is

* rigid bodies (:class:`RigidBody`: a mass for the vertical coordinate and optional
  rotational inertias, small angles);
* points with linear kinematics: a point of body ``B`` moves
  :math:`z_P = \sum_c g_c\,q_{B,c}` over the body's coordinates (``{'zs': 1,
  'theta': 1.2}`` is 1.2 m in front of the centre of mass of the main body);
* wheels (a vertical mass each, point ``wheel_<w>``) with tires to the road;
* one-port networks (:class:`~halfcar_isd.OnePort`) connecting any two points:
  body to wheel (a strut), body to body (a seat, a trailer hitch), wheel to wheel;
* anti-roll bars: a network on the twist ``(x_left - x_right) / track`` of two
  deflections (:meth:`VehicleBuilder.antiroll`);
* loads (a force at a point) and actuators (a force pair between two points).

:meth:`VehicleBuilder.build` turns the description into a :class:`VehicleModel`, an immutable
model with the same methods as :class:`~halfcar_isd.HalfCar` (``system()``,
``matrices()``, and it works with :func:`~halfcar_isd.modes`,
:func:`~halfcar_isd.frf_peak`, :func:`~halfcar_isd.stochastic_rms`).
Both assembly paths take it through the generic :class:`~halfcar_isd.vehicles.spec.VehicleSpec`.

Coordinates and signals
    The body named ``'body'`` has the vertical coordinate ``zs`` and its rotations keep
    their names (``theta``, ``phi``); any other body ``B`` has ``z_B`` and ``<rot>_B``.
    Wheel ``w`` has ``zu_w``. Each body also has a point of its own name (its centre).
    A wheel with a tire is an *axle*: the first connection between it and a non-wheel
    point is its strut (defl ``body point - wheel``) and it has the inputs ``zr_w``
    (road), ``Fa_w`` (actuator in parallel with the strut) and the outputs ``defl_w``,
    ``tire_w``. Other connections are links with an output ``defl_<name>`` (end ``a``
    minus end ``b``).

    inputs: ``zr_*``; ``F_s`` (vertical force on the main body), ``M_pitch`` (on
    ``theta``), ``M_roll`` (on ``phi``), ``M_<rot>`` (other rotations), ``F_B`` and
    ``M_<rot>_B`` for other bodies, then :meth:`VehicleBuilder.load` and
    :meth:`VehicleBuilder.actuator` inputs; ``Fa_*``.
    outputs: every coordinate; the accelerations of the body coordinates (``body_acc``,
    ``pitch_acc``, ``roll_acc``, ``<coord>_acc``); ``defl_*``, ``tire_*`` of the axles;
    the body velocities (``body_vel``, ``pitch_vel``, ``roll_vel``, ``<coord>_vel``);
    ``defl_<link>``; ``point_acc_<p>`` of every named point.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np

from .._base.frozen import Frozen
from .._base.validate import check_value, format_value
from ..networks.oneport import OnePort
from .base import ModelBase, check_magnitudes, check_name, static_support_warning
from .spec import Axle, Link, VehicleSpec

if TYPE_CHECKING:
    from numpy.typing import ArrayLike

    #: a point: ``(body, {coordinate: coefficient})``
    PointSpec = tuple[str, dict[str, ArrayLike]]

__all__ = ["RigidBody", "Vehicle", "VehicleBuilder", "VehicleModel"]

_MAIN = "body"
_ACC = {"zs": "body_acc", "theta": "pitch_acc", "phi": "roll_acc"}
_VEL = {"zs": "body_vel", "theta": "pitch_vel", "phi": "roll_vel"}
_MOM = {"theta": "M_pitch", "phi": "M_roll"}


def _check_ident(kind, name):
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"{kind} name must be an identifier string; got {name!r}")
    return name


class RigidBody(Frozen):
    """A rigid body: vertical mass plus optional rotational inertias (small angles).

    Parameters
    ----------
    mass : float
        Mass, kg (> 0).
    inertia : dict, optional
        Rotation name -> moment of inertia about the centre of mass, kg m^2 (> 0), e.g.
        ``{'theta': 1400}`` (pitch) or ``{'theta': 2000, 'phi': 500}``.

    Examples
    --------
    >>> RigidBody(mass=75.0)
    RigidBody(mass=75.0)
    >>> RigidBody(mass=700, inertia={'theta': -1})
    Traceback (most recent call last):
    ...
    ValueError: moment of inertia theta must be > 0 kg m^2; got -1
    """

    mass: Any
    inertia: dict[str, Any]

    def __init__(self, mass: ArrayLike, inertia: dict[str, ArrayLike] | None = None) -> None:
        mass = check_value("body mass", mass, "kg", positive=True)
        inertia = {} if inertia is None else inertia
        if not isinstance(inertia, dict):
            raise TypeError(f"inertia must be a dict rotation name -> kg m^2; got {inertia!r}")
        rots = {}
        for rot, j in inertia.items():
            _check_ident("rotation", rot)
            if rot in ("z", "zs"):
                raise ValueError(f"rotation name {rot!r} is reserved for the vertical "
                                 "coordinate")
            rots[rot] = check_value(f"moment of inertia {rot}", j, "kg m^2", positive=True)
        self._set(mass=mass, inertia=rots)

    def _args(self):
        return (self.mass, dict(self.inertia))

    def __repr__(self):
        extra = f", inertia={self.inertia!r}" if self.inertia else ""
        return f"RigidBody(mass={self.mass!r}{extra})"


class VehicleBuilder:
    """Mutable construction object; :meth:`build` returns an immutable model.

    Parameters
    ----------
    bodies : dict
        Body name -> :class:`RigidBody` (one of them is usually ``'body'``).
    points : dict, optional
        Point name -> ``(body, {coordinate: coefficient})``; the coordinates are
        ``'zs'`` (or ``'z'``) for the vertical one and the body's rotation names;
        coefficients in m per rad for rotations (lever arms, signed).
    wheels : dict, optional
        Wheel name -> unsprung mass, kg.
    name : str, optional

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> veh = hc.VehicleBuilder(
    ...     bodies={'body': hc.RigidBody(mass=700, inertia={'theta': 1400})},
    ...     points={'front': ('body', {'zs': 1, 'theta': 1.2}),
    ...             'rear': ('body', {'zs': 1, 'theta': -1.5})},
    ...     wheels={'f': 40, 'r': 45})
    >>> _ = veh.connect('front', 'wheel_f', hc.paper_isd()).connect('rear', 'wheel_r',
    ...                                                             hc.paper_isd())
    >>> _ = veh.tire('f', kt=150e3).tire('r', kt=150e3)
    >>> _ = veh.connect('front', 'rear', hc.Inerter(30))
    >>> model = veh.build()
    >>> model.system().nstates, model.inputs[:4]
    (12, ('zr_f', 'zr_r', 'F_s', 'M_pitch'))
    """

    bodies: dict[str, RigidBody]
    wheels: dict[str, Any]
    points: dict[str, tuple[Any, Any]]
    named_points: list[str]
    connections: list[tuple[str, str, OnePort, str | None]]
    bars: list[tuple[str, tuple[str, str], tuple[str, str], OnePort, Any]]
    tires: dict[str, tuple[Any, Any, float | None, str | None]]
    loads: list[tuple[str, str, str | None]]
    name: str

    def __init__(self, bodies: dict[str, RigidBody], points: dict[str, PointSpec] | None = None,
                 wheels: dict[str, ArrayLike] | None = None, name: str = "vehicle") -> None:
        if not isinstance(bodies, dict) or not bodies:
            raise TypeError(f"bodies must be a non-empty dict name -> RigidBody; got {bodies!r}")
        self.bodies, self.wheels, self.points, self.named_points = {}, {}, {}, []
        for bname, body in bodies.items():
            self.add_body(bname, body)
        for wname, m in (wheels or {}).items():
            self.add_wheel(wname, m)
        for pname, spec in (points or {}).items():
            self.add_point(pname, spec)
        self.connections = []
        self.bars = []
        self.tires = {}
        self.loads = []
        self.name = check_name(name)

    # -- description -----------------------------------------------------------------------
    def add_body(self, name: str, body: RigidBody) -> VehicleBuilder:
        """Add a :class:`RigidBody` (and its centre point ``name``); returns ``self``."""
        _check_ident("body", name)
        if not isinstance(body, RigidBody):
            raise TypeError(f"body {name!r} must be a RigidBody; got {body!r}")
        if name in self.bodies or name in self.points:
            raise ValueError(f"body or point {name!r} exists already")
        self.bodies[name] = body
        self.points[name] = (name, {"zs": 1.0})
        return self

    def add_wheel(self, name: str, mass: ArrayLike) -> VehicleBuilder:
        """Add a wheel ``name`` of ``mass`` kg (point ``wheel_<name>``); returns ``self``."""
        _check_ident("wheel", name)
        if name in self.wheels or f"wheel_{name}" in self.points:
            raise ValueError(f"wheel {name!r} exists already")
        self.wheels[name] = check_value(f"unsprung mass of wheel {name!r}", mass, "kg",
                                        positive=True)
        self.points[f"wheel_{name}"] = (None, name)
        return self

    def add_point(self, name: str, spec: PointSpec) -> VehicleBuilder:
        """Add a point ``name``: ``(body, {coordinate: coefficient})``; returns ``self``."""
        self._add_point(name, spec)
        return self

    def _add_point(self, pname, spec):
        _check_ident("point", pname)
        if pname in self.points:
            raise ValueError(f"point {pname!r} already exists (bodies and wheels have "
                             "points of their own name / wheel_<name>)")
        if not (isinstance(spec, tuple) and len(spec) == 2 and isinstance(spec[1], dict)):
            raise TypeError(f"point {pname!r} must be (body, {{coordinate: coefficient}}); "
                            f"got {spec!r}")
        bname, coefs = spec
        if bname not in self.bodies:
            raise ValueError(f"point {pname!r}: unknown body {bname!r}; bodies: "
                             f"{', '.join(self.bodies)}")
        allowed = ("zs", "z", *self.bodies[bname].inertia)
        out = {}
        for c, v in coefs.items():
            if c not in allowed:
                raise ValueError(f"point {pname!r}: body {bname!r} has no coordinate {c!r}; "
                                 f"use {', '.join(map(repr, allowed))}")
            key = "zs" if c in ("z", "zs") else c
            unit = "m/rad" if key != "zs" else "(dimensionless)"
            out[key] = out.get(key, 0.0) + check_value(f"point {pname!r} coefficient {c}", v,
                                                       unit, signed=True)
        self.points[pname] = (bname, out)
        self.named_points.append(pname)

    def _check_point(self, p, what):
        if p not in self.points:
            raise ValueError(f"{what}: unknown point {p!r}; points: {', '.join(self.points)}")
        return p

    def connect(self, a: str, b: str, network: OnePort,
                name: str | None = None) -> VehicleBuilder:
        """Connect points ``a`` and ``b`` with a one-port network (returns ``self``).

        Parameters
        ----------
        a, b : str
            Point names (``wheel_<w>`` for a wheel, a body's name for its centre).
        network : OnePort
        name : str, optional
            Name of a link (default ``link<i>``); its output is ``defl_<name>``.
        """
        self._check_point(a, "connect")
        self._check_point(b, "connect")
        if a == b:
            raise ValueError(f"connect: both ends are the point {a!r}")
        if not isinstance(network, OnePort):
            raise TypeError(f"network must be a OnePort (e.g. Spring(k) | Damper(c)); got "
                            f"{network!r}")
        if name is not None:
            _check_ident("link", name)
            if any(c[3] == name for c in self.connections):
                raise ValueError(f"a connection named {name!r} exists already")
        self.connections.append((a, b, network, name))
        return self

    def antiroll(self, name: str, left: tuple[str, str], right: tuple[str, str],
                 network: OnePort, track: ArrayLike) -> VehicleBuilder:
        r"""Anti-roll bar ``name``: ``network`` acts on the twist :math:`(x_l - x_r)/T`.

        Parameters
        ----------
        name : str
        left, right : (str, str)
            ``(body point, wheel point)`` of each side; :math:`x = z_{point} -
            z_{wheel}` is that side's deflection.
        network : OnePort
            Torsional values (N m/rad, N m s/rad, kg m^2).
        track : float
            Distance :math:`T` between the two sides, m (a vertical element of
            :math:`k/T^2` on the difference of the deflections).
        """
        for pair in (left, right):
            if not (isinstance(pair, tuple) and len(pair) == 2):
                raise TypeError(f"antiroll: left and right must be (body point, wheel point) "
                                f"pairs; got {pair!r}")
            for pt in pair:
                self._check_point(pt, "antiroll")
        if not isinstance(network, OnePort):
            raise TypeError(f"network must be a OnePort; got {network!r}")
        _check_ident("anti-roll bar", name)
        track = check_value("anti-roll bar track", track, "m", positive=True)
        self.bars.append((name, left, right, network, track))
        return self

    def tire(self, wheel: str, kt: ArrayLike, ct: ArrayLike = 0.0, x: float | None = None,
             side: str | None = None) -> VehicleBuilder:
        """Put a tire (``kt`` N/m, ``ct`` N s/m) between wheel ``wheel`` and the road.

        ``x`` (m) is the wheel's distance behind the front-most wheel (the road reaches
        it ``x / v`` later). Default: from the pitch lever arms ``a`` of the struts' body
        points (their ``theta`` coefficients), ``x = max(a) - a``; 0 without pitch.
        ``side`` is ``None`` (single-track road), ``'left'`` or ``'right'`` (two-track
        roads). A wheel has one tire: a second call for it raises ``ValueError``.
        """
        if wheel not in self.wheels:
            raise ValueError(f"tire: unknown wheel {wheel!r}; wheels: {', '.join(self.wheels)}")
        if side not in (None, "left", "right"):
            raise ValueError(f"tire side must be None, 'left' or 'right'; got {side!r}")
        if x is not None:
            x = check_value(f"road position x of wheel {wheel!r}", x, "m")
            if np.ndim(x) != 0:
                raise TypeError(f"road position x of wheel {wheel!r} must be a number in m")
            x = float(x)
        tire = (check_value(f"tire stiffness kt of wheel {wheel!r}", kt, "N/m", positive=True),
                check_value(f"tire damping ct of wheel {wheel!r}", ct, "N s/m"), x, side)
        if wheel in self.tires:           # as connect() and add_point() refuse duplicates
            kt0, ct0 = self.tires[wheel][:2]
            raise ValueError(f"tire: wheel {wheel!r} has a tire already "
                             f"(kt = {format_value(kt0)} N/m, "
                             f"ct = {format_value(ct0)} N s/m); a wheel has one tire: give its "
                             "stiffness and damping in one call")
        self.tires[wheel] = tire
        return self

    def load(self, name: str, point: str) -> VehicleBuilder:
        """Add an input ``name``: a vertical force (N, up positive) at ``point``."""
        self._check_point(point, "load")
        self._new_input(name)
        self.loads.append((name, point, None))
        return self

    def actuator(self, name: str, a: str, b: str) -> VehicleBuilder:
        """Add an input ``name``: a force pair between ``a`` and ``b`` (N, positive pushes
        them apart: up on ``a``, down on ``b``)."""
        self._check_point(a, "actuator")
        self._check_point(b, "actuator")
        self._new_input(name)
        self.loads.append((name, a, b))
        return self

    def _new_input(self, name):
        _check_ident("input", name)
        if any(n == name for n, _, _ in self.loads):
            raise ValueError(f"an input named {name!r} exists already")

    def build(self) -> VehicleModel:
        """The immutable :class:`VehicleModel` of the current description."""
        return VehicleModel(
            tuple(self.bodies.items()),
            tuple((p, self.points[p][0], tuple(self.points[p][1].items()))
                  for p in self.named_points),
            tuple(self.wheels.items()),
            tuple(self.connections),
            tuple(self.tires.items()),
            tuple(self.loads),
            self.name,
            tuple(self.bars),
        )


#: the former name of :class:`VehicleBuilder` (``hc.Vehicle``), kept working
Vehicle = VehicleBuilder


class VehicleModel(ModelBase):
    """An immutable vehicle built by :class:`VehicleBuilder` (see the module docstring).

    Equal and hashed by value, picklable; ``system()``, ``matrices()``, ``spec()``.

    Examples
    --------
    A quarter car with a seat and a driver:

    >>> import halfcar_isd as hc
    >>> veh = hc.VehicleBuilder(
    ...     bodies={'body': hc.RigidBody(350), 'driver': hc.RigidBody(75)},
    ...     points={'seat': ('body', {'zs': 1})}, wheels={'w': 50})
    >>> _ = veh.connect('body', 'wheel_w', hc.conventional()).tire('w', kt=200e3)
    >>> _ = veh.connect('seat', 'driver', hc.Spring(3e4) | hc.Damper(800), name='seat')
    >>> model = veh.build()
    >>> model.matrices().dofs, model.outputs[-2:]
    (('zs', 'z_driver', 'zu_w'), ('defl_seat', 'point_acc_seat'))
    >>> model == veh.build()
    True
    """

    bodies: tuple[tuple[str, RigidBody], ...]
    points: tuple[tuple[str, str, tuple[tuple[str, Any], ...]], ...]
    wheels: tuple[tuple[str, Any], ...]
    connections: tuple[tuple[str, str, OnePort, str | None], ...]
    tires: tuple[tuple[str, tuple[Any, Any, float | None, str | None]], ...]
    loads: tuple[tuple[str, str, str | None], ...]
    name: str
    bars: tuple[tuple[str, tuple[str, str], tuple[str, str], OnePort, Any], ...]
    _spec: VehicleSpec
    _layout: tuple[tuple[str, float, str | None], ...]

    def __init__(self, bodies: Iterable[tuple[str, RigidBody]],
                 points: Iterable[tuple[str, str, tuple[tuple[str, Any], ...]]],
                 wheels: Iterable[tuple[str, Any]],
                 connections: Iterable[tuple[str, str, OnePort, str | None]],
                 tires: Iterable[tuple[str, tuple[Any, Any, float | None, str | None]]],
                 loads: Iterable[tuple[str, str, str | None]], name: str = "vehicle",
                 bars: Iterable[tuple[str, tuple[str, str], tuple[str, str], OnePort, Any]] = ()
                 ) -> None:
        self._set(bodies=tuple(bodies), points=tuple(points), wheels=tuple(wheels),
                  connections=tuple(connections), tires=tuple(tires), loads=tuple(loads),
                  name=check_name(name), bars=tuple(bars))
        spec = self._make_spec()           # validates the description once
        object.__setattr__(self, "_spec", spec)
        object.__setattr__(self, "_layout", self._make_layout(spec))
        check_magnitudes(spec)
        if self.is_scalar:
            static_support_warning(spec)

    def _args(self):
        return (self.bodies, self.points, self.wheels, self.connections, self.tires,
                self.loads, self.name, self.bars)

    @property
    def struts(self) -> tuple[OnePort, ...]:
        return tuple(c[2] for c in self.connections) + tuple(b[3] for b in self.bars)

    @property
    def is_scalar(self) -> bool:
        vals = [b.mass for _, b in self.bodies] + [j for _, b in self.bodies
                                                   for j in b.inertia.values()]
        vals += [m for _, m in self.wheels] + [v for _, kc in self.tires for v in kc[:2]]
        vals += [v for _, _, co in self.points for _, v in co] + [b[4] for b in self.bars]
        return (all(np.ndim(v) == 0 for v in vals)
                and all(s.is_scalar for s in self.struts))

    def spec(self) -> VehicleSpec:
        return self._spec

    def road_layout(self) -> tuple[tuple[str, float, str | None], ...]:
        """Road inputs as ``(name, x, side)`` (see :meth:`VehicleBuilder.tire`).

        Examples
        --------
        >>> import halfcar_isd as hc
        >>> veh = hc.VehicleBuilder({'body': hc.RigidBody(700, {'theta': 1000})},
        ...                         points={'f': ('body', {'zs': 1, 'theta': 1.2}),
        ...                                 'r': ('body', {'zs': 1, 'theta': -1.5})},
        ...                         wheels={'f': 40, 'r': 40})
        >>> _ = veh.connect('f', 'wheel_f', hc.conventional()).tire('f', 2e5)
        >>> _ = veh.connect('r', 'wheel_r', hc.conventional()).tire('r', 2e5)
        >>> veh.build().road_layout()
        (('zr_f', 0.0, None), ('zr_r', 2.7, None))
        """
        return self._layout

    def _make_layout(self, spec):
        theta = spec.dofs.index("theta") if "theta" in spec.dofs else None
        arms = {}
        for axle in spec.axles:
            g = np.asarray(axle.g_body, float)
            arms[axle.name] = (float(g.reshape(-1, g.shape[-1])[0, theta])
                               if theta is not None else 0.0)
        top = max(arms.values()) if arms else 0.0
        return tuple((f"zr_{w}", float(top - arms[w]) if x is None else x, side)
                     for w, (_, _, x, side) in self.tires)

    def _coordinates(self):
        """Coordinates: names, ``(body, coordinate) -> index``, masses, rigid count, wheels."""
        dofs, body_coord = [], {}
        masses = []
        for bname, body in self.bodies:
            vert = "zs" if bname == _MAIN else f"z_{bname}"
            body_coord[(bname, "zs")] = len(dofs)
            dofs.append(vert)
            masses.append(body.mass)
            for rot, j in body.inertia.items():
                body_coord[(bname, rot)] = len(dofs)
                dofs.append(rot if bname == _MAIN else f"{rot}_{bname}")
                masses.append(j)
        n_body = len(dofs)
        wheel_index = {}
        for wname, m in self.wheels:
            wheel_index[wname] = len(dofs)
            dofs.append(f"zu_{wname}")
            masses.append(m)
        if len(set(dofs)) != len(dofs):
            raise ValueError(f"coordinate names collide: {dofs}")
        return dofs, body_coord, masses, n_body, wheel_index

    @staticmethod
    def _point_vector(coefs, body_coord, wheel_index, shape, n):
        """``vec(point)``: the point's displacement over the coordinates (``shape + (n,)``)."""
        def vec(point):
            g = np.zeros(shape + (n,))
            if point.startswith("wheel_") and point[6:] in wheel_index:
                g[..., wheel_index[point[6:]]] = 1.0
            elif point in coefs:
                b, co = coefs[point]
                for c, v in co.items():
                    g[..., body_coord[(b, c)]] = v
            else:                                            # a body's centre
                g[..., body_coord[(point, "zs")]] = 1.0
            return g

        return vec

    def _axles(self, vec, wheel_index):
        """Each tired wheel's first connection to a non-wheel point; the indices used."""
        def is_wheel(point):
            return point.startswith("wheel_") and point[6:] in wheel_index

        axles, used = [], set()
        for wname, (kt, ct_, _, _) in self.tires:
            wp = f"wheel_{wname}"
            for k, (a, b, net, _) in enumerate(self.connections):
                if k in used or wp not in (a, b):
                    continue
                other = b if a == wp else a
                if is_wheel(other):
                    continue
                used.add(k)
                axles.append(Axle(wname, net, vec(other), wheel_index[wname], kt, ct_))
                break
            else:
                raise ValueError(f"wheel {wname!r} has a tire but no connection to a body "
                                 f"point (connect(point, {wp!r}, strut))")
        return axles, used

    def _links(self, vec, used):
        """The other connections and the anti-roll bars as links, with their outputs."""
        links, point_outputs, count = [], [], 0
        for k, (a, b, net, lname) in enumerate(self.connections):
            if k in used:
                continue
            count += 1
            lname = lname or f"link{count}"
            links.append(Link(lname, net, vec(a), vec(b)))
            point_outputs.append((f"defl_{lname}", 0, vec(a) - vec(b)))
        for bname, (lp, lw), (rp, rw), net, track in self.bars:
            t = np.asarray(track, float)[..., None]
            links.append(Link(bname, net, (vec(lp) - vec(lw)) / t, (vec(rp) - vec(rw)) / t))
        lnames = [lk.name for lk in links]
        if len(set(lnames)) != len(lnames):
            raise ValueError(f"link and anti-roll bar names collide: {lnames}")
        point_outputs += [(f"point_acc_{p}", 2, vec(p)) for p, _, _ in self.points]
        return links, point_outputs

    def _loads(self, vec, body_coord, n, axles):
        """Force inputs: one per body coordinate, then the loads and actuators."""
        eye = np.eye(n)
        loads = []
        for (bname, c), i in body_coord.items():
            if c == "zs":
                lname = "F_s" if bname == _MAIN else f"F_{bname}"
            else:
                lname = _MOM.get(c, f"M_{c}") if bname == _MAIN else f"M_{c}_{bname}"
            loads.append((lname, eye[i]))
        for lname, a, b in self.loads:
            g = vec(a) if b is None else vec(a) - vec(b)
            if g.ndim > 1:
                raise ValueError(f"load {lname!r} needs scalar point coefficients")
            loads.append((lname, g))
        names = [nm for nm, _ in loads] + [f"zr_{a.name}" for a in axles]
        if len(set(names)) != len(names):
            raise ValueError(f"input names collide: {names}")
        return loads

    def _make_spec(self):
        dofs, body_coord, masses, n_body, wheel_index = self._coordinates()
        n = len(dofs)
        coefs = {p: (b, dict(co)) for p, b, co in self.points}
        vals = [np.asarray(v, float) for _, (_, co) in coefs.items() for v in co.values()]
        shape = np.broadcast_shapes(*(np.shape(m) for m in masses), *(v.shape for v in vals))
        vec = self._point_vector(coefs, body_coord, wheel_index, shape, n)
        mass = np.zeros(shape + (n, n))
        for i, m in enumerate(masses):
            mass[..., i, i] = m
        axles, used = self._axles(vec, wheel_index)
        links, point_outputs = self._links(vec, used)
        loads = self._loads(vec, body_coord, n, axles)
        rigid_names = [dofs[i] for i in range(n_body)]

        def label(table, d, suffix):
            return table.get(d, f"{d}_{suffix}")

        spec = VehicleSpec(
            dofs=tuple(dofs), mass=mass, axles=tuple(axles), loads=tuple(loads),
            disp_outputs=tuple((d, i) for i, d in enumerate(dofs)),
            acc_outputs=tuple((label(_ACC, d, "acc"), i) for i, d in enumerate(rigid_names)),
            vel_outputs=tuple((label(_VEL, d, "vel"), i) for i, d in enumerate(rigid_names)),
            links=tuple(links), point_outputs=tuple(point_outputs),
        )
        outs = spec.outputs
        dup = sorted({o for o in outs if outs.count(o) > 1})
        if dup:
            raise ValueError(f"output names collide: {', '.join(dup)} (rename the link, "
                             "point, body or wheel)")
        return spec

    def __repr__(self):
        return (f"VehicleModel(bodies={dict(self.bodies)!r}, wheels={dict(self.wheels)!r}, "
                f"{len(self.connections)} connections)")
