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
    (``LQRDesign.cost``, :func:`halfcar_isd.stochastic_rms`) keeps exactly.

Measured signals
    Every relative state: the absolute velocities of body (bounce, pitch), wheels and
    inner strut nodes, and every deflection (strut, tire, inner nodes) relative to the
    static equilibrium on the road.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from .._base.tolerances import EPS, FLOOR, RICCATI_RANK_FACTOR, RTILDE_SINGULAR_RTOL
from ._linear_design import LinearDesign, certify_stable, check_road, parse_weights
from .relative import _static_controller, close_loop, relative_plant

if TYPE_CHECKING:
    from ..roads import Road
    from ..vehicles.base import ModelBase
    from .relative import RelativePlant

__all__ = ["LQRDesign", "lqr", "lqr_gain"]


def _weight_scale(w, r):
    """Power of two near the largest weight: the gain is invariant to a common factor of
    all weights, and a power of two scales the Riccati solution without rounding."""
    top = max(float(np.max(w, initial=0.0)), float(np.max(r, initial=0.0)))
    if top <= 0.0:
        return 1.0
    return float(2.0 ** -np.round(np.log2(top)))


def _span(weights):
    """``(ratio, largest key, smallest key)`` over the positive weights, or None."""
    pos = {k: float(v) for k, v in weights.items() if v > 0}
    if len(pos) < 2:
        return None
    hi, lo = max(pos, key=pos.get), min(pos, key=pos.get)
    return pos[hi] / pos[lo], hi, lo


def _span_text(weights):
    ratio, hi, lo = _span(weights)
    return (f"the weights span {ratio:.3g} ({hi!r}: {weights[hi]:g} against {lo!r}: "
            f"{weights[lo]:g}), more than floating point resolves in one Riccati equation "
            "(1/eps = 4.5e15)")


def _axis_text(lam, rad):
    """``'0, ±j63.25'``-style list of imaginary-axis eigenvalues (rad/s)."""
    ws = sorted({0.0 if abs(x.imag) <= r else float(f"{abs(x.imag):.4g}")
                 for x, r in zip(lam, rad, strict=True)})
    return ", ".join("0" if x == 0 else f"±j{x:.4g}" for x in ws)


def riccati_obstruction(A, B, Q, R, N):
    r"""Why no stabilising solution of the Riccati equation of ``(A, B, Q, R, N)``
    exists (to rounding), or ``None``.

    With cross term :math:`N` it exists if and only if :math:`(A, B)` is stabilisable
    and the Hamiltonian

    .. math::

        H = \begin{bmatrix} \bar A & -B R^{-1} B^T \\ -\bar Q & -\bar A^T \end{bmatrix},
        \quad \bar A = A - B R^{-1} N^T,\ \bar Q = Q - N R^{-1} N^T

    has no eigenvalue on the imaginary axis (equivalently, no mode of :math:`\bar A` on
    the axis is unobservable through :math:`\bar Q`: the weighted signals can then be
    held small while that mode stays undamped). "On the axis" is decided to rounding:
    an eigenvalue whose real part is within its rounding radius
    (:func:`~halfcar_isd.control._linear_design.eigen_radii`) counts, since no stabilising
    solution can be certified there.

    Returns ``None`` or ``(kind, detail)``: ``kind`` is ``'unreachable'`` (a mode of
    :math:`A` not certified stable that :math:`B` does not reach, detail: the mode) or
    ``'axis'`` (detail: ``(eigenvalues, radii, Qbar_vanishes)``).
    """
    from ._linear_design import eigen_radii

    n = A.shape[0]
    lam, rad = eigen_radii(A)
    size = np.linalg.norm(np.hstack([A, B]), "fro")
    for mu, r in zip(lam, rad, strict=True):
        if mu.real + r < 0:
            continue
        smin = np.linalg.svd(np.hstack([A - mu * np.eye(n), B]), compute_uv=False)[-1]
        if smin <= RICCATI_RANK_FACTOR * n * EPS * size:
            return "unreachable", (mu, smin, size * EPS)
    Ri = np.linalg.inv(R)
    Abar = A - B @ Ri @ N.T
    Qbar = Q - N @ Ri @ N.T
    Qbar = (Qbar + Qbar.T) / 2
    H = np.block([[Abar, -B @ Ri @ B.T], [-Qbar, -Abar.T]])
    lam, rad = eigen_radii(H)
    on = np.abs(lam.real) <= rad
    if not np.any(on):
        return None
    zero_q = np.linalg.norm(Qbar, 2) <= RICCATI_RANK_FACTOR * n * EPS * max(
        np.linalg.norm(Q, 2), np.linalg.norm(N @ Ri @ N.T, 2), FLOOR)
    return "axis", (lam[on], rad[on], bool(zero_q))


