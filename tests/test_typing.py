"""The package ships its type information and passes a type checker.

``halfcar_isd/py.typed`` (PEP 561) tells type checkers that the package's annotations
are meant to be used; mypy, configured in ``pyproject.toml`` (``[tool.mypy]``), checks
every annotated function of the package. The level is the one the package holds: the
public API is annotated, unannotated private helpers are not checked, and libraries
without type information (python-control, scipy, dask, tqdm) are taken as ``Any``.
"""

from __future__ import annotations

import importlib.util
import pathlib
import subprocess
import sys

import pytest

import halfcar_isd

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = pathlib.Path(halfcar_isd.__file__).parent


def test_py_typed_is_shipped():
    assert (PACKAGE / "py.typed").is_file()
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert '"py.typed"' in pyproject.split("[tool.setuptools.package-data]", 1)[1].split(
        "\n[", 1)[0]


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy is not installed")
def test_mypy_passes(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"),
         "--cache-dir", str(tmp_path / "mypy_cache"), "halfcar_isd"],
        cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
