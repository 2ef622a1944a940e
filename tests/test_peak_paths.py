"""Which path the exact FRF peak search takes, and what the costly paths cost.

The peak engine (``halfcar_isd.analysis.peaks``) solves a point from its poles and residues
unless the modal form cannot be trusted; then it searches by direct solves of the
model (``peak_direct``). These tests pin the path (by counting ``peak_direct`` calls
and the frequencies its evaluators are asked for, never by wall-clock time) and check
every value against an independent side: dense solves of ``Z(w)`` (``MCK.frf``), a
50-digit mpmath evaluation, or an exactly equivalent smaller model. The timings are in
``benchmarks/bench_peak_paths.py``.
"""

import mpmath
import numpy as np
import pytest

import halfcar_isd as hc
import halfcar_isd.analysis.frequency as fq
import halfcar_isd.analysis.peakdirect as pdir
import halfcar_isd.analysis.peakexact as pex
import halfcar_isd.analysis.peaks as pk


class Count:
    """Counts direct-search points and the frequencies its evaluators solve."""

    def __init__(self, monkeypatch):
        self.direct = 0
        self.freqs = 0
        pd, me, dh = pk.peak_direct, pk.mck_exact, pk.direct_h

        def wrap(h):
            def hh(w):
                self.freqs += int(np.size(w))
                return h(w)

            for name in ("terms", "singular_k"):
                if hasattr(h, name):
                    setattr(hh, name, getattr(h, name))
            return hh

        def peak_direct(*a, **k):
            self.direct += 1
            return pd(*a, **k)

        def mck_exact(*a, **k):
            factory = me(*a, **k)
            return lambda h1: wrap(factory(h1))

        monkeypatch.setattr(pk, "peak_direct", peak_direct)
        monkeypatch.setattr(pk, "mck_exact", mck_exact)
        monkeypatch.setattr(pk, "direct_h", lambda *a, **k: wrap(dh(*a, **k)))


def mp_abs_h(mck, inp, out, w, dps=50):
    """|H(i w)| of an MCK channel at 50 digits (mpmath LU of Z(w); matrices exact)."""
    with mpmath.workdps(dps):
        ii, oo = mck.inputs.index(inp), mck.outputs.index(out)
        w = mpmath.mpf(float(w))
        n = mck.ndof
        Z = mpmath.matrix(n, n)
        for i in range(n):
            for j in range(n):
                Z[i, j] = (mpmath.mpf(float(mck.K[i, j])) - w * w * float(mck.M[i, j])
                           + 1j * w * float(mck.C[i, j]))
        b = mpmath.matrix([mpmath.mpf(float(mck.Bk[i, ii])) + 1j * w * float(mck.Bc[i, ii])
                           for i in range(n)])
        x = mpmath.lu_solve(Z, b)
        H = float(mck.Dd[oo, ii]) + 1j * w * float(mck.Dv[oo, ii])
        for i in range(n):
            H += (float(mck.Cd[oo, i]) + 1j * w * float(mck.Cv[oo, i])
                  - w * w * float(mck.Ca[oo, i])) * x[i]
        return float(abs(H))


def dense_max(mck, inp, out, wmin, wmax, n=20001):
    """Largest |H| over a uniform grid, by dense solves of Z(w) (MCK.frf)."""
    w = np.linspace(wmin, wmax, n)
    return float(np.max(np.abs(mck.frf(w, inp, out)[:, 0, 0])))


# ---------------------------------------------------- repeated poles of the paper car ---
#: js = ms lf lr: every pole of the paper car is double; the channels from the front road
ROAD = [("zr_f", "body_acc", 50.0), ("zr_f", "body_acc", 1000.0), ("zr_f", "tire_f", 50.0),
        ("zr_f", "defl_f", 50.0), ("zr_f", "zs", 50.0), ("zr_r", "zu_r", 50.0)]


