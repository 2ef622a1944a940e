r"""Common parts of the linear designs: weights, exact evaluation, equivalent admittance."""

from __future__ import annotations

import numbers

import control as ct
import numpy as np

from ..road import Road


def parse_weights(plant, weights):
    r"""Weighted signals :math:`z = C_z x_{rel} + D_z u` and their weights.

    Returns ``(names, w, Cz, Dz, r)``: weighted plant signals (zero-DC outputs or
    relative states) with weights ``w``, their rows, and the actuator weights ``r``
    (diagonal of :math:`R`, in actuator order).
    """
    if not isinstance(weights, dict) or not weights:
        raise TypeError("weights must be a non-empty dict signal name -> weight (>= 0), e.g. "
                        "{'body_acc': 1.0, 'defl_f': 1e4, 'Fa_f': 1e-8}")
    acts = plant.actuator_names
    names, w = [], []
    r = np.zeros(len(acts))
    for k, v in weights.items():
        if not isinstance(k, str):
            raise TypeError(f"weight keys must be signal names; got {k!r}")
        if (isinstance(v, (bool, np.bool_)) or not isinstance(v, numbers.Real)
                or not np.isfinite(v) or v < 0):
            raise ValueError(f"weight of {k!r} must be a finite real >= 0 (1/unit^2); "
                             f"got {v!r}")
        if k in acts:
            r[acts.index(k)] = float(v)
        else:
            names.append(k)
            w.append(float(v))
    Cz, Dz, _ = plant.signal_rows(names)
    return names, np.array(w), Cz, Dz, r


def check_road(road, speed):
    from ..response import _check_scalar

    if road is None:
        if speed is not None:
            raise TypeError("speed given without a road")
        return None, None
    if not isinstance(road, Road):
        raise TypeError(f"road must be a Road (e.g. ISORoad('B')); got {type(road).__name__}")
    if speed is None:
        raise TypeError("a road needs speed= (m/s)")
    return road, _check_scalar("speed", speed, "m/s", positive=True)


class LinearDesign:
    """A linear controller on a vehicle and its closed loop (base of the designs).

    Attributes
    ----------
    plant : RelativePlant
    controller : control.StateSpace
        Inputs: the measured signals; outputs: the actuator forces (N).
    closed_loop : control.StateSpace
        Road displacement (and load) inputs; the vehicle's outputs plus the actuator
        forces; attribute ``wheelbase``.
    weights : dict
        The design weights.
    road, speed : Road, float or None
        The evaluation road (and design road for H2).
    """

    def __init__(self, plant, controller, closed_loop, weights, road, speed):
        self.plant = plant
        self.controller = controller
        self.closed_loop = closed_loop
        self.weights = dict(weights)
        self.road = road
        self.speed = speed
        self._rms = None

    @property
    def measurements(self):
        """Signals the controller measures (its input names)."""
        return tuple(self.controller.input_labels)

    @property
    def poles(self):
        """Closed-loop poles (rad/s), sorted by real part."""
        p = np.linalg.eigvals(self.closed_loop.A)
        return p[np.argsort(p.real)]

    @property
    def rms(self):
        """Exact closed-loop RMS of every output on ``road`` at ``speed`` (dict, SI units).

        By :func:`~halfcar_isd.control.relative.closed_loop_rms` on :attr:`closed_loop`
        (road inputs only; the wheelbase delay exact).
        """
        if self.road is None:
            raise ValueError("no road given: design with road=..., speed=... or call "
                             "hc.stochastic_rms(design.closed_loop, road, speed)")
        if self._rms is None:
            from .relative import closed_loop_rms

            self._rms = closed_loop_rms(self.closed_loop, self.road, self.speed)
        return dict(self._rms)

    @property
    def cost(self):
        r"""Exact cost :math:`J = \sum_i w_i E[y_i^2]` of the weights on the road."""
        rms = self.rms
        return float(sum(w * rms[k] ** 2 for k, w in self.weights.items()))

    def equivalent_admittance(self, axle="front", excitation=None):
        r"""Force per relative velocity that the closed loop puts across a strut.

        .. math::

            Y_{eq}(s) = Y_p(s) - \frac{G_{F_a}(s)}{s\,G_{defl}(s)}

        (:math:`Y_p`: the passive strut's admittance, tension per extension rate;
        :math:`G`: closed-loop transfer functions from the road input ``excitation``
        to the actuator force and to the strut deflection). A passive strut with
        admittance :math:`Y_{eq}` reproduces the closed loop's response to that
        excitation exactly; on a quarter car that is the whole response, on a half car
        only the response to that one road input (default: the axle's own), so the
        equivalent strut is well defined there only for decentralised controllers.

        Parameters
        ----------
        axle : {'front', 'rear'}
            Half car only (a quarter car has one strut).
        excitation : str, optional
            Road input name (default the axle's own: ``zr``, ``zr_f`` or ``zr_r``).

        Returns
        -------
        control.TransferFunction
            Input ``v`` (m/s), output ``F`` (N); common factors cancelled
            (:func:`control.minreal`, tolerance 1e-9 relative).
        """
        quarter = len(self.plant.road) == 1
        if quarter:
            suffix, strut = "", self.plant.model.strut
        else:
            if axle not in ("front", "rear"):
                raise ValueError(f"axle must be 'front' or 'rear'; got {axle!r}")
            suffix = "_" + axle[0]
            strut = getattr(self.plant.model, axle)
        defl, fa = "defl" + suffix, "Fa" + suffix
        road = excitation if excitation is not None else "zr" + suffix
        cl = self.closed_loop
        if road not in cl.input_labels:
            raise ValueError(f"excitation must be a road input {self.plant.road_names}; "
                             f"got {road!r}")
        ratio = _ratio_tf(cl[fa, road], cl[defl, road])
        Yp = strut.admittance() if strut is not None else ct.tf([0.0], [1.0])
        Y = _cancel(Yp + ratio)
        return ct.tf(Y.num_array[0, 0], Y.den_array[0, 0], inputs="v", outputs="F",
                     name=f"Y_eq_{axle if not quarter else 'strut'}")


