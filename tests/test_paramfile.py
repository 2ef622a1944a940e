"""TOML parameter files and the safe strut-expression parser."""

import pickle

import numpy as np
import pytest

import halfcar_isd as hc
from halfcar_isd.paramfile import ParamFileError, load_params, paper_setup, parse_strut

PAPER_STRUT = "Spring(22e3) | ((Spring(10e3) | Damper(1100)) + Inerter(220))"


def test_paper_toml_is_table1():
    s = paper_setup()
    assert s.params == hc.HalfCarParams()
    assert s.front == s.rear == hc.paper_isd()
    a, b = s.model().matrices(), hc.paper_model().matrices()
    for f in ("M", "C", "K"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))


def test_expression_equals_the_api():
    assert parse_strut(PAPER_STRUT) == hc.paper_isd()
    assert parse_strut("Tire(2e5, c=10) + Spring(k=1)") == hc.Tire(2e5, 10) + hc.Spring(1)
    assert parse_strut("conventional_rigid(k1=2e4)") == hc.conventional_rigid(k1=2e4)


@pytest.mark.parametrize("text, match", [
    ("__import__('os').system('echo hi')", "unknown element"),
    ("open('/etc/passwd')", "unknown element 'open'"),
    ("Spring(1).__class__", "Attribute is not allowed"),
    ("Spring(1) * 2", "operator Mult is not allowed"),
    ("Spring(1) - Damper(1)", "operator Sub is not allowed"),
    ("Spring(x)", "only numbers may be arguments"),
    ("Spring('1')", "only numbers may be arguments"),
    ("Spring(True)", "only numbers may be arguments"),
    ("Spring(**{'k': 1})", "'\\*\\*' is not allowed"),
    ("Spring(-1)", "stiffness k must be >= 0 N/m; got -1"),
    ("Spring(1, 2)", "Spring"),
    ("[Spring(1)]", "List is not allowed"),
    ("Spring(1) |", "syntax error"),
    ("1", "Constant is not allowed"),
])
def test_unsafe_or_bad_expressions_are_refused(text, match):
    with pytest.raises(ParamFileError, match=match):
        parse_strut(text, "car.toml [front] strut")


def _write(tmp_path, text, name="car.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_file_with_expression_and_layout(tmp_path):
    p = _write(tmp_path, f'[vehicle]\nms = 800\n[front]\nstrut = "{PAPER_STRUT}"\n'
                         '[rear]\nlayout = "conventional"\nk1 = 25e3\nc = 900\n')
    s = load_params(p)
    assert s.params.ms == 800.0 and s.params.js == 1093.75
    assert s.front == hc.paper_isd() and s.rear == hc.conventional(25e3, 900)
    assert s.front_layout is None and s.rear_layout[0] == "conventional"
    with pytest.raises(ParamFileError, match=r"\[front\]: layout 'isd' takes its values"):
        s.layout_model("isd")
    assert s.model().name == "file"


def test_rear_defaults_to_front_and_builder_broadcasts(tmp_path):
    s = load_params(_write(tmp_path, '[front]\nlayout = "isd"\nk1 = 30e3\nb = 100\n'))
    assert s.rear == s.front == hc.paper_isd(k1=30e3, b=100)
    build = s.builder("isd")
    m = hc.response_map(build, x=("c", [500.0, 1500.0]), y=("b", [50.0, 200.0]))
    ref = hc.response_map(hc.paper_model, x=("c", [500.0, 1500.0]), y=("b", [50.0, 200.0]),
                          fixed={"k1": 30e3})
    np.testing.assert_allclose(m.peak, ref.peak, rtol=1e-10)
    assert pickle.loads(pickle.dumps(build))(c=800.0).front == hc.paper_isd(k1=30e3, c=800.0,
                                                                             b=100)


@pytest.mark.parametrize("text, match", [
    ("[vehicle]\nms = -1\n[front]\nlayout='isd'\n",
     r"car.toml \[vehicle\] ms: sprung mass ms must be > 0 kg; got -1"),
    ("[vehicle]\nmass = 1\n[front]\nlayout='isd'\n", r"car.toml \[vehicle\] mass: unknown field"),
    ("[vehicle]\nms = 'heavy'\n[front]\nlayout='isd'\n",
     r"car.toml \[vehicle\] ms must be a finite number"),
    ("[front]\nlayout = 'isd'\nk3 = 1\n", r"car.toml \[front\] k3: layout 'isd' has no value"),
    ("[front]\nlayout = 'isd'\nc = -5\n", r"car.toml \[front\] c: damping c must be >= 0 N s/m"),
    ("[front]\nlayout = 'magic'\n", r"car.toml \[front\] layout: unknown layout 'magic'"),
    ("[front]\nstrut = 'Spring(1)'\nk1 = 2\n", r"cannot be combined with k1"),
    ("[front]\n", r"car.toml \[front\]: give either layout"),
    ("[vehicle]\nms = 700\n", r"car.toml: no \[front\] table"),
    ("[wheels]\n[front]\nlayout='isd'\n", r"car.toml: unknown table 'wheels'"),
    ("[front\nlayout = 'isd'\n", r"car.toml: not valid TOML"),
    ("[front]\nstrut = 'eval(1)'\n", r"car.toml \[front\] strut: unknown element 'eval'"),
])
def test_file_errors_name_file_table_and_key(tmp_path, text, match):
    p = _write(tmp_path, text)
    with pytest.raises(ParamFileError, match=match.replace("car.toml", str(p).replace(".", r"\."))):
        load_params(p)


def test_unreadable_file(tmp_path):
    with pytest.raises(ParamFileError, match="cannot read the file"):
        load_params(tmp_path / "missing.toml")
    (tmp_path / "bin.toml").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ParamFileError, match="not valid TOML"):
        load_params(tmp_path / "bin.toml")