@pytest.mark.parametrize("inp, out, wmax", ROAD)
def test_merged_repeated_pole_does_not_send_the_point_to_the_direct_search(
        monkeypatch, inp, out, wmax):
    """The partner of a merged repeated pole carries a zero residue (the sum is on the
    cluster's first pole); counted as a residue dropped as noise, it sent the paper car's
    road channels to ~1440 direct solves per point (body_acc to 50 rad/s: 40x the
    call to 1000 rad/s)."""
    model = hc.paper_model()
    mck = model.matrices()
    c = Count(monkeypatch)
    peak, w = fq.frf_peak(model, inp, out, omega_max=wmax)
    assert (c.direct, c.freqs) == (0, 0)
    # the value is attained at its frequency (50-digit evaluation) ...
    assert abs(mp_abs_h(mck, inp, out, w) - peak) <= 1e-12 * peak
    # ... and no frequency of a dense grid exceeds it (dense solves)
    assert dense_max(mck, inp, out, 0.0, wmax) <= peak * (1 + 1e-12)
    # the direct search (every point "near-defective") finds the same maximum
    monkeypatch.setattr(pk, "PEAK_COND_MAX", 0.0)
    monkeypatch.setattr(pdir, "PEAK_COND_MAX", 0.0)
    slow, _ = fq.frf_peak(model, inp, out, omega_max=wmax)
    assert c.direct == 1
    assert abs(slow - peak) <= 1e-9 * peak


def test_road_input_map_of_the_paper_car_takes_the_modal_path(monkeypatch):
    ks, bs = np.linspace(20e3, 100e3, 4), np.linspace(20.0, 220.0, 3)
    c = Count(monkeypatch)
    m = hc.response_map(hc.paper_model, x=("k1", ks), y=("b", bs), fixed={"c": 1100.0},
                        input="zr_f", output="body_acc", progress=False)
    assert (c.direct, c.freqs) == (0, 0)
    monkeypatch.setattr(pk, "PEAK_COND_MAX", 0.0)
    monkeypatch.setattr(pdir, "PEAK_COND_MAX", 0.0)
    for i, b in enumerate(bs):
        for j, k in enumerate(ks):
            ref, _ = fq.frf_peak(hc.paper_model(k1=k, b=b, c=1100.0), "zr_f", "body_acc")
            assert abs(m.peak[i, j] - ref) <= 1e-9 * ref
    assert c.direct == bs.size * ks.size


#: channels that js = ms lf lr decouples exactly: the front road and the front actuator
#: do not reach the rear wheel, the body force does not pitch, the body moment does not heave
DECOUPLED = [("zr_f", "zu_r"), ("zr_f", "defl_r"), ("zr_f", "tire_r"), ("zr_r", "zu_f"),
             ("Fa_f", "tire_r"), ("F_s", "theta"), ("M_s", "zs"), ("M_s", "body_acc")]


def dense_noise(mck, inp, out, w):
    """max over w of |H(i w)| / (|row| |x|) by dense solves of Z(w) x = b (its rounding
    level: an exactly zero channel is at ~1e-16, a real response at ~1)."""
    ii, oo = mck.inputs.index(inp), mck.outputs.index(out)
    Z = mck.K[None] + 1j * w[:, None, None] * mck.C[None] - (w**2)[:, None, None] * mck.M[None]
    x = np.linalg.solve(Z, (mck.Bk[:, ii] + 1j * w[:, None] * mck.Bc[:, ii])[..., None])[..., 0]
    row = mck.Cd[oo] + 1j * w[:, None] * mck.Cv[oo] - (w**2)[:, None] * mck.Ca[oo]
    h = np.sum(row * x, axis=1) + mck.Dd[oo, ii] + 1j * w * mck.Dv[oo, ii]
    return float(np.max(np.abs(h) / (np.linalg.norm(row, axis=1) * np.linalg.norm(x, axis=1))))


