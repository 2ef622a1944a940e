r"""The :math:`\omega \to 0` limit of an FRF whose stiffness matrix is singular.

A body left without static support (struts of zero static stiffness such as
``Spring(k) + Inerter(b)``) or a strut node held only by dampers and inerters makes
:math:`K` singular: :math:`H(i\omega) = r(s)\,Z(s)^{-1} f(s) + d_d + s\,d_v` with
:math:`Z(s) = K + sC + s^2M`, :math:`f = b_k + s\,b_c`, :math:`r = c_d + s\,c_v + s^2 c_a`
(:math:`s = i\omega`) may then tend to a finite value, to zero or to infinity. In
floating point the null space of :math:`K` is only known to rounding (a sum like
``(k1 + k2) - k1 - k2`` need not vanish), which acts as a spring of about
``eps * ||K||``: a creep with a time constant of years, whose FRF at any
representable small frequency says nothing about the exact limit.

:func:`static_limit` computes the limit of the exact structure instead:

1. **Deflation.** :math:`K = Q\,\mathrm{diag}(\lambda)\,Q^T`; eigenvalues below
   :data:`~halfcar_isd._base.tolerances.STATIC_NULL_RTOL` times the largest are exact
   zeros (coordinates ``n``, the rest ``r``). Inside ``n`` the basis is rotated to the
   eigenvectors of :math:`C_{nn}`; directions with a rounding-level damping eigenvalue
   are *free* (``u``: :math:`Cu = 0` exactly, since :math:`C` is positive
   semi-definite), the others *damped* (``d``). Input and
   output components along ``n`` at rounding level (below that level of the vector: what
   the rotation smears into them) are exact zeros.
2. **Scaling.** With :math:`x_d = y_d / s`, :math:`x_u = y_u / s^2`, the columns of
   :math:`Z(s)` become :math:`Z'(s) = Z_0 + sZ_1 + s^2Z_2` with
   :math:`Z_0 = [K_{\cdot r}\;C_{\cdot d}\;M_{\cdot u}]`,
   :math:`Z_1 = [C_{\cdot r}\;M_{\cdot d}\;0]`, :math:`Z_2 = [M_{\cdot r}\;0\;0]`.
   :math:`Z_0` is block upper triangular with the regular diagonal blocks
   :math:`K_{rr}, C_{dd}, M_{uu}`, so :math:`x' = Z'^{-1}f` is analytic at 0:
   :math:`Z_0x'_0 = f_0`, :math:`Z_0x'_1 = f_1 - Z_1x'_0`,
   :math:`Z_0x'_2 = -Z_1x'_1 - Z_2x'_0` (block back-substitution: an exactly zero force
   on a free direction gives an exactly zero response there).
3. **Laurent coefficients.** :math:`H(s) = \sum_m h_m s^m` with
   :math:`h_m = \sum_{k + j = m} R_k\,x'_j`, :math:`R_k` the coefficients of
   :math:`r(s)\,\mathrm{diag}(1, s^{-1}, s^{-2})`. The limit is infinite when
   :math:`h_{-2}` or :math:`h_{-1}` is *proven* non-zero: above the bound
   :math:`\beta_m` of its error (step 4), else it is :math:`h_0`.
4. **Error bound.** A divergent coefficient that vanishes exactly (a channel blind to
   the drift: the pitch moment seen in heave of a car with ``lf == lr``) is computed as
   a product of rounded factors, e.g. a single term of ``1e-18``, whose own magnitude
   says nothing about its error. The error comes from the basis. The computed
   deflation is the exact one of a stiffness at distance
   :math:`\epsilon_K = \gamma\|K\| + \max_n|\lambda_n|` (the backward error of ``eigh``,
   :math:`\gamma = 10\,n\,\epsilon`, plus the discarded null eigenvalues), so its null
   space is turned by at most :math:`\theta_K = \epsilon_K / g_K` (Davis-Kahan,
   :math:`g_K = \min_r|\lambda_r|`), and the free/damped split inside it by at most
   :math:`\theta_C = ((\gamma + 2\theta_K)\|C\| + \max_u|\mu_u|) / \min_d|\mu_d|`. In the
   turned basis :math:`K` is still exactly deflated, so a turn
   :math:`\theta = \gamma + \theta_K + \theta_C` perturbs the range columns of
   :math:`Z_0` by :math:`\epsilon_K`, its damped columns by
   :math:`\theta\|C\| + \max_u|\mu_u|`, its free ones by :math:`\theta\|M\|` (those of
   :math:`Z_1` by :math:`\theta\|C\|, \theta\|M\|`, of :math:`Z_2` by :math:`\theta\|M\|`),
   the inputs by :math:`\theta\|b_k\|, \theta\|b_c\|` and the output rows by
   :math:`\theta\|c\|`. To first order the solves then move componentwise by at most

   .. math:: \delta_0 = |Z_0^{-1}|\,v_0\mathbf 1, \quad
             \delta_1 = |Z_0^{-1}|\,(v_1\mathbf 1 + |Z_1|\,\delta_0), \quad
             \delta_2 = |Z_0^{-1}|\,(v_2\mathbf 1 + |Z_1|\,\delta_1 + |Z_2|\,\delta_0),

   :math:`v_j` the perturbations entering step :math:`j` times the group norms of the
   :math:`x'_i`, and the coefficients by at most
   :math:`\beta_m = \sum_{k + j = m} |R_k|\,\delta_j + \theta\,\|c\|\,\|x'_j\|` (rows and
   vectors on the groups where :math:`R_k` takes them). Through :math:`|Z_0^{-1}|` each
   diagonal block meets only its own perturbation (:math:`K_{rr}` with
   :math:`\epsilon_K`, :math:`C_{dd}` with :math:`\theta\|C\|`, :math:`M_{uu}` with
   :math:`\theta\|M\|`), not the mixed-unit condition number of :math:`Z_0`. A
   coefficient above :math:`\beta_m` (and above ``1e3 eps`` times the sum of its
   terms) is non-zero for every rounding of this computation within those backward
   errors, i.e. on every machine: an infinite limit is never the last bits of one
   machine's arithmetic.
   One below :math:`\beta_m` is not determined by the deflated structure (whose null
   space is known to :math:`\theta_K` only).
5. **Exact decision.** Where a coefficient is below its bound but above the rounding of
   its own terms (``1e3 eps`` times their sum), rational arithmetic of the model's
   float entries decides (up to ``EXACT_STATIC_MAX_DOFS`` coordinates):
   :math:`H = N/D` with :math:`D = \det Z(s)` and, for the divergent part,
   :math:`N \simeq -\det\begin{bmatrix} Z & f \\ r & 0 \end{bmatrix}`, both
   interpolated exactly at integer :math:`s`; :math:`H` diverges as :math:`s \to 0`
   exactly when :math:`N` has the lower order of zero there (the feedthrough
   :math:`(d_d + s d_v) D` never has). A strut of ``Damper(7e6) + Inerter(200) +
   (Damper(3000) | (Inerter(50) + Spring(10)))``: :math:`h_{-1} = 1.04 \cdot 10^{-4}`
   against a bound of :math:`1.35 \cdot 10^{-4}` (a 10 N/m spring beside a 7e6 N s/m
   damper: the null space of :math:`K` is turned by up to 3e-5), where the pitch rate
   diverges like :math:`1.04 \cdot 10^{-4}/\omega`. That is the deflated structure's
   answer only where the float model's :math:`\det Z(s)` vanishes at 0 to the same
   order (:math:`d + 2u`); a model whose stiffness is singular to rounding only, or one
   larger than ``EXACT_STATIC_MAX_DOFS``, stays undetermined: the limit returns
   :math:`h_0` and reports its doubt (``doubt``), which the direct search's solves
   towards :math:`\omega = 0` can refute.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

from .._base import exact
from .._base.tolerances import EPS, FLOOR, STATIC_BLOCK_COND_MAX, STATIC_NULL_RTOL

__all__ = ["static_limit"]

#: largest model (coordinates) whose undetermined static divergence is decided exactly
#: (rational determinants: about 40 ms at 10 coordinates)
EXACT_STATIC_MAX_DOFS = 16


def _clean(v, null):
    """Components along the null space at rounding level of the vector are exactly 0."""
    v = v.copy()
    tiny = null & (np.abs(v) <= STATIC_NULL_RTOL * max(float(np.abs(v).max()), FLOOR))
    v[tiny] = 0.0
    return v


def static_limit(M, C, K, bk, bc, cd, cv, ca, dd, doubt=None):
    """Exact :math:`\\lim_{\\omega\\to 0} H(i\\omega)` of one channel (see the module notes).

    Parameters
    ----------
    M, C, K : ndarray, shape (n, n)
        Mass, damping and stiffness matrices of one model.
    bk, bc : ndarray, shape (n,)
        Force per unit input and per unit input rate.
    cd, cv, ca : ndarray, shape (n,)
        Output row on displacements, velocities and accelerations.
    dd : float
        Feedthrough of the input (that of its rate, ``s d_v``, vanishes at 0).
    doubt : list, optional
        Gets ``True`` appended when a divergent coefficient was neither proven nor
        decided exactly (below its bound, above the rounding of its terms, and the float
        stiffness only singular to rounding): the finite value returned then rests on
        taking that coefficient as zero, which solves at small frequencies can refute
        (:func:`~halfcar_isd.analysis.peakdirect.peak_direct`); ``False`` otherwise.

    Returns
    -------
    complex or None
        The limit (``inf`` when :math:`|H|` grows without bound as :math:`\\omega \\to 0`),
        or ``None`` when ``K`` is regular (the ordinary static solve applies) or a
        diagonal block is singular (a coordinate held by nothing).

    Examples
    --------
    A body on a spring in series with a damper floats: it follows the road exactly as
    :math:`\\omega \\to 0`, and a constant force on it makes it drift.

    >>> import warnings
    >>> import halfcar_isd as hc
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore")          # "not statically supported"
    ...     car = hc.QuarterCar(hc.QuarterCarParams(), hc.Spring(2e4) + hc.Damper(1e3))
    >>> m = car.matrices()
    >>> def limit(inp, out):
    ...     i, o = m.inputs.index(inp), m.outputs.index(out)
    ...     return static_limit(m.M, m.C, m.K, m.Bk[:, i], m.Bc[:, i], m.Cd[o], m.Cv[o],
    ...                         m.Ca[o], m.Dd[o, i])
    >>> limit("zr", "zs"), limit("F_s", "zs")
    ((1+0j), (inf+0j))
    """
    M, C, K = (np.asarray(x, float) for x in (M, C, K))
    lam, Q = np.linalg.eigh(K)
    kmax = float(np.abs(lam).max()) if lam.size else 0.0
    null = np.abs(lam) <= STATIC_NULL_RTOL * max(kmax, FLOOR)
    if not null.any():
        return None
    nidx = np.flatnonzero(null)
    Ct = Q.T @ C @ Q
    mu, P = np.linalg.eigh(Ct[np.ix_(nidx, nidx)])
    Q[:, nidx] = Q[:, nidx] @ P
    cmax = max(float(np.abs(C).max()) if C.size else 0.0, FLOOR)
    free = np.zeros(lam.size, bool)
    free[nidx] = np.abs(mu) <= STATIC_NULL_RTOL * cmax
    r = np.flatnonzero(~null)
    d = np.flatnonzero(null & ~free)
    u = np.flatnonzero(free)
    Mt, Ct = Q.T @ M @ Q, Q.T @ C @ Q
    Ct[free, :] = 0.0
    Ct[:, free] = 0.0
    lam_raw, lam = lam, np.where(null, 0.0, lam)
    f0, f1 = _clean(Q.T @ bk, null), _clean(Q.T @ bc, null)
    c0, c1, c2 = (_clean(np.asarray(x, float) @ Q, null) for x in (cd, cv, ca))
    order = np.concatenate([r, d, u])
    nr, nd = r.size, d.size
    # Z' = Z0 + s Z1 + s^2 Z2 in the order [r, d, u]; Z0 block upper triangular
    Kt = np.diag(lam)
    Mo, Co, Ko = (X[np.ix_(order, order)] for X in (Mt, Ct, Kt))
    Z0 = np.concatenate([Ko[:, :nr], Co[:, nr:nr + nd], Mo[:, nr + nd:]], axis=1)
    Z1 = np.concatenate([Co[:, :nr], Mo[:, nr:nr + nd], np.zeros_like(Mo[:, nr + nd:])],
                        axis=1)
    Z2 = np.concatenate([Mo[:, :nr], np.zeros_like(Mo[:, nr:])], axis=1)
    blocks = [slice(0, nr), slice(nr, nr + nd), slice(nr + nd, order.size)]
    for b in blocks:
        D = Z0[b, b]
        if D.size and np.linalg.cond(D) > STATIC_BLOCK_COND_MAX:
            return None

    def solve(rhs):
        """Z0 x = rhs by block back-substitution (exact zeros stay exact)."""
        x = np.zeros(order.size, complex)
        for b in reversed(blocks):
            if b.stop == b.start:
                continue
            rest = rhs[b] - Z0[b, b.stop:] @ x[b.stop:]
            if np.any(rest != 0):
                x[b] = np.linalg.solve(Z0[b, b], rest)
        return x

    f0, f1 = f0[order].astype(complex), f1[order].astype(complex)
    x0 = solve(f0)
    x1 = solve(f1 - Z1 @ x0)
    x2 = solve(-(Z1 @ x1) - Z2 @ x0)
    xs = (x0, x1, x2)
    # R_k: coefficients of r(s) diag(1, 1/s, 1/s^2); row coefficient c_j of s^j on group
    # g (exponent e_g) lands at k = j - e_g
    rows = [c[order] for c in (c0, c1, c2)]
    expo = np.concatenate([np.zeros(nr, int), np.ones(nd, int), np.full(u.size, 2)])

    def R(k):
        out = np.zeros(order.size)
        for j, c in enumerate(rows):
            sel = expo == j - k
            out[sel] = c[sel]
        return out

    def coeff(m):
        val, size = 0j, 0.0
        for k in range(-2, 3):
            j = m - k
            if 0 <= j < len(xs):
                t = R(k) * xs[j]
                val += t.sum()
                size += float(np.abs(t).sum())
        return val, size

    norms = [float(np.linalg.norm(X, 2)) if X.size else 0.0 for X in (M, C)]
    norms += [float(np.linalg.norm(v)) for v in (bk, bc, cd, cv, ca)]
    bounds = _coefficient_bounds(_basis_turn(lam_raw, null, mu, free[nidx], C),
                                 (Z0, Z1, Z2), expo, norms, xs, R)
    # the deflated structure's det Z(s) vanishes at s = 0 to the order d + 2 u
    verdict = _divergence(coeff, bounds, lambda: _exact_divergence(
        M, C, K, bk, bc, cd, cv, ca, order=d.size + 2 * u.size))
    if doubt is not None:
        doubt.append(verdict is None)
    if verdict:
        return complex(np.inf)
    h0, _ = coeff(0)
    return complex(h0 + dd)


def _divergence(coeff, bounds, exact_verdict):
    """True when a divergent Laurent coefficient is proven (above its bound and the
    rounding of its terms) or, undetermined by the bound, decided so exactly; False
    when none is, or the exact decision says so; None when an undetermined one could not
    be decided exactly (module notes, steps 4 and 5)."""
    undetermined = False
    for m in (-2, -1):
        v, size = coeff(m)
        if abs(v) > max(1e3 * EPS * size, bounds[m]):
            return True
        undetermined |= abs(v) > 1e3 * EPS * size
    return exact_verdict() if undetermined else False


def _exact_divergence(M, C, K, bk, bc, cd, cv, ca, order):
    r"""Whether the channel diverges as :math:`s \to 0`, in rational arithmetic of the
    float entries (module notes, step 5): True or False; None for a model larger than
    ``EXACT_STATIC_MAX_DOFS``, with :math:`\det Z(s) \equiv 0`, or where the exact
    :math:`\det Z(s)` vanishes at 0 to another ``order`` than the deflated structure's
    (:math:`d + 2u`: a stiffness singular to rounding only, so the exact model is not
    the deflated one, whose question this is)."""
    n = len(M)
    if n > EXACT_STATIC_MAX_DOFS:
        return None
    Mf, Cf, Kf = ([[Fraction(float(v)) for v in row] for row in np.asarray(X, float)]
                  for X in (M, C, K))
    bkf, bcf, cdf, cvf, caf = ([Fraction(float(v)) for v in np.asarray(x, float)]
                               for x in (bk, bc, cd, cv, ca))

    def Z(s):
        return [[Kf[i][j] + s * Cf[i][j] + s * s * Mf[i][j] for j in range(n)]
                for i in range(n)]

    def bordered(s):
        rows = [z + [bkf[i] + s * bcf[i]] for i, z in enumerate(Z(s))]
        return exact.det(rows + [[cdf[j] + s * cvf[j] + s * s * caf[j] for j in range(n)]
                                 + [Fraction(0)]])

    D = exact.through_integers([exact.det(Z(s)) for s in range(2 * n + 1)])
    if not D or exact.lowest_power(D) != order:
        return None
    N = exact.through_integers([bordered(s) for s in range(2 * n + 3)])
    return bool(N) and exact.lowest_power(N) < exact.lowest_power(D)


def _basis_turn(lam, null, mu, free, C):
    """The turn of the deflated basis and the discarded eigenvalues (module notes, step 4).

    ``lam``: eigenvalues of ``K`` (before deflation), ``null`` the deflated ones; ``mu``
    the eigenvalues of ``C`` on the null space, ``free`` those taken as zero. Returns
    ``(theta, eps_k, mu_u)``: the bound of the turn, the distance of the deflated ``K``
    from the computed one and the largest discarded damping eigenvalue.
    """
    gamma = 10 * lam.size * EPS
    knorm = float(np.abs(lam).max()) if lam.size else 0.0
    eps_k = gamma * knorm + float(np.abs(lam[null]).max())
    theta_k = eps_k / float(np.abs(lam[~null]).min()) if (~null).any() else 0.0
    mu_u = float(np.abs(mu[free]).max()) if free.any() else 0.0
    theta = gamma + theta_k
    if free.any() and (~free).any():
        cnorm = float(np.linalg.norm(C, 2)) if C.size else 0.0
        theta += ((gamma + 2 * theta_k) * cnorm + mu_u) / float(np.abs(mu[~free]).min())
    return theta, eps_k, mu_u


def _coefficient_bounds(turn, Z, expo, norms, xs, R):
    """Error bounds :math:`\\beta_{-2}, \\beta_{-1}` of the Laurent coefficients
    (module notes, step 4): ``{m: beta_m}``.

    ``turn`` is :func:`_basis_turn`'s ``(theta, eps_k, mu_u)``; ``Z`` the scaled
    ``(Z0, Z1, Z2)`` and ``expo`` the group of each scaled coordinate (0: range, 1:
    damped, 2: free); ``norms`` the full norms ``(|M|, |C|, |b_k|, |b_c|, |c_d|, |c_v|,
    |c_a|)``; ``xs`` the computed :math:`x'_0, x'_1, x'_2` and ``R(k)`` the coefficient
    rows. The first-order changes of the solves are bounded componentwise through
    :math:`|Z_0^{-1}|`, so a block's scale only meets its own perturbation.
    """
    theta, eps_k, mu_u = turn
    mn, cn, f0n, f1n, *rows = norms
    Z0, Z1, Z2 = Z
    with np.errstate(all="ignore"):
        Zi = np.abs(np.linalg.inv(Z0))
    A1, A2 = np.abs(Z1), np.abs(Z2)
    # perturbation of the columns of Z0, Z1, Z2 per group (range, damped, free)
    p = (np.array([eps_k, theta * cn + mu_u, theta * mn]),
         np.array([theta * cn, theta * mn, 0.0]), np.array([theta * mn, 0.0, 0.0]))

    def groups(x):
        return np.array([np.linalg.norm(x[expo == g]) for g in range(3)])

    gx = [groups(x) for x in xs]
    ones = np.ones(expo.size)
    v0 = theta * f0n + p[0] @ gx[0]
    b0 = Zi @ (v0 * ones)
    v1 = theta * f1n + p[0] @ gx[1] + p[1] @ gx[0]
    b1 = Zi @ (v1 * ones + A1 @ b0)
    v2 = p[0] @ gx[2] + p[1] @ gx[1] + p[2] @ gx[0]
    b2 = Zi @ (v2 * ones + A1 @ b1 + A2 @ b0)
    bs = (b0, b1, b2)

    def beta(m):
        total = 0.0
        for k in range(-2, 3):
            j = m - k
            if 0 <= j <= 2:
                total += float(np.abs(R(k)) @ bs[j])
                # the rows' own turn: row c_i enters R_k on the group of exponent i - k
                total += theta * sum(rows[i] * np.linalg.norm(xs[j][expo == i - k])
                                     for i in range(3) if 0 <= i - k <= 2)
        return total

    with np.errstate(all="ignore"):
        return {m: beta(m) for m in (-2, -1)}
