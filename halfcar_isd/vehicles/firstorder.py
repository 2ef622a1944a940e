r"""First-order (state-space) form of a second-order model, for any legal strut network.

The direct model :math:`M\ddot z + C\dot z + K z = B_k u + B_c \dot u` of a vehicle with
custom struts may have a **singular mass matrix**: a series junction that touches no
inerter is a massless node. Such a node is either *damped* (it obeys a first-order
equation) or *purely elastic* (an algebraic constraint). This module turns every such
model into an exact proper state-space system

.. math:: \dot x = A x + B u, \qquad y = C x + D u + E \dot u

(``E``: the improper road-velocity term of a damped tire), in four exact steps, all
batched over a grid of models with the same structure:

1. **Inertial split.** :math:`M = U \operatorname{diag}(\mu) U^T`. Coordinates along
   :math:`\mu = 0` carry no inertia (only internal strut nodes can: the rigid bodies have
   positive mass). Among them, those along the null space of the damping
   :math:`U_n^T C U_n` are *algebraic* (``a``), the rest *damped* (``d``); the inertial
   coordinates are ``r``. Because :math:`M` and :math:`C` are positive semi-definite,
   :math:`M_{r\cdot}` has no coupling to ``d``, ``a`` and :math:`C_{a\cdot} = 0`.
2. **Static condensation** of the algebraic coordinates,
   :math:`y_a = K_{aa}^{-1}(B_a u - K_{ao} y_o)`, ``o = [r, d]``:
   :math:`K_o = K_{oo} - K_{oa}K_{aa}^{-1}K_{ao}` (a Schur complement).
3. **First-order form** with velocity states :math:`w = \dot y_r - M_{rr}^{-1}B_{c,r} u`
   (the shift removes :math:`\dot u` from the state equation) and position states
   :math:`\eta = P^T y_o`:

   .. math::
       \dot y_d = C_{dd}^{-1}\big(B_d u - C_{dr}\dot y_r - K_{d\cdot} y_o\big), \quad
       \dot w = M_{rr}^{-1}\big(B_r u - C_{rr}\dot y_r - C_{rd}\dot y_d - K_{r\cdot} y_o\big).

   Writing :math:`\dot y_o = Y_w w + Y_\eta \eta + Y_u u`, the outputs are
   :math:`C = [C_v Y_w,\ C_d P + C_v Y_\eta] + C_a [Y_w, Y_\eta] A`,
   :math:`D = D_d + C_v Y_u + C_a [Y_w, Y_\eta] B`, :math:`E = D_v + C_a Y_u`.
4. **Drift removal.** Position directions :math:`v` with :math:`K_o v = 0` and
   :math:`C_d v = 0` (a strut node without stiffness: its position drifts but acts on
   nothing and is seen by no output) are unobservable states with eigenvalue 0; ``P``
   spans their orthogonal complement, so they are left out exactly.

With a non-singular mass matrix and no drifting node this is the paper's eq. (10):
``x = [zdot - M^-1 Bc u, z]``, :math:`A = [[-M^{-1}C, -M^{-1}K], [I, 0]]`.

A coordinate with neither mass, damping nor stiffness (a node held by nothing) has no
equation at all: such a model is refused with a ``ValueError``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .._base.linalg import batch_rows
from .._base.tolerances import (
    CONDENSE_RESIDUAL_RTOL,
    DRIFT_SV_EPS,
    EPS,
    MCK_PIVOT_RTOL,
    MCK_RANK_RTOL,
    TINY,
)

if TYPE_CHECKING:
    from .mck import MCK

__all__ = ["FirstOrder", "first_order"]


@dataclass(frozen=True)
class FirstOrder:
    """State-space matrices of a group of grid points with the same structure.

    Attributes
    ----------
    index : ndarray of int
        Positions of the points in the batch given to :func:`first_order`.
    A, B, C, D, E : ndarray
        Shapes ``(N, ns, ns)``, ``(N, ns, m)``, ``(N, p, ns)``, ``(N, p, m)``,
        ``(N, p, m)``.
    n_inertial, n_damped, n_algebraic, n_drift : int
        Numbers of coordinates of each kind (``n_drift`` positions left out).
    """

    index: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    E: np.ndarray
    n_inertial: int
    n_damped: int
    n_algebraic: int
    n_drift: int

    @property
    def regular(self) -> bool:
        """True for the paper's form: non-singular mass matrix, no drift removed."""
        return self.n_damped == 0 and self.n_algebraic == 0 and self.n_drift == 0


