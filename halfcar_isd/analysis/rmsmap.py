r"""Exact stationary RMS batched over many models: the engine of maps and optimisers.

:func:`~halfcar_isd.analysis.rmsmap.rms_points` evaluates the exact RMS of
:func:`~halfcar_isd.stochastic_rms`
for a whole batch of models at once (a parameter grid, an optimiser population);
:func:`rms_map` arranges it on a two-parameter grid as a
:class:`~halfcar_isd.ResponseMap`.

Method (ISO 8608 road, waviness 2, whole axis: the road *velocity* is white with
intensity :math:`q`, :meth:`~halfcar_isd.roads.random_roads.ISORoad.velocity_intensity`)
    Each batch of models is assembled once (:meth:`MCK <halfcar_isd.MCK>` with a
    grid shape) and put in its exact first-order form
    (:func:`~halfcar_isd.vehicles.firstorder.first_order`), :math:`H_c(s) = D_c + C(sI - A)^{-1}
    B_c` per road channel :math:`c` (front, and for a half car the rear, delayed by
    :math:`\tau = (l_f + l_r)/v`). An output whose DC gain vanishes on every channel
    has the strictly proper transfer function :math:`H_c(s)/s = C(sI - A)^{-1}\tilde
    B_c` from road velocity, :math:`\tilde B_c = A^{-1}B_c`. One batched
    eigendecomposition :math:`A = V\Lambda V^{-1}` turns every Lyapunov equation into
    an elementwise division: with the modal residues :math:`u_{c,i} = (CV)_i
    (V^{-1}\tilde B_c)_i`,

    .. math::

        E[y^2] = q\,\mathrm{Re}\sum_{i,j}
        \frac{u_{f,i}\bar u_{f,j} + u_{r,i}\bar u_{r,j}
              + 2\,e^{\lambda_i\tau}\,u_{f,i}\bar u_{r,j}}{-(\lambda_i + \bar\lambda_j)},

    the three terms being :math:`C P_{ff} C^T`, :math:`C P_{rr} C^T` and the
    cross-covariance at lag :math:`\tau`, :math:`C e^{A\tau} P_{fr} C^T`
    (:math:`e^{A\tau} = V e^{\Lambda\tau} V^{-1}`): exact, including the wheelbase
    delay. The ISO 2631-1 :math:`W_k` weighting is appended to the state exactly as in
    :func:`~halfcar_isd.stochastic_rms`.

    When the two channels' DC gains are opposite, :math:`g_f = -g_r = g \ne 0` (the
    pitch angle of a half car, :math:`\theta = (z_{rf} - z_{rr})/L` statically; the
    difference channel of a full car, whose static twist warps it: four wheels, three
    body coordinates), the sum
    :math:`H_f + H_r e^{-s\tau}` still vanishes at :math:`s = 0` and the velocity
    transfer function is :math:`C(sI-A)^{-1}(\tilde B_f + \tilde B_r e^{-s\tau})
    + g\,(1 - e^{-s\tau})/s`, the last term a box of width :math:`\tau`. It adds

    .. math::

        q\left(g^2\tau + 2g\,\mathrm{Re}\sum_i u_{f,i}
        \frac{e^{\lambda_i\tau} - 1}{\lambda_i}\right)

    (its covariance with the rear term is zero: disjoint supports in time).

Full car on a two-track road (:class:`~halfcar_isd.TwoTrackRoad` with a
*constant* coherence :math:`\gamma` and an ISO base road with waviness 2)
    A model with road inputs ``zr_fl, zr_fr, zr_rl, zr_rr`` (parameters ``lf, lr`` and,
    if present, ``tf = tr`` = half the road's track width) is split, as in
    ``stochastic_rms``, into the uncorrelated sum and difference channels (left
    :math:`\pm` right columns of :math:`B_k, B_c, D_d, D_v`, outputs a channel cannot
    excite set to exactly zero:
    :func:`halfcar_isd.analysis.stochastic_twotrack.channel_mcks`); each is
    a front/rear problem on white road velocity of intensity :math:`q(1 \pm
    \gamma)/2`, computed as above, and the variances and error estimates add. An
    isotropic or user-function coherence depends on frequency: those points are
    computed one by one by ``stochastic_rms``.

Accuracy guard (never silently wrong)
    The modal route is as accurate as the eigenvectors are well conditioned. Per point
    and output the error is estimated as

    .. math::

        \epsilon_{est} = \epsilon\,
        \frac{\sum_{ij} |t_{ij}|\,(\kappa_i + \kappa_j)\left(1 +
        \frac{\max(|\lambda_i|, |\lambda_j|)}
        {|\mathrm{Re}(\lambda_i + \bar\lambda_j)|}\right)}{|E[y^2]|} + 10\,n\,\epsilon

    (:math:`t_{ij}` the terms of the sum, :math:`\kappa_i = \|x_i\|\,\|y_i\|` the
    condition number of eigenvalue :math:`i` (right and left eigenvectors with
    :math:`y_i^H x_i = 1`): rounding of the residues, relative rounding of the
    eigenvalues, which matters most for lightly damped modes, and cancellation in the
    sum). Measured against ``stochastic_rms`` on random quarter cars and half cars it is
    mostly 10 to 1000 times larger than the observed difference, at worst 2 times smaller
    where that difference (1e-10) is at the reference's own accuracy; with the threshold
    :data:`~halfcar_isd._base.tolerances.MODAL_RTOL` = 3e-10 the accepted points agree to better
    than 1e-9.
    Points with :math:`\epsilon_{est} >`
    :data:`~halfcar_isd._base.tolerances.MODAL_RTOL`, a non-zero DC gain, a road-velocity
    feedthrough (damped tire),
    a pole not clearly in the left half plane, a different road, or a structure the
    batch does not share are computed one by one by
    :func:`~halfcar_isd.stochastic_rms` (exact, with its own checks; such
    outputs may be ``inf``). Repeated eigenvalues (the paper's :math:`j_s = m_s l_f l_r`
    car splits into two identical quarter cars) are not a failure in themselves: a
    diagonalisable matrix with a repeated eigenvalue usually gets a well-conditioned
    eigenvector basis, and the estimate decides.

Work is split into chunks of at most ``chunk`` points, each a picklable description
(the build function and the parameter arrays, never a built system), computed through
:func:`halfcar_isd.distributed.dispatch.map_chunks`; memory is bounded by one chunk.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._base.linalg import eig_conditions
from .._base.progress import Progress
from .._base.tolerances import DC_ZERO_RTOL, EPS, MODAL_RTOL, TINY, TRACK_WIDTH_RTOL
from .._base.validate import check_memory, memory_budget
from ..distributed.dispatch import map_chunks
from ..roads import ISORoad
from ..roads.profiles import Road
from ..roads.twotrack import TwoTrackRoad
from ..vehicles.firstorder import first_order
from .grid import RMS_BYTES, grid_axes, map_budget, working_memory
from .peaks import repeated_clusters, rounding_levels
from .sweep import ResponseMap

__all__ = ["CHUNK", "MODAL_RTOL", "RMSMap", "rms_map", "rms_points"]

# MODAL_RTOL (imported above, in halfcar_isd._base.tolerances): estimated relative error
# of a modal variance above which a point is recomputed by stochastic_rms.

#: Default number of models per chunk.
CHUNK = 1024

_FOUR = ("zr_fl", "zr_fr", "zr_rl", "zr_rr")      # road inputs of a full car


# --------------------------------------------------------------------------- engine


def _wk_append(A, B, C, D, E, row):
    """Batched ``stochastic_problem._append_wk`` (one more output: W_k of ``row``)."""
    from .stochastic_problem import wk_arrays

    Aw, Bw, Cw, Dw = wk_arrays()
    N, n, nw = A.shape[0], A.shape[-1], Aw.shape[0]
    cb, db, eb = C[:, [row]], D[:, [row]], E[:, [row]]
    A2 = np.zeros((N, n + nw, n + nw))
    A2[:, :n, :n] = A
    A2[:, n:, :n] = Bw @ cb
    A2[:, n:, n:] = Aw
    B2 = np.concatenate([B, Bw @ db + Aw @ Bw @ eb], axis=1)
    C2 = np.zeros((N, C.shape[1] + 1, n + nw))
    C2[:, :-1, :n] = C
    C2[:, -1:, :n] = Dw @ cb
    C2[:, -1:, n:] = Cw
    D2 = np.concatenate([D, Dw @ db + Cw @ Bw @ eb], axis=1)
    E2 = np.concatenate([E, Dw @ eb], axis=1)
    return A2, B2, C2, D2, E2


def _modal_terms(A, B, C, D, E, taus, q):
    r"""Variances (N, p), their absolute error estimates :math:`\epsilon_{est}|E[y^2]|`
    and a mask of the points and outputs the modal route can take (zero DC gain, no
    road-velocity feedthrough, stable, regular, finite), for one batch of state spaces.

    ``B, D, E`` hold the road columns only (front[, rear]); ``taus`` (N, nch) their
    delays. Formula and estimate: module docstring.
    """
    n = A.shape[-1]
    nch = B.shape[-1]
    with np.errstate(all="ignore"):
        regular = np.ones(A.shape[0], bool)
        try:
            Bt = np.linalg.solve(A, B)                               # A^-1 B, (N, n, nch)
        except np.linalg.LinAlgError:       # a zero pole somewhere: those points fall back
            Bt = np.zeros(B.shape)
            for i in range(A.shape[0]):
                try:
                    Bt[i] = np.linalg.solve(A[i], B[i])
                except np.linalg.LinAlgError:
                    regular[i] = False
        # size of a DC gain: the row's coefficients times the largest static state
        # response (a structurally zero entry, e.g. the rear tire of a decoupled half car
        # on the front road, is rounding noise relative to that, not to itself)
        scale = (np.abs(D).max(-1, keepdims=True) + np.abs(C).sum(-1, keepdims=True)
                 * np.abs(Bt).max(axis=(-1, -2))[:, None, None])
        g0 = D - C @ Bt                                               # DC gains
        dc_zero = np.all(np.abs(g0) <= DC_ZERO_RTOL * scale, axis=-1)
        eligible = dc_zero.copy()
        gf = None
        if nch == 2:     # opposite DC gains (the warp of a full car): the box term below
            eligible |= np.abs(g0.sum(-1)) <= DC_ZERO_RTOL * scale[..., 0]
            gf = np.where(dc_zero, 0.0, g0[..., 0])                   # (N, p)
        eligible &= np.all(E == 0, axis=-1)
        lam, V = np.linalg.eig(A)
        Vi = np.linalg.inv(V)
        # condition number of each eigenvalue (and of its residue): |x_i| |y_i| with
        # y_i^H = row i of V^-1 (so that y_i^H x_i = 1)
        kap, _ = eig_conditions(V, Vi)
        rho = np.abs(lam).max(-1)
        stable = lam.real.max(-1) < -1e2 * EPS * rho
        bt = Vi @ Bt                                                  # (N, n, nch)
        ct = C @ V                                                    # (N, p, n)
        u = ct[:, :, None, :] * np.swapaxes(bt, 1, 2)[:, None, :, :]  # (N, p, nch, n)
        # the residues as computed, and summed over each repeated eigenvalue: each gives
        # a variance and its error estimate; the better-estimated one is kept (the sums
        # are the basis-independent form, the single terms are exact for eigenvalues
        # that are merely close)
        eu = kap[:, None, None, :] * np.abs(u)               # the residues' rounding weights
        var, err = _modal_sum(lam, u, eu, taus, gf, scale)
        um, eum = _merge_modes(A, lam, kap, u, eu)
        if um is not u:
            var_m, err_m = _modal_sum(lam, um, eum, taus, gf, scale)
            take = err_m * np.abs(var) < err * np.abs(var_m)
            var, err = np.where(take, var_m, var), np.where(take, err_m, err)
        var = q * var
        abserr = EPS * (q * err + 10 * n * np.abs(var))
    valid = eligible & (stable & regular)[:, None] & np.isfinite(var)
    return var, abserr, valid


def _modal_sum(lam, u, eu, taus, gf, scale):
    """Variance (N, p) (before the factor q) and its error size from the modal residues
    ``u`` (N, p, nch, n) and their rounding weights ``eu`` (module docstring)."""
    n, nch = lam.shape[-1], u.shape[2]
    mag = np.abs(lam)
    with np.errstate(all="ignore"):
        den = -(lam[:, :, None] + lam.conj()[:, None, :])             # (N, n, n)
        K = 1.0 / den
        # |K| times the effect of the poles' rounding (symmetric in i, j); the residues'
        # rounding (kappa_i |u_i|, summed over a repeated pole) is in eu
        W = np.abs(K) * (1.0 + np.maximum(mag[:, :, None], mag[:, None, :])
                         / np.abs(den.real))
        uf, ef = u[:, :, 0], eu[:, :, 0]

        def quad(a, M, b):          # sum_ij a_pi M_ij b_pj, batched over points
            return np.sum((a @ M) * b, axis=-1)

        var = quad(uf, K, uf.conj()).real
        au = np.abs(uf)
        err = 2 * quad(au, W, ef)
        if nch == 2:
            ur, er = u[:, :, 1], eu[:, :, 1]
            ph = np.exp(lam * taus[:, 1:2])                           # (N, n)
            uph = uf * ph[:, None, :]
            var = var + quad(ur, K, ur.conj()).real + 2 * quad(uph, K, ur.conj()).real
            ar = np.abs(ur)
            err = (err + 2 * quad(ar, W, er)
                   + 2 * (quad(np.abs(uph), W, er)
                          + quad(ef * np.abs(ph)[:, None, :], W, ar)))
            # g_f (1 - e^{-s tau}) / s: a box of width tau, variance g^2 tau, covariance
            # with the front term int_0^tau C e^{A s} Bt_f ds = sum_i u_fi (e^{l tau}-1)/l
            tau = taus[:, 1:2]
            with np.errstate(all="ignore"):
                box = np.where(lam == 0, tau, (ph - 1.0) / lam)        # (N, n)
            cross = np.sum(uf * box[:, None, :], -1)
            var = var + gf**2 * tau + 2 * gf * cross.real
            absbox = np.sum(ef * (np.abs(box) * (1.0 + mag * tau))[:, None, :], -1)
            gerr = n * scale[..., 0] * 2 * (np.abs(gf) * tau + np.sum(
                au * np.abs(box)[:, None, :], -1))                    # rounding of g_f
            err = err + gf**2 * tau + 2 * np.abs(gf) * absbox + np.where(gf != 0, gerr, 0)
    return var, err


def _merge_modes(A, lam, kap, u, eu):
    r"""Residues ``u`` (N, p, nch, n) summed over each repeated eigenvalue, and their
    rounding weights (``eu`` :math:`= \kappa_i |u_i|`, summed over the cluster; same
    shape).

    Eigenvalues closer than their rounding levels :math:`10\,n\,\epsilon \|A\|_F
    \kappa_i` are one repeated eigenvalue
    (``peaks.repeated_clusters``; the paper car, ``js = ms lf
    lr``, has every eigenvalue twice). Every term of the variance is a sum over
    eigenvalues of :math:`f(\lambda_i)\,u_i` or of :math:`g(\lambda_i, \lambda_j)\,u_i
    \bar u_j`, so for an eigenvalue repeated exactly only the sum of its residues over
    the eigenspace enters, and that sum is independent of the basis the eigensolver
    chose; the individual residues are not, and in an unlucky basis they are large and
    cancel, which inflated the error estimate of those points past ``MODAL_RTOL``
    (4 of a 41 x 41 map of the paper car went to ``stochastic_rms``). The cluster's
    first eigenvalue carries the sum; the error estimate keeps every member's
    rounding (its weight) and the error of giving its terms the first eigenvalue
    (:math:`|u_i|\,|\lambda_i - \lambda_1|`), which for eigenvalues that are merely
    close can exceed the estimate of the single terms: :func:`_modal_terms` computes
    both forms and keeps, per point and output, the one with the smaller relative
    estimate (so no point falls back that did not with the single terms). A single
    eigenvalue is left as it was.
    """
    member = repeated_clusters(lam, rounding_levels(A, kap), kap)
    if member is None:
        return u, eu
    m = member.astype(float)
    # a member's eigenvalue replaced by the first one's: an error of |u_i| |lam_i - lam_1|
    # in its terms, counted as a rounding of that size (W scales eu by eps |lam|)
    lead = np.einsum("kij,kj->ki", m, lam)                     # each pole's cluster lead
    with np.errstate(all="ignore"):
        moved = np.abs(lam - lead) / (EPS * np.maximum(np.abs(lead), TINY))
    eu = eu + moved[:, None, None, :] * np.abs(u)
    return np.einsum("kij,kpci->kpcj", m, u), np.einsum("kij,kpci->kpcj", m, eu)


def _accept(var, abserr, valid, rtol):
    """Accepted mask and relative estimate of (summed) modal variances; an output whose
    residues are all exactly zero (a row a two-track channel cannot excite) is an exact
    zero."""
    with np.errstate(all="ignore"):
        est = np.where((var == 0) & (abserr == 0), 0.0, abserr / np.abs(var))
    return valid & (var >= 0) & (est <= rtol), est


def _modal_variances(A, B, C, D, E, taus, q, rtol=MODAL_RTOL):
    r"""Variances (N, p), an accepted mask (N, p) and the estimated relative errors for
    one batch of state spaces.

    ``B, D, E`` hold the road columns only (front[, rear]); ``taus`` (N, nch) their
    delays. Formula and estimate: module docstring.
    """
    var, abserr, valid = _modal_terms(A, B, C, D, E, taus, q)
    ok, est = _accept(var, abserr, valid, rtol)
    return var, ok, est


def _road_columns(inputs):
    if "zr" in inputs:
        return [inputs.index("zr")]
    return [inputs.index("zr_f"), inputs.index("zr_r")]


def _wheelbase(model, N):
    p = model.params
    if hasattr(p, "lf"):
        return np.broadcast_to(np.asarray(p.lf, float) + np.asarray(p.lr, float),
                               (N,)).astype(float)
    return np.zeros(N)


def _batch_models(build, params, fixed):
    """The batch's vehicle model (parameters as arrays of shape (N,))."""
    return build(**params, **fixed)


