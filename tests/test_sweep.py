"""Response maps: against per-point peaks and a dense-grid-plus-refinement search."""

import io

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from halfcar_isd.analysis.frequency import frf_peak
from halfcar_isd.analysis.sweep import Progress, ResponseMap, response_map
from halfcar_isd.networks.elements import Damper, Inerter, Spring
from halfcar_isd.vehicles.cars import HalfCar, paper_model
from halfcar_isd.vehicles.params import HalfCarParams

KS = np.linspace(20e3, 100e3, 9)
BS = np.linspace(20.0, 220.0, 7)


@pytest.fixture(scope="module")
def map1():
    return response_map(paper_model, x=("k1", KS), y=("b", BS), fixed={"c": 1100.0},
                        input="F_s", output="zs", omega_max=50.0)


def dense_reference(model, wmax=50.0, n=20001):
    mck = model.matrices()

    def h(w):
        return np.abs(mck.frf(np.atleast_1d(w), "F_s", "zs")[:, 0, 0])

    w = np.linspace(0.0, wmax, n)
    g = h(w)
    k = int(np.argmax(g))
    lo, hi = w[max(k - 1, 0)], w[min(k + 1, n - 1)]
    res = minimize_scalar(lambda x: -h(x)[0], bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-12})
    return max(-res.fun, g[k])


def test_map_shape_and_contents(map1):
    assert map1.peak.shape == map1.omega_peak.shape == (len(BS), len(KS))
    np.testing.assert_array_equal(map1.x, KS)
    np.testing.assert_array_equal(map1.y, BS)
    assert map1.x_name == "k1" and map1.y_name == "b" and map1.fixed == {"c": 1100.0}
    assert np.all(np.isfinite(map1.peak)) and np.all(map1.peak > 0)
    assert np.all((map1.omega_peak >= 0) & (map1.omega_peak <= 50))


@pytest.mark.parametrize("i, j", [(0, 0), (0, 8), (6, 0), (6, 8), (3, 4), (1, 2)])
def test_map_peaks_vs_dense_search(map1, i, j):
    ref = dense_reference(paper_model(k1=KS[j], b=BS[i], c=1100.0))
    assert abs(map1.peak[i, j] - ref) <= 1e-7 * ref


def test_map_equals_pointwise_frf_peak(map1):
    for i in (0, 4):
        for j in (1, 7):
            p, w = frf_peak(paper_model(k1=KS[j], b=BS[i], c=1100.0))
            assert map1.peak[i, j] == pytest.approx(p, rel=1e-10)
            assert map1.omega_peak[i, j] == pytest.approx(w, rel=1e-6)


def test_non_broadcasting_builder_gives_the_same_map(map1):
    calls = []

    def scalar_only(k1, b, c):
        calls.append(1)
        return paper_model(k1=float(k1), b=float(b), c=c)   # float() fails on arrays

    m = response_map(scalar_only, x=("k1", KS), y=("b", BS), fixed={"c": 1100.0})
    np.testing.assert_allclose(m.peak, map1.peak, rtol=1e-12)
    assert len(calls) == 2 + len(KS) * len(BS)   # check, failed broadcast, one per point


def test_chunking_does_not_change_the_result(map1):
    m = response_map(paper_model, x=("k1", KS), y=("b", BS), fixed={"c": 1100.0}, chunk=5)
    np.testing.assert_array_equal(m.peak, map1.peak)


def test_user_layout_and_other_channel():
    """A user's own strut (parallel inerter) mapped over its own parameter names."""
    def build(stiffness, inertance):
        strut = Spring(stiffness) | Damper(1200.0) | Inerter(inertance)
        return HalfCar(HalfCarParams(), strut, strut)

    m = response_map(build, x=("stiffness", [20e3, 40e3]), y=("inertance", [0.0, 30.0, 90.0]),
                     input="zr_f", output="tire_f")
    assert m.peak.shape == (3, 2)
    for i, b in enumerate([0.0, 30.0, 90.0]):
        for j, k in enumerate([20e3, 40e3]):
            p, _ = frf_peak(build(k, b), "zr_f", "tire_f")
            assert m.peak[i, j] == pytest.approx(p, rel=1e-9)