@pytest.mark.parametrize("inp, out", DECOUPLED)
def test_exactly_decoupled_channel_is_zero_without_direct_search(monkeypatch, inp, out):
    """All residues of an exactly decoupled channel cancel to rounding on the merged
    repeated poles; the modal form proves the channel is rounding noise on every sample
    (``peaks.rounding_noise``) instead of sending every point to ~4000 direct solves
    (30-150 ms per point), with the same zero peak as the direct search."""
    model = hc.paper_model(k1=60e3, b=120.0, c=1100.0)
    mck = model.matrices()
    c = Count(monkeypatch)
    peak, _ = fq.frf_peak(model, inp, out)
    assert peak == 0.0 and (c.direct, c.freqs) == (0, 0)
    # independent side: dense solves of Z(w) are rounding noise of their own terms ...
    assert dense_noise(mck, inp, out, np.linspace(0.01, 50.0, 2001)) <= 1e-12
    # ... while the mirrored channel (same input) is a response of its own size
    assert dense_noise(mck, "zr_f", "zu_f", np.linspace(0.01, 50.0, 201)) > 1e-3
    # the direct search (every point "near-defective") also reports zero
    monkeypatch.setattr(pk, "PEAK_COND_MAX", 0.0)
    monkeypatch.setattr(pdir, "PEAK_COND_MAX", 0.0)
    slow, _ = fq.frf_peak(model, inp, out)
    assert c.direct == 1 and slow == 0.0


def test_decoupled_road_channel_map_takes_the_modal_path(monkeypatch):
    ks, bs = np.linspace(20e3, 100e3, 4), np.linspace(20.0, 220.0, 3)
    c = Count(monkeypatch)
    m = hc.response_map(hc.paper_model, x=("k1", ks), y=("b", bs), fixed={"c": 1100.0},
                        input="zr_f", output="tire_r", progress=False)
    assert (c.direct, c.freqs) == (0, 0)
    assert np.all(m.peak == 0.0)
    assert np.all((m.omega_peak >= 0.0) & (m.omega_peak <= 50.0))


@pytest.mark.parametrize("rel", [1e-4, 1e-8])
def test_nearly_decoupled_channel_is_not_taken_for_noise(monkeypatch, rel):
    """js off ms lf lr by ``rel``: the front road reaches the rear wheel weakly but
    really; its peak is not zero, and equals the dense solves' maximum."""
    p = hc.HalfCarParams()
    model = hc.paper_model(k1=60e3, b=120.0, c=1100.0, js=p.ms * p.lf * p.lr * (1 + rel))
    mck = model.matrices()
    Count(monkeypatch)
    peak, w = fq.frf_peak(model, "zr_f", "zu_r")
    assert peak > 0.0
    assert dense_noise(mck, "zr_f", "zu_r", np.array([w])) > 1e-9
    assert abs(mp_abs_h(mck, "zr_f", "zu_r", w) - peak) <= 1e-9 * peak
    assert dense_max(mck, "zr_f", "zu_r", 0.0, 50.0) <= peak * (1 + 1e-9)


def _modal_batch(mck, inp, out, wmin, wmax):
    """The peak engine's modal data of one channel over a flat batch of models."""
    from halfcar_isd._base.linalg import eig_conditions
    from halfcar_isd.analysis.peakmodal import samples
    from halfcar_isd.vehicles.firstorder import first_order

    (g,) = first_order(mck.select(inp, out))
    A, B, C = g.A, g.B[..., 0], g.C[..., 0, :]
    p, V, Vi = pk._eig_batch(A)
    kap, _ = eig_conditions(V, Vi)
    _, _, _, width, delta, _ = pk.classify(A, B, C, p, V, Vi, kap, wmin, wmax)
    return p, V, Vi, B, C, delta, kap, samples(p, wmin, wmax, width, delta)


NOISE_GRID = dict(k1=np.linspace(20e3, 100e3, 5)[None, :], b=np.linspace(20.0, 220.0, 4)[:, None],
                  c=1100.0)


