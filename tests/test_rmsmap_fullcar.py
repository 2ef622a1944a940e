"""Batched exact RMS of full cars on two-track roads (halfcar_isd.analysis.rmsmap) against
per-point stochastic_rms (the sum/difference channel method, quadrature where it needs)."""

import functools
import warnings

import numpy as np
import pytest

import halfcar_isd as hc
from halfcar_isd import layouts
from halfcar_isd.analysis.rmsmap import rms_map, rms_points

ISO = hc.ISORoad("B")
SPEED = 20.0
OUTS = ("body_acc", "pitch_acc", "roll_acc", "defl_fl", "defl_rr", "tire_fr", "tire_rl",
        "point_acc_fl")
K = [3e4, 6e4]
B = [50.0, 200.0]


def _car(k, b, asym=False, bar=None):
    """ISD struts at all corners: series inerters (swept) at the front, the paper's ISD
    layout with the inerter scaled by the sweep at the rear; ``asym``: unequal corners."""
    params = hc.FullCarParams()
    if asym:
        params = hc.FullCarParams(mu_fl=45.0, mu_rr=55.0, kt_fr=220e3, lf=1.1, lr=1.4)
    struts = {"fl": layouts.series_inerter(k, 1500.0, b),
              "fr": layouts.series_inerter(k, 1800.0 if asym else 1500.0, b),
              "rl": hc.paper_isd(b=b), "rr": hc.paper_isd(b=b)}
    antiroll = None if bar is None else {"front": hc.Spring(bar), "rear": hc.Spring(bar / 2)}
    return hc.FullCar(params, struts=struts, antiroll=antiroll)


def _road(coherence):
    return hc.TwoTrackRoad(ISO, track_width=2 * hc.FullCarParams().tf, coherence=coherence)


def _check(build, road, outputs=OUTS, weighting=None):
    rm = rms_map(build, x=("k", K), y=("b", B), road=road, speed=SPEED, outputs=outputs,
                 weighting=weighting)
    for i, b in enumerate(B):
        for j, k in enumerate(K):
            ref = hc.stochastic_rms(build(k, b), road, SPEED, weighting=weighting,
                                    outputs=outputs)
            scale = max(ref.values())           # roll of a symmetric car: an exact zero
            for nm in outputs:
                got = rm[nm].peak[i, j]
                assert np.isfinite(got), (nm, k, b)
                assert abs(got - ref[nm]) <= 1e-9 * ref[nm] + 1e-14 * scale, (nm, k, b, got,
                                                                              ref[nm])
    return rm


@pytest.mark.parametrize("coherence", [1.0, 0.0, 0.6])
def test_symmetric_car_equals_stochastic_rms_without_fallback(coherence):
    rm = _check(_car, _road(coherence))
    assert rm.n_fallback == 0
    if coherence == 1.0:       # identical tracks: a symmetric car does not roll at all
        assert np.all(rm["roll_acc"].peak == 0.0)
    else:
        assert np.all(rm["roll_acc"].peak > 0.0)


@pytest.mark.parametrize("coherence", [1.0, 0.6, -0.3])
def test_asymmetric_car_with_antiroll_bars(coherence):
    build = functools.partial(_car, asym=True, bar=20e3)
    rm = _check(build, _road(coherence), weighting=None)
    assert rm.n_fallback == 0
    assert np.all(rm["roll_acc"].peak > 0.0)   # asymmetry couples roll to bounce


def test_wk_weighting_and_the_warp_term():
    """``defl_*`` on the difference channel has opposite front/rear DC gains (a static
    twist warps the car): the batched route adds the exact box term (module docstring)."""
    rm = _check(_car, _road(0.0), outputs=("body_acc_wk", "defl_fl", "tire_rr"),
                weighting="Wk")
    assert rm.n_fallback == 0


def _half(k, b):
    """The half car with the two corners of each axle of ``_car(k, b)`` combined."""
    p = hc.FullCarParams()
    hp = hc.HalfCarParams(ms=p.ms, js=p.jy, mu_f=2 * p.mu_fl, mu_r=2 * p.mu_rl,
                          kt_f=2 * p.kt_fl, kt_r=2 * p.kt_rl, lf=p.lf, lr=p.lr)
    front, rear = layouts.series_inerter(k, 1500.0, b), hc.paper_isd(b=b)
    return hc.HalfCar(hp, front | front, rear | rear)


def test_coherence_one_equals_the_batched_half_car():
    """Identical tracks: the full-car map (sum channel) equals the half car's map on the
    single-track road (its own batched route), the tire force per corner being half."""
    full = rms_map(_car, x=("k", K), y=("b", B), road=_road(1.0), speed=SPEED,
                   outputs=("body_acc", "pitch_acc", "defl_fl", "tire_rr"))
    half = rms_map(_half, x=("k", K), y=("b", B), road=ISO, speed=SPEED,
                   outputs=("body_acc", "pitch_acc", "defl_f", "tire_r"))
    assert full.n_fallback == 0 and half.n_fallback == 0
    for fo, ho, factor in [("body_acc", "body_acc", 1), ("pitch_acc", "pitch_acc", 1),
                           ("defl_fl", "defl_f", 1), ("tire_rr", "tire_r", 0.5)]:
        np.testing.assert_allclose(full[fo].peak, factor * half[ho].peak, rtol=1e-9)


def test_isotropic_coherence_is_computed_point_by_point():
    road = hc.TwoTrackRoad(ISO, track_width=1.5, coherence="isotropic")
    vals, nf = rms_points(_car, {"k": np.array([4e4]), "b": np.array([80.0])}, road, SPEED,
                          outputs=("body_acc", "roll_acc"))
    assert nf == 1
    ref = hc.stochastic_rms(_car(4e4, 80.0), road, SPEED, outputs=("body_acc", "roll_acc"))
    assert vals["roll_acc"][0] == pytest.approx(ref["roll_acc"], rel=1e-12)


def test_track_mismatch_falls_back_and_reports():
    road = hc.TwoTrackRoad(ISO, track_width=1.2, coherence=0.5)   # the car's track is 1.5
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        vals, nf = rms_points(_car, {"k": np.array([4e4]), "b": np.array([80.0])}, road,
                              SPEED, outputs=("body_acc",))
    assert nf == 1 and np.isnan(vals["body_acc"][0])
    assert any("track_width" in str(w.message) for w in rec)


def test_single_track_road_on_a_full_car_is_refused_as_before():
    with pytest.raises(TypeError, match="TwoTrackRoad"):
        rms_points(_car, {"k": np.array([4e4]), "b": np.array([80.0])}, ISO, SPEED)


def test_half_car_pitch_angle_is_batched_with_the_box_term():
    """The pitch angle's front and rear DC gains are opposite (+-1/L): exact through the
    box term, no fallback, equal to stochastic_rms (its quadrature path)."""
    hp = hc.HalfCarParams(ms=650.0, js=1200.0, lf=1.1, lr=1.5)

    def build(k, b):
        return hc.HalfCar(hp, layouts.series_inerter(k, 1500.0, b), hc.paper_isd(b=b))

    pts = {"k": np.array([3e4, 7e4]), "b": np.array([40.0, 300.0])}
    vals, nf = rms_points(build, pts, ISO, SPEED, outputs=("theta", "pitch_acc"))
    assert nf == 0
    for i in range(2):
        ref = hc.stochastic_rms(build(pts["k"][i], pts["b"][i]), ISO, SPEED,
                                outputs=("theta",))
        assert vals["theta"][i] == pytest.approx(ref["theta"], rel=1e-9)
