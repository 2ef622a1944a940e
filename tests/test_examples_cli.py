"""The examples and the command line run end to end."""

import pathlib
import runpy
import subprocess
import sys

import pytest

import halfcar_isd as hc

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("script", sorted((ROOT / "examples").glob("*.py")), ids=lambda p: p.name)
def test_example_runs(script, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    runpy.run_path(str(script), run_name="__main__")
    assert capsys.readouterr().out.strip()


def test_cli_modes():
    out = subprocess.run([sys.executable, "-m", "halfcar_isd", "modes"], capture_output=True,
                         text=True, check=True).stdout
    assert "Modes of paper_model('isd')" in out and "f_n [Hz]" in out


def test_cli_help():
    out = subprocess.run([sys.executable, "-m", "halfcar_isd", "--help"], capture_output=True,
                         text=True, check=True).stdout
    assert "reproduce" in out


def test_cli_reproduce_writes_artefacts(tmp_path):
    out = subprocess.run([sys.executable, "-m", "halfcar_isd", "reproduce", "--out",
                          str(tmp_path)], capture_output=True, text=True, check=True).stdout
    assert "Table 2" in out and "red. %" in out
    assert (tmp_path / "table2.md").read_text().count("| body acceleration") >= 4
    assert (tmp_path / "figure3.png").stat().st_size > 10_000
    assert "Fig. 2 map 1 (k1 x b, 101x101" in out
    for name in ("figure2.png", "figure2_log_contour.png"):
        assert (tmp_path / name).stat().st_size > 10_000
    m1 = hc.ResponseMap.from_csv(tmp_path / "figure2_map1.csv")
    assert m1.shape == (101, 101) and m1.x_name == "k1" and m1.y_name == "b"