def _T(x):
    return np.swapaxes(x, -1, -2)


def _scale(X):
    """Largest absolute entry per batch item, at least the smallest normal float."""
    return np.maximum(np.abs(X).max(axis=(-1, -2)), TINY)


def _groups(keys):
    """Indices of equal rows of an integer key array (N, k), in first-seen order."""
    if np.all(keys == keys[:1]):                   # one structure (the usual grid)
        return [(tuple(int(v) for v in keys[0]), np.arange(len(keys)))] if len(keys) else []
    uniq, inv = np.unique(keys, axis=0, return_inverse=True)
    inv = np.asarray(inv).reshape(-1)
    return [(tuple(int(v) for v in uniq[g]), np.flatnonzero(inv == g))
            for g in range(len(uniq))]


def _definite(X):
    """True when every matrix of the batch is clearly positive definite.

    A Cholesky factorisation that succeeds with a pivot :math:`L_{ii}^2` above
    :data:`~halfcar_isd._base.tolerances.MCK_PIVOT_RTOL` times the largest diagonal
    entry; a rounding-level pivot (an exactly singular matrix can factor with a tiny
    positive one) sends the batch to the eigen-analysis.
    """
    try:
        L = np.linalg.cholesky(X)
    except np.linalg.LinAlgError:
        return False
    piv = np.diagonal(L, axis1=-2, axis2=-1) ** 2
    return bool(np.all(piv.min(axis=-1) > MCK_PIVOT_RTOL * np.diagonal(X, axis1=-2,
                                                                  axis2=-1).max(axis=-1)))


def _null_count(eigvals, scale):
    return np.sum(eigvals <= MCK_RANK_RTOL * scale[:, None], axis=1)


def first_order(mck: MCK) -> list[FirstOrder]:
    """Exact first-order forms of every point of a flat batch of models.

    Parameters
    ----------
    mck : MCK
        Grid shape ``(N,)`` (e.g. from :meth:`~halfcar_isd.MCK.take`) or ``()``.

    Returns
    -------
    list of FirstOrder
        One entry per group of points with the same structure; their ``index`` arrays
        partition ``range(N)``.

    Raises
    ------
    ValueError
        A coordinate with neither mass, damping nor stiffness.

    Examples
    --------
    A massless, damped node: ``Spring(2e4) | (Damper(1e3) + Spring(1e4))`` on a
    quarter car has 3 coordinates but only 5 states (2 x 2 inertial + 1 damped).

    >>> import halfcar_isd as hc
    >>> car = hc.QuarterCar(hc.QuarterCarParams(),
    ...                     hc.Spring(2e4) | (hc.Damper(1e3) + hc.Spring(1e4)))
    >>> [g.A.shape for g in first_order(car.matrices())]
    [(1, 5, 5)]
    """
    single = mck.shape == ()
    M, C, K = (np.asarray(getattr(mck, f), float) for f in ("M", "C", "K"))
    f = {k: np.asarray(getattr(mck, k), float)
         for k in ("Bk", "Bc", "Cd", "Cv", "Ca", "Dd", "Dv")}
    if single:
        M, C, K = M[None], C[None], K[None]
        f = {k: v[None] for k, v in f.items()}
    N = M.shape[0]
    # 1. inertial split (cheap test first: Cholesky succeeds for every regular point)
    if _definite(M):
        nm = np.zeros(N, int)
        U: Any = None                   # eigenvectors of M (only when it is singular)
    else:
        mu, U = np.linalg.eigh(M)
        nm = _null_count(mu, _scale(M))
    out = []
    for (m0,), idx in _groups(nm[:, None]):
        rows = batch_rows(idx, N)
        sub = {k: rows(v) for k, v in f.items()}
        if m0 == 0:
            out += _regular_or_drift(idx, rows(M), rows(C), rows(K), sub)
        else:
            out += _singular(idx, rows(U), m0, rows(M), rows(C), rows(K), sub)
    return out


