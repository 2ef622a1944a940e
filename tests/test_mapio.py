"""File output: atomic writes (halfcar_isd.atomic), ResponseMap CSV checks, ComparisonTable CSV."""

import errno
import hashlib
import io
import json
import os
import re
import stat

import numpy as np
import pytest

import halfcar_isd.atomic as atomic
from halfcar_isd.atomic import (
    AtomicBatch,
    atomic_open,
    atomic_path,
    check_writable_dir,
    write_text_atomic,
)
from halfcar_isd.compare import ComparisonTable
from halfcar_isd.sweep import ResponseMap, response_map
from halfcar_isd.vehicle import paper_model


def umask():
    m = os.umask(0o022)
    os.umask(m)
    return m


def listing(folder):
    return sorted(os.listdir(folder))


# -- atomic writes ---------------------------------------------------------------------------
def test_atomic_path_renames_a_complete_file(tmp_path):
    target = tmp_path / "v.txt"
    with atomic_path(target) as tmp:
        assert tmp.parent == tmp_path and tmp.name.startswith(".v.txt.")
        assert tmp.suffix == ".txt" and tmp.exists() and not target.exists()
        np.savetxt(tmp, [1.5, 2.5])
    assert np.loadtxt(target).tolist() == [1.5, 2.5]
    assert listing(tmp_path) == ["v.txt"]
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask()


def test_atomic_path_keeps_the_suffix_for_savefig(tmp_path):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(1, 1))
    with atomic_path(tmp_path / "f.png") as tmp:
        fig.savefig(tmp, dpi=20)
    plt.close(fig)
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert listing(tmp_path) == ["f.png"]


@pytest.mark.parametrize("exc", [OSError(errno.ENOSPC, "No space left on device"),
                                 KeyboardInterrupt()])
def test_atomic_path_error_keeps_the_old_file(tmp_path, exc):
    target = tmp_path / "v.txt"
    target.write_text("old, good\n")
    with pytest.raises(type(exc)):
        with atomic_path(target) as tmp:
            tmp.write_text("new, half")
            raise exc
    assert target.read_text() == "old, good\n" and listing(tmp_path) == ["v.txt"]


def test_atomic_open_fsync_failure_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "v.txt"
    target.write_text("old")

    def eio(fd):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(os, "fsync", eio)
    with pytest.raises(OSError, match="Input/output error"):
        write_text_atomic(target, "new")
    assert target.read_text() == "old" and listing(tmp_path) == ["v.txt"]


def test_atomic_open_and_write_text(tmp_path):
    target = tmp_path / "t.md"
    target.write_text("old")
    os.chmod(target, 0o600)
    write_text_atomic(target, "néw\n")
    assert target.read_text(encoding="utf-8") == "néw\n"
    assert stat.S_IMODE(target.stat().st_mode) == 0o600        # the replaced file's mode
    with atomic_open(tmp_path / "b.bin", "wb") as fh:
        fh.write(b"\x00\x01")
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"
    with pytest.raises(ValueError, match="mode must be"):
        with atomic_open(target, "a"):
            pass
    with pytest.raises(TypeError, match="text must be a str"):
        write_text_atomic(target, b"bytes")
    assert listing(tmp_path) == ["b.bin", "t.md"]


def test_atomic_path_refusals(tmp_path):
    with pytest.raises(IsADirectoryError):
        with atomic_path(tmp_path):
            pass
    with pytest.raises(FileNotFoundError):
        with atomic_path(tmp_path / "missing" / "x.txt"):
            pass
    with pytest.raises(ValueError, match="empty file name"):
        with atomic_path(""):
            pass
    with pytest.raises(TypeError):
        with atomic_path(3):
            pass
    assert listing(tmp_path) == []


def test_atomic_path_long_name(tmp_path):
    target = tmp_path / ("x" * 250 + ".csv")
    write_text_atomic(target, "1\n")
    assert target.read_text() == "1\n" and listing(tmp_path) == [target.name]


