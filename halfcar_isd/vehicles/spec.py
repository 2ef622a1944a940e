"""Generic description of a vehicle: rigid masses, axles (strut + tire), links, loads.

Both assembly paths start from a :class:`VehicleSpec`: the python-control block
interconnection (:mod:`halfcar_isd.vehicles.assembly`) and the direct ``M, C, K``
assembly (:mod:`halfcar_isd.vehicles.mck`). Quarter, half and full cars are three short
instances; :class:`halfcar_isd.Vehicle` builds any other one.

Geometry is linear: every point is a vector ``g`` over the rigid coordinates ``q``,
its displacement ``g @ q`` (``zs + lf*theta`` at the front of a half car,
``zs - lr*theta`` at the rear). A one-port network acts on the relative
displacement ``x = d @ q`` of its two ends, ``d = g_a - g_b``, with the tension
``F`` (positive when it pulls the ends together: generalized force ``-d F``):

* :class:`Axle`: a strut from a body point to a wheel plus the tire; it owns the
  signals ``zr_<a>``, ``Fa_<a>``, ``defl_<a>``, ``tire_<a>``;
* :class:`Link`: any other connection between two points (body-body, wheel-wheel, a
  seat, a trailer hitch), or a generalized one: an anti-roll bar acts on the twist
  ``(x_left - x_right) / (2 t)`` (``g_a = d_left/(2t)``, ``g_b = d_right/(2t)``), so its
  network's values are torsional (N m/rad, N m s/rad, kg m^2).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._base.types import FloatArray, Value

if TYPE_CHECKING:
    from ..networks.oneport import OnePort

__all__ = ["Axle", "Link", "VehicleSpec"]


@dataclass(frozen=True)
class Axle:
    """One corner: strut between a body point and a wheel, tire between wheel and road.

    Attributes
    ----------
    name : str
        Suffix of the axle's signals (``'f'``, ``'r'``; ``''`` for a quarter car).
    strut : OnePort or None
        Suspension network (``None``: no connection).
    g_body : ndarray, shape (..., n_rigid)
        Body attachment point as a combination of the rigid coordinates.
    wheel : int
        Index of the wheel's rigid coordinate.
    kt, ct : float or ndarray
        Tire stiffness (N/m) and damping (N s/m).
    """

    name: str
    strut: OnePort | None
    g_body: np.ndarray
    wheel: int
    kt: Value
    ct: Value

    @property
    def sfx(self) -> str:
        """Signal suffix, ``'_f'`` or ``''``."""
        return f"_{self.name}" if self.name else ""

    def d_rigid(self, n_rigid: int) -> FloatArray:
        """Deflection vector over the rigid coordinates: body point minus wheel."""
        e = np.zeros(n_rigid)
        e[self.wheel] = 1.0
        return np.asarray(self.g_body, dtype=float) - e


@dataclass(frozen=True)
class Link:
    """A one-port network between two points (neither a tire nor an axle's strut).

    Attributes
    ----------
    name : str
        Name of the link (internal signals ``strut_link_<name>``, nodes ``zn_<name><i>``).
    network : OnePort or None
    g_a, g_b : ndarray, shape (..., n_rigid)
        The two ends as combinations of the rigid coordinates; the network's
        displacement is ``(g_a - g_b) @ q``.
    """

    name: str
    network: OnePort | None
    g_a: np.ndarray
    g_b: np.ndarray

    @property
    def sfx(self) -> str:
        """Signal suffix of the internal signals, ``'_link_<name>'``."""
        return f"_link_{self.name}"

    @property
    def strut(self) -> OnePort | None:
        """The network (same attribute name as :attr:`Axle.strut`)."""
        return self.network

    def d_rigid(self, n_rigid: int) -> FloatArray:
        """Relative displacement vector ``g_a - g_b`` over the rigid coordinates.

        ``n_rigid`` is not needed here (``g_a`` and ``g_b`` have that length already):
        the signature is :meth:`Axle.d_rigid`'s, since the assemblies call it on every
        connection of :attr:`VehicleSpec.connections` alike.
        """
        ga, gb = np.asarray(self.g_a, dtype=float), np.asarray(self.g_b, dtype=float)
        return ga - gb


@dataclass(frozen=True)
class VehicleSpec:
    """Rigid masses plus axles plus external loads; the common source of both assemblies.

    Attributes
    ----------
    dofs : tuple of str
        Names of the rigid coordinates (``zs``, ``theta``, ``zu_f``, ...).
    mass : ndarray, shape (..., n, n)
        Mass matrix of the rigid bodies (no inerters).
    axles : tuple of Axle
    loads : tuple of (str, ndarray)
        External load inputs and their generalized-force vectors (``F_s``, ``M_s``).
    disp_outputs, acc_outputs : tuple of (str, int)
        Outputs equal to a rigid coordinate or to its second derivative.
    vel_outputs : tuple of (str, int)
        Outputs equal to the first derivative of a rigid coordinate (listed after
        the tire loads, so that the earlier outputs keep their positions).
    links : tuple of Link
        Connections between any two points besides the axles' struts.
    point_outputs : tuple of (str, int, ndarray)
        Outputs ``g @ q`` (order 0), ``g @ qdot`` (1) or ``g @ qddot`` (2) of any point
        vector ``g`` (shape ``(..., n_rigid)``), listed last.
    """

    dofs: tuple[str, ...]
    mass: np.ndarray
    axles: tuple[Axle, ...]
    loads: tuple[tuple[str, np.ndarray], ...]
    disp_outputs: tuple[tuple[str, int], ...]
    acc_outputs: tuple[tuple[str, int], ...]
    vel_outputs: tuple[tuple[str, int], ...] = ()
    links: tuple[Link, ...] = ()
    point_outputs: tuple[tuple[str, int, np.ndarray], ...] = ()

    @property
    def n_rigid(self) -> int:
        return len(self.dofs)

    @property
    def connections(self) -> tuple[Axle | Link, ...]:
        """Every network of the spec: the axles' struts, then the links."""
        return tuple(self.axles) + tuple(self.links)

    @property
    def inputs(self) -> tuple[str, ...]:
        """Input names: road displacements, loads, actuator forces."""
        return (tuple(f"zr{a.sfx}" for a in self.axles) + tuple(n for n, _ in self.loads)
                + tuple(f"Fa{a.sfx}" for a in self.axles))

    @property
    def outputs(self) -> tuple[str, ...]:
        """Output names: displacements, accelerations, deflections, tire loads, velocities."""
        return (tuple(n for n, _ in self.disp_outputs) + tuple(n for n, _ in self.acc_outputs)
                + tuple(f"defl{a.sfx}" for a in self.axles)
                + tuple(f"tire{a.sfx}" for a in self.axles)
                + tuple(n for n, _ in self.vel_outputs)
                + tuple(n for n, _, _ in self.point_outputs))