def check_riccati_conditions(plant, Q, R, N, what="LQR"):
    """Refuse (ValueError, with the cause) unless the LQR Riccati equation of ``plant``
    with state-form weights ``Q, R, N`` has a stabilising solution
    (:func:`riccati_obstruction`)."""
    acts = list(plant.actuator_names)
    why = riccati_obstruction(plant.A, plant.Bu, Q, R, N)
    if why is None:
        return
    kind, detail = why
    if kind == "unreachable":
        mu, smin, level = detail
        raise ValueError(
            f"{what}: no stabilising design exists: the vehicle's mode at s = "
            f"{complex(mu):.6g} rad/s is not asymptotically stable and the actuators "
            f"{acts} cannot reach it (PBH: smallest singular value of [A - sI, B] is "
            f"{smin:.2g}, rounding level {level:.2g})")
    lam, rad, zero_q = detail
    cause = ("Q - N R^-1 N' vanishes: the actuators can hold every weighted signal at zero"
             if zero_q else "the modes of A - B R^-1 N' there are not seen by Q - N R^-1 N'")
    raise ValueError(
        f"{what}: no stabilising Riccati solution: the Hamiltonian has eigenvalues on "
        f"the imaginary axis (to rounding) at s = {_axis_text(lam, rad)} rad/s; {cause}, "
        "so the weighted signals have transmission zeros from the actuators on the axis "
        "and the optimal loop leaves those modes undamped. Weight the actuator forces "
        f"({', '.join(repr(a) + ': 1e-8' for a in acts)}) or signals that see those modes "
        "(deflections, tire loads)")


def lqr_gain(plant: RelativePlant, weights: Mapping[str, float], what: str = "LQR"
             ) -> tuple[NDArray[np.float64], NDArray[np.float64],
                        tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]]:
    r"""The LQR gain and Riccati solution for ``weights`` on a :class:`RelativePlant`.

    The weights are scaled by a common power of two near the largest (the gain does not
    change; the solution is scaled back exactly), the existence conditions are checked
    (:func:`check_riccati_conditions`) and the Riccati equation is solved by
    :func:`scipy.linalg.solve_continuous_are`.

    Returns ``(K, X, (Q, R~, N))``.

    Raises
    ------
    ValueError
        Singular :math:`\tilde R`, no stabilising solution (with its cause), or a
        Riccati equation that floating point cannot solve.
    """
    import scipy.linalg

    _, w, Cz, Dz, r = parse_weights(plant, weights)
    sc = _weight_scale(w, r)
    Wz = np.diag(w * sc)
    Q = Cz.T @ Wz @ Cz
    N = Cz.T @ Wz @ Dz
    Rt = np.diag(r * sc) + Dz.T @ Wz @ Dz
    if np.linalg.eigvalsh(Rt)[0] <= RTILDE_SINGULAR_RTOL * max(np.abs(Rt).max(), FLOOR):
        acts = list(plant.actuator_names)
        bare = [a for j, a in enumerate(acts) if r[j] == 0 and not np.any(Dz[:, j])]
        if bare or (not np.any(r) and np.linalg.matrix_rank(Dz) < len(acts)):
            raise ValueError(f"the actuator weights make R + Dz'W Dz singular: weight every "
                             f"actuator {acts} (> 0)")
        raise ValueError(f"{what}: R + Dz'W Dz is singular to rounding: {_span_text(weights)}"
                         "; the actuator weights count as zero there")
    Q = (Q + Q.T) / 2
    try:
        check_riccati_conditions(plant, Q, Rt, N, what)
    except ValueError as err:
        span = _span(weights)
        if span is not None and span[0] > 1 / EPS:
            raise ValueError(f"{err}. Note: {_span_text(weights)}, so the smaller weights "
                             "count as zero") from None
        raise
    A, B = plant.A, plant.Bu
    try:
        X = scipy.linalg.solve_continuous_are(A, B, Q, Rt, s=N)
    except (np.linalg.LinAlgError, ValueError) as err:
        raise ValueError(f"{what}: the Riccati equation cannot be solved in floating point "
                         f"for weights {dict(weights)} ({err}); bring the weights closer "
                         "together") from None
    X = (X + X.T) / 2
    K = np.linalg.solve(Rt, B.T @ X + N.T)
    if not np.all(np.isfinite(K)):
        raise ValueError(f"{what}: the gain overflows floating point for weights "
                         f"{dict(weights)}")
    with np.errstate(over="ignore"):
        return K, X / sc, (Q / sc, Rt / sc, N / sc)


