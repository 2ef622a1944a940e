"""Generic description of a vehicle: rigid masses, axles (strut + tire) and loads.

Both assembly paths start from a :class:`Plant`: the python-control block
interconnection (:mod:`halfcar_isd.assembly`) and the direct ``M, C, K``
assembly (:mod:`halfcar_isd.mck`). Quarter and half cars are two instances.

Geometry is linear: the displacement of the body point an axle's strut is
attached to is ``g_body @ q`` over the rigid coordinates ``q`` (``zs + lf*theta``
at the front of a half car, ``zs - lr*theta`` at the rear).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Axle", "Plant"]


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
    strut: object
    g_body: np.ndarray
    wheel: int
    kt: object
    ct: object

    @property
    def sfx(self):
        """Signal suffix, ``'_f'`` or ``''``."""
        return f"_{self.name}" if self.name else ""

    def d_rigid(self, n_rigid):
        """Deflection vector over the rigid coordinates: body point minus wheel."""
        e = np.zeros(n_rigid)
        e[self.wheel] = 1.0
        return np.asarray(self.g_body, dtype=float) - e


@dataclass(frozen=True)
class Plant:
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
        Outputs equal to the first derivative of a rigid coordinate (listed last, after
        the tire loads, so that the earlier outputs keep their positions).
    """

    dofs: tuple
    mass: np.ndarray
    axles: tuple
    loads: tuple
    disp_outputs: tuple
    acc_outputs: tuple
    vel_outputs: tuple = ()

    @property
    def n_rigid(self):
        return len(self.dofs)

    @property
    def inputs(self):
        """Input names: road displacements, loads, actuator forces."""
        return (tuple(f"zr{a.sfx}" for a in self.axles) + tuple(n for n, _ in self.loads)
                + tuple(f"Fa{a.sfx}" for a in self.axles))

    @property
    def outputs(self):
        """Output names: displacements, accelerations, deflections, tire loads, velocities."""
        return (tuple(n for n, _ in self.disp_outputs) + tuple(n for n, _ in self.acc_outputs)
                + tuple(f"defl{a.sfx}" for a in self.axles)
                + tuple(f"tire{a.sfx}" for a in self.axles)
                + tuple(n for n, _ in self.vel_outputs))
