r"""H2 / LQG output feedback from stated measurements, two Riccati equations (scipy).

Generalised plant (road-relative states, :mod:`halfcar_isd.control.relative`)

.. math::

    \dot x = A x + B_u u + B_w w, \qquad m = C_m x + D_{mu} u + n,

with :math:`w` the road velocities (white on an ISO road with waviness 2: the road's
shaping filter is the integrator :math:`z_r = w/s`, already absorbed by the relative
coordinates), two-sided intensity :math:`W = q I`, :math:`q = 2\pi^2 n_0^2 G_d(n_0) v`,
front and rear taken as independent in the design, and :math:`n` white measurement noise
of intensity :math:`V = \mathrm{diag}(v_i)`. The cost is the LQR's
(:mod:`halfcar_isd.control.lqr_design`), :math:`J = E[x^TQx + 2x^TNu + u^T\tilde R u]`.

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
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
import scipy.linalg

from ._linear_design import LinearDesign, certify_stable, check_road
from .lqr_design import _axis_text, lqr_gain, riccati_obstruction
from .relative import close_loop, relative_plant

if TYPE_CHECKING:
    from ..roads import Road
    from ..vehicles.base import ModelBase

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
    def h2_cost(self) -> float:
        r""":math:`\mathrm{tr}(X B_w W B_w^T) + \mathrm{tr}(\tilde R K S K^T)`: the optimal
        cost on independent white road velocities."""
        Bw = self.plant.Bw
        return float(np.trace(self.X @ Bw @ self.W @ Bw.T)
                     + np.trace(self.R @ self.K @ self.S @ self.K.T))

    @property
    def rms_noise(self) -> dict[str, float]:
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
            n = self.plant.A.shape[0]            # relative states: x_rel = x off the road
            self._noise_rms.update(zip(self.plant.states,
                                       np.sqrt(np.maximum(np.diag(P)[:n], 0.0)).tolist(),
                                       strict=True))
        return {k: self._noise_rms[k] for k in self.closed_loop.output_labels}

    def _weighted_rms(self):
        road = LinearDesign._weighted_rms(self)
        self.rms_noise                                    # noqa: B018 - fills the cache
        return {k: float(np.hypot(v, self._noise_rms[k])) for k, v in road.items()}

    @property
    def rms_road(self) -> dict[str, float]:
        """RMS of every output due to the road alone (exact, wheelbase delay included)."""
        return super().rms

    @property
    def rms(self) -> dict[str, float]:
        """Exact RMS of every output, road and measurement noise together."""
        road, noise = self.rms_road, self.rms_noise
        return {k: float(np.hypot(road[k], noise[k])) for k in road}

    def __repr__(self):
        return f"H2Design({self.plant.model.name}, measurements={self.measurements})"


def h2(model: ModelBase, weights: Mapping[str, float], measurements: Sequence[str],
       noise: float | Mapping[str, float], road: Road, speed: float,
       name: str = "H2") -> H2Design:
    r"""H2 (LQG) output-feedback active suspension (module docstring).

    Parameters
    ----------
    model : QuarterCar, HalfCar, FullCar or VehicleModel
    weights : dict
        As for :func:`~halfcar_isd.control.lqr`.
    measurements : sequence of str
        Measured signals (zero-DC outputs, relative states or ``<output>_dot`` rates).
    noise : float or dict
        Two-sided intensity of the white measurement noise (unit^2 s; e.g. m^2 s for a
        deflection), one value for all or a dict per measurement (> 0).
    road : ISORoad or TwoTrackRoad
        Design and evaluation road; the design needs white road velocity (waviness 2)
        and takes the road inputs as independent (the evaluation keeps the wheelbase
        delay and, for a :class:`~halfcar_isd.TwoTrackRoad` on a full car, the coherence
        of the tracks).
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
    from ..roads import ISORoad
    from ..roads.twotrack import TwoTrackRoad

    road, speed = check_road(road, speed)
    # Frozen attributes (set in __init__) are not declared to the type checker
    iso = road.road if isinstance(road, TwoTrackRoad) else road  # type: ignore[attr-defined]
    if not isinstance(iso, ISORoad) or iso.waviness != 2.0:  # type: ignore[attr-defined]
        raise ValueError("the H2 design needs an ISORoad with waviness 2 (white road "
                         f"velocity), or a TwoTrackRoad of one; got {road!r}")
    if isinstance(measurements, str) or not measurements:
        raise TypeError("measurements must be a non-empty sequence of signal names")
    measurements = list(measurements)
    if any(not isinstance(m, str) for m in measurements):
        raise TypeError(f"measurements must be signal names (str); got {measurements!r}")
    dup = sorted({m for m in measurements if measurements.count(m) > 1})
    if dup:
        raise ValueError(f"measurements must be distinct signals; repeated: {dup} (two "
                         "sensors of one signal with independent noise equal one sensor with "
                         "the combined intensity v1 v2 / (v1 + v2))")
    plant = relative_plant(model)
    K, X, QRN = lqr_gain(plant, weights)
    Cm, Dmu, _ = plant.signal_rows(measurements)
    v = _noise(measurements, noise)
    V = np.diag(v)
    q = iso.velocity_intensity(speed)
    W = q * np.eye(len(plant.road))
    Bw, A, Bu = plant.Bw, plant.A, plant.Bu
    # the Kalman gain is invariant to a common factor of W and V: a power of two near
    # the largest intensity keeps the filter equation in range and S exact to scale
    sc = float(2.0 ** -np.round(np.log2(max(q, float(v.max())))))
    smallest = measurements[int(np.argmin(v))]

    def refuse(cause):
        return ValueError(
            f"H2: the filter Riccati equation cannot be solved in floating point ({cause}): "
            f"the noise intensity of {smallest!r} ({v.min():g}, unit^2 s) is "
            f"{v.min() / q:.3g} times the road-velocity intensity q = {q:.4g} m^2/s"
            + (f" and the noise intensities span {v.max() / v.min():.3g}" if v.max() > v.min()
               else "") + "; use noise intensities closer to q (a noise that small makes "
            "the estimator gain overflow; the loop tends to its noise-free limit)")

    Wf, Vf = Bw @ (W * sc) @ Bw.T, V * sc
    why = riccati_obstruction(A.T, Cm.T, Wf, Vf, np.zeros((A.shape[0], len(measurements))))
    if why is not None:
        kind, detail = why
        if kind == "unreachable":
            raise ValueError(
                f"H2: no stabilising estimator: the vehicle's mode at s = "
                f"{complex(detail[0]):.6g} rad/s is not asymptotically stable and the "
                f"measurements {measurements} do not see it (PBH test of (Cm, A))")
        lam, rad, _ = detail
        raise ValueError(
            f"H2: no stabilising filter Riccati solution: its Hamiltonian has eigenvalues "
            f"on the imaginary axis (to rounding) at s = {_axis_text(lam, rad)} rad/s: the "
            "measurements have transmission zeros from the road there, which an estimator "
            f"with noise intensities this small ({smallest!r}: {v.min():g} unit^2 s, "
            f"{v.min() / q:.3g} times the road-velocity intensity q = {q:.4g} m^2/s) "
            "cannot damp; use larger noise intensities")
    try:
        with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
            S = scipy.linalg.solve_continuous_are(A.T, Cm.T, Wf, Vf)
            S = (S + S.T) / 2
            L = S @ Cm.T @ np.linalg.inv(Vf)
    except (np.linalg.LinAlgError, ValueError, FloatingPointError) as err:
        raise refuse(err) from None
    if not (np.all(np.isfinite(S)) and np.all(np.isfinite(L))):
        raise refuse("non-finite solution")
    with np.errstate(over="ignore"):
        S = S / sc
    Ak = A - Bu @ K - L @ Cm + L @ Dmu @ K
    import control as ct

    ctrl = ct.ss(Ak, L, -K, np.zeros((K.shape[0], len(measurements))),
                 inputs=measurements, outputs=list(plant.actuator_names),
                 states=[f"{s}_hat" for s in plant.states], name="h2_controller")
    design = H2Design(plant, K, X, QRN, L, S, W, V, ctrl, weights, road, speed, name)
    certify_stable(design.closed_loop.A, "the H2 loop",
                   "the Riccati solutions do not stabilise it to rounding")
    return design
