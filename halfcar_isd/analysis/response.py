r"""Road responses with :func:`control.forced_response`, and RMS metrics.

The vehicle at speed :math:`v` sees the front road input :math:`z(v t)` and the rear
input :math:`z(v t - L)` (:math:`L = l_f + l_r`, a delay :math:`\tau = L/v`), both
evaluated exactly on the spatial profile (:mod:`halfcar_isd.roads.road`). All other inputs
(loads, actuator forces) are zero.

Time step
    By default :math:`\Delta t = 1/(20 f_{max})` rounded down to 1, 2 or 5 times a power
    of ten, with :math:`f_{max} = \max_i |p_i| / 2\pi` the fastest mode (largest pole
    magnitude) of the system: 20 samples per period of the fastest mode.
    A user's ``dt`` larger than :math:`1/(10 f_{max})` triggers a warning.
    For a :class:`~halfcar_isd.WhiteNoiseRoad` the default step is the road's
    sample time divided by :math:`m = \max(10, \lceil \Delta t_{road} / \Delta t \rceil)`,
    so that the front road samples fall on the time grid and each linear segment of
    the road is resolved by at least 10 steps.

Memory
    A run of :math:`N = T/\Delta t + 1` samples holds time, inputs, outputs and states:
    :math:`8N(1 + n_u + n_y + n_x)` bytes. Above :data:`MAX_MEMORY` (or the
    ``max_memory`` argument) :func:`road_response` raises before allocating anything.
    Very stiff tires make :math:`f_{max}` (and so :math:`N`) large.
"""

from __future__ import annotations

import math
import numbers
import warnings
from dataclasses import dataclass

import numpy as np

from .._base.validate import MAX_MEMORY as _BUDGET
from .._base.validate import (
    check_bool,
    check_memory,
    check_scalar,
    check_value,
    memory_budget,
    show,
)
from ..roads.road import Profile, Road, WhiteNoiseRoad
from ..roads.twotrack import TwoTrackProfile, TwoTrackRoad

__all__ = ["MAX_MEMORY", "default_dt", "rms", "road_response"]

#: Largest memory (bytes) of a :func:`road_response` run without an explicit
#: ``max_memory``: 2 GiB.
MAX_MEMORY = _BUDGET          # one budget for every computation (halfcar_isd._base.validate)


def _check_seed(seed):
    if seed is None or isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, numbers.Integral):
        raise TypeError("seed must be None, a non-negative integer or a "
                        f"numpy.random.Generator; got {show(seed)}")
    if seed < 0:
        raise ValueError(f"seed must be a non-negative integer; got {seed}")
    return int(seed)


@dataclass(frozen=True)
class _RoadPlant:
    """A state-space system with its road inputs identified."""

    sys: object          # control.StateSpace
    front: int           # index of the front (or only) road input
    rear: int | None     # index of the rear road input (None: quarter car)
    wheelbase: float     # L = lf + lr, m (0 for a quarter car)
    E: np.ndarray        # road-rate feedthrough omitted from sys: y = sys u + E du/dt
    layout: tuple = ()   # general road inputs: (input index, x behind the first, side)

    def delay(self, speed):
        return self.wheelbase / speed

    @property
    def road_cols(self):
        if self.layout:
            return [i for i, _, _ in self.layout]
        return [self.front] + ([self.rear] if self.rear is not None else [])

    @property
    def two_track(self):
        """True when the road inputs are on a left and a right track."""
        return any(side is not None for _, _, side in self.layout)

    @property
    def has_rate_terms(self):
        """True when some output depends on the road velocity directly (tire damping)."""
        return bool(np.any(self.E[:, self.road_cols]))


