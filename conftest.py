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

import os

from hypothesis import HealthCheck, Phase, settings

os.environ.setdefault("MPLBACKEND", "Agg")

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
