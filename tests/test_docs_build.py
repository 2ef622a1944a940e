"""The Sphinx docs build with -W: user guide, API, tutorials, gallery pages, notebooks.

The gallery is built without running the examples (``-D plot_gallery=0``); every
example runs headless on its own in tests/test_examples_cli.py. Intersphinx reads the
inventories kept in docs/_inventories, so the build needs no network.
"""

import pathlib
import re

import pytest

sphinx_cmd = pytest.importorskip("sphinx.cmd.build")
pytest.importorskip("numpydoc")
pytest.importorskip("sphinx_gallery")

ROOT = pathlib.Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
TITLED = re.compile(r'^[rRuU]?"""[^\n]+\n=+\n')


@pytest.fixture(scope="module")
def html(tmp_path_factory):
    out = tmp_path_factory.mktemp("docs")
    status = sphinx_cmd.build_main(["-W", "-q", "-b", "html", "-D", "plot_gallery=0",
                                    "-d", str(out / "doctrees"), str(DOCS), str(out / "html")])
    assert status == 0
    return out / "html"


def test_pages_exist(html):
    for page in ("modelling", "frequency_maps", "road_responses", "api", "reproducing",
                 "tutorials/index", "auto_examples/index"):
        assert (html / f"{page}.html").exists(), page


def test_tutorials_in_teaching_order_with_folded_solutions(html):
    sources = sorted((DOCS / "tutorials").glob("0*.rst"))
    assert len(sources) >= 6
    index = (html / "tutorials" / "index.html").read_text(encoding="utf-8")
    positions = [index.find(f'href="{p.stem}.html"') for p in sources]
    assert all(p >= 0 for p in positions) and positions == sorted(positions)
    for p in sources:
        page = (html / "tutorials" / f"{p.stem}.html").read_text(encoding="utf-8")
        assert "Exercises" in page and '<details class="solution">' in page, p.name
        n_ex = len(re.findall(r"^\d+\. ", p.read_text(encoding="utf-8").split("Exercises")[1],
                              re.M))
        assert n_ex >= 4, f"{p.name}: 2-3 exercises and their solutions expected"


def test_every_titled_example_is_in_the_gallery_with_a_notebook(html):
    titled = [p.stem for p in sorted((ROOT / "examples").glob("*.py"))
              if TITLED.match(p.read_text(encoding="utf-8"))]
    assert len(titled) >= 4
    notebooks = {p.stem for p in (html / "_downloads").rglob("*.ipynb")}
    for stem in titled:
        assert (html / "auto_examples" / f"{stem}.html").exists(), stem
        assert stem in notebooks, stem


def test_intersphinx_links_resolve_offline(html):
    page = (html / "tutorials" / "01_quarter_car.html").read_text(encoding="utf-8")
    assert "python-control.readthedocs.io/en/0.10.2/generated/control.StateSpace.html" in page
    api = (html / "api.html").read_text(encoding="utf-8")
    assert "numpy.org/doc/stable/reference/generated/numpy.ndarray.html" in api


def test_reproducing_page_embeds_the_report(html):
    page = (html / "reproducing.html").read_text(encoding="utf-8")
    for words in ("Table 2", "Fig. 2", "Fig. 3", "holds", "invariant"):
        assert words in page, words
    for img in ("figure2.png", "figure3.png", "frf.png", "modes.png"):
        assert img in page and (html / "_static" / "report" / img).exists(), img