def test_batch_replaces_all_files_only_at_the_end(tmp_path):
    (tmp_path / "a.txt").write_text("old a")
    with AtomicBatch() as batch:
        batch.path(tmp_path / "a.txt").write_text("new a")
        batch.path(tmp_path / "b.txt").write_text("new b")
        assert (tmp_path / "a.txt").read_text() == "old a"
        assert not (tmp_path / "b.txt").exists()
        with pytest.raises(ValueError, match="already part of this batch"):
            batch.path(tmp_path / "a.txt")
    assert (tmp_path / "a.txt").read_text() == "new a"
    assert listing(tmp_path) == ["a.txt", "b.txt"]
    with pytest.raises(RuntimeError, match="already been committed"):
        batch.path(tmp_path / "c.txt")


def test_batch_error_touches_no_file(tmp_path):
    (tmp_path / "a.txt").write_text("old a")
    with pytest.raises(RuntimeError, match="half way"):
        with AtomicBatch() as batch:
            batch.path(tmp_path / "a.txt").write_text("new a")
            batch.path(tmp_path / "b.txt").write_text("new")
            raise RuntimeError("half way")
    assert listing(tmp_path) == ["a.txt"] and (tmp_path / "a.txt").read_text() == "old a"


def test_batch_commit_failure_removes_the_rest(tmp_path, monkeypatch):
    real = os.replace
    calls = []

    def second_fails(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise OSError(errno.EIO, "Input/output error")
        real(src, dst)

    monkeypatch.setattr(os, "replace", second_fails)
    batch = AtomicBatch()
    for name in ("a", "b", "c"):
        batch.path(tmp_path / name).write_text(name)
    with pytest.raises(OSError):
        batch.commit()
    assert listing(tmp_path) == ["a"]                 # renamed before the failure; no temp


def test_check_writable_dir(tmp_path):
    assert check_writable_dir(tmp_path / "x" / "y") == tmp_path / "x" / "y"
    assert listing(tmp_path / "x" / "y") == []
    (tmp_path / "f").write_text("")
    with pytest.raises(NotADirectoryError, match="exists and is not a folder"):
        check_writable_dir(tmp_path / "f")
    with pytest.raises(NotADirectoryError, match="cannot create the folder"):
        check_writable_dir(tmp_path / "f" / "sub")
    with pytest.raises(ValueError, match="empty"):
        check_writable_dir("")
    with pytest.raises(OSError, match="cannot create files in the folder /proc"):
        check_writable_dir("/proc")


def test_atomic_temp_names_are_hidden_and_distinct(tmp_path):
    names = {atomic._temp_name(tmp_path / "m.csv") for _ in range(50)}
    assert len(names) == 50
    assert all(re.fullmatch(r"\.m\.csv\.[0-9a-f]{12}\.tmp\.csv", n) for n in names)


# -- ResponseMap CSV -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def small_map():
    return response_map(paper_model, x=("k1", [20e3, 40e3, 60e3]), y=("b", [20.0, 120.0]),
                        fixed={"c": 1100.0})


def write(m, tmp_path, name="map.csv"):
    path = tmp_path / name
    m.to_csv(path)
    return path


def edit_meta(path, **changes):
    lines = path.read_text().split("\n")
    tag = "# halfcar_isd response map "
    meta = json.loads(lines[0][len(tag):])
    for k, v in changes.items():
        if v is KeyError:
            del meta[k]
        else:
            meta[k] = v
    lines[0] = tag + json.dumps(meta)
    path.write_text("\n".join(lines))


def edit_line(path, lineno, new):
    lines = path.read_text().split("\n")
    lines[lineno - 1] = new
    path.write_text("\n".join(lines))


def rejects(path, line, pattern):
    where = f"{path} line {line}: " if line else f"{path}: "
    with pytest.raises(ValueError, match=re.escape(where) + pattern):
        ResponseMap.from_csv(path)


def test_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(1)
    peak = rng.lognormal(size=(3, 4))
    peak[0, 0], peak[0, 1], peak[1, 2], peak[2, 3] = np.inf, 0.1 + 0.2, 5e-324, -0.0
    omega = rng.uniform(0, 50, size=(3, 4))
    omega[1, 1] = np.nan
    fixed = {"c": 1100, "kt": np.float64(2e5), "name": "isd", "flag": True, "none": None,
             "np_flag": np.bool_(False), "vec": np.array([1.0, 2.5]), "list": [1, 2, 3],
             "mat": np.arange(6.0).reshape(2, 3), "empty": np.zeros((0, 2)),
             "zero_d": np.array(7.25)}
    m = ResponseMap("k1", np.array([2e4, 3e4, 1 / 3, -0.0]), "b", np.array([20.0, 1e-300, 7.0]),
                    peak, omega, input="zr_f", output="tire_f", omega_min=0.5,
                    omega_max=np.float64(60.0), fixed=fixed)
    back = ResponseMap.from_csv(write(m, tmp_path))
    for name in ("x", "y", "peak", "omega_peak"):     # bit for bit (nan: the same nan)
        a, b = getattr(m, name), getattr(back, name)
        assert a.tobytes() == b.tobytes() or np.array_equal(a, b, equal_nan=True), name
    assert np.signbit(back.peak[2, 3]) and np.signbit(back.x[3])
    assert (back.x_name, back.y_name, back.input, back.output) == ("k1", "b", "zr_f", "tire_f")
    assert (back.omega_min, back.omega_max) == (0.5, 60.0)
    assert set(back.fixed) == set(fixed)
    for k in ("c", "kt", "zero_d"):
        assert type(back.fixed[k]) is float and back.fixed[k] == fixed[k]
    assert back.fixed["name"] == "isd" and back.fixed["none"] is None
    assert back.fixed["flag"] is True and back.fixed["np_flag"] is False
    for k in ("vec", "list", "mat", "empty"):
        a = back.fixed[k]
        assert isinstance(a, np.ndarray) and a.dtype == float
        np.testing.assert_array_equal(a, np.asarray(fixed[k], dtype=float))
        assert a.shape == np.shape(fixed[k])


def test_round_trip_of_a_computed_map(tmp_path, small_map):
    path = write(small_map, tmp_path)
    back = ResponseMap.from_csv(path)
    assert back.peak.tobytes() == small_map.peak.tobytes()
    assert back.omega_peak.tobytes() == small_map.omega_peak.tobytes()
    assert back.fixed == {"c": 1100.0}
    text = path.read_text()
    assert text.splitlines()[1] == "# k1,b,peak,omega_peak"
    assert '"version": 2' in text and '"rows": 6' in text
    body = "".join(line + "\n" for line in text.splitlines()[2:])
    assert f'"sha256": "{hashlib.sha256(body.encode()).hexdigest()}"' in text
    # written again from what was read: the same bytes
    assert write(back, tmp_path, "again.csv").read_bytes() == path.read_bytes()


def test_to_csv_to_an_open_file(tmp_path, small_map):
    buf = io.StringIO()
    small_map.to_csv(buf)
    (tmp_path / "m.csv").write_text(buf.getvalue())
    assert ResponseMap.from_csv(tmp_path / "m.csv").peak.tobytes() == small_map.peak.tobytes()


def test_to_csv_failure_keeps_the_old_file(tmp_path, small_map, monkeypatch):
    path = write(small_map, tmp_path)
    good = path.read_bytes()
    real_open = open

    class HalfWriter:
        def __init__(self, fh):
            self.fh = fh

        def write(self, text):
            self.fh.write(text[: len(text) // 2])
            raise OSError(errno.ENOSPC, "No space left on device")

        def __getattr__(self, name):
            return getattr(self.fh, name)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return self.fh.__exit__(*exc)

    monkeypatch.setattr(atomic, "open", lambda *a, **k: HalfWriter(real_open(*a, **k)),
                        raising=False)
    with pytest.raises(OSError, match="No space left"):
        small_map.to_csv(path)
    assert path.read_bytes() == good and listing(tmp_path) == ["map.csv"]


@pytest.mark.parametrize("change, pattern", [
    (dict(peak=np.zeros((3, 2))), r"peak has shape \(3, 2\)"),
    (dict(x=np.array([1.0, np.nan, 3.0])), "grid values x and y must be finite"),
    (dict(x_name="k,1"), "x_name must be a string without commas"),
    (dict(y_name="b\n"), "y_name must be a string without commas"),
    (dict(y_name="k1"), "x and y have the same name"),
    (dict(peak=np.ones((2, 3)) * 1j), "peak must be a 2-D array of real numbers"),
])
def test_to_csv_refuses_maps_it_cannot_write_exactly(tmp_path, small_map, change, pattern):
    from dataclasses import replace

    with pytest.raises(ValueError, match=pattern):
        replace(small_map, **change).to_csv(tmp_path / "m.csv")
    assert listing(tmp_path) == []


@pytest.mark.parametrize("value", [object(), 1 + 2j, ["a", "b"], {"nested": 1},
                                   [[1.0], [1.0, 2.0]]])
def test_to_csv_refuses_fixed_values_it_cannot_store(tmp_path, small_map, value):
    from dataclasses import replace

    with pytest.raises(TypeError, match=r"fixed\['strut'\]"):
        replace(small_map, fixed={"strut": value}).to_csv(tmp_path / "m.csv")
    assert listing(tmp_path) == []


# each corruption is refused with the file, the line and the reason
def test_swapped_nx_ny(tmp_path, small_map):
    path = write(small_map, tmp_path)             # nx = 3, ny = 2
    edit_meta(path, nx=2, ny=3)
    rejects(path, 5, r"x \(k1\) = 60000 does not match the grid \(expected 20000, as in line 3\);"
                     r" are nx = 2 and ny = 3 in line 1 right\?")


@pytest.mark.parametrize("nx, ny", [(6, 1), (1, 6)])
def test_other_factorisations_of_the_row_count(tmp_path, small_map, nx, ny):
    path = write(small_map, tmp_path)
    edit_meta(path, nx=nx, ny=ny)
    with pytest.raises(ValueError, match=re.escape(f"{path} line ") + r"\d+: [xy] \(.*does not "
                                         r"match the grid"):
        ResponseMap.from_csv(path)


def test_edited_x_coordinate(tmp_path, small_map):
    path = write(small_map, tmp_path)
    row = path.read_text().split("\n")[6].split(",")      # line 7 is row 4: x[1], y[1]
    row[0] = "3e4"
    edit_line(path, 7, ",".join(row))
    rejects(path, 7, r"x \(k1\) = 3e4 does not match the grid \(expected 40000, as in line 4\)")


def test_edited_y_coordinate(tmp_path, small_map):
    path = write(small_map, tmp_path)
    row = path.read_text().split("\n")[7].split(",")      # line 8: x[2], y[1] = 120
    row[1] = "121"
    edit_line(path, 8, ",".join(row))
    rejects(path, 8, r"y \(b\) = 121 does not match the grid \(expected 120, as in line 6\)")


def test_edited_first_block_x_shows_in_a_later_block(tmp_path, small_map):
    path = write(small_map, tmp_path)
    row = path.read_text().split("\n")[3].split(",")      # line 4: x[1] of the first block
    row[0] = "40001"
    edit_line(path, 4, ",".join(row))
    rejects(path, 7, r"x \(k1\) = 40000 does not match the grid \(expected 40001")


def test_non_finite_coordinate(tmp_path, small_map):
    path = write(small_map, tmp_path)
    row = path.read_text().split("\n")[2].split(",")
    row[1] = "nan"
    edit_line(path, 3, ",".join(row))
    rejects(path, 3, r"y \(b\) = nan is not finite")


def test_edited_peak_fails_the_checksum(tmp_path, small_map):
    path = write(small_map, tmp_path)
    row = path.read_text().split("\n")[4].split(",")
    row[2] = repr(float(row[2]) * 1.01)
    edit_line(path, 5, ",".join(row))
    rejects(path, 1, "the data lines 3-8 do not have the SHA-256 of the metadata")


@pytest.mark.parametrize("cut", [1, 2, 3, 5])
def test_cut_inside_the_last_number(tmp_path, small_map, cut):
    # cut 1 leaves e.g. "4.123" of "4.1234" (still a number: the checksum catches it);
    # deeper cuts leave "1.2e"-like text, a missing field or a missing separator
    path = write(small_map, tmp_path)
    text = path.read_text()
    path.write_text(text[: len(text) - 1 - cut])            # -1: the final newline
    with pytest.raises(ValueError, match=re.escape(f"{path} line 8: ")):
        ResponseMap.from_csv(path)


def test_cut_at_the_final_newline_or_after_an_edit(tmp_path, small_map):
    path = write(small_map, tmp_path)
    text = path.read_text()
    path.write_text(text[:-1])                     # the data are complete: accepted
    assert ResponseMap.from_csv(path).peak.tobytes() == small_map.peak.tobytes()
    path.write_text(text[:-2] + "\n")              # the last digit is gone, newline kept
    rejects(path, 1, "the data lines 3-8 do not have the SHA-256 of the metadata")
    path.write_text(text[:-2])
    rejects(path, 8, "the file ends inside this line .*: it was cut short")


def test_truncated_exponent_and_missing_field(tmp_path):
    m = ResponseMap("c", np.array([1.0, 2.0]), "b", np.array([5.0]),
                    np.array([[1.25e-4, 2.5e-4]]), np.array([[3.0, 4.5e1]]))
    path = write(m, tmp_path)
    lines = path.read_text().split("\n")
    assert lines[3] == "2,5,0.00025000000000000001,45"
    edit_line(path, 4, "2,5,2.5e-4,4.5e")
    rejects(path, 4, r"omega_peak = '4.5e' is not a number")
    edit_line(path, 4, "2,5,0.00025000000000000001")
    rejects(path, 4, r"3 fields '2,5,0.00025000000000000001'; expected 4 \(c,b,peak,omega_peak\)")
    edit_line(path, 4, "2,5,0.00025000000000000001,45,1")
    rejects(path, 4, "5 fields")
    edit_line(path, 4, "2,5,,45")
    rejects(path, 4, "peak = '' is not a number")
    edit_line(path, 4, "2,5,1_0,45")
    rejects(path, 4, "peak = '1_0' is not a number")
    edit_line(path, 4, "")
    rejects(path, 4, "1 field ''")


def test_missing_and_extra_rows(tmp_path, small_map):
    path = write(small_map, tmp_path)
    lines = path.read_text().split("\n")
    path.write_text("\n".join(lines[:-2]) + "\n")       # the last data row is gone
    rejects(path, 8, r"the file ends after 5 data rows; nx \* ny = 3 \* 2 = 6 \(file cut short\?\)")
    path.write_text("\n".join(lines[:2]) + "\n")
    rejects(path, 3, "the file ends after 0 data rows")
    path.write_text("\n".join(lines[:-1] + [lines[-2]]) + "\n")
    rejects(path, 9, r"more than nx \* ny = 3 \* 2 = 6 data rows")
    path.write_text(lines[0] + "\n")
    rejects(path, 2, "expected the column line '# k1,b,peak,omega_peak'; got 'end of file'")


@pytest.mark.parametrize("key", ["x_name", "y_name", "nx", "ny", "input", "output", "omega_min",
                                 "omega_max", "fixed", "rows", "sha256"])
def test_missing_key(tmp_path, small_map, key):
    path = write(small_map, tmp_path)
    edit_meta(path, **{key: KeyError})
    rejects(path, 1, f"the metadata has no '{key}'")


@pytest.mark.parametrize("key, value, what", [
    ("nx", -3, "a positive integer"), ("nx", 0, "a positive integer"),
    ("ny", 2.0, "a positive integer"), ("ny", "2", "a positive integer"),
    ("nx", True, "a positive integer"), ("rows", None, "a positive integer"),
    ("x_name", 3, "a string"), ("input", None, "a string"),
    ("omega_max", "50", "a number"), ("omega_min", False, "a number"),
    ("fixed", [], "a JSON object"), ("sha256", 0, "a hex string"),
])
def test_wrong_key_types(tmp_path, small_map, key, value, what):
    path = write(small_map, tmp_path)
    edit_meta(path, **{key: value})
    rejects(path, 1, f"{key} must be {what}; got {re.escape(repr(value))}")


def test_inconsistent_metadata(tmp_path, small_map):
    path = write(small_map, tmp_path)
    edit_meta(path, rows=5)
    rejects(path, 1, r"rows = 5 but nx \* ny = 3 \* 2 = 6")
    path = write(small_map, tmp_path)
    edit_meta(path, y_name="k1")
    rejects(path, 1, "x_name and y_name are both 'k1'")
    path = write(small_map, tmp_path)
    edit_meta(path, x_name="k2")
    rejects(path, 2, "expected the column line '# k2,b,peak,omega_peak'; got '# k1,b,peak,omega")
    for version in (3, "2", None):
        path = write(small_map, tmp_path)
        edit_meta(path, version=version)
        rejects(path, 1, f"unsupported response-map CSV version {re.escape(repr(version))}")
    path = write(small_map, tmp_path)
    edit_meta(path, fixed={"c": [1.0, 2.0]})
    rejects(path, 1, r"fixed\['c'\] = \[1.0, 2.0\] is not a stored value")
    edit_meta(path, fixed={"c": {"type": "array", "shape": [3], "data": [1.0, 2.0]}})
    rejects(path, 1, r"fixed\['c'\] is not a valid stored array")


def test_not_a_map(tmp_path):
    path = tmp_path / "other.csv"
    path.write_text("a,b\n1,2\n")
    rejects(path, None, "not a halfcar_isd response-map CSV")
    path.write_text("")
    rejects(path, None, "not a halfcar_isd response-map CSV")
    path.write_bytes(b"\xff\xfe\x00garbage")
    rejects(path, None, r"not a halfcar_isd response-map CSV \(not UTF-8")
    path.write_text('# halfcar_isd response map {"version": 2,\n')
    rejects(path, 1, "the metadata is not valid JSON")
    path.write_text("# halfcar_isd response map [2]\n")
    rejects(path, 1, "the metadata must be a JSON object")


# version 1 (before checksums): still read, with the structural checks
def write_v1(m, path, fixed):
    meta = {"version": 1, "x_name": m.x_name, "y_name": m.y_name, "nx": len(m.x),
            "ny": len(m.y), "input": m.input, "output": m.output, "omega_min": m.omega_min,
            "omega_max": m.omega_max, "fixed": fixed}
    X, Y = np.meshgrid(m.x, m.y)
    data = np.column_stack([X.ravel(), Y.ravel(), m.peak.ravel(), m.omega_peak.ravel()])
    header = (f"halfcar_isd response map {json.dumps(meta)}\n"
              f"{m.x_name},{m.y_name},peak,omega_peak")
    np.savetxt(path, data, delimiter=",", fmt="%.17g", header=header, comments="# ")


def test_version_1_files(tmp_path, small_map):
    path = tmp_path / "v1.csv"
    write_v1(small_map, path, {"c": 1100, "name": "isd", "arr": "array([1., 2.])"})
    back = ResponseMap.from_csv(path)
    assert back.peak.tobytes() == small_map.peak.tobytes()
    assert back.fixed == {"c": 1100.0, "name": "isd", "arr": "array([1., 2.])"}
    assert type(back.fixed["c"]) is float
    text = path.read_text()
    path.write_text(text[:-3] + "e\n")                    # "...1.2e"-like: refused
    rejects(path, 8, "omega_peak = '.*e' is not a number")
    write_v1(small_map, path, {})
    edit_meta(path, nx=2, ny=3)
    rejects(path, 5, r"x \(k1\) = 60000 does not match the grid")
    write_v1(small_map, path, {"c": {"type": "array", "shape": [1], "data": [1.0]}})
    rejects(path, 1, r"fixed\['c'\] = .* is not a stored value")


# -- ComparisonTable CSV ---------------------------------------------------------------------
def table(metrics=("body_acc", "tire_f")):
    ex = {"ISD": {"body_acc": 1.0, "tire_f": 2.0}, "conv": {"body_acc": 1.25, "tire_f": 2.5}}
    return ComparisonTable(["ISD", "conv"], "conv", list(metrics), ex, None,
                           {"body_acc": "m/s^2", "tire_f": "N"}, "test")


def test_comparison_table_csv_is_atomic(tmp_path, monkeypatch):
    path = tmp_path / "t.csv"
    table().to_csv(path)
    good = path.read_bytes()
    lines = good.decode().splitlines()
    assert lines[0] == "metric,unit,ISD exact,conv exact,ISD vs conv exact (%)"
    assert lines[1] == "body_acc,m/s^2,1.0,1.25,-20.0" and len(lines) == 3

    def eio(fd):
        raise OSError(errno.EIO, "Input/output error")

    monkeypatch.setattr(os, "fsync", eio)
    with pytest.raises(OSError):
        table(["tire_f"]).to_csv(path)
    assert path.read_bytes() == good and listing(tmp_path) == ["t.csv"]


def test_comparison_table_csv_without_metrics(tmp_path):
    table([]).to_csv(tmp_path / "t.csv")
    assert (tmp_path / "t.csv").read_bytes() == b"metric,unit\r\n"
