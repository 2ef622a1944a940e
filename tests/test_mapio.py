"""File output: atomic writes (``halfcar_isd._base.atomic``), map and comparison CSV checks."""

import errno
import hashlib
import io
import json
import os
import re
import stat

import numpy as np
import pytest

import halfcar_isd._base.atomic as atomic
from halfcar_isd._base.atomic import (
    AtomicBatch,
    FileTooLargeError,
    NotRegularFileError,
    atomic_open,
    atomic_path,
    check_target,
    check_writable_dir,
    read_regular,
    write_text_atomic,
)
from halfcar_isd.analysis.comparison import ComparisonTable
from halfcar_isd.analysis.sweep import ResponseMap, response_map
from halfcar_isd.vehicles.cars import paper_model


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


# -- only regular files are replaced (issue 16, section 3 item 5) -------------------------------
def test_symlink_is_written_through_and_kept(tmp_path, small_map):
    real = tmp_path / "data" / "real.csv"
    real.parent.mkdir()
    real.write_text("old\n")
    os.chmod(real, 0o640)
    link = tmp_path / "link.csv"
    os.symlink(os.path.join("data", "real.csv"), link)         # relative, as users make them
    small_map.to_csv(link)
    assert link.is_symlink() and os.readlink(link) == os.path.join("data", "real.csv")
    assert ResponseMap.from_csv(real).peak.tobytes() == small_map.peak.tobytes()
    assert stat.S_IMODE(real.stat().st_mode) == 0o640        # the target's mode kept
    assert listing(tmp_path) == ["data", "link.csv"] and listing(real.parent) == ["real.csv"]


def test_symlink_chain_and_batch(tmp_path):
    real = tmp_path / "real.txt"
    real.write_text("old")
    os.symlink(real, tmp_path / "a")
    os.symlink(tmp_path / "a", tmp_path / "b")
    write_text_atomic(tmp_path / "b", "new")
    assert real.read_text() == "new" and (tmp_path / "a").is_symlink()
    with AtomicBatch() as batch:
        batch.path(tmp_path / "b").write_text("newer")
        with pytest.raises(ValueError, match="already part of this batch"):
            batch.path(real)                                   # the same file by another name
    assert real.read_text() == "newer" and (tmp_path / "b").is_symlink()
    assert check_target(tmp_path / "b") == real


def test_dangling_symlink_creates_its_target(tmp_path):
    link = tmp_path / "link.txt"
    os.symlink("made.txt", link)
    write_text_atomic(link, "made\n")
    assert link.is_symlink() and (tmp_path / "made.txt").read_text() == "made\n"
    os.symlink(tmp_path / "missing" / "x.txt", tmp_path / "nowhere")
    with pytest.raises(FileNotFoundError):                      # its folder does not exist
        write_text_atomic(tmp_path / "nowhere", "x")
    assert listing(tmp_path) == ["link.txt", "made.txt", "nowhere"]


def test_symlink_loop_is_an_error(tmp_path):
    os.symlink("loop2", tmp_path / "loop1")
    os.symlink("loop1", tmp_path / "loop2")
    with pytest.raises(OSError):
        write_text_atomic(tmp_path / "loop1", "x")
    assert listing(tmp_path) == ["loop1", "loop2"]


def test_fifo_is_refused_without_blocking(tmp_path, small_map):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)                              # no reader: opening it to write would block
    with pytest.raises(NotRegularFileError, match=re.escape(f"{fifo} is a pipe (FIFO), not a "
                                                            "regular file")):
        small_map.to_csv(fifo)
    with pytest.raises(NotRegularFileError):
        write_text_atomic(fifo, "x")
    with pytest.raises(NotRegularFileError):
        AtomicBatch().path(fifo)
    os.symlink(fifo, tmp_path / "to_pipe")
    with pytest.raises(NotRegularFileError, match="to_pipe is a pipe"):
        small_map.to_csv(tmp_path / "to_pipe")
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert listing(tmp_path) == ["pipe.csv", "to_pipe"]