@pytest.mark.parametrize("inp, out", DECOUPLED)
@pytest.mark.parametrize("wmin, wmax", [(0.0, 50.0), (3.0, 400.0)])
def test_frequency_free_noise_bound_decides_decoupled_channels(inp, out, wmin, wmax):
    """The bound of ``peaks._noise_bound`` (one test per point, no frequency) proves the
    exactly decoupled channels rounding noise on the whole interval, as the sampled test
    of ``rounding_noise`` (72 samples x 12 terms per point) does on its samples, and as
    dense solves of Z(w) confirm independently."""
    mck = hc.paper_model(**NOISE_GRID).matrices()
    flat = mck.take(np.arange(mck.size))
    p, V, Vi, B, C, delta, kap, S = _modal_batch(flat, inp, out, wmin, wmax)
    assert pk._noise_bound(p, V, Vi, B, C, wmin, wmax, delta, kap).all()
    assert pk.rounding_noise(p, V, Vi, B, C, S).all()
    one = hc.paper_model(k1=60e3, b=220.0, c=1100.0).matrices()
    assert dense_noise(one, inp, out, np.linspace(max(wmin, 0.01), wmax, 501)) <= 1e-12


@pytest.mark.parametrize("rel", [0.0, 1e-8, 1e-4])
@pytest.mark.parametrize("inp, out", DECOUPLED[:5] + [("zr_f", "zs"), ("F_s", "zs")])
def test_frequency_free_noise_bound_claims_no_real_response(inp, out, rel):
    """A refusal to call a channel zero is checked like the claim: where the bound says
    noise, the sampled test of ``rounding_noise`` says so too (it can only be stricter
    than the samples); a real response (a coupled channel, or js off ms lf lr by 1e-8
    or 1e-4, whose weak coupling the dense solves see) is never called noise."""
    hp = hc.HalfCarParams()
    mck = hc.paper_model(**NOISE_GRID, js=hp.ms * hp.lf * hp.lr * (1 + rel)).matrices()
    flat = mck.take(np.arange(mck.size))
    p, V, Vi, B, C, delta, kap, S = _modal_batch(flat, inp, out, 0.0, 50.0)
    bound = pk._noise_bound(p, V, Vi, B, C, 0.0, 50.0, delta, kap)
    sampled = pk.rounding_noise(p, V, Vi, B, C, S)
    assert not (bound & ~sampled).any()
    real = rel > 0 or (inp, out) not in DECOUPLED
    if real:
        one = hc.paper_model(k1=60e3, b=120.0, c=1100.0,
                             js=hp.ms * hp.lf * hp.lr * (1 + rel)).matrices()
        assert dense_noise(one, inp, out, np.linspace(0.01, 50.0, 501)) > 1e-9
        assert not bound.any()
    else:
        assert bound.all()


# ----------------------------------------- poles closer than rounding, yet not repeated ---
#: two creep poles 1.1e-9 apart next to a stiff one (-5e6 rad/s: the rounding level of
#: the others is 3.3e-8); residues +-9.23e-3 that cancel to 9.2e-11
CLOSE_P = np.array([-0.12247, -0.12247 - 1.1e-9, -5e6])
CLOSE_B = np.array([1.0, -(1 - 1e-8), 1.0])
CLOSE_C = np.array([9.23e-3, 9.23e-3, 1.0])


def close_abs_h(w, dps=50):
    """|H(i w)| of the diagonal system at 50 digits (its single terms are exact)."""
    with mpmath.workdps(dps):
        s = mpmath.mpc(0, float(w))
        return float(abs(sum(mpmath.mpf(c) * mpmath.mpf(b) / (s - mpmath.mpf(p))
                             for p, b, c in zip(CLOSE_P, CLOSE_B, CLOSE_C, strict=True))))