def _regular_or_drift(idx, M, C, K, f):
    return _assemble_groups(idx, None, M.shape[-1], 0, 0, M, C, K, f)


def _singular(idx, U, m0, M, C, K, f):
    """Points whose mass matrix has m0 null directions: split them into d and a."""
    n = M.shape[-1]
    Un = U[..., :m0]                         # eigh sorts ascending: null space first
    Ur = U[..., m0:]
    Cnn = _T(Un) @ C @ Un
    nu, V = np.linalg.eigh(Cnn)
    na = _null_count(nu, _scale(C))
    out = []
    for (a0,), g in _groups(na[:, None]):
        Ua, Ud = Un[g] @ V[g][..., :a0], Un[g] @ V[g][..., a0:]
        T = np.concatenate([Ur[g], Ud, Ua], axis=-1)
        sub = {k: v[g] for k, v in f.items()}
        out += _assemble_groups(idx[g], T, n - m0, m0 - a0, a0, M[g], C[g], K[g], sub)
    return out


def _assemble_groups(idx, T, nr, nd, na, M, C, K, f):
    """Condense, find drift directions, and assemble (per group of drift count)."""
    no = nr + nd
    if T is None:                       # regular points: the original coordinates
        Mt, Ct, Kt, Bk, Bc, Cd, Cv, Ca = (M, C, K, f["Bk"], f["Bc"], f["Cd"], f["Cv"],
                                          f["Ca"])
    else:
        Tt = _T(T)
        Mt, Ct, Kt = Tt @ M @ T, Tt @ C @ T, Tt @ K @ T
        Bk, Bc = Tt @ f["Bk"], Tt @ f["Bc"]
        Cd, Cv, Ca = f["Cd"] @ T, f["Cv"] @ T, f["Ca"] @ T
    Dd, Dv = f["Dd"], f["Dv"]
    Ko, Bko = Kt[..., :no, :no], Bk[..., :no, :]
    if na:
        Kaa = Kt[..., no:, no:]
        Kao, Ba = Kt[..., no:, :no], Bk[..., no:, :]
        rhs = np.concatenate([Kao, Ba], axis=-1)
        ev = np.linalg.eigvalsh(Kaa)
        if np.any(ev[:, 0] <= MCK_RANK_RTOL * _scale(K)):
            # a coordinate with neither mass, damping nor stiffness: harmless only when it
            # is also decoupled (an open branch of a grid point, e.g. Spring(0) + Spring(0)),
            # then the pseudo-inverse condenses exactly
            X = np.linalg.pinv(Kaa, rcond=MCK_PIVOT_RTOL) @ rhs
            resid = np.abs(Kaa @ X - rhs).max(axis=(-1, -2))
            if np.any(resid > CONDENSE_RESIDUAL_RTOL * np.maximum(
                    np.abs(rhs).max(axis=(-1, -2)), _scale(K))):
                raise ValueError(
                    "a strut node has neither mass, damping nor stiffness (it is held by "
                    "nothing): the network is not a well-posed mechanical system")
        else:
            X = np.linalg.solve(Kaa, rhs)                  # Kaa^-1 [Kao, Ba]
        Xo, Xu = X[..., :no], X[..., no:]
        Koa = Kt[..., :no, no:]
        Ko = Ko - Koa @ Xo
        Bko = Bko - Koa @ Xu
        Cda, Cva = Cd[..., no:], Cv[..., no:]
        Dd = Dd + Cda @ Xu
        Dv = Dv + Cva @ Xu
        Cd = Cd[..., :no] - Cda @ Xo
        Cv = Cv[..., :no] - Cva @ Xo
    else:
        Cd, Cv = Cd[..., :no], Cv[..., :no]
    Ca = Ca[..., :no]
    Mo, Co, Bco = Mt[..., :no, :no], Ct[..., :no, :no], Bc[..., :no, :]
    # 4. drift directions: K_o v = 0 and Cd v = 0
    if _definite(Ko):
        nq = np.zeros(len(idx), int)
        Q: Any = None                   # drift bases (only where K_o is singular)
    else:
        nq, Q = _drift(Ko, Cd)
    out = []
    for (q0,), g in _groups(nq[:, None]):
        rows = batch_rows(g, len(idx))
        P = Q[g][..., q0:] if q0 else None
        A, B, Cm, D, E = _state(nr, nd, rows(Mo), rows(Co), rows(Ko), rows(Bko), rows(Bco),
                                rows(Cd), rows(Cv), rows(Ca), rows(Dd), rows(Dv), P)
        out.append(FirstOrder(idx[g], A, B, Cm, D, E, nr, nd, na, q0))
    return out


