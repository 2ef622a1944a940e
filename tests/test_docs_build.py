"""The Sphinx user guide builds without warnings (autodoc of every documented object)."""

import pathlib

import pytest

sphinx_cmd = pytest.importorskip("sphinx.cmd.build")
pytest.importorskip("numpydoc")

DOCS = pathlib.Path(__file__).resolve().parents[1] / "docs"


def test_docs_build_without_warnings(tmp_path):
    status = sphinx_cmd.build_main(["-W", "-q", "-b", "html", "-d", str(tmp_path / "doctrees"),
                                    str(DOCS), str(tmp_path / "html")])
    assert status == 0
    for page in ("modelling", "frequency_maps", "road_responses", "api"):
        assert (tmp_path / "html" / f"{page}.html").exists()
