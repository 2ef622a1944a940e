"""The suite's own settings: the Hypothesis CI profile and the registered markers."""

import os

import pytest
from hypothesis import Phase, settings


@pytest.mark.skipif(os.environ.get("HYPOTHESIS_PROFILE", "ci") != "ci",
                    reason="another Hypothesis profile was chosen")
def test_ci_profile_is_loaded_and_bounded():
    s = settings.default
    assert s.derandomize and s.database is None and s.deadline is None
    assert Phase.shrink not in s.phases and Phase.explain not in s.phases   # no long shrinks
    assert Phase.generate in s.phases


def test_slow_marker_is_registered(pytestconfig):
    assert any(m.startswith("slow:") for m in pytestconfig.getini("markers"))
    addopts = pytestconfig.getini("addopts")
    assert "--strict-markers" in addopts
    # slow runs are left out by default (README: ``python -m pytest -m slow`` runs them)
    assert addopts[addopts.index("-m") + 1] == "not slow"
