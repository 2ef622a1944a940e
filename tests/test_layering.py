"""The package's plan, enforced: layers, private names, cycles, sizes, names, references.

The measurements are :mod:`structure` (``python tests/structure.py`` prints them); the
plan is ``docs/structure.rst``. Each rule is also shown to catch what it forbids, on a
small package written for the purpose.
"""

from __future__ import annotations

import importlib
import pathlib
import pkgutil
import re
import textwrap

import pytest
import structure

import halfcar_isd

ROOT = structure.ROOT
MODULES = structure.measure()

#: "No module much over 800 lines; no function over about 80 lines of code."
MAX_MODULE_LINES = 850
MAX_FUNCTION_CODE_LINES = 80


def _show(rows):
    return "\n".join("  " + " ".join(map(str, r)) for r in rows)


def test_every_module_belongs_to_a_layer():
    unknown = sorted({m.subpackage for m in MODULES.values()} - set(structure.LAYERS))
    assert not unknown, f"subpackages without a layer in tests/structure.py: {unknown}"


def test_no_import_into_the_same_or_a_higher_layer():
    bad = structure.layer_violations(MODULES)
    assert not bad, "imports that run up (or sideways) between subpackages:\n" + _show(bad)


def test_no_private_name_imported_across_subpackages():
    bad = structure.private_imports(MODULES, cross_package_only=True)
    assert not bad, "private names taken from another subpackage:\n" + _show(bad)


def test_no_import_cycle():
    assert structure.cycles(MODULES) == []


def test_module_sizes():
    big = sorted((m.lines, n) for n, m in MODULES.items() if m.lines > MAX_MODULE_LINES)
    assert not big, f"modules over {MAX_MODULE_LINES} lines:\n" + _show(big)


def test_function_sizes():
    big = sorted((c, f"{n}.{q}") for n, m in MODULES.items() for q, c in m.functions.items()
                 if c > MAX_FUNCTION_CODE_LINES)
    assert not big, f"functions over {MAX_FUNCTION_CODE_LINES} code lines:\n" + _show(big)


def test_no_module_is_shadowed_by_a_name_of_its_package():
    """``import halfcar_isd.x.y`` then ``halfcar_isd.x.y`` is the module, not a function."""
    shadowed = []
    for info in pkgutil.walk_packages(halfcar_isd.__path__, "halfcar_isd."):
        if info.name.endswith("__main__"):               # runs the CLI when imported
            continue
        parent, _, leaf = info.name.rpartition(".")
        module = importlib.import_module(info.name)
        if getattr(importlib.import_module(parent), leaf) is not module:
            shadowed.append(info.name)
    assert not shadowed


#: Files named in code and docs must be files of the repository (not the team's notes).
_PATH = re.compile(r"(?<![\w./-])((?:[\w-]+/)+[\w.-]+\.(?:py|rst|md|toml|txt|csv)|[A-Z]\w+\.md)\b")
#: Named but not in the repository on purpose: written by the docs build, or placeholders.
_NOT_FILES = re.compile(r"(^|/)_generated/|NAME|NN_")


def _text_files():
    yield ROOT / "README.md"
    for folder in ("halfcar_isd", "tests", "benchmarks", "examples", "docs"):
        for path in (ROOT / folder).rglob("*"):
            skip = {"_build", "auto_examples", "_generated"} & set(path.parts)
            if path.suffix in (".py", ".rst", ".md", ".toml") and not skip:
                yield path


def test_referenced_files_exist():
    missing = []
    for path in _text_files():
        if path == pathlib.Path(__file__):
            continue
        for ref in _PATH.findall(path.read_text(encoding="utf-8")):
            if _NOT_FILES.search(ref):
                continue
            if not any((base / ref).exists() for base in (ROOT, path.parent, ROOT / "docs")):
                missing.append((path.relative_to(ROOT), ref))
    assert not missing, "references to files that are not in the repository:\n" + _show(missing)


# ------------------------------------------------------------- the rules catch violations

def _package(tmp_path, files):
    for name, text in files.items():
        p = tmp_path / "halfcar_isd" / name
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(textwrap.dedent(text))
    for d in {p.parent for p in (tmp_path / "halfcar_isd").rglob("*.py")}:
        (d / "__init__.py").touch()
    return structure.measure(tmp_path)