def _road_inputs(names, model, wheelbase):
    """``(front, rear, L)`` from input names (road inputs start with ``zr``).

    ``wheelbase`` (m) is needed for a bare system with two road inputs; for a model it
    must agree with ``params.lf + params.lr`` if given; with one road input it must be
    ``None``.
    """
    names = list(names)
    road = [i for i, n in enumerate(names) if n.startswith("zr")]
    layout = _layout(model, names)
    if layout and len(layout) == 2 and not any(side for _, _, side in layout):
        (i0, x0, _), (i1, x1, _) = sorted(layout, key=lambda t: t[1])
        if x1 > x0:                     # a single-track vehicle with its own geometry
            if wheelbase is not None:
                raise ValueError("wheelbase applies only to a bare StateSpace (this model "
                                 "knows the positions of its wheels)")
            return i0, i1, float(x1 - x0)
    if len(road) == 1:
        if wheelbase is not None:
            raise ValueError(f"wheelbase applies only to systems with two road inputs "
                             f"('zr_f', 'zr_r'); this one has one ({names[road[0]]!r}); got "
                             f"wheelbase={show(wheelbase)}")
        return road[0], None, 0.0
    if len(road) == 2:
        try:
            front, rear = names.index("zr_f"), names.index("zr_r")
        except ValueError:
            raise ValueError(
                f"a system with two road inputs must name them 'zr_f' and 'zr_r'; got "
                f"{[names[i] for i in road]}"
            ) from None
        params = getattr(model, "params", None)
        own = (float(params.lf) + float(params.lr)
               if params is not None and hasattr(params, "lf") else None)
        if own is None and isinstance(getattr(model, "wheelbase", None), (int, float)):
            own = float(model.wheelbase)     # a closed loop of halfcar_isd.control
        if wheelbase is None:
            if own is None:
                raise TypeError(
                    "a bare StateSpace with inputs zr_f, zr_r needs wheelbase=lf+lr (m)"
                )
            wheelbase = own
        wheelbase = check_scalar("wheelbase lf+lr", wheelbase, "m", positive=True)
        if own is not None and abs(wheelbase - own) > 1e-12 * own:
            raise ValueError(f"wheelbase = {wheelbase:g} m contradicts the model's "
                             f"lf + lr = {own:g} m (leave wheelbase out for models)")
        return front, rear, wheelbase
    raise ValueError(
        f"the system must have one road input 'zr' or two 'zr_f', 'zr_r'; inputs: {names}"
    )


def _layout(model, names):
    """``((input index, x, side), ...)`` of a model with ``road_layout()``, else ``()``."""
    fn = getattr(model, "road_layout", None)
    if not callable(fn):
        return ()
    return tuple((list(names).index(n), float(x), side) for n, x, side in fn())


def _two_track_layout(model, names, wheelbase):
    """Layout of a model or bare system with left and right road inputs, else ``()``."""
    lay = _layout(model, names)
    if any(side is not None for _, _, side in lay) or len(lay) > 2:
        if wheelbase is not None:
            raise ValueError("wheelbase applies only to a bare StateSpace (models know theirs)")
        return lay
    if not lay and {"zr_fl", "zr_fr", "zr_rl", "zr_rr"} <= set(names):
        if wheelbase is None:
            raise TypeError("a bare StateSpace with inputs zr_fl, zr_fr, zr_rl, zr_rr needs "
                            "wheelbase=lf+lr (m)")
        L = check_scalar("wheelbase lf+lr", wheelbase, "m", positive=True)
        return tuple((names.index(n), x, side) for n, x, side in (
            ("zr_fl", 0.0, "left"), ("zr_fr", 0.0, "right"), ("zr_rl", L, "left"),
            ("zr_rr", L, "right")))
    return ()


def _road_plant(model, wheelbase=None):
    """Identify the road inputs (names starting with ``zr``) of a model or system."""
    import control as ct

    if callable(getattr(model, "_proper_system", None)):
        # the improper road-rate term omitted from the system is added back from E, so
        # the model's warning about it does not apply (never touch the global filters)
        sys = model._proper_system()
        E = model.rate_feedthrough()
    else:
        sys = model
        E = np.zeros((getattr(sys, "noutputs", 0), getattr(sys, "ninputs", 0)))
    if not isinstance(sys, ct.StateSpace):
        raise TypeError(
            f"model must be a vehicle model with .system() or a control.StateSpace; "
            f"got {type(model).__name__}"
        )
    two = _two_track_layout(model, list(sys.input_labels), wheelbase)
    if two:
        span = max(x for _, x, _ in two) - min(x for _, x, _ in two)
        return _RoadPlant(sys, two[0][0], None, span, E, two)
    front, rear, L = _road_inputs(sys.input_labels, model, wheelbase)
    return _RoadPlant(sys, front, rear, L, E)


def _fastest_mode_hz(sys):
    poles = np.linalg.eigvals(np.asarray(sys.A, dtype=float))
    return float(np.max(np.abs(poles))) / (2 * np.pi) if poles.size else 0.0


