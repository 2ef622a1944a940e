r"""Skyhook and groundhook control: ideal (linear) and clipped semi-active (nonlinear).

Sign convention: the actuator force :math:`F_a` acts in parallel with the strut and
is positive when it extends the strut (it pushes the body point up and the wheel
down). :math:`v_b` is the absolute vertical velocity of the body point above the strut
(``body_vel`` :math:`\pm l\,` ``pitch_vel`` on a half car), :math:`v_w` the wheel's,
:math:`v_r = v_b - v_w` the strut's extension rate.

Ideal skyhook
    :math:`F_a = -c_{sky} v_b`: a damper from the body to a fixed "sky". Measures the
    body velocities (``body_vel``, ``pitch_vel``; in practice integrated body
    accelerometers). Linear: analysed exactly.
Ideal groundhook
    :math:`F_a = c_{gnd} v_w`: a damper from the wheel to the ground (force on the
    wheel :math:`-c_{gnd} v_w`). Measures the wheel velocities.
Clipped semi-active skyhook
    A controllable damper in parallel with the strut makes only dissipative forces,
    :math:`F_a = -c(t)\,v_r` with :math:`c_{min} \le c(t) \le c_{max}`. The clipped
    skyhook law asks for the skyhook force where the damper can make it,

    .. math::

        c(t) = \begin{cases} \mathrm{clip}\big(c_{sky} v_b / v_r,\ c_{min},\ c_{max}\big)
        & v_b v_r > 0 \\ c_{min} & \text{otherwise,} \end{cases}

    so :math:`F_a v_r = -c\,v_r^2 \le 0` always. It measures the body-point velocity
    and the strut's extension rate. The closed loop is a python-control nonlinear
    system (``ct.nlsys``) simulated on the toolbox's roads
    (:func:`~halfcar_isd.control.simulate`); its RMS comes from simulation, with the
    sampling error stated.

The struts of ``model`` stay in place: the controllers act in parallel with them (for
a pure skyhook on a spring, pass a model whose strut is the spring alone).
"""

from __future__ import annotations

import numbers

import control as ct
import numpy as np

from .relative import _static_controller, close_loop, relative_plant

__all__ = ["groundhook", "semi_active_skyhook", "skyhook"]


def _coef(label, value):
    if (isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real)
            or not np.isfinite(value) or value < 0):
        raise ValueError(f"damping {label} must be a finite real >= 0 N s/m; got {value!r}")
    return float(value)


def _axles(plant):
    """Per actuator: (suffix, signed lever arm of the pitch velocity)."""
    acts = plant.actuator_names
    if acts == ("Fa",):
        return [("", None)]
    p = plant.model.params
    return [("_f", float(p.lf)), ("_r", -float(p.lr))]


def _body_rows(plant):
    """Measured signals and the matrix giving the body-point velocities from them."""
    axles = _axles(plant)
    if axles[0][1] is None:
        return ["body_vel"], np.array([[1.0]])
    return ["body_vel", "pitch_vel"], np.array([[1.0, arm] for _, arm in axles])


def skyhook(model, c_sky, name="skyhook"):
    r"""Ideal skyhook active suspension, :math:`F_a = -c_{sky} v_b` at each strut.

    Parameters
    ----------
    model : HalfCar or QuarterCar
    c_sky : float
        Skyhook damping per strut, N s/m (>= 0).
    name : str

    Returns
    -------
    control.StateSpace
        The closed loop (road inputs; the vehicle's outputs and ``Fa...``), attribute
        ``wheelbase``; the controller is ``closed_loop.controller``.

    Examples
    --------
    >>> import halfcar_isd as hc, halfcar_isd.control as hcc
    >>> sky = hcc.skyhook(hc.paper_model('conventional'), c_sky=3000.0)
    >>> sky.output_labels[-2:], sky.controller.input_labels
    (['Fa_f', 'Fa_r'], ['body_vel', 'pitch_vel'])
    """
    c = _coef("c_sky", c_sky)
    plant = relative_plant(model)
    meas, G = _body_rows(plant)
    ctrl = _static_controller(-c * G, meas, plant.actuator_names, "skyhook")
    cl = close_loop(plant, ctrl, name=name)
    cl.controller = ctrl
    return cl


