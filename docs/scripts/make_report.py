"""Refresh the report embedded in docs/reproducing.rst from a fresh reproduction run.

Runs ``halfcar-isd reproduce`` (the same code, default options) into a temporary folder,
copies its figures, tables and manifest to ``docs/_static/report/`` and converts
``report.md`` to ``docs/_generated/report.rst.inc`` (included by reproducing.rst)::

    OPENBLAS_NUM_THREADS=1 MPLBACKEND=Agg python docs/scripts/make_report.py
"""

import pathlib
import shutil
import sys
import tempfile

from halfcar_isd import cli
from halfcar_isd.paper.markup import markdown_to_rst

DOCS = pathlib.Path(__file__).resolve().parents[1]
KEEP = (".png", ".md", ".csv", ".json")


def main():
    with tempfile.TemporaryDirectory() as tmp:
        status = cli.main(["reproduce", "--out", tmp, "--quiet"])
        if status:
            sys.exit(status)
        static = DOCS / "_static" / "report"
        static.mkdir(parents=True, exist_ok=True)
        for f in sorted(pathlib.Path(tmp).iterdir()):
            if f.suffix in KEEP and f.name not in ("frf.csv", "figure2_map1.csv",
                                                   "figure2_map2.csv"):
                shutil.copy2(f, static / f.name)
        md = (pathlib.Path(tmp) / "report.md").read_text(encoding="utf-8")
    gen = DOCS / "_generated"
    gen.mkdir(exist_ok=True)
    (gen / "report.rst.inc").write_text(markdown_to_rst(md, "/_static/report"),
                                        encoding="utf-8")
    print(f"wrote {static} and {gen / 'report.rst.inc'}")


if __name__ == "__main__":
    main()
