r"""H2 / LQG output feedback from stated measurements, two Riccati equations (scipy).

Generalised plant (road-relative states, :mod:`halfcar_isd.control.relative`)

.. math::

    \dot x = A x + B_u u + B_w w, \qquad m = C_m x + D_{mu} u + n,

with :math:`w` the road velocities (white on an ISO road with waviness 2: the road's
shaping filter is the integrator :math:`z_r = w/s`, already absorbed by the relative
coordinates), two-sided intensity :math:`W = q I`, :math:`q = 2\pi^2 n_0^2 G_d(n_0) v`,
front and rear taken as independent in the design, and :math:`n` white measurement noise
of intensity :math:`V = \mathrm{diag}(v_i)`. The cost is the LQR's
(:mod:`halfcar_isd.control.lqr`), :math:`J = E[x^TQx + 2x^TNu + u^T\tilde R u]`.

Separation (no slycot: both equations by :func:`scipy.linalg.solve_continuous_are`)

.. math::

    K = \tilde R^{-1}(B_u^T X + N^T), \qquad
    A S + S A^T - S C_m^T V^{-1} C_m S + B_w W B_w^T = 0,\quad L = S C_m^T V^{-1},

controller :math:`\dot{\hat x} = A\hat x + B_u u + L(m - C_m\hat x - D_{mu}u)`,
:math:`u = -K\hat x`; optimal cost on independent road velocities

.. math:: J^* = \mathrm{tr}(X B_w W B_w^T) + \mathrm{tr}(\tilde R K S K^T).

Evaluation: the closed loop (:attr:`H2Design.closed_loop`) has the road displacements and
the noise inputs ``noise_<measurement>``; :attr:`H2Design.rms` adds the exact road part
(:func:`halfcar_isd.stochastic_rms`, the wheelbase delay exact: the rear road is the front
one delayed, which the design ignores) and the exact noise part (Lyapunov equation),
independent of each other. :func:`halfcar_isd.compare` sees the road inputs only.
When python-control's ``h2syn`` is usable (slycot installed) the tests cross-check the
controller with it; it is never required.

Measured signals: the ``measurements`` (zero-DC outputs such as ``defl_f``,
``body_acc``, ``tire_f``, or rates such as ``defl_f_dot``), each with its noise.
"""

from __future__ import annotations

import numbers

import numpy as np
import scipy.linalg

from ._design import LinearDesign, check_road
from .lqr import lqr_gain
from .relative import close_loop, relative_plant

__all__ = ["H2Design", "h2"]


def _noise(measurements, noise):
    if isinstance(noise, dict):
        unknown = set(noise) - set(measurements)
        if unknown:
            raise ValueError(f"noise given for signals that are not measured: {sorted(unknown)}")
        missing = [m for m in measurements if m not in noise]
        if missing:
            raise ValueError(f"noise intensity missing for {missing}")
        vals = [noise[m] for m in measurements]
    else:
        vals = [noise] * len(measurements)
    out = []
    for m, v in zip(measurements, vals, strict=True):
        if (isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real)
                or not np.isfinite(v) or v <= 0):
            raise ValueError(f"noise intensity of {m!r} must be a finite real > 0 "
                             f"(unit^2 s); got {v!r}")
        out.append(float(v))
    return np.array(out)


