"""Which path the exact FRF peak search takes, and what the costly paths cost.

The peak engine (``halfcar_isd.frequency``) solves a point from its poles and residues
unless the modal form cannot be trusted; then it searches by direct solves of the
model (``_peak_direct``). These tests pin the path (by counting ``_peak_direct`` calls
and the frequencies its evaluators are asked for, never by wall-clock time) and check
every value against an independent side: dense solves of ``Z(w)`` (``MCK.frf``), a
50-digit mpmath evaluation, or an exactly equivalent smaller model. The timings are in
``benchmarks/bench_peak_paths.py``.
"""

import mpmath
import numpy as np
import pytest

import halfcar_isd as hc
import halfcar_isd.frequency as fq


class Count:
    """Counts direct-search points and the frequencies its evaluators solve."""

    def __init__(self, monkeypatch):
        self.direct = 0
        self.freqs = 0
        pd, me, dh = fq._peak_direct, fq._mck_exact, fq._direct_h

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
            return lambda j, h1: wrap(factory(j, h1))

        monkeypatch.setattr(fq, "_peak_direct", peak_direct)
        monkeypatch.setattr(fq, "_mck_exact", mck_exact)
        monkeypatch.setattr(fq, "_direct_h", lambda *a, **k: wrap(dh(*a, **k)))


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
    monkeypatch.setattr(fq, "_COND_MAX", 0.0)
    slow, _ = fq.frf_peak(model, inp, out, omega_max=wmax)
    assert c.direct == 1
    assert abs(slow - peak) <= 1e-9 * peak


def test_road_input_map_of_the_paper_car_takes_the_modal_path(monkeypatch):
    ks, bs = np.linspace(20e3, 100e3, 4), np.linspace(20.0, 220.0, 3)
    c = Count(monkeypatch)
    m = hc.response_map(hc.paper_model, x=("k1", ks), y=("b", bs), fixed={"c": 1100.0},
                        input="zr_f", output="body_acc", progress=False)
    assert (c.direct, c.freqs) == (0, 0)
    monkeypatch.setattr(fq, "_COND_MAX", 0.0)
    for i, b in enumerate(bs):
        for j, k in enumerate(ks):
            ref, _ = fq.frf_peak(hc.paper_model(k1=k, b=b, c=1100.0), "zr_f", "body_acc")
            assert abs(m.peak[i, j] - ref) <= 1e-9 * ref
    assert c.direct == bs.size * ks.size