def test_devices_are_refused(tmp_path, small_map):
    # a link to /dev/null: refused (nothing is written to /dev/null, and it is not replaced)
    os.symlink(os.devnull, tmp_path / "null.csv")
    with pytest.raises(NotRegularFileError, match=r"null\.csv is a character device"):
        small_map.to_csv(tmp_path / "null.csv")
    assert os.path.islink(tmp_path / "null.csv")
    assert stat.S_ISCHR(os.stat(os.devnull).st_mode)
    assert listing(tmp_path) == ["null.csv"]


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0,
                    reason="making a device node needs root")
def test_device_node_is_refused_not_replaced(tmp_path, small_map):
    node = tmp_path / "full"                     # a private copy of /dev/full (1, 7)
    os.mknod(node, stat.S_IFCHR | 0o600, os.makedev(1, 7))
    with pytest.raises(NotRegularFileError, match="full is a character device"):
        small_map.to_csv(node)
    with AtomicBatch() as batch:
        with pytest.raises(NotRegularFileError):
            batch.path(node)
    assert stat.S_ISCHR(os.lstat(node).st_mode) and listing(tmp_path) == ["full"]


@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="needs /proc")
def test_proc_fd_links(tmp_path, small_map):
    r, w = os.pipe()
    try:
        with pytest.raises(NotRegularFileError, match=f"/proc/self/fd/{w} is a pipe"):
            small_map.to_csv(f"/proc/self/fd/{w}")
    finally:
        os.close(r)
        os.close(w)
    # an open regular file: written through to it, by its real name
    target = tmp_path / "open.csv"
    target.write_text("old")
    with open(target) as fh:
        small_map.to_csv(f"/proc/self/fd/{fh.fileno()}")
    assert ResponseMap.from_csv(target).shape == small_map.shape
    # an open file that was deleted: its name says nothing, so nothing is written
    gone = tmp_path / "gone.csv"
    gone.write_text("old")
    with open(gone) as fh:
        os.remove(gone)
        with pytest.raises(NotRegularFileError, match="cannot tell which file it names"):
            small_map.to_csv(f"/proc/self/fd/{fh.fileno()}")
    assert listing(tmp_path) == ["open.csv"]


def test_target_that_becomes_a_fifo_before_the_rename_is_kept(tmp_path):
    target = tmp_path / "t.txt"
    with pytest.raises(NotRegularFileError, match="it changed while the new file was written"):
        with atomic_path(target) as tmp:
            tmp.write_text("new")
            os.mkfifo(target)
    assert stat.S_ISFIFO(os.lstat(target).st_mode) and listing(tmp_path) == ["t.txt"]
    other = tmp_path / "o.txt"
    batch = AtomicBatch()
    batch.path(other).write_text("new")
    os.mkfifo(other)
    with pytest.raises(NotRegularFileError):
        batch.commit()
    assert stat.S_ISFIFO(os.lstat(other).st_mode) and listing(tmp_path) == ["o.txt", "t.txt"]


def test_check_target_names(tmp_path):
    with pytest.raises(ValueError, match="contains a NUL character"):
        check_target(str(tmp_path / "a\0b"))
    with pytest.raises(IsADirectoryError):
        check_target(tmp_path)
    assert check_target(tmp_path / "new.txt") == tmp_path / "new.txt"