def test_undamped_points_are_infinite_with_a_warning():
    with pytest.warns(RuntimeWarning, match=r"undamped mode .* at c=0, b=20"):
        m = response_map(paper_model, x=("c", [0.0, 1000.0]), y=("b", [20.0, 100.0]))
    assert np.all(np.isinf(m.peak[:, 0])) and np.all(np.isfinite(m.peak[:, 1]))


def test_csv_round_trip(tmp_path, map1):
    path = tmp_path / "map.csv"
    map1.to_csv(path)
    back = ResponseMap.from_csv(path)
    for name in ("x", "y", "peak", "omega_peak"):
        np.testing.assert_array_equal(getattr(back, name), getattr(map1, name))
    assert (back.x_name, back.y_name, back.input, back.output) == ("k1", "b", "F_s", "zs")
    assert back.fixed == {"c": 1100.0} and back.omega_max == 50.0
    text = path.read_text()
    assert "k1,b,peak,omega_peak" in text


def test_csv_round_trip_keeps_inf(tmp_path):
    m = ResponseMap("c", np.array([0.0, 1.0]), "b", np.array([5.0]),
                    np.array([[np.inf, 2.5]]), np.array([[3.0, 4.0]]))
    m.to_csv(tmp_path / "m.csv")
    back = ResponseMap.from_csv(tmp_path / "m.csv")
    assert back.peak[0, 0] == np.inf and back.peak[0, 1] == 2.5


def test_from_csv_rejects_other_files(tmp_path):
    p = tmp_path / "other.csv"
    p.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="not a halfcar_isd response-map CSV"):
        ResponseMap.from_csv(p)


def test_argmin_and_repr(map1):
    best = map1.argmin()
    i, j = np.unravel_index(np.argmin(map1.peak), map1.shape)
    assert best["k1"] == KS[j] and best["b"] == BS[i] and best["peak"] == map1.peak[i, j]
    assert "ResponseMap(|zs/F_s|" in repr(map1)


def test_progress_bar():
    buf = io.StringIO()
    bar = Progress("map", enabled=True, stream=buf)
    bar(1, 2)
    bar(2, 2)
    assert "map [" in buf.getvalue() and "100.0%" in buf.getvalue()
    buf = io.StringIO()
    bar = Progress("map", enabled=None, after=1e9, stream=buf)   # fast map: silent
    bar(1, 2)
    bar(2, 2)
    assert buf.getvalue() == ""


def test_progress_false_is_silent(capsys):
    response_map(paper_model, x=("k1", KS[:2]), y=("b", BS[:2]), progress=False)
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize("kw, exc, match", [
    ({"x": ("k1", [])}, ValueError, "x grid for 'k1' is empty"),
    ({"y": ("b", [20.0, np.nan])}, ValueError, "y grid for 'b' must be finite"),
    ({"x": ("k1", [[1.0, 2.0]])}, ValueError, "1-D"),
    ({"x": ("kk", [1.0, 2.0])}, TypeError, "unexpected keyword 'kk'"),
    ({"x": [1.0, 2.0]}, TypeError, r"\(name, values\) pair"),
    ({"y": ("k1", [20e3])}, ValueError, "same parameter 'k1'"),
    ({"fixed": {"b": 3.0}}, ValueError, "'b' is swept and also in fixed"),
    ({"output": "zq"}, ValueError, "unknown output 'zq'"),
    ({"input": "zr"}, ValueError, "unknown input 'zr'"),
    ({"omega_max": 0.0}, ValueError, "omega_max must be > 0"),
    ({"x": ("k1", [-5.0, 1.0])}, ValueError, "main spring stiffness k1 must be >= 0 N/m; got -5"),
])
def test_bad_input(kw, exc, match):
    args = {"x": ("k1", [20e3, 30e3]), "y": ("b", [20.0, 60.0])}
    args.update(kw)
    with pytest.raises(exc, match=match):
        response_map(paper_model, **args)


def test_build_must_return_a_model():
    with pytest.raises(TypeError, match="build must return a toolbox vehicle model"):
        response_map(lambda k1, b: 3.0, x=("k1", [1.0]), y=("b", [1.0]))