def _zpk(g):
    """Finite zeros of a SISO state-space channel (the poles are shared)."""
    z = np.asarray(ct.zeros(g), complex)
    scale = max(1.0, float(np.max(np.abs(np.linalg.eigvals(g.A)), initial=0.0)))
    return z[np.isfinite(z) & (np.abs(z) < 1e7 * scale)]   # the rest are infinite zeros


def _ratio_tf(gF, gd):
    r"""The rational function :math:`-G_F(s)/(s\,G_d(s))` of two channels of one system.

    Both channels share the system's poles, so the ratio is
    :math:`\kappa \prod(s - z_{F,i}) / (s \prod (s - z_{d,j}))` with the zeros of each
    channel (generalised eigenvalues of the Rosenbrock pencil) and :math:`\kappa` from
    one evaluation of both frequency responses.
    """
    zF, zd = _zpk(gF), _zpk(gd)
    s0 = 1j * max(1.0, float(np.median(np.abs(np.linalg.eigvals(gF.A)))))
    hF = complex(gF(s0))
    hd = complex(gd(s0))
    if hd == 0:
        raise ValueError("the deflection does not respond to this excitation")
    kappa = -hF / (s0 * hd) * s0 * np.prod(s0 - zd) / np.prod(s0 - zF)
    num = np.real_if_close(kappa * np.poly(zF), tol=1e6)
    den = np.real_if_close(np.polymul(np.poly(zd), [1.0, 0.0]), tol=1e6)
    return _cancel(ct.tf(np.real(num), np.real(den)))


def _cancel(G, rtol=1e-7):
    """Cancel pole/zero pairs of a SISO transfer function closer than ``rtol`` (relative)."""
    num = np.trim_zeros(np.atleast_1d(np.asarray(G.num_array[0, 0], float)), "f")
    den = np.trim_zeros(np.atleast_1d(np.asarray(G.den_array[0, 0], float)), "f")
    if num.size == 0 or not np.any(num):
        return ct.tf([0.0], [1.0])
    z, p = list(np.roots(num)), list(np.roots(den))
    kz, kp = num[0], den[0]
    changed = True
    while changed:
        changed = False
        for i, zi in enumerate(z):
            for j, pj in enumerate(p):
                if abs(zi - pj) <= rtol * max(1.0, abs(pj)):
                    z.pop(i)
                    p.pop(j)
                    changed = True
                    break
            if changed:
                break
    num = np.real_if_close(kz * np.poly(z)) if z else np.array([kz])
    den = np.real_if_close(kp * np.poly(p)) if p else np.array([kp])
    s = den[0]
    return ct.tf(np.real(num) / s, np.real(den) / s)