def test_read_regular_refuses_pipes_devices_and_large_files(tmp_path):
    f = tmp_path / "f.txt"
    f.write_bytes(b"12345")
    assert read_regular(f, 5) == b"12345"
    with pytest.raises(FileTooLargeError, match="5 bytes; a file is at most 4 bytes"):
        read_regular(f, 4)
    os.mkfifo(tmp_path / "p")
    with pytest.raises(NotRegularFileError, match="is a pipe"):
        read_regular(tmp_path / "p", 10)
    for dev in ("/dev/zero", "/dev/urandom"):
        if os.path.exists(dev):
            with pytest.raises(NotRegularFileError, match="is a character device"):
                read_regular(dev, 10)
    with pytest.raises(IsADirectoryError):
        read_regular(tmp_path, 10)
    with pytest.raises(FileNotFoundError):
        read_regular(tmp_path / "missing", 10)


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs /proc")
def test_read_regular_caps_files_that_report_no_size():
    assert os.stat("/proc/self/status").st_size == 0            # a pseudo-file
    assert b"Name:" in read_regular("/proc/self/status", 1 << 20)
    with pytest.raises(FileTooLargeError, match="more than 10 bytes"):
        read_regular("/proc/self/status", 10)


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


def digest(meta, data):
    """The format's SHA-256, computed here from its description (not the package's code):
    canonical JSON of the metadata without ``sha256``, a line end, the data lines."""
    head = {k: v for k, v in meta.items() if k != "sha256"}
    text = json.dumps(head, sort_keys=True, separators=(",", ":")) + "\n" + data
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def forge(path, rows=None, **changes):
    """Edit the metadata (and data ``rows``: {row index: [4 strings]}) and give the file a
    matching SHA-256: what only a deliberate forger (or another writer) produces."""
    lines = path.read_text().split("\n")[:-1]
    tag = "# halfcar_isd response map "
    meta = json.loads(lines[0][len(tag):])
    meta.update(changes)
    for r, fields in (rows or {}).items():
        lines[2 + r] = ",".join(fields)
    meta["sha256"] = digest(meta, "".join(line + "\n" for line in lines[2:]))
    lines[0] = tag + json.dumps(meta)
    path.write_text("\n".join(lines) + "\n")


def rejects(path, line, pattern):
    where = f"{path} line {line}: " if line else f"{path}: "
    with pytest.raises(ValueError, match=re.escape(where) + pattern):
        ResponseMap.from_csv(path)


def test_round_trip_is_exact(tmp_path):
    rng = np.random.default_rng(1)
    peak = rng.lognormal(size=(3, 4))
    peak[0, 0], peak[0, 1], peak[1, 2], peak[2, 3] = np.inf, 0.1 + 0.2, 5e-324, -0.0
    omega = rng.uniform(0.5, 60, size=(3, 4))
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
    assert '"version": 3' in text and '"rows": 6' in text
    meta = json.loads(text.splitlines()[0][len("# halfcar_isd response map "):])
    body = "".join(line + "\n" for line in text.splitlines()[2:])
    assert meta["sha256"] == digest(meta, body)          # metadata and data lines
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
    rejects(path, 1, r"the metadata \(line 1\) and the data lines 3-8 do not have the SHA-256")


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
    rejects(path, 1, r"the metadata \(line 1\) and the data lines 3-8 do not have the SHA-256")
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
    rejects(path, 1, f"{key} must be {what}; got {re.escape(repr(value))}$")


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
    for version in (4, "3", None, 3.0):
        path = write(small_map, tmp_path)
        edit_meta(path, version=version)
        rejects(path, 1, f"unsupported response-map CSV version {re.escape(repr(str(version)))}")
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


# older versions cannot be verified: refused with the reason (issue 16, section 3 item 6)
def write_v1(m, path, fixed):
    meta = {"version": 1, "x_name": m.x_name, "y_name": m.y_name, "nx": len(m.x),
            "ny": len(m.y), "input": m.input, "output": m.output, "omega_min": m.omega_min,
            "omega_max": m.omega_max, "fixed": fixed}
    X, Y = np.meshgrid(m.x, m.y)
    data = np.column_stack([X.ravel(), Y.ravel(), m.peak.ravel(), m.omega_peak.ravel()])
    header = (f"halfcar_isd response map {json.dumps(meta)}\n"
              f"{m.x_name},{m.y_name},peak,omega_peak")
    np.savetxt(path, data, delimiter=",", fmt="%.17g", header=header, comments="# ")