@pytest.mark.filterwarnings("ignore:frf_peak. the peak.*is sensitive")
@pytest.mark.parametrize("wmin, wmax", [(0.0, 1.0), (0.05, 1.0), (0.3, 2.0)])
def test_close_poles_merged_as_repeated_are_searched_directly(monkeypatch, wmin, wmax):
    """Poles closer than their rounding levels are merged as one repeated pole
    (``peaks._merge_repeated``): right for an exactly repeated pole, but these two are
    1.1e-9 apart, and the term the merge drops, :math:`\\sum r_i (p_i - p_l) /
    ((i\\omega - p_i)(i\\omega - p_l))`, moved the modal curve by 3e-3 of the FRF near
    ``w = 0`` (the modal peak was off by 3.4e-3, 2.1e-3 and 3.4e-4 on these intervals).
    Its bound over the interval (``peaks._merge_moved``) covers the change on a dense
    grid; above the tolerance the point goes to the direct search, which finds the
    maximum of the FRF."""
    A, b, c = np.diag(CLOSE_P), CLOSE_B, CLOSE_C
    p, V, Vi = pk._eig_batch(A[None])
    kap = np.linalg.norm(V, axis=1) * np.linalg.norm(Vi, axis=2)
    delta = 10 * 3 * np.finfo(float).eps * np.linalg.norm(A) * kap
    r = np.einsum("kj,kji->ki", c[None], V) * np.einsum("kij,kj->ki", Vi, b[None])
    merged, _, absorbed, lead = pk._merge_repeated(p, r, np.zeros_like(delta), delta, kap)
    assert absorbed.sum() == 1                       # not vacuous: the pair is merged
    bound = pk._merge_moved(p, r, lead, absorbed, np.zeros(p.shape, bool), wmin, wmax)[0]
    w = np.linspace(wmin, wmax, 2001)
    q = 1.0 / (1j * w[:, None] - p[0])
    change = np.abs(q @ merged[0] - q @ r[0])
    slack = 4 * np.finfo(float).eps * np.abs(q * r[0]).sum(axis=1).max()   # its rounding
    assert change.max() <= bound + slack
    assert bound <= 1.01 * change.max()              # tight: the sup is at the lower end
    assert bound > 1e-4 * np.abs(q @ r[0]).max()
    cnt = Count(monkeypatch)
    peak, omega = fq.frf_peak(ct_ss(A, b, c), "u[0]", "y[0]", omega_max=wmax, omega_min=wmin)
    assert cnt.direct == 1
    top = max(close_abs_h(x) for x in np.linspace(wmin, wmax, 201))
    assert wmin <= omega <= wmax
    assert abs(close_abs_h(omega) - peak) <= 1e-9 * peak       # attained ...
    assert top <= peak * (1 + 1e-9)                              # ... and the maximum


def ct_ss(A, b, c):
    import control as ct

    return ct.ss(A, b[:, None], c[None], 0)


# ------------------------------------------------------ a long chain of series cells ---
def kelvin_chain(n, k=1e5, c=1e3, kp=2e4):
    cell = hc.Spring(k) | hc.Damper(c)
    s = cell
    for _ in range(n - 1):
        s = s + cell
    return hc.QuarterCar(hc.QuarterCarParams(), s | hc.Spring(kp))


def equivalent_cell(n, k=1e5, c=1e3, kp=2e4):
    """n equal Kelvin cells in series carry one force: exactly one cell k/n | c/n."""
    return hc.QuarterCar(hc.QuarterCarParams(), (hc.Spring(k / n) | hc.Damper(c / n))
                         | hc.Spring(kp))


def test_long_series_chain_direct_search_is_bounded_and_exact(monkeypatch):
    """300 cells: the 299-fold pole at -100 1/s (the cells' relative motions, which the
    strut's end forces do not excite) makes the eigenvector matrix ill-conditioned
    (~1e10 > 1e8), so the point is searched by direct solves. That search solved
    3378 frequencies (each sample of the 299 coincident pole clusters again, and 41
    per zoom round down to the last bit) with dense refined solves of the 301 x 301
    Z(w) (minutes); now each distinct frequency once, zoom rounds stop where the
    maximum is flat to rounding, and the tridiagonal Z(w) is solved as a band."""
    n = 300
    model = kelvin_chain(n)
    mck = model.matrices()
    c = Count(monkeypatch)
    peak, w = fq.frf_peak(mck, "F_s", "zs")
    assert c.direct == 1                       # the path: ill-conditioned, searched directly
    assert c.freqs <= 600                      # was 3378
    ref, wref = fq.frf_peak(equivalent_cell(n), "F_s", "zs")
    assert abs(peak - ref) <= 1e-9 * ref
    assert abs(w - wref) <= 1e-5 * wref
    # the value at its frequency by dense solves of the full 301-DOF model
    h = abs(mck.frf([w], "F_s", "zs")[0, 0, 0])
    assert abs(h - peak) <= 1e-10 * peak


