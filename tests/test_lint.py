"""The repository is ruff-clean (configuration in pyproject.toml)."""

import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_ruff_clean():
    try:
        import ruff  # noqa: F401
        cmd = [sys.executable, "-m", "ruff"]
    except ImportError:
        if shutil.which("ruff") is None:
            pytest.skip("ruff is not installed")
        cmd = ["ruff"]
    out = subprocess.run([*cmd, "check", "."], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_no_control_characters_in_sources():
    """A backslash escape written into a non-raw string (``\\f`` of ``\\frac``, ``\\t`` of
    ``\\tilde``) leaves a form feed or tab in a docstring's math; ruff does not flag it."""
    bad = []
    for path in sorted(ROOT.glob("**/*.py")) + sorted(ROOT.glob("docs/**/*.rst")):
        if ".venv" in path.parts or "build" in path.parts:
            continue
        text = path.read_text(encoding="utf-8")       # (splitlines would split on \f)
        for i, c in enumerate(text):
            if c in "\t\x07\x08\x0b\x0c":
                bad.append(f"{path.relative_to(ROOT)}:{text.count(chr(10), 0, i) + 1}")
    assert not bad, "control characters in: " + ", ".join(bad)
