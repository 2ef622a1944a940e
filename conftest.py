"""pytest configuration: headless plotting, and the Hypothesis settings profiles.

Profiles (choose with ``HYPOTHESIS_PROFILE=name``; ``ci`` is loaded by default, it is
what the README's test command and CI run):

``ci``
    Derandomised (the same examples on every run and machine), no example database,
    no deadline and no wall-clock health check (tests never depend on the speed of the
    machine), and no shrinking: a failure reports the first falsifying example found,
    so a failing property costs what its examples cost, never minutes of shrinking.
``dev``
    The ``ci`` profile with shrinking and the explain phase: for minimising a failure
    found by ``ci`` (Hypothesis bounds a shrink by its own time limit, a few minutes).

Every ``@settings(...)`` in the suite builds on the loaded profile (a ``settings``
object without ``parent`` inherits from it), so it only sets what it changes
(``max_examples``, a suppressed health check).
"""

import importlib
import os
import pkgutil

import pytest
from hypothesis import HealthCheck, Phase, settings

os.environ.setdefault("MPLBACKEND", "Agg")


def _import_every_package_module():
    """Import every ``halfcar_isd`` module now, before any test runs.

    Hypothesis mixes into its draws constants read from the source of the project
    modules imported so far; a module first imported by a test (a lazy import) would
    change the examples of every derandomised test that runs after it, so the examples
    would depend on which tests were selected and in what order. With every module
    imported up front they depend on the test alone.
    """
    import halfcar_isd

    for mod in pkgutil.walk_packages(halfcar_isd.__path__, "halfcar_isd."):
        if not mod.name.endswith(".__main__"):          # __main__ runs the CLI
            importlib.import_module(mod.name)


_import_every_package_module()

settings.register_profile(
    "ci",
    derandomize=True,
    database=None,
    deadline=None,
    phases=(Phase.explicit, Phase.reuse, Phase.generate, Phase.target),
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "dev",
    parent=settings.get_profile("ci"),
    phases=tuple(Phase),
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture(autouse=True)
def _restore_mpmath_precision():
    """Tests that raise mpmath's working precision (the exact references) leave it as found."""
    try:
        import mpmath
    except ImportError:          # only the test extras install it
        yield
        return
    dps = mpmath.mp.dps
    yield
    mpmath.mp.dps = dps
