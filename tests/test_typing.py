"""The package ships its type information and passes a type checker.

``halfcar_isd/py.typed`` (PEP 561) tells type checkers that the package's annotations
are meant to be used; mypy, configured in ``pyproject.toml`` (``[tool.mypy]``), checks
every annotated function of the package. The level is the one the package holds: the
public API is annotated, unannotated private helpers are not checked, and libraries
without type information (python-control, scipy, dask, tqdm) are taken as ``Any``.
The public API (``halfcar_isd`` and ``halfcar_isd.control``) has parameter and return
annotations.
"""

from __future__ import annotations

import importlib.util
import inspect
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


def _unannotated(module, names):
    """``module.name`` (and public methods) whose parameters or return lack annotations."""
    out = []
    for name in names:
        obj = getattr(module, name)
        if inspect.isclass(obj):
            members = [(f"{name}.{a}", v) for a, v in vars(obj).items()
                       if not a.startswith("_") or a in ("__init__", "__call__")]
        elif inspect.isfunction(obj):
            members = [(name, obj)]
        else:
            continue
        for label, member in members:
            func = member.fget if isinstance(member, property) else member
            func = getattr(func, "__func__", func)          # classmethod, staticmethod
            if not inspect.isfunction(func):
                continue
            ann = func.__annotations__
            params = [p for p in inspect.signature(func).parameters if p not in ("self", "cls")]
            if "return" not in ann or any(p not in ann for p in params):
                out.append(f"{module.__name__}.{label}")
    return out


#: Not annotated yet: the constructors of two result classes that :func:`halfcar_isd.control.h2`
#: and :func:`halfcar_isd.control.lqr` build (users receive these objects, they do not
#: construct them).
NOT_YET_ANNOTATED = {"halfcar_isd.control.H2Design.__init__",
                     "halfcar_isd.control.LQRDesign.__init__"}


def test_public_api_is_annotated():
    """What ``hc.*`` and ``halfcar_isd.control`` export has parameter and return hints."""
    import halfcar_isd.control as hcc

    found = _unannotated(halfcar_isd, halfcar_isd.__all__) + _unannotated(hcc, hcc.__all__)
    missing = sorted(set(found) - NOT_YET_ANNOTATED)
    assert not missing, "public functions without type hints:\n  " + "\n  ".join(missing)