def groundhook(model, c_gnd, name="groundhook"):
    r"""Ideal groundhook active suspension, :math:`F_a = c_{gnd} v_w` at each strut.

    Parameters
    ----------
    model : HalfCar or QuarterCar
    c_gnd : float
        Groundhook damping per wheel, N s/m (>= 0).
    name : str

    Returns
    -------
    control.StateSpace
        As :func:`skyhook`; the controller measures ``zu_dot`` (``zu_f_dot``,
        ``zu_r_dot``), the wheels' absolute velocities.

    Examples
    --------
    >>> import halfcar_isd as hc, halfcar_isd.control as hcc
    >>> gh = hcc.groundhook(hc.paper_model('conventional'), c_gnd=1000.0)
    >>> gh.controller.input_labels
    ['zu_f_dot', 'zu_r_dot']
    """
    c = _coef("c_gnd", c_gnd)
    plant = relative_plant(model)
    meas = [f"zu{sfx}_dot" for sfx, _ in _axles(plant)]
    ctrl = _static_controller(c * np.eye(len(meas)), meas, plant.actuator_names, "groundhook")
    cl = close_loop(plant, ctrl, name=name)
    cl.controller = ctrl
    return cl


def semi_active_skyhook(model, c_min, c_max, c_sky=None, name="semi_active_skyhook"):
    r"""Clipped semi-active skyhook damper in parallel with each strut (``ct.nlsys``).

    Parameters
    ----------
    model : HalfCar or QuarterCar
    c_min, c_max : float
        Damping range of the controllable damper, N s/m (``0 <= c_min <= c_max``).
    c_sky : float, optional
        Skyhook gain, N s/m (default ``c_max``).
    name : str

    Returns
    -------
    control.NonlinearIOSystem
        States: the vehicle's absolute states; inputs: the road displacements (and
        loads); outputs: the vehicle's outputs, then ``Fa...`` (the damper forces) and
        ``c...`` (the damping coefficients, N s/m). Attributes ``wheelbase``,
        ``linear_bounds`` (the two linear closed loops with :math:`c = c_{min}` and
        :math:`c = c_{max}` fixed) and ``plant``.

    Examples
    --------
    >>> import halfcar_isd as hc, halfcar_isd.control as hcc
    >>> semi = hcc.semi_active_skyhook(hc.paper_model('conventional'), 300.0, 4000.0)
    >>> semi.output_labels[-4:]
    ['Fa_f', 'Fa_r', 'c_f', 'c_r']
    """
    cmin, cmax = _coef("c_min", c_min), _coef("c_max", c_max)
    if cmin > cmax:
        raise ValueError(f"c_min must be <= c_max; got c_min = {cmin:g}, c_max = {cmax:g} "
                         "N s/m")
    csky = cmax if c_sky is None else _coef("c_sky", c_sky)
    plant = relative_plant(model)
    axles = _axles(plant)
    meas, G = _body_rows(plant)
    Cb, Dbu, _ = plant.signal_rows(meas)
    Cb, Dbu = G @ Cb, G @ Dbu                      # body-point velocities
    Cr, Dru, _ = plant.signal_rows([f"defl{sfx}_dot" for sfx, _ in axles])
    if np.any(Dbu) or np.any(Dru):      # pragma: no cover - velocities never feed through
        raise ValueError("velocities depend directly on the actuator force")
    A, B, C, D, T = plant.A, plant.B, plant.C, plant.D, plant.T
    r, lo, ac = list(plant.road), list(plant.loads), list(plant.actuators)
    Br, Bl, Bu = B[:, r], B[:, lo], B[:, ac]
    Dr, Dl, Du = D[:, r], D[:, lo], D[:, ac]
    nr = len(r)

    def coefficient(x, u):
        xr = x - T @ u[:nr]
        vb, vr = Cb @ xr, Cr @ xr
        with np.errstate(divide="ignore", invalid="ignore"):
            want = np.where(vb * vr > 0, csky * vb / vr, cmin)
        return np.clip(np.nan_to_num(want, nan=cmin, posinf=cmax), cmin, cmax), vr

    def updfcn(t, x, u, params):
        c, vr = coefficient(x, u)
        return A @ x + Br @ u[:nr] + Bl @ u[nr:] + Bu @ (-c * vr)

    def outfcn(t, x, u, params):
        c, vr = coefficient(x, u)
        fa = -c * vr
        y = C @ x + Dr @ u[:nr] + Dl @ u[nr:] + Du @ fa
        return np.concatenate([y, fa, c])

    acts = list(plant.actuator_names)
    sys = ct.nlsys(updfcn, outfcn, states=list(plant.abs_states),
                   inputs=[plant.inputs[i] for i in r + lo],
                   outputs=list(plant.outputs) + acts + [f"c{sfx}" for sfx, _ in axles],
                   name=name)
    if nr == 2:
        sys.wheelbase = plant.wheelbase
    sys.plant = plant
    sys.parameters = {"c_min": cmin, "c_max": cmax, "c_sky": csky}
    sys.linear_bounds = tuple(
        close_loop(plant, _static_controller(
            -c * np.eye(len(axles)), [f"defl{sfx}_dot" for sfx, _ in axles], acts, "damper"),
            name=f"{name}_c={c:g}") for c in (cmin, cmax))
    return sys