def default_dt(model):
    r"""Default time step (s): :math:`1/(20 f_{max})` rounded down to 1, 2 or 5 x 10^k.

    :math:`f_{max} = \max_i |p_i|/2\pi` (Hz) over the poles :math:`p_i` of
    ``model.system()``.

    Examples
    --------
    >>> import control as ct
    >>> sys = ct.ss([[0, 1], [-(2 * 3.14159 * 10) ** 2, -1]], [[0], [1]], [[1, 0]], 0,
    ...             inputs=['zr'], outputs=['y'])
    >>> default_dt(sys)
    0.005
    """
    plant = _road_plant(model) if not hasattr(model, "A") else None
    sys = plant.sys if plant is not None else model
    fmax = _fastest_mode_hz(sys)
    if fmax == 0:
        return 0.01
    raw = 1.0 / (20.0 * fmax)
    e = math.floor(math.log10(raw))
    for m in (5, 2, 1):
        if m * 10.0**e <= raw * (1 + 1e-12):
            return m * 10.0**e
    return 10.0**e  # pragma: no cover


def _check_dt(dt, sys):
    fmax = _fastest_mode_hz(sys)
    if fmax > 0 and dt > 1.0 / (10.0 * fmax):
        warnings.warn(
            f"time step dt = {dt:g} s does not resolve the fastest mode ({fmax:.3g} Hz): "
            f"use dt <= {1 / (10 * fmax):.3g} s (1/(10 f_max)) for accurate responses",
            stacklevel=4,
        )


# ------------------------------------------------------------- road_response, in steps


@dataclass(frozen=True)
class _RunArgs:
    speed: float            # m/s
    duration: float         # s
    dt: float | None        # s (None: default)
    seed: object
    warn: bool
    max_memory: float       # bytes


def _check_run_arguments(road, speed, duration, seed, dt, warn, max_memory):
    if not isinstance(road, (Road, Profile, TwoTrackProfile)):
        raise TypeError(f"road must be a Road or a Profile; got {type(road).__name__}")
    v = check_scalar("speed", speed, "m/s", positive=True)
    T = check_scalar("duration", duration, "s", positive=True)
    if dt is not None:
        dt = check_scalar("time step dt", dt, "s", positive=True)
    max_memory = memory_budget(max_memory)
    return _RunArgs(v, T, dt, _check_seed(seed), check_bool("warn", warn), max_memory)


def _time_grid(sys, road, args):
    r"""Uniform time grid :math:`t_k = kT/(N-1)` with a step at most the chosen ``dt``."""
    dt = args.dt
    if dt is None:
        dt = default_dt(sys)
        if isinstance(road, WhiteNoiseRoad):
            dt = road.dt / max(10, math.ceil(road.dt / dt - 1e-9))
    else:
        _check_dt(dt, sys)
    n = math.ceil(args.duration / dt - 1e-9) + 1
    return n, args.duration / (n - 1)


def _check_memory(sys, n, dt, args):
    r"""Refuse runs whose arrays need more than ``max_memory`` bytes (module docstring)."""
    per_sample = 8 * (1 + sys.ninputs + sys.noutputs + sys.nstates)
    need = n * per_sample
    longest = args.max_memory / per_sample * dt
    check_memory(
        "road_response", need, args.max_memory,
        f"{n} samples of dt = {dt:.3g} s x ({sys.ninputs} inputs + {sys.noutputs} outputs + "
        f"{sys.nstates} states + time) x 8 bytes",
        f"use a shorter duration (<= {longest:.3g} s at this dt), a larger dt, or a model "
        "with fewer outputs/states (very stiff tires force a small default dt), or raise "
        "max_memory")


def _road_samples(sys, plant, road, args, n, dt):
    """Input array (inputs x samples): the profile at ``x = vt`` and ``x = vt - L``."""
    v, T, L = args.speed, args.duration, plant.wheelbase
    if isinstance(road, TwoTrackRoad) and not plant.two_track:
        raise TypeError("a TwoTrackRoad needs a vehicle with left and right road inputs "
                        "(FullCar); use its single-track road for this one")
    if isinstance(road, Road):
        profile = road.profile(v * T + L + 2 * v * dt, seed=args.seed, start=-L - v * dt,
                               speed=v)
    else:
        profile = road
    if isinstance(profile, TwoTrackProfile) and not plant.two_track:
        raise TypeError("a TwoTrackProfile needs a vehicle with left and right road inputs")
    U = np.zeros((sys.ninputs, n))
    if plant.layout:
        x0 = min(x for _, x, _ in plant.layout)
        for i, x, side in plant.layout:
            x = x - x0
            track = profile
            if isinstance(profile, TwoTrackProfile):
                track = profile.left if side == "left" else profile.right
            U[i] = track.sample(-x, v * dt, n)
        return U
    U[plant.front] = profile.sample(0.0, v * dt, n)
    if plant.rear is not None:
        U[plant.rear] = profile.sample(-L, v * dt, n)
    return U