def _scalar_model(build, params, fixed, i):
    return build(**{k: float(v[i]) for k, v in params.items()}, **fixed)


def _pointwise(build, params, fixed, i, road, speed, names, weighting):
    """One point by :func:`stochastic_rms`; ``(values, error message or None)``.

    A point that ``stochastic_rms`` refuses (it raises ``ValueError`` naming the cause)
    gets NaN values and the message, never a guessed number.
    """
    from .stochastic import stochastic_rms

    model = _scalar_model(build, params, fixed, i)
    known = list(getattr(model, "outputs", ())) + (["body_acc_wk"] if weighting == "Wk"
                                                   else [])
    unknown = [nm for nm in names if nm not in known]
    if unknown:                     # a usage error, not a point that cannot be computed
        raise ValueError(f"unknown output {unknown[0]!r}; the model's outputs are {known}")
    try:                  # only the outputs asked for: another one's refusal is no NaN here
        res = stochastic_rms(model, road, speed, weighting=weighting, outputs=list(names))
    except ValueError as err:
        return np.full(len(names), np.nan), str(err)
    return np.array([res[nm] for nm in names]), None


def _rms_chunk(desc):
    """Chunk function of :func:`~halfcar_isd.analysis.rmsmap.rms_points` (module level: picklable).

    ``desc`` is a dict: ``build``, ``params`` (name -> 1-D array, one value per point),
    ``fixed``, ``road``, ``speed``, ``outputs``, ``weighting``. Returns
    ``(values (N, n_out), n_fallback, failures)``, ``failures`` a list of
    ``(point index in the chunk, message)`` for points that no method could compute.
    """
    build, params, fixed = desc["build"], desc["params"], desc["fixed"]
    road, speed, names, weighting = (desc["road"], desc["speed"], desc["outputs"],
                                     desc["weighting"])
    rtol = desc.get("rtol", MODAL_RTOL)
    fallback = desc.get("fallback", True)
    N = len(next(iter(params.values())))
    out = np.full((N, len(names)), np.nan)
    ok = np.zeros((N, len(names)), bool)
    batched = _white_velocity(road) or (isinstance(road, TwoTrackRoad)
                                        and road.constant is not None
                                        and _white_velocity(road.road))
    if batched:
        try:
            model = _batch_models(build, params, fixed)
            mck = model.matrices()
            if mck.shape != (N,):
                mck = mck.take(np.arange(N)) if mck.size == N else None
        except (TypeError, ValueError, AttributeError, IndexError):
            mck = None
        if mck is not None and mck.shape == (N,):
            _chunk_budget(desc, N, mck.ndof)
            _batched_values(mck, model, names, road, speed, out, ok, rtol)
    bad = np.flatnonzero(~ok.all(axis=1))
    failures = []
    if not fallback:
        out[bad] = np.nan
        return out, 0, failures
    for i in bad:
        out[i], msg = _pointwise(build, params, fixed, i, road, speed, names, weighting)
        if msg is not None:
            failures.append((int(i), msg))
    return out, len(bad), failures


