r"""Full-state LQR active suspension with output weights (exact cost, cross term).

Cost
    .. math::

        J = \lim_{t\to\infty} E\big[z^T W z + u^T R u\big], \qquad
        z = C_z x_{rel} + D_z u,

    with :math:`W = \mathrm{diag}(w_i)` over weighted zero-DC outputs (accelerations,
    deflections, tire loads, velocities) and :math:`R = \mathrm{diag}(r_j)` over the
    actuator forces. The accelerations and tire loads depend directly on the actuator
    forces (:math:`D_z \ne 0`), so in state form

    .. math::

        J = E[x^T Q x + 2 x^T N u + u^T \tilde R u],\quad Q = C_z^T W C_z,\
        N = C_z^T W D_z,\ \tilde R = R + D_z^T W D_z,

    and the gain is ``ct.lqr(A, B_u, Q, R~, N)``: :math:`u = -K x_{rel}`,
    :math:`K = \tilde R^{-1}(B_u^T X + N^T)` with :math:`X` the stabilising solution of
    the Riccati equation. On white road velocities of two-sided intensity :math:`q`
    (ISO roads with waviness 2), independent between the road inputs, the optimal cost
    is :math:`J^* = q\,\mathrm{tr}(B_w^T X B_w)` (:attr:`LQRDesign.riccati_cost`); the
    half car's rear road is the front one delayed, which the evaluation
    (:attr:`LQRDesign.cost`, :func:`halfcar_isd.stochastic_rms`) keeps exactly.

Measured signals
    Every relative state: the absolute velocities of body (bounce, pitch), wheels and
    inner strut nodes, and every deflection (strut, tire, inner nodes) relative to the
    static equilibrium on the road.
"""

from __future__ import annotations

import control as ct
import numpy as np

from ._design import LinearDesign, check_road, parse_weights
from .relative import _static_controller, close_loop, relative_plant

__all__ = ["LQRDesign", "lqr", "lqr_gain"]


def lqr_gain(plant, weights):
    r"""The LQR gain and Riccati solution for ``weights`` on a :class:`RelativePlant`.

    Returns ``(K, X, (Q, R~, N))``.
    """
    _, w, Cz, Dz, r = parse_weights(plant, weights)
    Wz = np.diag(w)
    Q = Cz.T @ Wz @ Cz
    N = Cz.T @ Wz @ Dz
    Rt = np.diag(r) + Dz.T @ Wz @ Dz
    if np.linalg.eigvalsh(Rt)[0] <= 1e-14 * max(np.abs(Rt).max(), 1e-300):
        raise ValueError(f"the actuator weights make R + Dz'W Dz singular: weight every "
                         f"actuator {list(plant.actuator_names)} (> 0)")
    Q = (Q + Q.T) / 2
    K, X, _ = ct.lqr(plant.A, plant.Bu, Q, Rt, N)
    return np.asarray(K, float), np.asarray(X, float), (Q, Rt, N)


class LQRDesign(LinearDesign):
    """Result of :func:`lqr`.

    Attributes
    ----------
    K : ndarray (n_actuators, n_states)
        Gain on the relative states, :math:`u = -K x_{rel}`.
    gain : control.StateSpace
        The same as a static named system (inputs: relative states, outputs: actuator
        forces); equal to :attr:`controller`.
    X : ndarray
        Riccati solution.
    Q, R, N : ndarray
        State-form weights (:math:`R` is :math:`\\tilde R = R + D_z^T W D_z`).
    closed_loop, controller, plant, rms, cost
        See :class:`~halfcar_isd.control._design.LinearDesign`.
    """

    def __init__(self, plant, K, X, QRN, weights, road, speed, name):
        gain = _static_controller(-K, plant.states, plant.actuator_names, "lqr_gain")
        cl = close_loop(plant, gain, name=name)
        super().__init__(plant, gain, cl, weights, road, speed)
        self.K, self.X = K, X
        self.Q, self.R, self.N = QRN
        self.gain = gain

    @property
    def riccati_cost(self):
        r"""Optimal cost :math:`q\,\mathrm{tr}(B_w^T X B_w)` on independent white road
        velocities of the road's intensity :math:`q` (ISO, waviness 2)."""
        from ..road import ISORoad

        if not isinstance(self.road, ISORoad) or self.road.waviness != 2.0:
            raise ValueError("riccati_cost needs an ISORoad with waviness 2 (white road "
                             "velocity)")
        q = self.road.velocity_intensity(self.speed)
        Bw = self.plant.Bw
        return float(q * np.trace(Bw.T @ self.X @ Bw))

    def __repr__(self):
        return (f"LQRDesign({self.plant.model.name}, weights={self.weights}, "
                f"poles min damping {np.min(-self.poles.real / np.abs(self.poles)):.3g})")


def lqr(model, weights, road=None, speed=None, name="LQR"):
    r"""Full-state LQR active suspension of a vehicle (module docstring).

    Parameters
    ----------
    model : HalfCar or QuarterCar
        The passive vehicle; the actuators ``Fa...`` act in parallel with its struts.
    weights : dict
        Signal -> weight (1/unit^2): zero-DC outputs (``body_acc``, ``pitch_acc``,
        ``defl_f``, ``tire_f``, ``body_vel`` ...), relative states, and every actuator
        (``Fa_f``, ``Fa_r``; ``Fa`` on a quarter car, > 0 unless the weighted outputs
        already penalise it).
    road : Road, optional
        Evaluation road for :attr:`~LQRDesign.rms` and :attr:`~LQRDesign.cost` (the
        gain does not depend on it).
    speed : float, optional
        m/s, with ``road``.
    name : str
        Name of the closed loop.

    Returns
    -------
    LQRDesign

    Examples
    --------
    >>> import halfcar_isd as hc, halfcar_isd.control as hcc
    >>> q = hc.QuarterCar(hc.QuarterCarParams(), hc.conventional())
    >>> d = hcc.lqr(q, {'body_acc': 1.0, 'defl': 1e4, 'tire': 1e-5, 'Fa': 1e-8},
    ...             road=hc.ISORoad('B'), speed=40 / 3.6)
    >>> d.closed_loop.output_labels[-1], bool(max(d.poles.real) < 0)
    ('Fa', True)
    >>> abs(d.cost / d.riccati_cost - 1) < 1e-8
    True
    """
    road, speed = check_road(road, speed)
    plant = relative_plant(model)
    K, X, QRN = lqr_gain(plant, weights)
    return LQRDesign(plant, K, X, QRN, weights, road, speed, name)