def test_chain_direct_search_equals_modal_path(monkeypatch):
    """A 60-cell chain (61 DOFs: banded solves) searched directly on purpose equals its
    modal result and the exactly equivalent single cell."""
    model = kelvin_chain(60)
    fast, wf = fq.frf_peak(model, "F_s", "zs")
    ref, _ = fq.frf_peak(equivalent_cell(60), "F_s", "zs")
    assert abs(fast - ref) <= 1e-9 * ref
    c = Count(monkeypatch)
    monkeypatch.setattr(pk, "PEAK_COND_MAX", 0.0)
    monkeypatch.setattr(pdir, "PEAK_COND_MAX", 0.0)
    slow, ws = fq.frf_peak(model, "F_s", "zs")
    assert c.direct == 1 and c.freqs <= 400
    assert abs(slow - fast) <= 1e-9 * fast
    assert abs(ws - wf) <= 1e-5 * wf


# ------------------------------------------------- the solver of the direct evaluator ---
def _pattern_model(n, kind, rng):
    """M, C, K with a chain (band after reordering), star (sparse, wide) or dense pattern."""
    A = np.zeros((n, n))
    perm = rng.permutation(n)
    if kind == "chain":
        edges = [(perm[i], perm[i + 1]) for i in range(n - 1)]
    elif kind == "star":
        edges = [(0, i) for i in range(1, n)] + [(i, i + 1) for i in range(1, n - 1, 7)]
    else:
        edges = [(i, j) for i in range(n) for j in range(i + 1, n)]
    K, C = A.copy(), A.copy()
    for i, j in edges:
        for X, v in ((K, rng.uniform(1e3, 1e5)), (C, rng.uniform(1.0, 1e3))):
            X[i, i] += v
            X[j, j] += v
            X[i, j] -= v
            X[j, i] -= v
    K[np.diag_indices(n)] += rng.uniform(1e2, 1e4, n)
    M = np.diag(rng.uniform(1.0, 100.0, n))
    bk, bc = rng.standard_normal(n), rng.standard_normal(n)
    return M, C, K, bk, bc


@pytest.mark.parametrize("kind, mode", [("chain", "band"), ("star", "sparse"),
                                        ("dense", "dense")])
def test_z_solver_modes_equal_dense_solves(kind, mode):
    rng = np.random.default_rng(16)
    M, C, K, bk, bc = _pattern_model(60, kind, rng)
    s = pex.ZSolver(M, C, K, bk, bc)
    assert s.mode == mode
    w = np.geomspace(0.1, 300.0, 37)
    x, hit = s(w)
    assert not hit.any()
    Z = K - w[:, None, None] ** 2 * M + 1j * w[:, None, None] * C
    ref = np.linalg.solve(Z, (bk + 1j * w[:, None] * bc)[..., None])[..., 0]
    err = np.abs(x.astype(complex) - ref).max(axis=1) / np.abs(ref).max(axis=1)
    cond = np.linalg.cond(Z)
    assert np.all(err <= 100 * np.finfo(float).eps * cond)


@pytest.mark.parametrize("kind", ["chain", "star", "dense"])
def test_z_solver_flags_an_exactly_singular_frequency(kind):
    """On a pole exactly (Z(w) singular in floating point) every mode flags the frequency,
    which the evaluator turns into an infinite |h| (never an error, never a silent 0)."""
    rng = np.random.default_rng(3)
    M, C, K, bk, bc = _pattern_model(60, kind, rng)
    # one undamped, uncoupled DOF with k/m = 4: Z = 0 there at w = 2 exactly
    for X in (M, C, K):
        X[5, :] = 0.0
        X[:, 5] = 0.0
    M[5, 5], K[5, 5] = 1.0, 4.0
    s = pex.ZSolver(M, C, K, bk, bc)
    x, hit = s(np.array([1.0, 2.0, 3.0]))
    assert hit.tolist() == [False, True, False]
    assert np.all(np.isfinite(x.astype(complex)))
