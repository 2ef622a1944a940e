r"""Two-track roads in :func:`~halfcar_isd.stochastic_rms`: sum and difference channels.

A vehicle with left and right road inputs on a
:class:`~halfcar_isd.roads.twotrack.TwoTrackRoad` (coherence :math:`\gamma(n)` between
the tracks) is the sum of two uncorrelated problems: the *sum* channel (left + right
road columns) driven by :math:`G_d(n)(1 + \gamma(n))/2` and the *difference* channel
(left - right) driven by :math:`G_d(n)(1 - \gamma(n))/2`. :func:`channel_models` builds
the two channels of a model (:func:`channel_mcks` of a direct :math:`M, C, K` model,
also batched, as :mod:`halfcar_isd.analysis.rmsmap` uses it); outputs a channel cannot
excite (by the vehicle's symmetry) are set exactly to zero, tested at the frequencies
:data:`TEST_W`. :class:`ChannelRoad` is the road one channel sees.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._base.tolerances import CHANNEL_SILENT_RTOL, TRACK_WIDTH_RTOL
from .._base.validate import check_scalar
from ..roads.twotrack import TwoTrackRoad


@dataclass(frozen=True)
class ChannelRoad:
    r"""The sum (``sign = +1``) or difference (``-1``) channel of a two-track road:
    PSD :math:`G_d(n)(1 \pm \gamma(n))/2` (:mod:`halfcar_isd.roads.twotrack`)."""

    two: TwoTrackRoad
    sign: int

    @property
    def waviness(self):
        return float(self.two.road.waviness)

    @property
    def constant(self):
        r"""The constant factor :math:`(1 \pm \gamma)/2`, or ``None``."""
        g = self.two.constant
        return None if g is None else (1.0 + self.sign * g) / 2

    @property
    def w_low(self):
        c = self.constant
        if self.sign > 0 or (c is not None and c > 0):
            return self.waviness
        return self.waviness - self.two.low_exponent_difference()

    def factor(self, n):
        omc = self.two.one_minus_coherence(n)
        return (2.0 - omc) / 2 if self.sign > 0 else omc / 2


def road_sides(model):
    """``road_layout()`` of a model with left/right road inputs, else ``None``."""
    layout = getattr(model, "road_layout", None)
    if callable(layout):
        lay = tuple(layout())
        if any(side is not None for _, _, side in lay):
            return lay
        return None
    names = list(getattr(model, "input_labels", None) or [])
    if {"zr_fl", "zr_fr", "zr_rl", "zr_rr"} <= set(names):
        return "bare"
    return None


class _TrackChannel:
    """A vehicle-like view of one two-track channel: its direct model, with the road
    columns of each left/right pair added (sum) or subtracted (difference)."""

    params = None
    is_scalar = True

    def __init__(self, mck):
        self._mck = mck

    def matrices(self):
        return self._mck


def _combine_columns(mat, pairs, sign, rest):
    cols = [mat[..., li] + sign * mat[..., ri] for li, ri in pairs]
    return np.concatenate([np.stack(cols, -1), mat[..., rest]], -1)


TEST_W = np.geomspace(1e-3, 1e5, 170)     # rad/s (w = 0 would be singular for some struts)


def _silent_rows(H, pairs, sign):
    r"""Outputs that a channel cannot excite: :math:`|H_L \pm H_R| \le 10^{-12}
    (|H_L| + |H_R|)` at every test frequency (the symmetry of the vehicle makes them
    exactly zero; what is left is rounding). ``H`` has shape (..., nw, p, m) (a leading
    grid shape gives one answer per model, shape (..., p))."""
    silent = np.ones(H.shape[:-3] + H.shape[-2:-1], bool)
    for li, ri in pairs:
        comb = np.abs(H[..., li] + sign * H[..., ri]).max(axis=-2)
        size = (np.abs(H[..., li]) + np.abs(H[..., ri])).max(axis=-2)
        silent &= comb <= CHANNEL_SILENT_RTOL * size
    return silent


def channel_models(model, road, wheelbase):
    r"""The sum and difference channels of a vehicle with left/right road inputs.

    Returns ``[(channel, wheelbase), ...]`` for signs +1, -1; each channel has the road
    inputs ``zr`` (one axle) or ``zr_f``, ``zr_r`` (two axles, delayed by their
    distance) and the other inputs unchanged.
    """
    import control as ct

    layout = road_sides(model)
    if layout == "bare":
        names = list(model.input_labels)
        if wheelbase is None:
            raise TypeError("a bare StateSpace with inputs zr_fl, zr_fr, zr_rl, zr_rr needs "
                            "wheelbase=lf+lr (m)")
        wheelbase = check_scalar("wheelbase lf+lr", wheelbase, "m", positive=True)
        layout = (("zr_fl", 0.0, "left"), ("zr_fr", 0.0, "right"),
                  ("zr_rl", wheelbase, "left"), ("zr_rr", wheelbase, "right"))
    elif layout is None:
        raise TypeError(f"a TwoTrackRoad needs a vehicle with left and right road inputs "
                        f"(FullCar, a Vehicle with tire sides); got {type(model).__name__}")
    elif wheelbase is not None:
        raise ValueError("wheelbase applies only to a bare StateSpace (models know theirs)")
    tracks = getattr(model, "track_widths", None)
    if callable(tracks):
        for t in tracks():
            if abs(t - road.track_width) > TRACK_WIDTH_RTOL * road.track_width:
                raise ValueError(
                    f"the road's track_width = {road.track_width:g} m differs from the "
                    f"vehicle's track {t:g} m: the wheels must run in the two tracks "
                    "(use TwoTrackRoad(..., track_width=2*tf) with tf == tr)")
    xs = sorted({x for _, x, _ in layout})
    if len(xs) > 2:
        raise NotImplementedError("stochastic_rms handles at most two axles on a two-track "
                                  f"road; this vehicle has road inputs at x = {xs} m")
    names = [n for n, _, _ in layout]
    by = {(x, side): n for n, x, side in layout}
    if any(side is None for _, _, side in layout) or len(by) != 2 * len(xs):
        raise ValueError("every axle on a two-track road needs one left and one right road "
                         f"input; layout: {layout}")
    pairs_names = [(by[(x, "left")], by[(x, "right")]) for x in xs]
    L = xs[-1] - xs[0] if len(xs) == 2 else None
    road_names = ["zr_f", "zr_r"] if len(xs) == 2 else ["zr"]
    out = []
    if road_sides(model) == "bare" or isinstance(model, ct.StateSpace):
        inputs = list(model.input_labels)      # (a closed loop carries its road_layout)
        pairs = [(inputs.index(a), inputs.index(b)) for a, b in pairs_names]
        rest = [i for i, n in enumerate(inputs) if n not in names]
        A, C = np.asarray(model.A, float), np.asarray(model.C, float)
        n = A.shape[0]
        H = np.stack([C @ np.linalg.solve(1j * w * np.eye(n) - A, np.asarray(model.B, float))
                      for w in TEST_W]) + np.asarray(model.D, float)
        for sign in (1, -1):
            B = _combine_columns(np.asarray(model.B, float), pairs, sign, rest)
            D = _combine_columns(np.asarray(model.D, float), pairs, sign, rest)
            silent = _silent_rows(H, pairs, sign)
            Cs, D = C.copy(), D.copy()
            Cs[silent], D[silent] = 0.0, 0.0
            sys = ct.ss(A, B, Cs, D, inputs=road_names + [inputs[i] for i in rest],
                        outputs=list(model.output_labels))
            out.append((sys, L))
        return out
    if not model.is_scalar:
        raise ValueError("stochastic_rms needs a model with scalar parameters; this one "
                         "holds arrays (a grid): evaluate one point at a time")
    mck = model.matrices()
    return [(_TrackChannel(ch), L) for ch in channel_mcks(mck, pairs_names, road_names)]


def channel_mcks(mck, pairs_names, road_names, outputs=None, omega=TEST_W):
    r"""The sum and difference channels (signs +1, -1) of a direct model ``mck``.

    Each left/right pair ``pairs_names`` of road columns of :math:`B_k, B_c, D_d, D_v`
    becomes one column (left :math:`\pm` right) named by ``road_names``; the other
    inputs are kept. Output rows that a channel cannot excite (:func:`_silent_rows`)
    are set exactly to zero. ``mck`` may hold a grid (one test per model); ``outputs``
    (names) limits the test to those rows (the others are left as they are); ``omega``
    (rad/s) are the test frequencies.
    """
    from dataclasses import replace

    inputs = list(mck.inputs)
    names = {n for pair in pairs_names for n in pair}
    pairs = [(inputs.index(a), inputs.index(b)) for a, b in pairs_names]
    rest = [i for i, n in enumerate(inputs) if n not in names]
    test = list(mck.outputs) if outputs is None else list(outputs)
    rows_t = [list(mck.outputs).index(n) for n in test]
    H = mck.frf(omega, inputs=[inputs[i] for p in pairs for i in p], outputs=test)
    local = [(2 * k, 2 * k + 1) for k in range(len(pairs))]
    out = []
    for sign in (1, -1):
        silent = np.zeros(mck.shape + (len(mck.outputs),), bool)
        silent[..., rows_t] = _silent_rows(H, local, sign)
        rows = {f: np.where(silent[..., None], 0.0, np.asarray(getattr(mck, f)))
                for f in ("Cd", "Cv", "Ca")}
        cols = {f: _combine_columns(np.asarray(getattr(mck, f)), pairs, sign, rest)
                for f in ("Bk", "Bc", "Dd", "Dv")}
        for f in ("Dd", "Dv"):
            cols[f] = np.where(silent[..., None], 0.0, cols[f])
        out.append(replace(mck, **rows, **cols,
                           inputs=tuple(road_names + [inputs[i] for i in rest])))
    return out