def write_v2(m, path):
    """A file as the version-2 writer made it: the SHA-256 of the data lines only."""
    m.to_csv(path)
    lines = path.read_text().split("\n")
    tag = "# halfcar_isd response map "
    meta = json.loads(lines[0][len(tag):])
    body = "".join(line + "\n" for line in lines[2:-1])
    meta.update(version=2, sha256=hashlib.sha256(body.encode()).hexdigest())
    lines[0] = tag + json.dumps(meta)
    path.write_text("\n".join(lines))


def test_version_1_and_2_files_are_refused_with_the_reason(tmp_path, small_map):
    path = tmp_path / "v1.csv"
    write_v1(small_map, path, {"c": 1100})
    rejects(path, 1, "a version-1 file has no checksum, so its contents cannot be verified; "
                     "recompute the map")
    write_v2(small_map, path)
    rejects(path, 1, "a version-2 file has a checksum of the data lines only, not of the "
                     r"metadata \(names, channel, interval, fixed values\), so its contents "
                     "cannot be verified")


def test_a_file_edited_to_an_older_version_is_refused(tmp_path, small_map):
    # the reproducer: '"version": 1' used to skip the checksum, so edited data loaded
    path = write(small_map, tmp_path)
    row = path.read_text().split("\n")[4].split(",")
    row[2] = repr(float(row[2]) * 2)
    edit_line(path, 5, ",".join(row))
    for version in (1, 2):
        edit_meta(path, version=version)
        rejects(path, 1, f"a version-{version} file .* cannot be verified")


# the checksum covers the metadata (reproducers of issue 16, section 3 item 6)
@pytest.mark.parametrize("change", [dict(fixed={"c": 900.0}), dict(fixed={}),
                                    dict(input="zr_f"), dict(output="tire_f"),
                                    dict(omega_max=60.0), dict(omega_min=1e-9)])
def test_edited_metadata_fails_the_checksum(tmp_path, small_map, change):
    path = write(small_map, tmp_path)
    edit_meta(path, **change)
    rejects(path, 1, r"the metadata \(line 1\) and the data lines 3-8 do not have the SHA-256 "
                     "of the metadata: the file was changed or cut after writing")


def test_edited_key_order_and_spacing_are_the_same_metadata(tmp_path, small_map):
    # the checksum covers what the metadata says, not how the JSON is spaced
    path = write(small_map, tmp_path)
    lines = path.read_text().split("\n")
    tag = "# halfcar_isd response map "
    meta = json.loads(lines[0][len(tag):])
    lines[0] = tag + json.dumps(dict(reversed(list(meta.items()))), indent=None,
                                separators=(" ,  ", " :  "))
    path.write_text("\n".join(lines))
    assert ResponseMap.from_csv(path).peak.tobytes() == small_map.peak.tobytes()


@pytest.mark.parametrize("change, line, pattern", [
    (dict(omega_min=60.0), 1, r"omega_max = 50.0 must be > omega_min = 60.0 rad/s"),
    (dict(omega_min=50.0), 1, r"omega_max = 50.0 must be > omega_min = 50.0 rad/s"),
    (dict(omega_min=-1.0), 1, r"omega_min = -1.0 must be finite and >= 0 rad/s"),
    (dict(omega_min=-2.0, omega_max=-1.0), 1, r"omega_min = -2.0 must be finite"),
])
def test_impossible_interval_is_refused_even_with_a_matching_checksum(tmp_path, small_map,
                                                                      change, line, pattern):
    path = write(small_map, tmp_path)
    forge(path, **change)
    rejects(path, line, pattern)