_CLEAN = {
    "_base/validate.py": "def check(x):\n    return x\n",
    "networks/elements.py": "from .._base.validate import check\n",
    "analysis/peaks.py": "from ..networks import elements\n_engine = 1\n",
    "analysis/frequency.py": "from .peaks import _engine\n",
}


def test_rules_pass_a_layered_package(tmp_path):
    modules = _package(tmp_path, _CLEAN)
    assert structure.layer_violations(modules) == []
    assert structure.private_imports(modules) == []
    assert structure.cycles(modules) == []


def test_an_upward_import_is_caught(tmp_path):
    modules = _package(tmp_path, {**_CLEAN, "networks/elements.py":
                                  "from .._base.validate import check\n"
                                  "def f():\n    from ..analysis import frequency\n"})
    assert [(a, b) for a, b, _ in structure.layer_violations(modules)] == \
        [("halfcar_isd.networks.elements", "halfcar_isd.analysis.frequency")]


def test_a_sideways_import_is_caught(tmp_path):
    modules = _package(tmp_path, {**_CLEAN, "roads/road.py": "from ..networks.elements import x\n"})
    assert [(a, b) for a, b, _ in structure.layer_violations(modules)] == \
        [("halfcar_isd.roads.road", "halfcar_isd.networks.elements")]


def test_a_private_name_across_subpackages_is_caught(tmp_path):
    modules = _package(tmp_path, {**_CLEAN,
                                  "vehicles/car.py": "from ..analysis.peaks import _engine\n"})
    assert structure.private_imports(modules) == \
        [("halfcar_isd.vehicles.car", "halfcar_isd.analysis.peaks", "_engine")]
    assert structure.layer_violations(modules)          # and it runs upward


def test_a_cycle_is_caught(tmp_path):
    modules = _package(tmp_path, {**_CLEAN, "analysis/peaks.py":
                                  "from ..networks import elements\n_engine = 1\n"
                                  "def f():\n    from . import frequency\n"})
    assert structure.cycles(modules) == [["halfcar_isd.analysis.frequency",
                                          "halfcar_isd.analysis.peaks"]]


def test_sizes_are_code_lines(tmp_path):
    modules = _package(tmp_path, {"analysis/f.py": '''
        def f(x):
            """Docstring lines

            do not count."""
            # nor comments

            y = (x +
                 1)
            return y
        '''})
    assert modules["halfcar_isd.analysis.f"].functions == {"f": 4}


@pytest.mark.parametrize("ref", ["DESIGN.md", "docs/nowhere.rst"])
def test_a_missing_file_reference_is_caught(ref):
    assert _PATH.findall(f"see {ref} section 3") == [ref]


def test_the_readme_names_every_module_in_its_row():
    """The README's layout table lists every module, in the row of its subpackage."""
    rows = {}
    for line in (ROOT / "README.md").read_text(encoding="utf-8").splitlines():
        m = re.match(r"\|\s*\d\s*\|\s*`halfcar_isd/([\w/]*)`\s*\|(.*)\|\s*$", line)
        if m:
            rows[m.group(1).strip("/")] = set(re.findall(r"`(\w+)`", m.group(2)))
    missing = []
    for name, mod in MODULES.items():
        leaf = mod.path.stem
        if leaf == "__init__" and mod.subpackage:
            continue
        if leaf not in rows.get(mod.subpackage, set()):
            missing.append(name)
    assert not missing, "modules missing from the README's layout table: " + ", ".join(missing)


def test_the_former_name_plant_still_works_and_says_so():
    model = halfcar_isd.paper_model()
    with pytest.warns(DeprecationWarning, match=r"use model\.spec\(\)"):
        old = model.plant()
    assert type(old) is type(model.spec()) and old.dofs == model.spec().dofs


def test_every_tolerance_is_named_once():
    """A second assignment to a name in tolerances.py would silently change the first."""
    import ast

    tree = ast.parse((ROOT / "halfcar_isd/_base/tolerances.py").read_text(encoding="utf-8"))
    names = [t.id for node in tree.body if isinstance(node, ast.Assign)
             for t in node.targets if isinstance(t, ast.Name)]
    twice = sorted({n for n in names if names.count(n) > 1})
    assert not twice, f"assigned more than once in _base/tolerances.py: {twice}"
