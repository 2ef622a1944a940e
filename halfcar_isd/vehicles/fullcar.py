r"""Full-car model: bounce, pitch, roll and four wheels, any network at each corner.

Rigid coordinates (SI units): ``zs`` body bounce at the centre of mass (m, up
positive), ``theta`` pitch (rad, nose up positive), ``phi`` roll (rad, positive when the
right side rises), ``zu_fl``, ``zu_fr``, ``zu_rl``, ``zu_rr`` the wheels (m, up
positive). Small-angle kinematics: the body points above the wheels move

.. math::

    z_{fl} = z_s + l_f\theta - t_f\phi, \quad z_{fr} = z_s + l_f\theta + t_f\phi,\quad
    z_{rl} = z_s - l_r\theta - t_r\phi, \quad z_{rr} = z_s - l_r\theta + t_r\phi,

(:math:`t_f, t_r` half tracks). Seen from behind, left is left::

        left (l)            right (r)
       z_s - t phi  ----+----  z_s + t phi        phi > 0: right side up
                        | z_s
       front (f): + lf theta,  rear (r): - lr theta          theta > 0: nose up

Each corner has a strut (any :class:`~halfcar_isd.OnePort`) from its body point
to its wheel and a tire (``kt``, ``ct``) from the wheel to the road. An anti-roll bar on
an axle is a one-port acting on the bar's twist

.. math:: \psi = \frac{x_l - x_r}{2t}, \qquad x = z_{body\ point} - z_u,

with torsional values (a :class:`~halfcar_isd.Spring` of ``k`` N m/rad, a
damper in N m s/rad, an inerter in kg m^2). At the wheels it is a vertical element of
:math:`k/(2t)^2` on the difference of the left and right deflections; it adds
:math:`k` to the body roll stiffness and nothing to bounce or pitch. Roll-centre
heights are not modelled (the body rolls about the line through the centre of mass).

Signals
    inputs ``zr_fl``, ``zr_fr``, ``zr_rl``, ``zr_rr`` (m), ``F_s`` (N), ``M_pitch``,
    ``M_roll`` (N m), ``Fa_fl`` .. ``Fa_rr`` (N, actuators in parallel with the
    struts, positive extends); outputs ``zs``, ``theta``, ``phi``, ``zu_*``,
    ``body_acc``, ``pitch_acc``, ``roll_acc``, ``defl_*`` (body point minus wheel),
    ``tire_*`` (dynamic tire loads, compression positive), ``body_vel``, ``pitch_vel``,
    ``roll_vel``, then ``point_acc_*`` and ``point_vel_*`` (the four body points).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, TypeAlias

import numpy as np

from ..networks.oneport import OnePort
from .base import ModelBase, check_magnitudes, check_name, static_support_warning
from .params import FullCarParams
from .spec import Axle, Link, VehicleSpec

if TYPE_CHECKING:
    import control

__all__ = ["CORNERS", "FullCar", "full_car"]

#: Corner names, in signal order.
CORNERS = ("fl", "fr", "rl", "rr")
_AXLES = ("front", "rear")
#: One network for every key, or a dict over some keys (missing keys: no network).
Networks: TypeAlias = "OnePort | dict[str, OnePort | None] | None"


def _check_net(net, what):
    if net is not None and not isinstance(net, OnePort):
        raise TypeError(f"{what} must be a OnePort (e.g. Spring(k) | Damper(c)) or None; "
                        f"got {net!r}")
    return net


def _corner_dict(value, keys, what):
    """A OnePort for all keys, or a dict over (a subset of) ``keys``; missing -> None."""
    if value is None or isinstance(value, OnePort):
        return {k: value for k in keys}
    if not isinstance(value, dict):
        raise TypeError(f"{what} must be a OnePort, None or a dict with keys "
                        f"{', '.join(map(repr, keys))}; got {value!r}")
    unknown = sorted(set(value) - set(keys), key=str)
    if unknown:
        raise ValueError(f"unknown {what} key(s) {', '.join(map(repr, unknown))}; "
                         f"use {', '.join(map(repr, keys))}")
    return {k: _check_net(value.get(k), f"{what}[{k!r}]") for k in keys}


def corner_points(p):
    """Body-point vectors over ``(zs, theta, phi)`` for each corner, batched.

    Returns
    -------
    dict
        Corner -> ndarray of shape ``(..., 3)``.
    """
    lf, lr, tf, tr = (np.asarray(getattr(p, k), float) for k in ("lf", "lr", "tf", "tr"))
    return {"fl": np.stack(np.broadcast_arrays(1.0, lf, -tf), -1),
            "fr": np.stack(np.broadcast_arrays(1.0, lf, tf), -1),
            "rl": np.stack(np.broadcast_arrays(1.0, -lr, -tr), -1),
            "rr": np.stack(np.broadcast_arrays(1.0, -lr, tr), -1)}


class FullCar(ModelBase):
    """Full car (7 rigid DOF) with a network at each corner and optional anti-roll bars.

    Parameters
    ----------
    params : FullCarParams, optional
    struts : OnePort or dict, optional
        One network for all four corners, or a dict over ``'fl', 'fr', 'rl', 'rr'``
        (missing corners: no strut).
    antiroll : OnePort or dict, optional
        Anti-roll networks over ``'front', 'rear'`` acting on the twist
        :math:`(x_l - x_r)/(2t)`, torsional values (module docstring).
    name : str, optional

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> car = hc.FullCar(hc.FullCarParams(), struts=hc.paper_isd(),
    ...                  antiroll={'front': hc.Spring(15e3)})
    >>> sys = car.system()
    >>> sys.nstates, sys.input_labels[:4]
    (22, ['zr_fl', 'zr_fr', 'zr_rl', 'zr_rr'])
    >>> car.matrices().dofs[:7]
    ('zs', 'theta', 'phi', 'zu_fl', 'zu_fr', 'zu_rl', 'zu_rr')
    """

    params: FullCarParams
    corner_struts: dict[str, OnePort | None]    #: corner -> strut network
    antiroll: dict[str, OnePort | None]         #: 'front'/'rear' -> anti-roll network

    def __init__(self, params: FullCarParams | None = None, struts: Networks = None,
                 antiroll: Networks = None, name: str = "full_car") -> None:
        params = FullCarParams() if params is None else params
        if not isinstance(params, FullCarParams):
            raise TypeError(f"params must be FullCarParams; got {type(params).__name__}")
        self._set(params=params, corner_struts=_corner_dict(struts, CORNERS, "struts"),
                  antiroll=_corner_dict(antiroll, _AXLES, "antiroll"), name=check_name(name))
        check_magnitudes(self.spec(), params)
        if self.is_scalar:
            static_support_warning(self.spec())

    def _args(self):
        return (self.params, dict(self.corner_struts), dict(self.antiroll), self.name)

    @property
    def struts(self) -> tuple[OnePort | None, ...]:
        """Every network: the four corners, then the front and rear anti-roll bars."""
        return tuple(self.corner_struts[c] for c in CORNERS) + tuple(
            self.antiroll[a] for a in _AXLES)

    def spec(self) -> VehicleSpec:
        p = self.params
        pts = corner_points(p)
        shape = np.broadcast_shapes(*(np.shape(getattr(p, f)) for f in
                                      ("ms", "jx", "jy", "mu_fl", "mu_fr", "mu_rl", "mu_rr")),
                                    *(g.shape[:-1] for g in pts.values()))
        mass = np.zeros(shape + (7, 7))
        for i, f in enumerate(("ms", "jy", "jx", "mu_fl", "mu_fr", "mu_rl", "mu_rr")):
            mass[..., i, i] = getattr(p, f)
        zero4 = np.zeros(4)
        g = {c: np.concatenate([pts[c], np.broadcast_to(zero4, pts[c].shape[:-1] + (4,))], -1)
             for c in CORNERS}
        axles = tuple(Axle(c, self.corner_struts[c], g[c], 3 + i, getattr(p, f"kt_{c}"),
                           getattr(p, f"ct_{c}")) for i, c in enumerate(CORNERS))
        links = []
        for ax, (left, right), t in (("front", ("fl", "fr"), p.tf), ("rear", ("rl", "rr"), p.tr)):
            if self.antiroll[ax] is None:
                continue
            t2 = 2 * np.asarray(t, float)[..., None]
            links.append(Link(f"arb_{ax}", self.antiroll[ax],
                              axles[CORNERS.index(left)].d_rigid(7) / t2,
                              axles[CORNERS.index(right)].d_rigid(7) / t2))
        eye = np.eye(7)
        return VehicleSpec(
            dofs=("zs", "theta", "phi", "zu_fl", "zu_fr", "zu_rl", "zu_rr"), mass=mass,
            axles=axles,
            loads=(("F_s", eye[0]), ("M_pitch", eye[1]), ("M_roll", eye[2])),
            disp_outputs=(("zs", 0), ("theta", 1), ("phi", 2), ("zu_fl", 3), ("zu_fr", 4),
                          ("zu_rl", 5), ("zu_rr", 6)),
            acc_outputs=(("body_acc", 0), ("pitch_acc", 1), ("roll_acc", 2)),
            vel_outputs=(("body_vel", 0), ("pitch_vel", 1), ("roll_vel", 2)),
            links=tuple(links),
            point_outputs=tuple((f"point_acc_{c}", 2, g[c]) for c in CORNERS)
            + tuple((f"point_vel_{c}", 1, g[c]) for c in CORNERS),
        )

    def road_layout(self) -> tuple[tuple[str, float, str], ...]:
        """Road inputs as ``(name, x, side)``: ``x`` m behind the front axle, side
        ``'left'``/``'right'`` (scalar parameters only).

        Examples
        --------
        >>> FullCar().road_layout()[2]
        ('zr_rl', 2.5, 'left')
        """
        L = float(self.params.lf) + float(self.params.lr)
        return (("zr_fl", 0.0, "left"), ("zr_fr", 0.0, "right"), ("zr_rl", L, "left"),
                ("zr_rr", L, "right"))

    def track_widths(self) -> tuple[float, float]:
        """Front and rear tracks ``(2 tf, 2 tr)``, m."""
        return (2 * float(self.params.tf), 2 * float(self.params.tr))

    def __repr__(self) -> str:
        parts = ", ".join(f"{c}={self.corner_struts[c]!r}" for c in CORNERS)
        bars = ", ".join(f"{a}={self.antiroll[a]!r}" for a in _AXLES
                         if self.antiroll[a] is not None)
        return f"FullCar({self.params!r}, struts=({parts}), antiroll=({bars}))"


def full_car(params: FullCarParams | None = None, struts: Networks = None,
             antiroll: Networks = None) -> control.StateSpace:
    """Full-car :class:`control.StateSpace`; ``FullCar(params, struts, antiroll).system()``.

    Examples
    --------
    >>> import halfcar_isd as hc
    >>> sys = hc.full_car(hc.FullCarParams(), struts=hc.conventional())
    >>> sys.nstates, sys.output_labels[:3]
    (14, ['zs', 'theta', 'phi'])
    """
    return FullCar(params, struts, antiroll).system()