def _drift(Ko, Cd):
    """Number of drift directions and an orthonormal basis with them first."""
    N, no = Ko.shape[0], Ko.shape[-1]
    kap, W = np.linalg.eigh(Ko)
    nk = _null_count(kap, _scale(Ko))
    nq = np.zeros(N, int)
    Q = np.broadcast_to(np.eye(no), (N, no, no)).copy()
    cscale = _scale(Cd)
    for i in np.flatnonzero(nk):
        Wn = W[i][:, : nk[i]]
        _, s, Vh = np.linalg.svd(Cd[i] @ Wn)
        s = np.concatenate([s, np.zeros(Wn.shape[1] - s.size)])
        quiet = Wn @ Vh.T[:, s <= DRIFT_SV_EPS * EPS * cscale[i]]
        if quiet.shape[1] == 0:
            continue
        # orthonormal basis: the drift directions first, then their complement
        full, _ = np.linalg.qr(np.concatenate([quiet, np.eye(no)], axis=1))
        Q[i] = full[:, :no]
        nq[i] = quiet.shape[1]
    return nq, Q


def _state(nr, nd, Mo, Co, Ko, Bko, Bco, Cd, Cv, Ca, Dd, Dv, P):
    """Step 3 of the module docstring for one structure (batched)."""
    N, no = Mo.shape[0], Mo.shape[-1]
    r, d = slice(0, nr), slice(nr, no)
    Mi = np.linalg.inv(Mo[..., r, r])
    G = Mi @ Bco[..., r, :]                                    # shift of the velocity state
    KP = Ko if P is None else Ko @ P                           # forces per position state
    if nd:
        Cddi = np.linalg.inv(Co[..., d, d])
        Fw = -Cddi @ Co[..., d, r]
        Fe = -Cddi @ KP[..., d, :]
        Fu = Cddi @ (Bko[..., d, :] - Co[..., d, r] @ G)
        Crd = Co[..., r, d]
        Aww = -Mi @ (Co[..., r, r] + Crd @ Fw)
        Awe = -Mi @ (KP[..., r, :] + Crd @ Fe)
        Bw = Mi @ (Bko[..., r, :] - Co[..., r, r] @ G - Crd @ Fu)
        eye = np.broadcast_to(np.eye(nr), (N, nr, nr))
        Yw = np.concatenate([eye, Fw], axis=-2)
        Ye = np.concatenate([np.zeros((N, nr, KP.shape[-1])), Fe], axis=-2)
        Yu = np.concatenate([G, Fu], axis=-2)
    else:
        Aww = -Mi @ Co
        Awe = -Mi @ KP
        Bw = Mi @ (Bko - Co @ G)
        Yw = np.broadcast_to(np.eye(nr), (N, nr, nr))
        Ye = np.zeros((N, nr, KP.shape[-1]))
        Yu = G
    if P is None:
        Pw, Pe, Pu, CdP = Yw, Ye, Yu, Cd
    else:
        Pt = _T(P)
        Pw, Pe, Pu, CdP = Pt @ Yw, Pt @ Ye, Pt @ Yu, Cd @ P
    A = np.concatenate([np.concatenate([Aww, Awe], axis=-1),
                        np.concatenate([Pw, Pe], axis=-1)], axis=-2)
    B = np.concatenate([Bw, Pu], axis=-2)
    Y = np.concatenate([Yw, Ye], axis=-1)
    Cm = np.concatenate([Cv @ Yw, CdP + Cv @ Ye], axis=-1) + Ca @ Y @ A
    D = Dd + Cv @ Yu + Ca @ Y @ B
    E = Dv + Ca @ Yu
    return A, B, Cm, D, E