def test_impossible_contents_are_refused_even_with_a_matching_checksum(tmp_path, small_map):
    path = write(small_map, tmp_path)
    good = path.read_text().split("\n")
    row = good[4].split(",")                              # line 5: data row 2
    cases = [
        ([row[0], row[1], "-1e-05", row[3]], r"peak = -1e-05 is negative"),
        ([row[0], row[1], "nan", row[3]], r"peak = nan with omega_peak = .* rad/s"),
        ([row[0], row[1], row[2], "-3"], r"omega_peak = -3.0 is not a frequency"),
        ([row[0], row[1], row[2], "inf"], r"omega_peak = inf is not a frequency"),
        ([row[0], row[1], row[2], "50.5"],
         r"omega_peak = 50.5 rad/s lies outside \[omega_min, omega_max\] = \[0.0, 50.0\]"),
        ([row[0], row[1], "inf", "51"], r"omega_peak = 51.0 rad/s lies above omega_max"),
    ]
    for fields, pattern in cases:
        path.write_text("\n".join(good))
        forge(path, rows={2: fields})
        rejects(path, 5, pattern + ".*: no response map holds this")
    # what a map may hold: inf (undamped) at its mode, nan without a frequency (RMS maps)
    for fields in ([row[0], row[1], "inf", "0"], [row[0], row[1], "nan", "nan"],
                   [row[0], row[1], "0", "nan"]):
        path.write_text("\n".join(good))
        forge(path, rows={2: fields})
        assert ResponseMap.from_csv(path).shape == (2, 3)


@pytest.mark.parametrize("change, pattern", [
    (dict(peak=np.full((2, 3), -1.0)), r"peak = -1.0 is negative .*\(at k1=20000, b=20\)"),
    (dict(omega_peak=np.full((2, 3), 60.0)), r"omega_peak = 60.0 rad/s lies outside"),
    (dict(omega_min=-1.0), r"omega_min = -1.0 must be finite and >= 0"),
    (dict(omega_min=50.0), r"omega_max = 50.0 must be > omega_min"),
])
def test_to_csv_refuses_contents_from_csv_would_refuse(tmp_path, small_map, change, pattern):
    from dataclasses import replace

    with pytest.raises(ValueError, match="to_csv: the map holds what no map can: " + pattern):
        replace(small_map, **change).to_csv(tmp_path / "m.csv")
    assert listing(tmp_path) == []


def test_rms_maps_round_trip(tmp_path):
    # rms_map's maps: the whole frequency axis (omega_max = inf), no frequencies, and nan
    # where the RMS could not be computed
    m = ResponseMap("c", np.array([1e3, 2e3]), "b", np.array([5.0]),
                    np.array([[1.5, np.nan]]), np.full((1, 2), np.nan), input="road",
                    output="body_acc", omega_min=0.0, omega_max=np.inf)
    back = ResponseMap.from_csv(write(m, tmp_path))
    assert back.omega_max == np.inf and back.peak[0, 0] == 1.5 and np.isnan(back.peak[0, 1])


def test_deeply_nested_metadata_is_a_named_error(tmp_path):
    path = tmp_path / "deep.csv"
    path.write_text("# halfcar_isd response map " + "[" * 100_000 + "]" * 100_000 + "\n")
    rejects(path, 1, "the metadata is nested too deeply")
    path.write_text('# halfcar_isd response map {"fixed": ' + '{"a": ' * 100_000 + "1"
                    + "}" * 100_001 + "\n")
    rejects(path, 1, "the metadata is nested too deeply")


def test_from_csv_reads_regular_files_only(tmp_path, small_map):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)                             # no writer: open() would wait for ever
    with pytest.raises(ValueError, match=re.escape(f"{fifo} is a pipe (FIFO), not a regular "
                                                   "file")):
        ResponseMap.from_csv(fifo)
    with pytest.raises(ValueError, match="is a character device, not a regular file"):
        ResponseMap.from_csv(os.devnull)
    with pytest.raises(ValueError, match="contains a NUL character"):
        ResponseMap.from_csv(str(tmp_path / "a\0b.csv"))
    link = tmp_path / "link.csv"
    os.symlink(write(small_map, tmp_path), link)          # a link to a map: read through
    assert ResponseMap.from_csv(link).peak.tobytes() == small_map.peak.tobytes()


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
