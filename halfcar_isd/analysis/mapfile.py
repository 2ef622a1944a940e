"""The CSV file format of a response map (:meth:`ResponseMap.to_csv
<halfcar_isd.analysis.sweep.ResponseMap.to_csv>` and ``from_csv``).

A map file is UTF-8 text with ``\n`` line ends:

1. ``# halfcar_isd response map {...}``: the metadata as one JSON object (``version``,
   ``x_name``, ``y_name``, ``nx``, ``ny``, ``input``, ``output``, ``omega_min``,
   ``omega_max``, ``fixed``, ``rows`` and ``sha256``);
2. ``# <x_name>,<y_name>,peak,omega_peak``: the column line;
3. ``nx * ny`` data lines of 4 numbers with 17 significant digits (read back bit for
   bit), ``x`` varying fastest: row ``r`` holds ``x[r % nx]``, ``y[r // nx]``.

``fixed`` values are stored as JSON (:func:`_jsonable`: numbers as floats, strings,
booleans, ``None``, numeric arrays as tagged lists). The SHA-256 covers the metadata
(every key but ``sha256``, canonical JSON) and the data lines, so that an edit or a
truncation is caught, including one that still leaves a number. :func:`write_map`
writes a map atomically; :func:`read_map` checks a file one step at a time
(:class:`MapFile`: metadata, column line, values, grid, contents, checksum) and
returns the fields of the map.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import reprlib

import numpy as np

__all__ = ["MapFile", "csv_text", "read_map", "write_map"]


def write_map(m, path):
    """Write the map ``m`` to ``path`` (atomically) or to an open text file."""
    from .._base.atomic import atomic_open

    text = csv_text(m)
    if hasattr(path, "write"):
        path.write(text)
        return
    with atomic_open(path, "w", encoding="utf-8", newline="\n") as fh:
        fh.write(text)


def read_map(path):
    """The fields of the map in the file ``path`` (keywords of ``ResponseMap``), checked."""
    doc = MapFile(path)
    meta, fixed = doc.metadata()
    doc.columns(meta)
    grid = doc.grid(doc.values(meta), meta)
    doc.contents(grid, meta)
    doc.digest(meta)
    return dict(x_name=meta["x_name"], x=grid[0, :, 0].copy(), y_name=meta["y_name"],
                y=grid[:, 0, 1].copy(), peak=grid[:, :, 2].copy(),
                omega_peak=grid[:, :, 3].copy(), input=meta["input"],
                output=meta["output"], omega_min=float(meta["omega_min"]),
                omega_max=float(meta["omega_max"]), fixed=fixed)


def _jsonable(d):
    """``fixed`` as JSON values that :func:`_unjsonable` turns back into equal values.

    Numbers become floats, strings, booleans and ``None`` stay, numeric arrays (and
    lists, tuples) become ``{"type": "array", "shape": [...], "data": [...]}``;
    anything else is refused (``TypeError``) rather than stored as an unreadable repr.
    """
    out = {}
    for k, v in d.items():
        if not isinstance(k, str):
            raise TypeError(f"fixed keys must be strings; got {k!r}")
        if v is None or isinstance(v, (str, bool)):
            out[k] = v
            continue
        if isinstance(v, np.bool_):
            out[k] = bool(v)
            continue
        try:
            a = np.asarray(v)
        except ValueError as err:              # ragged sequences
            raise TypeError(f"fixed[{k!r}] = {v!r} cannot be stored in a CSV: {err}") from None
        if a.dtype.kind not in "biuf":
            raise TypeError(f"fixed[{k!r}]: only numbers, numeric arrays, strings, booleans "
                            f"and None can be stored in a CSV; got {type(v).__name__} {v!r}")
        if a.ndim == 0:
            out[k] = bool(a) if a.dtype.kind == "b" else float(a)
        else:
            out[k] = {"type": "array", "shape": list(a.shape),
                      "data": a.astype(float).ravel().tolist()}
    return out


def _unjsonable(d, fail):
    """Inverse of :func:`_jsonable`; calls ``fail(reason)`` on a value it did not write."""
    out = {}
    for k, v in d.items():
        if v is None or isinstance(v, (str, bool)):
            out[k] = v
        elif type(v) is float:
            out[k] = v
        elif isinstance(v, dict) and v.get("type") == "array":
            shape, data = v.get("shape"), v.get("data")
            if not (isinstance(shape, list) and all(type(s) is int and s >= 0 for s in shape)
                    and isinstance(data, list) and all(type(e) is float for e in data)
                    and set(v) == {"type", "shape", "data"}
                    and len(data) == math.prod(shape)):
                fail(f"fixed[{k!r}] is not a valid stored array: {json.dumps(v)[:80]}")
            out[k] = np.array(data, dtype=float).reshape(shape)
        else:
            fail(f"fixed[{k!r}] = {json.dumps(v)[:80]} is not a stored value")
    return out


# -- the CSV file of a map -------------------------------------------------------------------
_CSV_VERSION = 3      # 3: the SHA-256 covers the metadata and the data lines


_CSV_TAG = "# halfcar_isd response map "


_CSV_MAX_BYTES = 1 << 30


_CSV_OLD = {1: "has no checksum", 2: "has a checksum of the data lines only, not of the "
                                     "metadata (names, channel, interval, fixed values)"}


def _csv_digest(meta, data):
    """SHA-256 of the metadata (every key but ``sha256``, canonical JSON) and the data lines."""
    head = json.dumps({k: v for k, v in meta.items() if k != "sha256"}, sort_keys=True,
                      separators=(",", ":"))
    return hashlib.sha256(f"{head}\n{data}".encode()).hexdigest()


def _real_array(name, value, ndim):
    a = np.asarray(value)
    if a.dtype.kind not in "biuf" or a.ndim != ndim:
        raise ValueError(f"to_csv: {name} must be a {ndim}-D array of real numbers; "
                         f"got {a.dtype} of shape {a.shape}")
    return a.astype(float)


def csv_text(m):
    """The whole CSV file of the map ``m`` (checked to read back exactly, and valid)."""
    for name in ("x_name", "y_name", "input", "output"):
        v = getattr(m, name)
        if not isinstance(v, str) or any(c in v for c in ",\r\n"):
            raise ValueError(f"to_csv: {name} must be a string without commas or line "
                             f"breaks; got {v!r}")
    if m.x_name == m.y_name:
        raise ValueError(f"to_csv: x and y have the same name {m.x_name!r}")
    x, y = _real_array("x", m.x, 1), _real_array("y", m.y, 1)
    peak, omega = _real_array("peak", m.peak, 2), _real_array("omega_peak", m.omega_peak, 2)
    if x.size == 0 or y.size == 0:
        raise ValueError(f"to_csv: the grid is empty ({y.size} x {x.size})")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError("to_csv: the grid values x and y must be finite")
    for name, a in (("peak", peak), ("omega_peak", omega)):
        if a.shape != (len(y), len(x)):
            raise ValueError(f"to_csv: {name} has shape {a.shape}; the grid is "
                             f"(len(y), len(x)) = {(len(y), len(x))}")
    wmin = float(_real_array("omega_min", m.omega_min, 0))
    wmax = float(_real_array("omega_max", m.omega_max, 0))
    why = _interval_problem(wmin, wmax)
    if why is None:
        bad = _contents_problem(peak, omega, wmin, wmax)
        if bad is not None:
            i, j = np.unravel_index(bad[0], peak.shape)
            why = f"{bad[1]} (at {m.x_name}={x[j]:g}, {m.y_name}={y[i]:g})"
    if why is not None:
        raise ValueError(f"to_csv: the map holds what no map can: {why}")
    X, Y = np.meshgrid(x, y)
    rows = np.column_stack([X.ravel(), Y.ravel(), peak.ravel(), omega.ravel()])
    data = "".join(f"{a:.17g},{b:.17g},{c:.17g},{d:.17g}\n" for a, b, c, d in rows.tolist())
    meta = {"version": _CSV_VERSION, "x_name": m.x_name, "y_name": m.y_name, "nx": len(x),
            "ny": len(y), "input": m.input, "output": m.output, "omega_min": wmin,
            "omega_max": wmax, "fixed": _jsonable(m.fixed), "rows": len(rows)}
    meta["sha256"] = _csv_digest(meta, data)
    return f"{_CSV_TAG}{json.dumps(meta)}\n# {m.x_name},{m.y_name},peak,omega_peak\n{data}"


def _interval_problem(wmin, wmax):
    """Why ``[wmin, wmax]`` (rad/s) is no frequency interval of a map, or ``None``.

    ``wmax`` may be ``inf``: the whole frequency axis (the RMS maps of
    :func:`~halfcar_isd.rms_map`).
    """
    if not (math.isfinite(wmin) and wmin >= 0):
        return f"omega_min = {wmin!r} must be finite and >= 0 rad/s"
    if not wmax > wmin:
        return f"omega_max = {wmax!r} must be > omega_min = {wmin!r} rad/s"
    return None


def _contents_problem(peak, omega, wmin, wmax):
    """``(flat index, reason)`` of the first point no map can hold, or ``None``.

    A peak is a magnitude (or an RMS): ``>= 0``, ``inf`` for an undamped mode, or
    ``nan`` for a point without a value, which then has no frequency either. A peak
    frequency is ``nan`` (none recorded) or finite and ``>= 0``; that of a finite peak
    lies in ``[omega_min, omega_max]``, that of an infinite one (the mode's, or 0 for
    an unsupported body) at most ``omega_max``.
    """
    p, w = peak.ravel(), omega.ravel()
    with np.errstate(invalid="ignore"):
        tests = [(p < 0, "peak = {p!r} is negative (a magnitude is >= 0)"),
                 (np.isnan(p) & ~np.isnan(w),
                  "peak = nan with omega_peak = {w!r} rad/s (a point without a value has "
                  "no peak frequency)"),
                 (np.isinf(w) | (w < 0), "omega_peak = {w!r} is not a frequency (finite, "
                                         ">= 0 rad/s)"),
                 (np.isfinite(p) & ((w < wmin) | (w > wmax)),
                  "omega_peak = {w!r} rad/s lies outside [omega_min, omega_max] = "
                  f"[{wmin!r}, {wmax!r}]"),
                 (np.isinf(p) & (w > wmax),
                  f"omega_peak = {{w!r}} rad/s lies above omega_max = {wmax!r}")]
    first = None
    for mask, why in tests:
        hits = np.flatnonzero(mask)
        if hits.size and (first is None or hits[0] < first[0]):
            k = int(hits[0])
            first = (k, why.format(p=float(p[k]), w=float(w[k])))
    return first


class MapFile:
    """A response-map CSV being read (:meth:`ResponseMap.from_csv`), one check at a time.

    Every error is a ``ValueError`` naming the file, the line and the reason.
    """

    def __init__(self, path):
        from .._base.atomic import read_regular

        self.where = os.fspath(path)
        data = read_regular(path, _CSV_MAX_BYTES, "response-map CSV")   # regular files only
        try:
            self.text = data.decode("utf-8")
        except UnicodeDecodeError as err:
            self.fail(None, f"not a halfcar_isd response-map CSV (not UTF-8 text: "
                            f"{err.reason} at byte {err.start})")
        self.lines = self.text.split("\n")
        if self.lines[-1] == "":
            self.lines.pop()                    # the newline that ends the last line
        self.body = self.lines[2:]

    def fail(self, line, why):
        raise ValueError(f"{self.where} line {line}: {why}" if line else f"{self.where}: {why}")

    def metadata(self):
        """Line 1: the metadata (every key with its type) and ``fixed`` decoded."""
        first = self.lines[0] if self.lines else ""
        if not first.startswith(_CSV_TAG):
            self.fail(None, f"not a halfcar_isd response-map CSV (first line "
                            f"{first.strip()[:60]!r})")
        try:
            meta = json.loads(first[len(_CSV_TAG):])
        except RecursionError:
            self.fail(1, "the metadata is nested too deeply to be a response-map header")
        except ValueError as err:
            self.fail(1, f"the metadata is not valid JSON ({str(err)[:120]})")
        if not isinstance(meta, dict):
            self.fail(1, f"the metadata must be a JSON object; got {type(meta).__name__}")
        version = meta.get("version")
        if type(version) is int and version in _CSV_OLD:
            self.fail(1, f"a version-{version} file {_CSV_OLD[version]}, so its contents "
                         f"cannot be verified; recompute the map and write it again with "
                         f"to_csv (version {_CSV_VERSION})")
        if type(version) is not int or version != _CSV_VERSION:
            self.fail(1, f"unsupported response-map CSV version {str(version)[:20]!r} (this "
                         f"reader: {_CSV_VERSION}; older files cannot be verified)")
        self._keys(meta)
        if meta["x_name"] == meta["y_name"]:
            self.fail(1, f"x_name and y_name are both {meta['x_name']!r}")
        n = meta["nx"] * meta["ny"]
        if meta["rows"] != n:
            self.fail(1, f"rows = {meta['rows']} but nx * ny = {meta['nx']} * {meta['ny']} "
                         f"= {n}")
        why = _interval_problem(float(meta["omega_min"]), float(meta["omega_max"]))
        if why:
            self.fail(1, why)
        return meta, _unjsonable(meta["fixed"], lambda why: self.fail(1, why))

    def _keys(self, meta):
        def string(v):
            return isinstance(v, str)

        def positive(v):
            return type(v) is int and v >= 1

        def real(v):
            return type(v) is float or (type(v) is int and abs(v) <= 2 ** 53)

        keys = {"x_name": (string, "a string"), "y_name": (string, "a string"),
                "nx": (positive, "a positive integer"), "ny": (positive, "a positive integer"),
                "input": (string, "a string"), "output": (string, "a string"),
                "omega_min": (real, "a number"), "omega_max": (real, "a number"),
                "fixed": (lambda v: isinstance(v, dict), "a JSON object"),
                "rows": (positive, "a positive integer"), "sha256": (string, "a hex string")}
        for key, (ok, what) in keys.items():
            if key not in meta:
                self.fail(1, f"the metadata has no {key!r}")
            if not ok(meta[key]):
                self.fail(1, f"{key} must be {what}; got {reprlib.repr(meta[key])}")

    def columns(self, meta):
        """Line 2: the column line of the metadata's names."""
        self.names = (f"x ({meta['x_name']})", f"y ({meta['y_name']})", "peak", "omega_peak")
        self.header = f"{meta['x_name']},{meta['y_name']},peak,omega_peak"
        if len(self.lines) < 2 or self.lines[1] != f"# {self.header}":
            got = self.lines[1][:60] if len(self.lines) > 1 else "end of file"
            self.fail(2, f"expected the column line '# {self.header}'; got {got!r}")

    def values(self, meta):
        """The data lines as an ``(nx * ny, 4)`` array: 4 numbers each, as many as said."""
        number = re.compile(r"\s*[+-]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|inf|infinity"
                            r"|nan)\s*", re.IGNORECASE)
        nx, ny = meta["nx"], meta["ny"]
        n, body = nx * ny, self.body
        values = np.empty((len(body), 4))
        for r, line in enumerate(body):
            fields = line.split(",")
            if len(fields) != 4:
                self.fail(3 + r, f"{len(fields)} field{'s' * (len(fields) != 1)} "
                                 f"{line[:60]!r}; expected 4 ({self.header})")
            for c, f in enumerate(fields):
                if not number.fullmatch(f):
                    self.fail(3 + r, f"{self.names[c]} = {f[:40]!r} is not a number")
                values[r, c] = float(f)
        if len(body) < n:
            self.fail(3 + len(body), f"the file ends after {len(body)} data rows; nx * ny = "
                                     f"{nx} * {ny} = {n} (file cut short?)")
        if len(body) > n:
            self.fail(3 + n, f"more than nx * ny = {nx} * {ny} = {n} data rows")
        return values

    def grid(self, values, meta):
        """The values as ``(ny, nx, 4)``, every coordinate finite and on the grid."""
        nx, ny, body = meta["nx"], meta["ny"], self.body
        for c in (0, 1):
            bad = np.flatnonzero(~np.isfinite(values[:, c]))
            if bad.size:
                r = int(bad[0])
                self.fail(3 + r, f"{self.names[c]} = {body[r].split(',')[c]} is not finite")
        grid = values.reshape(ny, nx, 4)
        for c, ref in ((0, grid[:1, :, 0]), (1, grid[:, :1, 1])):
            bad = np.flatnonzero(grid[:, :, c] != ref)
            if bad.size:
                r = int(bad[0])
                rr = r % nx if c == 0 else r - r % nx
                hint = f"; are nx = {nx} and ny = {ny} in line 1 right?" if c == 0 else ""
                self.fail(3 + r, f"{self.names[c]} = {body[r].split(',')[c]} does not match "
                                 f"the grid (expected {body[rr].split(',')[c]}, as in line "
                                 f"{3 + rr}){hint}")
        return grid

    def contents(self, grid, meta):
        """Peaks and frequencies that a map can hold (:func:`_contents_problem`)."""
        bad = _contents_problem(grid[:, :, 2], grid[:, :, 3], float(meta["omega_min"]),
                                float(meta["omega_max"]))
        if bad is not None:
            self.fail(3 + bad[0], f"{bad[1]}: no response map holds this")

    def digest(self, meta):
        """The SHA-256 of the metadata matches the metadata and the data lines."""
        data = "".join(f"{line}\n" for line in self.body)
        if _csv_digest(meta, data) != meta["sha256"].lower():
            if not self.text.endswith("\n"):
                self.fail(2 + len(self.body), "the file ends inside this line (no line end, "
                                              "and the file does not have the SHA-256 of its "
                                              "metadata): it was cut short")
            self.fail(1, f"the metadata (line 1) and the data lines 3-{2 + len(self.body)} do "
                         f"not have the SHA-256 of the metadata: the file was changed or cut "
                         f"after writing")