def test_zero_inertance_anywhere_in_the_grid():
    """A b = 0 row gives the same map whatever its position (no pruned coordinates)."""
    import warnings

    ks = np.array([20e3, 60e3])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        first = response_map(paper_model, x=("k1", ks), y=("b", [0.0, 220.0]))
        last = response_map(paper_model, x=("k1", ks), y=("b", [220.0, 0.0]))
    np.testing.assert_array_equal(first.peak[::-1], last.peak)
    assert np.all(np.isinf(first.peak[0])) and np.all(np.isfinite(first.peak[1]))


# ------------------------------------------------- issue 16: memory budget before allocating
def _advised_points(message):
    import re

    m = re.search(r"at most (\d+) grid points fit as a square \(e\.g\. (\d+) x (\d+), "
                  r"chunk=\d+\)", message)
    assert m, message
    return [int(g) for g in m.groups()]


def test_a_map_over_the_memory_budget_is_refused_before_allocating():
    """Issue 16: maps over huge grids failed only by numpy's MemoryError (74.5 GiB asked
    for). The estimate is checked first, as road_response does, with the same budget
    (max_memory, default 2 GiB) and the same message form."""
    import tracemalloc

    from halfcar_isd._base.validate import MAX_MEMORY
    from halfcar_isd.analysis.response import MAX_MEMORY as ROAD_BUDGET

    assert ROAD_BUDGET == MAX_MEMORY == 2 * 2**30           # one budget, one place
    huge = dict(x=("k1", np.linspace(2e4, 1e5, 100000)), y=("b", np.linspace(20, 220, 100000)),
                fixed={"c": 1100.0})
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match=r"response_map would need about 303 GiB \(grid "
                                             r"100000 x 100000 = 1e\+10 points x 32 bytes .*"
                                             r"more than max_memory = 2\.14748e\+09 bytes "
                                             r"\(2 GiB\): at most \d+ grid points fit as a "
                                             r"square .*or raise max_memory"):
            response_map(paper_model, **huge)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 50e6                                       # nothing big was allocated
    # a lowered budget: the advice is a claim, and the advised grid is accepted
    grid = dict(x=("k1", np.linspace(2e4, 1e5, 300)), y=("b", np.linspace(20, 220, 300)),
                fixed={"c": 1100.0}, chunk=8)
    budget = 2**21
    with pytest.raises(ValueError, match=r"response_map would need .*grid 300 x 300 = 9e\+04 "
                                         r"points.*more than max_memory = 2\.09715e\+06 "
                                         r"bytes") as info:
        response_map(paper_model, max_memory=budget, **grid)
    total, nx, ny = _advised_points(str(info.value))
    assert nx * ny == total and 20 < nx < 300
    m = response_map(paper_model, max_memory=budget, x=("k1", np.linspace(2e4, 1e5, nx)),
                     y=("b", np.linspace(20, 220, ny)), fixed={"c": 1100.0}, chunk=8,
                     progress=False)
    assert m.shape == (ny, nx)
    with pytest.raises(ValueError, match="max_memory must be > 0 bytes"):
        response_map(paper_model, max_memory=0, **grid)
    with pytest.raises(TypeError, match="max_memory must be a single real number in bytes"):
        response_map(paper_model, max_memory="2GB", **grid)


def test_the_map_memory_estimate_bounds_the_measured_peak():
    """The estimate (results with their copies, plus one block) is not below what a map
    really allocates (numpy's allocations, traced)."""
    import tracemalloc

    from halfcar_isd.analysis.grid import FRF_BYTES, working_memory

    x, y = np.linspace(2e4, 1e5, 60), np.linspace(20, 220, 12)
    response_map(paper_model, x=("k1", x[:3]), y=("b", y[:2]), fixed={"c": 1100.0})
    tracemalloc.start()
    try:
        response_map(paper_model, x=("k1", x), y=("b", y), fixed={"c": 1100.0}, chunk=360)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    estimate = 32 * x.size * y.size + working_memory(360, 6, FRF_BYTES)
    assert peak <= estimate, (peak, estimate)


def test_cli_map_over_the_budget_is_one_line_and_status_2(capsys):
    from halfcar_isd import cli

    assert cli.main(["map", "--x", "k1=20e3:100e3:100000", "--y", "b=20:220:100000",
                     "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "response_map would need about" in err and "GiB" in err