class LQRDesign(LinearDesign):
    """Result of :func:`lqr`.

    Attributes
    ----------
    K : ndarray (n_actuators, n_states)
        Gain on the relative states, :math:`u = -K x_{rel}`.
    gain : control.StateSpace
        The same as a static named system (inputs: relative states, outputs: actuator
        forces); equal to ``controller``.
    X : ndarray
        Riccati solution.
    Q, R, N : ndarray
        State-form weights (:math:`R` is :math:`\\tilde R = R + D_z^T W D_z`).
    closed_loop, controller, plant, rms, cost
        See :class:`~halfcar_isd.control._linear_design.LinearDesign`.
    """

    def __init__(self, plant, K, X, QRN, weights, road, speed, name):
        gain = _static_controller(-K, plant.states, plant.actuator_names, "lqr_gain")
        cl = close_loop(plant, gain, name=name)
        super().__init__(plant, gain, cl, weights, road, speed)
        self.K, self.X = K, X
        self.Q, self.R, self.N = QRN
        self.gain = gain

    @property
    def riccati_cost(self) -> float:
        r"""Optimal cost :math:`q\,\mathrm{tr}(B_w^T X B_w)` on independent white road
        velocities of the road's intensity :math:`q` (ISO, waviness 2)."""
        from ..roads import ISORoad
        from ..roads.twotrack import TwoTrackRoad

        # Frozen attributes (set in __init__) are not declared to the type checker
        iso = (self.road.road  # type: ignore[attr-defined]
               if isinstance(self.road, TwoTrackRoad) else self.road)
        if not isinstance(iso, ISORoad) or iso.waviness != 2.0:  # type: ignore[attr-defined]
            raise ValueError("riccati_cost needs an ISORoad with waviness 2 (white road "
                             "velocity), or a TwoTrackRoad of one")
        q = iso.velocity_intensity(self.speed)  # type: ignore[arg-type]  # set with the road
        Bw = self.plant.Bw
        return float(q * np.trace(Bw.T @ self.X @ Bw))

    def __repr__(self):
        return (f"LQRDesign({self.plant.model.name}, weights={self.weights}, "
                f"poles min damping {np.min(-self.poles.real / np.abs(self.poles)):.3g})")


def lqr(model: ModelBase, weights: Mapping[str, float], road: Road | None = None,
        speed: float | None = None, name: str = "LQR") -> LQRDesign:
    r"""Full-state LQR active suspension of a vehicle (module docstring).

    Parameters
    ----------
    model : QuarterCar, HalfCar, FullCar or VehicleModel
        The passive vehicle; the actuators ``Fa...`` act in parallel with its struts
        (one per axle: ``Fa``; ``Fa_f``, ``Fa_r``; ``Fa_fl`` ...; ``Fa_<wheel>``).
    weights : dict
        Signal -> weight (1/unit^2): zero-DC outputs (``body_acc``, ``pitch_acc``,
        ``defl_f``, ``tire_f``, ``body_vel`` ...), relative states, and every actuator
        (``Fa_f``, ``Fa_r``; ``Fa`` on a quarter car, > 0 unless the weighted outputs
        already penalise it).
    road : Road, optional
        Evaluation road for ``rms`` and ``cost`` (the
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
    design = LQRDesign(plant, K, X, QRN, weights, road, speed, name)
    certify_stable(design.closed_loop.A, f"the LQR loop for weights {dict(weights)}",
                   "the Riccati solution does not stabilise it to rounding")
    return design