def _initial_state(sys, u0, initial_state):
    r"""``'static'``: :math:`x_0 = -A^{-1}Bu(0)`; ``'zero'``; or a state vector."""
    if isinstance(initial_state, str):
        if initial_state == "static":
            return -np.linalg.solve(np.asarray(sys.A, dtype=float), sys.B @ u0)
        if initial_state == "zero":
            return np.zeros(sys.nstates)
        raise ValueError(
            f"initial_state must be 'static', 'zero' or an array; got {initial_state!r}"
        )
    try:
        x0 = np.asarray(initial_state, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"initial_state must be 'static', 'zero' or an array of "
                        f"{sys.nstates} states; got {show(initial_state)}") from None
    if isinstance(initial_state, (bool, np.bool_)) or x0.shape != (sys.nstates,):
        raise ValueError(f"initial_state must be 'static', 'zero' or an array of shape "
                         f"({sys.nstates},) (the system's states); got {show(initial_state)}")
    if not np.all(np.isfinite(x0)):
        raise ValueError(f"initial_state must be finite; got {show(initial_state)}")
    return x0


def _add_rate_terms(resp, plant, U, t):
    r"""Damped tires: add :math:`E\dot z_r` (second-order slope of the sampled road)."""
    if plant.has_rate_terms:
        resp.y[...] = resp.y + (plant.E @ np.gradient(U, t, axis=1)).reshape(resp.y.shape)


def road_response(model, road, speed, duration, seed=None, dt=None, *, wheelbase=None,
                  initial_state="static", warn=True, max_memory=None):
    r"""Time response of a vehicle driving over a road, by :func:`control.forced_response`.

    The road profile is sampled at :math:`x = v t` (front) and :math:`x = v t - L`
    (rear, :math:`L = l_f + l_r`), so the wheelbase delay :math:`\tau = L/v` is exact at
    any speed. ``forced_response`` treats the inputs as piecewise linear between the
    time points (first-order hold, exact matrix exponential). With tire damping the
    outputs also get the road-velocity term :math:`E\dot z_r` that the state-space
    system cannot hold (``model.rate_feedthrough()``), from the slope of the sampled
    road (second-order central differences).

    Steps: argument checking, time grid, memory check, road sampling, initial state,
    simulation, rate terms.

    Parameters
    ----------
    model : vehicle model or control.StateSpace
        Anything with a ``.system()`` method (``hc.paper_model(...)``, ``HalfCar``,
        ``QuarterCar``) or the system itself. Road inputs are those whose names start
        with ``zr`` (``zr`` for a quarter car, ``zr_f``/``zr_r`` for a half car).
    road : Road or Profile
        A road description (realised over ``[-L, v T]`` with ``seed``) or a
        ready-made :class:`~halfcar_isd.Profile` (e.g. measured data), which must
        cover that interval.
    speed : float
        Vehicle speed :math:`v`, m/s (a real scalar > 0).
    duration : float
        Simulated time :math:`T`, s (> 0).
    seed : int or numpy.random.Generator, optional
        Seed of the random road realisation (non-negative integer).
    dt : float, optional
        Time step, s. Default :func:`default_dt` (20 samples per period of the fastest
        mode); for a white-noise road ``road.dt/m`` with ``m >= 10`` (module docstring).
        Warns if ``dt > 1/(10 f_max)``.
    wheelbase : float, optional
        :math:`L` in m, only for a bare ``StateSpace`` with inputs ``zr_f``, ``zr_r``
        (models provide ``params.lf + params.lr``).
    initial_state : {'static', 'zero'} or array_like
        ``'static'`` (default): the static equilibrium on the initial road heights,
        :math:`x_0 = -A^{-1} B u(0)`, which removes most of the start transient;
        ``'zero'``: all states zero; or a vector of the system's states.
    warn : bool
        Emit the white-noise-road warning (tire-load RMS depends on the sample rate).
    max_memory : float, optional
        Memory budget of the run in bytes (default :data:`MAX_MEMORY`, 2 GiB), see
        the module docstring.

    Returns
    -------
    control.TimeResponseData
        python-control's own response object with the system's signal names
        (``resp.outputs``, ``resp.output_labels``, ``resp.plot()``, ``resp.to_pandas()``).

    Raises
    ------
    TypeError
        Arguments of the wrong type (e.g. an array speed).
    ValueError
        Non-positive speed or duration, a profile shorter than the run, or a run
        larger than ``max_memory``.

    Examples
    --------
    >>> import control as ct
    >>> from halfcar_isd.roads.road import Bump
    >>> qc = ct.ss([[0, 1], [-400, -4]], [[0], [400]], [[1, 0]], 0,
    ...            inputs=['zr'], outputs=['z'])
    >>> resp = road_response(qc, Bump(0.05, 0.5), speed=5.0, duration=2.0)
    >>> resp.output_labels
    ['z']
    >>> bool(abs(resp.outputs).max() > 0.01)
    True
    """
    import control as ct

    args = _check_run_arguments(road, speed, duration, seed, dt, warn, max_memory)
    plant = _road_plant(model, wheelbase)
    sys = plant.sys
    n, dt = _time_grid(sys, road, args)
    _check_memory(sys, n, dt, args)
    if isinstance(road, WhiteNoiseRoad) and args.warn:
        warnings.warn(
            "white-noise displacement road: its spectrum decays only as f^-4 and reaches the "
            "tire load directly, so the tire-load RMS depends on the road sample time "
            f"(dt = {road.dt:g} s); body responses depend on std^2*dt",
            stacklevel=2,
        )
    U = _road_samples(sys, plant, road, args, n, dt)
    x0 = _initial_state(sys, U[:, 0], initial_state)
    t = np.linspace(0.0, args.duration, n)
    resp = ct.forced_response(sys, t, U, x0)
    _add_rate_terms(resp, plant, U, t)
    resp.title = f"{road!r} at {args.speed:g} m/s"
    return resp


