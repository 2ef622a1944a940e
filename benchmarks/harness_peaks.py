"""Large differential run of ``hc.frf_peak`` / ``hc.response_map`` against the reference.

Thousands of hypothesis-generated cases (random series-parallel struts of up to 40
elements on quarter and half cars, every channel, ``omega_max`` 1 .. 1e9 rad/s) are
judged by the independent reference of ``tests/test_differential_peaks.py``; failures
are grouped by cause and each class gets a greedily shrunk, copy-pasteable reproducer.

Command (from the repository root)::

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/harness_peaks.py --cases 3000

Options: ``--cases N`` frf_peak cases on models (default 2000), ``--system N`` cases on
``model.system()`` (default N/10), ``--maps N`` response maps of 3x3 points (default
N/40), ``--seed S``, ``--no-shrink``, ``--strict-atol`` (absolute tolerance 1e-12 of the
rounding scale |row||x| instead of the tests' 1e-8: reports near-zero channels too),
``--max-seconds T`` (stop generating after T s), ``--markdown`` (table as markdown),
``--paper-map`` (only the 625-point map of issue 16, every barely damped or non-finite
point checked by exact rational arithmetic).

The exit status is 0 whatever the failures (this is a survey, not a gate).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
import warnings
from collections import defaultdict

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests"))

import numpy as np  # noqa: E402
from hypothesis import HealthCheck, Phase, given, seed, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from strategies import (  # noqa: E402
    VehicleSpec,
    channels,
    half_car_specs,
    omega_ranges,
    quarter_car_specs,
    rebuild,
    struts,
    vehicle_specs,
)
from test_differential_peaks import (  # noqa: E402
    call_frf_peak,
    case_code,
    judge_values,
    reference_peak,
)

import halfcar_isd as hc  # noqa: E402

_NUMS = __import__("re").compile(r"[-+]?\d[\d.]*(e[-+]?\d+)?")


class Survey:
    """Verdicts per class, with the smallest reproducer seen (or shrunk) for each."""

    def __init__(self, atol_scale):
        self.atol = atol_scale
        self.count = defaultdict(int)
        self.best = {}               # class -> (size, case, detail)
        self.skips = defaultdict(int)
        self.skip_example = {}
        self.n = self.passed = 0
        self.t_ref = self.t_pkg = 0.0

    # ---------------------------------------------------------------- one case ---
    def judge(self, case):
        """Class of a case ('' if it passes, 'skip: ...' if the reference is undecided)."""
        spec, inp, out, wmin, wmax, path = case
        if path == "map":
            if spec.struts[0] is None or sum(
                    leaf.value > 0 for leaf in spec.struts[0].leaves()) < 2:
                return "skip: map needs two non-zero leaves", ""
            return self._judge_map(case)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model = spec.build()
            t0 = time.perf_counter()
            try:
                ref = reference_peak(model.matrices(), inp, out, wmin, wmax)
            except Exception as e:  # the reference itself must not crash: report it
                return f"REFERENCE ERROR {type(e).__name__}", str(e)
            t1 = time.perf_counter()
            self.t_ref += t1 - t0
            if path == "system":
                model = model.system()
        got, exc, msgs = call_frf_peak(model, inp, out, wmin, wmax)
        self.t_pkg += time.perf_counter() - t1
        v = judge_values(ref, wmin, wmax, got, exc, msgs, atol_scale=self.atol)
        if v.cls == "skip":
            return "skip: " + v.detail, ""
        prefix = "system(): " if path == "system" else ""
        return ("" if v.ok else prefix + v.cls), v.detail

    def _judge_map(self, case):
        spec, inp, out, wmin, wmax, _ = case
        build, xs, ys = map_builder(spec)
        with warnings.catch_warnings(record=True) as rec:
            warnings.simplefilter("always")
            try:
                m = hc.response_map(build, x=("x", xs), y=("y", ys), input=inp, output=out,
                                    omega_max=wmax, omega_min=wmin)
                exc = None
            except Exception as e:  # classified below
                exc = e
        msgs = [str(w.message) for w in rec]
        for a, yv in enumerate(ys):
            for b, xv in enumerate(xs):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    ref = reference_peak(build(float(xv), float(yv)).matrices(), inp, out,
                                         wmin, wmax)
                got = None if exc else (float(m.peak[a, b]), float(m.omega_peak[a, b]))
                v = judge_values(ref, wmin, wmax, got, exc, msgs, grid=True,
                                 atol_scale=self.atol)
                if not v.ok and v.cls != "skip":
                    return "response_map: " + v.cls, f"at x={xv!r}, y={yv!r}: {v.detail}"
        return "", ""

    def record(self, case):
        self.n += 1
        cls, detail = self.judge(case)
        if cls.startswith("skip"):
            key = _NUMS.sub("#", cls[6:].split(" (")[0])[:60]
            self.skips[key] += 1
            self.skip_example.setdefault(key, case)
            return
        if not cls:
            self.passed += 1
            return
        self.count[cls] += 1
        size = case_size(case)
        if cls not in self.best or size < self.best[cls][0]:
            self.best[cls] = (size, case, detail)

    # ---------------------------------------------------------------- shrinking ---
    def shrink(self, cls, budget=150):
        size, case, detail = self.best[cls]
        tried = 0
        improved = True
        while improved and tried < budget:
            improved = False
            for cand in shrink_candidates(case):
                tried += 1
                if tried > budget:
                    break
                c2, d2 = self.judge(cand)
                if c2 == cls and case_size(cand) < size:
                    size, case, detail = case_size(cand), cand, d2
                    improved = True
                    break
        self.best[cls] = (size, case, detail)


# ------------------------------------------------------------------ case handling ---
def case_size(case):
    spec, wmin = case[0], case[3]
    nonround = sum(1 for leaf in _leaves(spec) if _sig(leaf.value) > 1)
    return (spec.n_leaves + (spec.struts[0] != spec.struts[-1]), len(spec.params), nonround,
            wmin != 0, len(repr(spec)))


def _leaves(spec):
    for s in spec.struts:
        if s is not None:
            yield from s.leaves()


def _sig(v):
    v = float(v)
    if v == 0:
        return 0
    return len(f"{v:.15g}".split("e")[0].replace(".", "").replace("-", "").strip("0"))


def _subtrees(net):
    """(path, node) of every node of a network."""
    yield (), net
    if not net.is_element and not isinstance(net, hc.Tire):
        for i, c in enumerate(net.children):
            for p, n in _subtrees(c):
                yield (i, *p), n


def _replace(net, path, new):
    if not path:
        return new
    kids = list(net.children)
    kids[path[0]] = _replace(kids[path[0]], path[1:], new)
    return (hc.Series if isinstance(net, hc.Series) else hc.Parallel)(*kids)


def _strut_variants(net):
    if net is None:
        return
    for path, node in _subtrees(net):
        if not node.is_element and not isinstance(node, hc.Tire):
            for c in node.children:
                yield _replace(net, path, c)
    vals = [leaf.value for leaf in net.leaves()]
    for i, v in enumerate(vals):
        if _sig(v) > 1:
            w = list(vals)
            w[i] = float(f"{v:.0e}")
            yield rebuild(net, w)


def shrink_candidates(case):
    spec, inp, out, wmin, wmax, path = case
    f, r = spec.struts[0], spec.struts[-1]
    if spec.kind == "half" and f != r:
        yield (VehicleSpec("half", spec.params, (f, f)), inp, out, wmin, wmax, path)
        yield (VehicleSpec("half", spec.params, (r, r)), inp, out, wmin, wmax, path)
    for k in spec.params:
        p2 = {kk: vv for kk, vv in spec.params.items() if kk != k}
        if spec.kind == "half" and k in ("ms", "lf", "lr") and "js" in p2:
            continue
        yield (VehicleSpec(spec.kind, p2, spec.struts), inp, out, wmin, wmax, path)
    if wmin != 0:
        yield (spec, inp, out, 0.0, wmax, path)
    for sv in _strut_variants(f):
        new = (sv,) if spec.kind == "quarter" else ((sv, sv) if f == r else (sv, r))
        yield (VehicleSpec(spec.kind, spec.params, new), inp, out, wmin, wmax, path)
    if spec.kind == "half" and f != r:
        for sv in _strut_variants(r):
            yield (VehicleSpec("half", spec.params, (f, sv)), inp, out, wmin, wmax, path)
    if _sig(wmax) > 1:
        yield (spec, inp, out, wmin, float(f"{wmax:.0e}"), path)


def map_builder(spec):
    """Builder sweeping the first two leaves of the strut by factors (0.1, 1, 10) x (0.3, 1, 3)."""
    strut = spec.struts[0]
    vals = [leaf.value for leaf in strut.leaves()]
    nz = [k for k, v in enumerate(vals) if v > 0][:2]
    i, j = nz

    def build(x, y):
        v = list(vals)
        v[i], v[j] = x, y
        s = rebuild(strut, v)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            if spec.kind == "quarter":
                return hc.QuarterCar(hc.QuarterCarParams(**spec.params), s)
            return hc.HalfCar(hc.HalfCarParams(**spec.params), s, s)

    return build, vals[i] * np.array([0.1, 1.0, 10.0]), vals[j] * np.array([0.3, 1.0, 3.0])


def map_code(case):
    spec, inp, out, wmin, wmax, _ = case
    _, xs, ys = map_builder(spec)
    strut = spec.struts[0]
    vals = [leaf.value for leaf in strut.leaves()]
    i, j = [k for k, v in enumerate(vals) if v > 0][:2]
    return (f"# response_map over leaves {i} and {j} of the strut of\n# {spec!r}\n"
            f"# x = {xs.tolist()}, y = {ys.tolist()}, input={inp!r}, output={out!r}, "
            f"omega_max={wmax!r}, omega_min={wmin!r}")


# ---------------------------------------------------------------------- generation ---
def cases_strategy(path):
    specs = vehicle_specs()
    if path == "system":
        specs = vehicle_specs(max_leaves=12)
    if path == "map":
        specs = st.one_of(quarter_car_specs(struts(12)),
                          half_car_specs(struts(8), max_leaves=8).map(
                              lambda s: VehicleSpec("half", s.params, (s.struts[0],) * 2)))

    @st.composite
    def make(draw):
        spec = draw(specs)
        model = spec.build()
        inp, out = draw(channels(model))
        wmin, wmax = draw(omega_ranges(hi=1e5 if path == "system" else 1e9))
        return spec, inp, out, wmin, wmax, path

    return make()


def run(survey, path, n, deadline, rng_seed):
    if n <= 0:
        return

    @seed(rng_seed)
    @settings(max_examples=n, deadline=None, database=None, derandomize=False,
              suppress_health_check=list(HealthCheck), phases=[Phase.generate])
    @given(case=cases_strategy(path))
    def body(case):
        if time.perf_counter() > deadline:
            return
        spec, inp, out, p = case[0], case[1], case[2], case[5]
        if p == "system":
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                E = spec.build().rate_feedthrough()
            m = spec.build()
            if E[m.outputs.index(out), m.inputs.index(inp)] != 0:
                return
        if p == "map":
            vals = [leaf.value for leaf in spec.struts[0].leaves()]
            if sum(v > 0 for v in vals) < 2:
                return
        survey.record(case)

    body()


def paper_map_survey():
    """The 625-point map of issue 16: response_map(paper_model) over k1 = geomspace(1e2,
    1e8, 25) and b = geomspace(1e-2, 1e4, 25), F_s -> zs. Prints the counts of infinite,
    refused (NaN) and finite points and checks every point that is not an ordinary
    finite peak (non-finite, or barely damped) by exact rational arithmetic."""
    from test_differential_peaks import _ref, exact_frf, judge_unresolved

    import halfcar_isd as hc

    k1, b = np.geomspace(1e2, 1e8, 25), np.geomspace(1e-2, 1e4, 25)
    t0 = time.perf_counter()
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        m = hc.response_map(hc.paper_model, x=("k1", k1), y=("b", b))
    msgs = [str(x.message) for x in rec]
    t = time.perf_counter() - t0
    print(f"625-point map in {t:.1f} s: {int(np.isinf(m.peak).sum())} inf, "
          f"{int(np.isnan(m.peak).sum())} NaN (not resolvable), "
          f"{int(np.isfinite(m.peak).sum())} finite")
    bad = 0
    for i in range(b.size):
        for j in range(k1.size):
            if b[i] > 0.1 and np.isfinite(m.peak[i, j]):
                continue
            model = hc.paper_model(k1=float(k1[j]), b=float(b[i]))
            w, pk = float(m.omega_peak[i, j]), float(m.peak[i, j])
            if np.isnan(pk):
                v = judge_unresolved(_ref(model), 0.0, 50.0, w, msgs)
                ok, what = v.ok and "confirmed" in v.cls, v.cls
            elif np.isfinite(pk):
                e = exact_frf(model.matrices(), "F_s", "zs", w)
                ok, what = abs(e - pk) <= 1e-12 * e, f"exact {e:.10g}"
            else:
                ok, what = False, "inf"
            bad += not ok
            print(f"  k1={k1[j]:<10.4g} b={b[i]:<8.4g} peak={pk:<14.10g} omega={w:<12.8g} "
                  f"{'ok ' if ok else 'BAD'} {what}")
    print(f"{bad} point(s) not confirmed")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--paper-map", action="store_true",
                    help="only the 625-point paper map of issue 16, checked exactly")
    ap.add_argument("--cases", type=int, default=2000)
    ap.add_argument("--system", type=int, default=None)
    ap.add_argument("--maps", type=int, default=None)
    ap.add_argument("--seed", type=int, default=20240601)
    ap.add_argument("--no-shrink", action="store_true")
    ap.add_argument("--strict-atol", action="store_true")
    ap.add_argument("--max-seconds", type=float, default=math.inf)
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--show-undecided", action="store_true",
                    help="print one case per reason the reference could not decide")
    a = ap.parse_args(argv)
    if a.paper_map:
        return paper_map_survey()
    n_sys = a.cases // 10 if a.system is None else a.system
    n_map = a.cases // 40 if a.maps is None else a.maps
    survey = Survey(1e-12 if a.strict_atol else None)
    t0 = time.perf_counter()
    deadline = t0 + a.max_seconds
    for path, n in (("model", a.cases), ("system", n_sys), ("map", n_map)):
        run(survey, path, n, deadline, a.seed)
    t_gen = time.perf_counter() - t0
    if not a.no_shrink:
        for cls in sorted(survey.best):
            survey.shrink(cls)
    t_all = time.perf_counter() - t0
    failed = sum(survey.count.values())
    print(f"halfcar_isd peak harness: {survey.n} cases in {t_gen:.0f} s (+{t_all - t_gen:.0f} s "
          f"shrinking): {survey.passed} passed, {failed} failed, "
          f"{sum(survey.skips.values())} undecided by the reference")
    print(f"time in the reference {survey.t_ref:.0f} s, in the package {survey.t_pkg:.0f} s")
    if survey.skips:
        print("undecided: " + "; ".join(f"{k} ({v})" for k, v in sorted(
            survey.skips.items(), key=lambda kv: -kv[1])))
    if a.show_undecided:
        for k, case in survey.skip_example.items():
            print(f"--- undecided ({k}):\n    " + case_code(*case[:5]).replace("\n", "\n    "))
    rows = sorted(survey.count.items(), key=lambda kv: -kv[1])
    if not rows:
        print("no failures")
        return 0
    print()
    if a.markdown:
        print("| cause | count | minimal reproducer |\n| --- | ---: | --- |")
    for cls, cnt in rows:
        _, case, detail = survey.best[cls]
        code = map_code(case) if case[5] == "map" else case_code(*case[:5],
                                                                    system=case[5] == "system")
        if a.markdown:
            print(f"| {cls} | {cnt} | `{code.splitlines()[1]}`; "
                  f"`{code.splitlines()[-1]}` |")
        else:
            print(f"=== {cls}: {cnt} case(s) ({100 * cnt / max(survey.n, 1):.1f} %)")
            print("    " + detail.strip().replace("\n", "\n    ")[:600])
            print("    " + code.replace("\n", "\n    "))
            print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
