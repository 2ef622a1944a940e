"""The reproduction report: numbers from the run, cross-checked against independent paths."""

import hashlib
import json
import re
import warnings

import numpy as np
import pytest

import halfcar_isd as hc
from halfcar_isd._base.atomic import AtomicBatch
from halfcar_isd.paper import report
from halfcar_isd.vehicles.paramfile import paper_setup

ROADS = (hc.ISORoad("B"), hc.WhiteNoiseRoad(0.01, 0.01))


@pytest.fixture(scope="module")
def rep():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return report.run(grid=7, roads=ROADS, duration=6.0, progress=False)


@pytest.fixture(scope="module")
def folder(rep, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    with AtomicBatch() as batch:
        digests = report.write(rep, out, batch)
    return out, digests


def test_all_files_and_manifest(folder):
    out, digests = folder
    assert sorted(p.name for p in out.iterdir()) == sorted(report.ARTEFACTS)
    man = json.loads((out / "manifest.json").read_text())
    names = [f["name"] for f in man["files"]]
    assert sorted(names) == sorted(set(report.ARTEFACTS) - {"manifest.json"})
    for f in man["files"]:
        data = (out / f["name"]).read_bytes()
        assert hashlib.sha256(data).hexdigest() == f["sha256"] == digests[f["name"]]
        assert len(data) == f["bytes"]
    assert man["versions"]["control"] and man["versions"]["numpy"]
    assert man["options"]["grid"] == 7 and man["options"]["conventional"] == "both"


def test_report_html_is_self_contained(folder):
    out, _ = folder
    page = (out / "report.html").read_text(encoding="utf-8")
    srcs = re.findall(r'<img[^>]* src="([^"]+)"', page)
    assert len(srcs) >= 5 and all(s.startswith("data:image/png;base64,") for s in srcs)
    assert "<table>" in page and "---" not in re.sub(r"<[^>]+>", "", page).split("Contents")[0]
    assert 'href="http' not in page and "<script" not in page


def test_report_sections_and_numbers_from_the_run(rep, folder):
    out, _ = folder
    md = (out / "report.md").read_text(encoding="utf-8")
    toc = report.report_toc(rep)
    assert toc[0].startswith("Table 1") and any("Fig. 2" in t for t in toc)
    for i, title in enumerate(toc, start=1):
        assert f"## {i}. {title}" in md
    m1, _ = rep.maps
    best = m1.argmin()
    assert f"{best['peak']:.4g}" in md                   # the map's own minimum
    for c in rep.claims:
        assert c.verdict in md and c.verdict in ("holds", "does not hold", "undecided")


def test_claims_use_exact_peaks(rep):
    first = rep.claims[0]
    p20, _ = hc.frf_peak(hc.paper_model(b=20.0), "F_s", "zs", 50.0)
    p220, _ = hc.frf_peak(hc.paper_model(b=220.0), "F_s", "zs", 50.0)
    assert f"{p20:.4g}" in first.evidence and f"{p220:.4g}" in first.evidence
    assert first.holds is (100 * (p20 - p220) / p20 > report.SIGNIFICANT)
    table2 = [c for c in rep.claims if "Table 2" in c.source]
    assert len(table2) == 4


def test_invariant_points_against_theory(rep):
    # Table 1 has js = ms lf lr and equal wheel hop: every invariance is exact
    for row in rep.invariants:
        assert row["exact"]
        for name, v in row["values"].items():
            np.testing.assert_allclose(v, row["theory"], rtol=1e-8, err_msg=name)
    # coupled axles (js != ms lf lr): the accelerations stay invariant (kt_f/ms and
    # kt_f lf/js), the deflection does not -- the values are computed, not assumed
    s = paper_setup()
    coupled = type(s)(s.params.replace(js=1500.0), s.front, s.rear, s.front_layout,
                      s.rear_layout)
    rows = {r["output"]: r for r in report._invariants(
        coupled, report._models(coupled, ("conventional", "conventional_rigid")))}
    for out in ("body_acc", "pitch_acc"):
        assert rows[out]["exact"]
        for v in rows[out]["values"].values():
            np.testing.assert_allclose(v, rows[out]["theory"], rtol=1e-8)
    np.testing.assert_allclose(rows["pitch_acc"]["theory"], 200e3 * 1.25 / 1500.0)
    assert not rows["defl_f"]["exact"] and rows["defl_f"]["spread"] > 1e-3


def test_frf_against_direct_solve(rep):
    d = rep.frf["ISD"]
    w = d["omega"][::97]
    direct = np.abs(hc.paper_model().matrices().frf(w, "zr_f", "body_acc")[:, 0, 0])
    np.testing.assert_allclose(d["body_acc"][::97], direct, rtol=1e-7)


def test_table2_and_figure3_agree(rep):
    road, conv = rep.fig3_road, rep.fig3_conventional
    sim = rep.table.values(road, conv, "simulated")
    for name in ("ISD", conv):
        for m, v in rep.figures["figure3"].rms[name].items():
            assert v == pytest.approx(sim[name][m], rel=1e-12)


def test_modes_csv_against_modes(folder):
    out, _ = folder
    lines = (out / "modes.csv").read_text().splitlines()
    assert lines[0] == "model,mode,frequency_hz,damping_ratio,dominant"
    isd = [r.split(",") for r in lines[1:] if r.startswith("ISD,")]
    md = hc.modes(hc.paper_model())
    np.testing.assert_allclose([float(r[2]) for r in isd], md.frequency, rtol=1e-12)


def test_markdown_converters():
    md = ("# T\n\n## Contents\n\n1. [A](#a)\n\n## 1. A\n\ntext with `a | b` and |x| and "
          "**bold**\n\n| h1 | h2 |\n|---|---:|\n| -1.5 | +2 |\n\n![cap](f.png)\n")
    rst = report.markdown_to_rst(md, "/img")
    assert "1. A\n~~~~" in rst and "Contents" not in rst
    assert "1. A\n----" in report.markdown_to_rst(md, "/img", underline="-")
    assert "``a | b``" in rst and "\\|x\\|" in rst and "**bold**" in rst
    assert "\\-1.5" in rst and "\\+2" in rst and ".. figure:: /img/f.png" in rst
    page = report.markdown_to_html(md, {"f.png": b"\x89PNG"})
    assert "data:image/png;base64,iVBORw==" in page and "<td>-1.5</td>" in page
    assert "<code>a | b</code>" in page and page.count("<tr>") == 2


def test_run_validates_options():
    with pytest.raises(ValueError, match="conventional must be one of"):
        report.run(conventional="passive")
    with pytest.raises(ValueError, match="grid must be an integer >= 2"):
        report.run(grid=1)
    s = paper_setup()
    expr = type(s)(s.params, s.front, s.rear, None, None, source="car.toml")
    with pytest.raises(ValueError, match=r'car\.toml: reproduce needs \[front\] and \[rear\] '
                                         r'given as layout = "isd"'):
        report.run(expr)