def rms(resp, skip=0.0, method="samples"):
    r"""RMS of every output of a time response.

    .. math:: y_{rms} = \sqrt{\frac{1}{T - t_s}\int_{t_s}^{T} y(t)^2\,dt}

    Parameters
    ----------
    resp : control.TimeResponseData
        E.g. from :func:`road_response`.
    skip : float
        Start transient to drop, s (>= 0): only samples with ``t >= skip`` count.
    method : {'samples', 'linear'}
        ``'samples'`` (default): the mean of the squared samples, unbiased for any
        signal content below the Nyquist frequency. ``'linear'``: exact time average
        of the piecewise-linear interpolation of the samples,
        :math:`\frac{1}{T}\sum \Delta t\,(y_k^2 + y_k y_{k+1} + y_{k+1}^2)/3`, exact
        for signals that are linear between samples (the tire load on a white-noise
        road when its samples fall on the grid) but biased low for content with few
        samples per period. On a white-noise road sampled with ``m`` steps per road
        sample, ``'samples'`` overestimates the tire-load mean square by about
        :math:`1/(2m^2)`.

    Returns
    -------
    dict
        Output name -> RMS in the output's unit.

    Examples
    --------
    >>> import numpy as np, control as ct
    >>> t = np.linspace(0, 10, 10001)
    >>> resp = ct.TimeResponseData(t, np.sin(2 * np.pi * t)[None], output_labels=['y'],
    ...                            issiso=False)
    >>> round(rms(resp)['y'], 4)
    0.7071
    """
    skip = check_value("skip", skip, "s")
    t = np.asarray(resp.time, dtype=float)
    y = np.asarray(resp.outputs, dtype=float)
    if y.ndim == 1:
        y = y[None, :]
    if y.ndim != 2:
        raise ValueError("rms() needs a single-trace response (outputs x time)")
    keep = t >= skip - 1e-12 * max(1.0, abs(skip))
    if np.count_nonzero(keep) < 2:
        raise ValueError(f"skip = {skip:g} s leaves fewer than 2 samples (run ends at {t[-1]:g} s)")
    t, y = t[keep], y[:, keep]
    if method == "linear":
        h = np.diff(t)
        a, b = y[:, :-1], y[:, 1:]
        ms = np.sum(h * (a * a + a * b + b * b), axis=1) / (3.0 * (t[-1] - t[0]))
    elif method == "samples":
        ms = np.mean(y * y, axis=1)
    else:
        raise ValueError(f"method must be 'linear' or 'samples'; got {method!r}")
    labels = resp.output_labels or [f"y[{i}]" for i in range(y.shape[0])]
    return {name: float(np.sqrt(m)) for name, m in zip(labels, ms, strict=True)}