def _chunk_budget(desc, N, n):
    """Refuse a chunk whose working memory exceeds what the results left of the budget
    (``desc['work_budget']``, bytes; checked before the batch is solved)."""
    room = desc.get("work_budget")
    if room is None:
        return
    need = working_memory(N, n, RMS_BYTES)
    fit = int(max(room, 0) // working_memory(1, n, RMS_BYTES))
    check_memory(f"{desc.get('label', 'rms')}: a chunk", need, room,
                 f"{N} points of a model with {n} coordinates, about "
                 f"{need / N / 1e3:.3g} kB each",
                 f"use chunk <= {fit} (points per chunk) or raise max_memory",
                 budget="what max_memory leaves after the results")


def _white_velocity(road):
    return isinstance(road, ISORoad) and road.waviness == 2.0


def _two_track_channels(mck, model, road, speed, needed):
    r"""``[(channel MCK, q), ...]`` of a batch of full cars on a constant-coherence
    two-track road, or ``None`` when the batch is not one (then every point falls back).

    The sum and difference channels
    (:func:`halfcar_isd.analysis.stochastic_twotrack.channel_mcks`, the
    helper of ``stochastic_rms``) see white road velocity of intensity
    :math:`q\,(1 \pm \gamma)/2`; a channel with a zero factor is left out.
    """
    from .stochastic_twotrack import TEST_W, channel_mcks

    if not set(_FOUR) <= set(mck.inputs):
        return None
    p = getattr(model, "params", None)
    if not (hasattr(p, "lf") and hasattr(p, "lr")):
        return None
    for t in ("tf", "tr"):                  # the wheels must run in the two tracks
        if hasattr(p, t) and np.any(np.abs(2 * np.asarray(getattr(p, t), float)
                                           - road.track_width)
                                    > TRACK_WIDTH_RTOL * road.track_width):
            return None
    chans = channel_mcks(mck, [("zr_fl", "zr_fr"), ("zr_rl", "zr_rr")], ["zr_f", "zr_r"],
                          outputs=needed, omega=TEST_W[::6])  # 29 of the 170: memory
    q = road.road.velocity_intensity(speed)
    g = road.constant
    return [(ch, q * (1 + sign * g) / 2) for ch, sign in zip(chans, (1, -1), strict=True)
            if (1 + sign * g) / 2 > 0]


def _batched_values(mck, model, names, road, speed, out, ok, rtol):
    N = mck.size
    base = [nm for nm in names if nm != "body_acc_wk"]
    if any(nm not in mck.outputs for nm in base):
        return
    want_wk = "body_acc_wk" in names
    if want_wk and "body_acc" not in mck.outputs:
        return
    needed = list(dict.fromkeys(base + (["body_acc"] if want_wk else [])))
    if isinstance(road, TwoTrackRoad):
        chans = _two_track_channels(mck, model, road, speed, needed)
        if chans is None:
            return
    elif not ({"zr"} <= set(mck.inputs) or {"zr_f", "zr_r"} <= set(mck.inputs)):
        return                  # e.g. a full car on one track: stochastic_rms says why
    else:
        chans = [(mck, road.velocity_intensity(speed))]
    taus = np.zeros((N, 2))
    taus[:, 1] = _wheelbase(model, N) / speed
    nsel = len(base) + want_wk
    var = np.zeros((N, nsel))
    abserr = np.zeros((N, nsel))
    valid = np.ones((N, nsel), bool)
    covered = np.zeros(N, int)              # a point must be in a group of every channel
    for ch, q in chans:
        rows = [ch.outputs.index(nm) for nm in base]
        cols = _road_columns(ch.inputs)
        try:
            groups = first_order(ch)
        except ValueError:
            return
        for g in groups:
            A, B, C, D, E = g.A, g.B[..., cols], g.C, g.D[..., cols], g.E[..., cols]
            sel = list(rows)
            if want_wk:
                A, B, C, D, E = _wk_append(A, B, C, D, E, ch.outputs.index("body_acc"))
                sel.append(C.shape[1] - 1)
            v, e, good = _modal_terms(A, B, C[:, sel], D[:, sel], E[:, sel],
                                      taus[g.index][:, :len(cols)], q)
            var[g.index] += v
            abserr[g.index] += e
            valid[g.index] &= good
            covered[g.index] += 1
    good, _ = _accept(var, abserr, valid & (covered == len(chans))[:, None], rtol)
    order = [base.index(nm) if nm != "body_acc_wk" else len(base) for nm in names]
    out[:] = np.sqrt(np.maximum(var[:, order], 0.0))
    ok[:] = good[:, order]


# ----------------------------------------------------------------------- public API


def _check_outputs(outputs, weighting):
    if isinstance(outputs, str):
        outputs = (outputs,)
    outputs = tuple(outputs)
    if not outputs or not all(isinstance(o, str) for o in outputs):
        raise TypeError(f"outputs must be a name or a sequence of output names; got "
                        f"{outputs!r}")
    if weighting not in (None, "Wk"):
        raise ValueError(f"weighting must be None or 'Wk'; got {weighting!r}")
    if "body_acc_wk" in outputs and weighting != "Wk":
        raise ValueError("output 'body_acc_wk' needs weighting='Wk'")
    if weighting == "Wk" and "body_acc_wk" not in outputs:
        # the weighting only adds that output: without it the call would return the
        # unweighted values as if weighted
        raise ValueError(f"weighting='Wk' adds the output 'body_acc_wk' (ISO 2631-1 "
                         f"weighted body acceleration, m/s^2), but outputs={outputs!r} "
                         "does not ask for it: the weighting would change nothing; add "
                         "'body_acc_wk' to outputs or leave weighting=None")
    return outputs


def _describe_chunk(desc):
    first = {k: float(v[0]) for k, v in desc["params"].items()}
    return "points from " + ", ".join(f"{k}={v:g}" for k, v in first.items())


def rms_points(build: Callable[..., Any], params: Mapping[str, ArrayLike], road: Road,
               speed: float, outputs: Sequence[str] = ("body_acc",),
               fixed: dict[str, Any] | None = None, weighting: str | None = None,
               chunk: int = CHUNK, scheduler: Any = None, progress: Any = None,
               label: str = "rms", rtol: float = MODAL_RTOL, warn: bool = True,
               fallback: bool = True,
               max_memory: float | None = None) -> tuple[dict[str, NDArray[np.float64]], int]:
    r"""Exact RMS of some outputs for a batch of models given by parameter arrays.

    Parameters
    ----------
    build : callable
        ``build(**params, **fixed)`` returns a vehicle model
        (:class:`~halfcar_isd.QuarterCar`, :class:`~halfcar_isd.HalfCar`); it is called
        with 1-D parameter arrays (one value per point) and, for points computed one by one, with
        scalars. Module-level functions (or ``functools.partial`` of them) are
        picklable for distributed schedulers.
    params : dict
        Parameter name -> 1-D array, all of the same length ``N`` (SI units).
    road : ISORoad, WhiteNoiseRoad, Sine or TwoTrackRoad
        As for :func:`~halfcar_isd.stochastic_rms`; the batched route needs
        an :class:`~halfcar_isd.ISORoad` with waviness 2, or for a full car a
        :class:`~halfcar_isd.TwoTrackRoad` on one with a constant coherence
        (module docstring); other roads (an isotropic coherence) are computed point by
        point.
    speed : float
        Vehicle speed, m/s.
    outputs : str or sequence of str
        Output names (``'body_acc_wk'`` with ``weighting='Wk'``).
    fixed : dict, optional
        Further keywords of ``build`` held constant.
    weighting : {None, 'Wk'}
    chunk : int
        Points per chunk (memory bound).
    scheduler : None or scheduler
        Passed to :func:`halfcar_isd.distributed.dispatch.map_chunks`.
    progress : bool, optional
        Progress bar (``None``: shown when predicted to take over 2 s).
    label : str
        Names the computation in progress and messages.
    rtol : float
        Accepted estimated relative error of a modal variance (default
        :data:`~halfcar_isd._base.tolerances.MODAL_RTOL`); the optimisers screen populations with a
        looser value and
        re-evaluate their optimum with the default.
    warn : bool
        Warn about points that could not be computed (NaN).
    fallback : bool
        Compute the points that the batched route does not accept one by one with
        ``stochastic_rms`` (default). ``False`` leaves them NaN (screening only).
    max_memory : float, optional
        Memory budget in bytes (default :data:`~halfcar_isd.analysis.response.MAX_MEMORY`, 2 GiB):
        the result arrays are checked before they are allocated, and each chunk's
        working memory (estimated from its model's size) before the chunk is solved.

    Returns
    -------
    values : dict
        Output name -> array of shape ``(N,)`` (SI units of the output).
    n_fallback : int
        Number of points computed one by one by ``stochastic_rms``.

    Warns
    -----
    RuntimeWarning
        Points that ``stochastic_rms`` refuses as well (their values are NaN; the
        message names the first point and the cause).

    Examples
    --------
    >>> import numpy as np, halfcar_isd as hc
    >>> veh = hc.QuarterCarParams(ms=250, mu=35, kt=150e3)
    >>> def build(k, c):
    ...     return hc.QuarterCar(veh, hc.conventional(k, c))
    >>> vals, nf = rms_points(build, {'k': np.array([20e3, 40e3]), 'c': np.array([1e3, 2e3])},
    ...                       hc.ISORoad(Gd0=1e-4), 25.0, outputs=('body_acc', 'defl'))
    >>> vals['body_acc'].shape, nf
    ((2,), 0)
    """
    outputs = _check_outputs(outputs, weighting)
    fixed = {} if fixed is None else dict(fixed)
    if not callable(build):
        raise TypeError(f"build must be callable; got {build!r}")
    if not isinstance(params, dict) or not params:
        raise TypeError("params must be a non-empty dict name -> 1-D array")
    arrs = {k: np.asarray(v, float).reshape(-1) for k, v in params.items()}
    sizes = {len(v) for v in arrs.values()}
    if len(sizes) != 1:
        raise ValueError(f"parameter arrays must have equal lengths; got "
                         f"{ {k: len(v) for k, v in arrs.items()} }")
    N = sizes.pop()
    if not (isinstance(chunk, (int, np.integer)) and chunk >= 1):
        raise ValueError(f"chunk must be a positive integer; got {chunk!r}")
    budget = memory_budget(max_memory)
    results = 8 * N * len(outputs)
    check_memory(label, results, budget,
                 f"{N:.4g} points x {len(outputs)} outputs x 8 bytes of results",
                 f"at most {int(budget // (8 * len(outputs)))} points fit; evaluate "
                 "fewer points per call, or raise max_memory")
    starts = range(0, N, int(chunk))
    chunks = (dict(build=build, params={k: v[s:s + chunk] for k, v in arrs.items()},
                   fixed=fixed, road=road, speed=float(speed), outputs=outputs,
                   weighting=weighting, rtol=float(rtol), fallback=bool(fallback),
                   work_budget=budget - results, label=label)
              for s in starts)                  # lazily: only the chunks in flight exist
    bar = Progress(label, progress) if len(starts) > 1 else None
    vals = np.empty((len(outputs), N))          # one contiguous row per output
    fails, counts = [], [0, 0]                  # counts: chunks done, fallback points

    def store(ci, r):                           # results arrive in any order on Dask
        vals[:, starts[ci]:starts[ci] + len(r[0])] = r[0].T
        fails.extend((starts[ci] + i, msg) for i, msg in r[2])
        counts[0] += 1
        counts[1] += r[1]
        if bar is not None:
            bar(counts[0], len(starts))

    map_chunks(_rms_chunk, chunks, scheduler, label=label, describe=_describe_chunk,
               on_result=store, total=len(starts), progress=progress)
    fails.sort(key=lambda f: f[0])              # the in-process order
    if fails and warn:
        i, msg = fails[0]
        where = ", ".join(f"{k}={arrs[k][i]:g}" for k in arrs)
        warnings.warn(f"{label}: {len(fails)} of {N} points could not be computed exactly "
                      f"and are NaN; first at {where}: {msg}", RuntimeWarning, stacklevel=2)
    return {nm: vals[i] for i, nm in enumerate(outputs)}, int(counts[1])


class RMSMap(dict):
    """Exact RMS maps of several outputs over one grid (from :func:`rms_map`).

    A dict output name -> :class:`~halfcar_isd.ResponseMap` whose ``peak`` holds
    the RMS (SI unit of the output; ``omega_peak`` is NaN: no frequency applies), so
    ``rm['body_acc'].plot(log=True)`` and ``.argmin()`` work as for FRF maps.

    Attributes
    ----------
    n_fallback : int
        Points computed one by one by :func:`~halfcar_isd.stochastic_rms`.

    Examples
    --------
    >>> import numpy as np, halfcar_isd as hc
    >>> veh = hc.QuarterCarParams(ms=250, mu=35, kt=150e3)
    >>> rm = hc.rms_map(lambda k, c: hc.QuarterCar(veh, hc.conventional(k, c)),
    ...                 x=('c', [1e3, 2e3, 4e3]), y=('k', [2e4, 6e4]),
    ...                 road=hc.ISORoad(Gd0=1e-4), speed=25.0, outputs=('body_acc', 'defl'))
    >>> sorted(rm), rm['defl'].shape, rm.n_fallback
    (['body_acc', 'defl'], (2, 3), 0)
    """

    n_fallback: int = 0

    def __repr__(self) -> str:
        m = next(iter(self.values()))
        return (f"RMSMap(outputs={list(self)}, grid {m.y_name} x {m.x_name} = {m.shape}, "
                f"n_fallback={self.n_fallback})")


def _probe_ndof(build, xn, xv, yn, yv, fixed):
    """Coordinates of the model at the grid's first point, for the working-memory
    estimate; 0 for a build without ``matrices()`` (those points are computed one by
    one, in little memory)."""
    model = build(**{xn: float(xv[0]), yn: float(yv[0])}, **fixed)
    try:
        return model.matrices().ndof
    except (AttributeError, TypeError, ValueError):
        return 0


def rms_map(build: Callable[..., Any], x: tuple[str, ArrayLike], y: tuple[str, ArrayLike],
            road: Road, speed: float, outputs: Sequence[str] = ("body_acc",),
            fixed: dict[str, Any] | None = None, weighting: str | None = None,
            chunk: int = CHUNK, scheduler: Any = None, progress: Any = None,
            max_memory: float | None = None) -> RMSMap:
    r"""Exact stationary RMS over a grid of two parameters.

    Parameters
    ----------
    build : callable
        Takes the swept names (and ``fixed``) as keywords and returns a vehicle model;
        called with flattened grid arrays (see :func:`~halfcar_isd.analysis.rmsmap.rms_points`).
    x, y : (str, array_like)
        Name and 1-D values (SI) of the two parameters; ``x`` along the columns.
    road, speed, outputs, fixed, weighting, chunk, scheduler, progress, max_memory
        As for :func:`~halfcar_isd.analysis.rmsmap.rms_points`; the budget covers the grid, the
        results and their
        maps (``8 (3 + 3 n_outputs)`` bytes per grid point), checked before anything
        is allocated, and each chunk's working memory.

    Returns
    -------
    RMSMap
        Output name -> :class:`~halfcar_isd.ResponseMap` of shape
        ``(len(y), len(x))`` holding the RMS.

    Examples
    --------
    >>> import numpy as np, halfcar_isd as hc
    >>> veh = hc.QuarterCarParams(ms=250, mu=35, kt=150e3)
    >>> rm = rms_map(lambda c, b: hc.QuarterCar(veh, hc.layouts.series_inerter(60e3, c, b)),
    ...              x=('c', np.geomspace(3e2, 1e4, 5)), y=('b', np.geomspace(5, 1e3, 4)),
    ...              road=hc.ISORoad(Gd0=1e-4), speed=25.0, outputs=('body_acc', 'defl'))
    >>> rm['body_acc'].shape
    (4, 5)
    """
    outputs = _check_outputs(outputs, weighting)
    fixed, xn, xv, yn, yv = grid_axes(x, y, fixed)
    shape = (len(yv), len(xv))
    budget = memory_budget(max_memory)
    if not (isinstance(chunk, (int, np.integer)) and chunk >= 1):
        raise ValueError(f"chunk must be a positive integer; got {chunk!r}")
    # the two grid arrays, the values, each output's map (peak and omega_peak, copied
    # by ResponseMap) and one transient NaN array: 8 (3 + 3 n) bytes per point, plus one
    # chunk of the model's size (from one scalar build)
    per_point = 8 * (3 + 3 * len(outputs))
    map_budget("rms_map", shape, _probe_ndof(build, xn, xv, yn, yv, fixed),
                int(chunk), budget, per_point, RMS_BYTES, rows=False)
    X, Y = np.meshgrid(xv, yv)
    vals, nf = rms_points(build, {xn: X.ravel(), yn: Y.ravel()}, road, speed, outputs,
                          fixed=fixed, weighting=weighting, chunk=chunk, scheduler=scheduler,
                          progress=progress, label=f"rms map {yn} x {xn}",
                          max_memory=max(budget - 8 * (3 + 2 * len(outputs)) * X.size, 1))
    del X, Y
    res = RMSMap()
    for nm in outputs:
        res[nm] = ResponseMap(x_name=xn, x=xv, y_name=yn, y=yv, peak=vals[nm].reshape(shape),
                              omega_peak=np.full(shape, np.nan), input="road", output=nm,
                              omega_min=0.0, omega_max=np.inf, fixed=fixed)
    res.n_fallback = nf
    return res
