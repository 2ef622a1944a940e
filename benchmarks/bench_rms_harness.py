"""Large run of the stochastic_rms differential harness, with a failure table.

Draws quarter cars, half cars, stiff tires and near-zero bands from the strategies of
``tests/test_differential_rms.py`` (deterministic: ``derandomize=True``), compares every
case with the independent reference there, and prints the outcome counts, timings, the
largest package-vs-reference error and a reproducer for every failure. Unlike the test,
it does not stop at the first failure.

Run::

    OPENBLAS_NUM_THREADS=1 python benchmarks/bench_rms_harness.py --examples 1000

``--against REV`` runs the harness against ``stochastic_rms`` as of a git revision (e.g.
``--against 7345da9``, before the stiff-tire and band fixes) to show that the harness
catches those bugs. The package of that revision (``git archive``, whatever its layout:
the flat modules of old revisions or the subpackages of today) is imported under another
name beside the working tree's; the models are the working tree's (the old
``stochastic_rms`` reads them through their methods), the roads are rebuilt as the old
package's own classes from their defining values.
"""

from __future__ import annotations

import argparse
import collections
import importlib.util
import io
import os
import platform
import re
import subprocess
import sys
import tarfile
import tempfile
import time
import warnings

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests"))


def _load_revision(rev):
    """``stochastic_rms`` of the package at git revision ``rev``, taking today's roads."""
    data = subprocess.run(["git", "-C", ROOT, "archive", "--format=tar", rev, "halfcar_isd"],
                          check=True, capture_output=True).stdout
    tmp = tempfile.mkdtemp()
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(tmp, filter="data")
    name = "halfcar_isd_at_" + re.sub(r"\W", "_", rev)
    pkg = os.path.join(tmp, "halfcar_isd")
    spec = importlib.util.spec_from_file_location(
        name, os.path.join(pkg, "__init__.py"), submodule_search_locations=[pkg])
    old = importlib.util.module_from_spec(spec)
    sys.modules[name] = old                   # the package's relative imports find it
    spec.loader.exec_module(old)

    def translate(value):
        """A road of today's package as the same road of the old one."""
        cls = type(value)
        if not cls.__module__.startswith("halfcar_isd.") or not hasattr(old, cls.__name__):
            return value
        make, args = value.__reduce__()[:2]
        if make is cls:
            return getattr(old, cls.__name__)(*(translate(a) for a in args))
        kind, kwargs = args                     # (rebuild, (class, keywords))
        return getattr(old, kind.__name__)(**{k: translate(v) for k, v in kwargs.items()})

    def stochastic_rms(model, road, *args, **kwargs):
        return old.stochastic_rms(model, translate(road), *args, **kwargs)

    return stochastic_rms


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--examples", type=int, default=500, help="cases per family")
    ap.add_argument("--against", default=None, help="git revision of the package to test")
    args = ap.parse_args()

    import test_differential_rms as T
    from hypothesis import HealthCheck, Phase, given, settings
    from hypothesis import strategies as st

    import halfcar_isd as hc

    if args.against:
        hc.stochastic_rms = _load_revision(args.against)
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"cpu_count={os.cpu_count()}, OPENBLAS_NUM_THREADS="
          f"{os.environ.get('OPENBLAS_NUM_THREADS')}, against={args.against or 'working tree'}")
    families = {
        "quarter": dict(spec=T.quarter_specs(), road=T.roads(), speed=T.speeds,
                        band=T.bands()),
        "half": dict(spec=T.half_specs(), road=T.roads(), speed=T.speeds, band=T.bands()),
        "stiff": dict(spec=T.half_specs(max_leaves=6, stiff_only=True), road=T._iso_roads(),
                      speed=T.speeds, band=st.none()),
        "band0": dict(spec=st.one_of(T.quarter_specs(8), T.half_specs(4)), road=T.roads(),
                      speed=T.speeds,
                      band=st.tuples(st.one_of(st.just(0.0),
                                               T.log_uniform(1e-9, 1e-4, digits=2)),
                                     T.log_uniform(0.05, 5.0, digits=3))),
    }
    _family = [None]
    counts = collections.Counter()
    seconds = collections.Counter()
    failures = []
    for fam, strategies in families.items():
        _family[0] = fam

        @settings(max_examples=args.examples, deadline=None, derandomize=True, database=None,
                  phases=[Phase.generate],
                  suppress_health_check=list(HealthCheck))
        @given(**strategies)
        def run(spec, road, speed, band):
            fam = _family[0]
            t0 = time.perf_counter()
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    outcome = T.check_case(spec, road, speed, band)
            except AssertionError as exc:
                outcome = "FAIL"
                failures.append((fam, repr(spec), road, speed, band, str(exc)))
            except Exception as exc:               # skipped (reference undecided) etc.
                outcome = "skipped" if "Unsatisfiable" in type(exc).__name__ or \
                    "assume" in str(exc) or type(exc).__name__ == "UnsatisfiedAssumption" \
                    else f"error {type(exc).__name__}"
                if outcome.startswith("error"):
                    failures.append((fam, repr(spec), road, speed, band, repr(exc)))
                    outcome = "FAIL"
            counts[fam, outcome] += 1
            seconds[fam, outcome] += time.perf_counter() - t0

        t0 = time.perf_counter()
        run()
        print(f"{fam:8s} {args.examples} cases in {time.perf_counter() - t0:7.1f} s")
    print("\noutcome counts (family, outcome): count, seconds")
    for key in sorted(counts):
        print(f"  {key[0]:8s} {key[1]:10s} {counts[key]:6d} {seconds[key]:8.1f} s")
    print(f"\nrows the reference could not decide (lost in rounding): "
          f"{T.STATS['rows_undecided']}; largest |package/reference - 1| over the compared "
          f"outputs: {T.STATS['max_rel']:.2g}")
    print(f"failures: {len(failures)}")
    for fam, spec, road, speed, band, msg in failures[:50]:
        print(f"- [{fam}] {spec}\n  road={road!r}, speed={speed!r}, band={band!r}\n  {msg}")


if __name__ == "__main__":
    main()