class H2Design(LinearDesign):
    """Result of :func:`h2`.

    Attributes
    ----------
    K, X : ndarray
        State-feedback gain and its Riccati solution.
    L, S : ndarray
        Kalman gain and the estimation-error covariance (filter Riccati solution).
    W, V : ndarray
        Road-velocity and measurement-noise intensities used in the design.
    closed_loop : control.StateSpace
        Inputs: road displacements, loads, ``noise_<measurement>``.
    """

    def __init__(self, plant, K, X, QRN, L, S, W, V, ctrl, weights, road, speed, name):
        cl = close_loop(plant, ctrl, noise=True, name=name)
        super().__init__(plant, ctrl, cl, weights, road, speed)
        self.K, self.X, self.L, self.S, self.W, self.V = K, X, L, S, W, V
        self.Q, self.R, self.N = QRN
        self._noise_rms = None

    @property
    def h2_cost(self):
        r""":math:`\mathrm{tr}(X B_w W B_w^T) + \mathrm{tr}(\tilde R K S K^T)`: the optimal
        cost on independent white road velocities."""
        Bw = self.plant.Bw
        return float(np.trace(self.X @ Bw @ self.W @ Bw.T)
                     + np.trace(self.R @ self.K @ self.S @ self.K.T))

    @property
    def rms_noise(self):
        r"""RMS of every output due to the measurement noise alone (exact, Lyapunov)."""
        if self._noise_rms is None:
            cl = self.closed_loop
            cols = [i for i, s in enumerate(cl.input_labels) if s.startswith("noise_")]
            A, B, C = np.asarray(cl.A), np.asarray(cl.B)[:, cols], np.asarray(cl.C)
            if np.any(np.asarray(cl.D)[:, cols]):   # pragma: no cover - Dk = 0
                raise ValueError("white noise feeds through: infinite RMS")
            P = scipy.linalg.solve_continuous_lyapunov(A, -B @ self.V @ B.T)
            var = np.maximum(np.einsum("ij,jk,ik->i", C, P, C), 0.0)
            self._noise_rms = dict(zip(cl.output_labels, np.sqrt(var).tolist(), strict=True))
        return dict(self._noise_rms)

    @property
    def rms_road(self):
        """RMS of every output due to the road alone (exact, wheelbase delay included)."""
        return LinearDesign.rms.fget(self)

    @property
    def rms(self):
        """Exact RMS of every output, road and measurement noise together."""
        road, noise = self.rms_road, self.rms_noise
        return {k: float(np.hypot(road[k], noise[k])) for k in road}

    def __repr__(self):
        return f"H2Design({self.plant.model.name}, measurements={self.measurements})"


def h2(model, weights, measurements, noise, road, speed, name="H2"):
    r"""H2 (LQG) output-feedback active suspension (module docstring).

    Parameters
    ----------
    model : HalfCar or QuarterCar
    weights : dict
        As for :func:`~halfcar_isd.control.lqr`.
    measurements : sequence of str
        Measured signals (zero-DC outputs, relative states or ``<output>_dot`` rates).
    noise : float or dict
        Two-sided intensity of the white measurement noise (unit^2 s; e.g. m^2 s for a
        deflection), one value for all or a dict per measurement (> 0).
    road : ISORoad
        Design and evaluation road; the design needs white road velocity (waviness 2).
    speed : float
        m/s.
    name : str

    Returns
    -------
    H2Design

    Examples
    --------
    >>> import halfcar_isd as hc, halfcar_isd.control as hcc
    >>> q = hc.QuarterCar(hc.QuarterCarParams(), hc.conventional())
    >>> d = hcc.h2(q, {'body_acc': 1.0, 'defl': 1e4, 'tire': 1e-5, 'Fa': 1e-8},
    ...            measurements=('defl', 'body_acc'), noise={'defl': 1e-10, 'body_acc': 1e-4},
    ...            road=hc.ISORoad('B'), speed=40 / 3.6)
    >>> d.controller.input_labels, d.controller.nstates
    (['defl', 'body_acc'], 4)
    """
    from ..road import ISORoad

    road, speed = check_road(road, speed)
    if not isinstance(road, ISORoad) or road.waviness != 2.0:
        raise ValueError("the H2 design needs an ISORoad with waviness 2 (white road "
                         f"velocity); got {road!r}")
    if isinstance(measurements, str) or not measurements:
        raise TypeError("measurements must be a non-empty sequence of signal names")
    measurements = list(measurements)
    plant = relative_plant(model)
    K, X, QRN = lqr_gain(plant, weights)
    Cm, Dmu, _ = plant.signal_rows(measurements)
    V = np.diag(_noise(measurements, noise))
    q = road.velocity_intensity(speed)
    W = q * np.eye(len(plant.road))
    Bw, A, Bu = plant.Bw, plant.A, plant.Bu
    S = scipy.linalg.solve_continuous_are(A.T, Cm.T, Bw @ W @ Bw.T, V)
    S = (S + S.T) / 2
    L = S @ Cm.T @ np.linalg.inv(V)
    Ak = A - Bu @ K - L @ Cm + L @ Dmu @ K
    import control as ct

    ctrl = ct.ss(Ak, L, -K, np.zeros((K.shape[0], len(measurements))),
                 inputs=measurements, outputs=list(plant.actuator_names),
                 states=[f"{s}_hat" for s in plant.states], name="h2_controller")
    return H2Design(plant, K, X, QRN, L, S, W, V, ctrl, weights, road, speed, name)
