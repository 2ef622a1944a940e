r"""Response maps: exact FRF peaks over a grid of two parameters (the paper's Fig. 2).

For every point :math:`(x_j, y_i)` of the grid the map holds

.. math::
    P_{ij} = \max_{\omega_{min} \le \omega \le \omega_{max}}
    |H_{yu}(i\omega;\ x_j, y_i)|

for one input :math:`u` and one output :math:`y` of the model; with ``F_s`` and
``zs`` this is the peak of :math:`|[Z(\omega)^{-1}]_{00}|` (m/N) of the paper.

The builder is called once with broadcast grid arrays (``x`` along the last axis,
``y`` along the first), so that one direct assembly gives the stacked
:math:`M, C, K` of the whole grid; the peaks are then found in chunks of bounded
memory by :func:`halfcar_isd.frf_peak`'s batched pole-residue search.
Builders that cannot broadcast are called once per point (slower, same result).
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import re
import reprlib
from dataclasses import dataclass, field, replace

import numpy as np

from .._base.notes import add_note
from .._base.progress import Progress
from .._base.validate import memory_budget
from ..distributed.dispatch import map_chunks
from ..vehicles.mck import MCK
from .frequency import (
    CHUNK,
    _as_mck,
    _check_omega_range,
    _Peaks,
    _peaks_mck,
    _signal,
    _warn_light,
    _warn_undamped,
    _warn_unresolved,
)
from .grid import FRF_BYTES, grid_axes, map_budget

__all__ = ["ResponseMap", "response_map"]


@dataclass(frozen=True, eq=False)
class ResponseMap:
    """FRF-peak response map over a grid of two parameters (from :func:`response_map`).

    Attributes
    ----------
    x_name, y_name : str
        Names of the swept parameters (builder keywords).
    x, y : ndarray
        Grid values, SI units of the parameters.
    peak : ndarray, shape (len(y), len(x))
        Peak of :math:`|H(i\\omega)|` over ``[omega_min, omega_max]`` (output units per
        input unit, m/N for ``zs`` per ``F_s``); ``inf`` where an undamped mode lies in
        the interval.
    omega_peak : ndarray, shape (len(y), len(x))
        Frequency of the peak, rad/s.
    input, output : str
        The channel.
    omega_min, omega_max : float
        The frequency interval, rad/s.
    fixed : dict
        Other builder keywords, held constant.

    Examples
    --------
    >>> from halfcar_isd.vehicles.cars import paper_model
    >>> m = response_map(paper_model, x=('c', [500.0, 1500.0]), y=('b', [50.0, 200.0]))
    >>> m.shape, m.x_name, m.y_name
    ((2, 2), 'c', 'b')
    """

    x_name: str
    x: np.ndarray
    y_name: str
    y: np.ndarray
    peak: np.ndarray
    omega_peak: np.ndarray
    input: str = "F_s"
    output: str = "zs"
    omega_min: float = 0.0
    omega_max: float = 50.0
    fixed: dict = field(default_factory=dict)

    def __post_init__(self):
        for name in ("x", "y", "peak", "omega_peak"):
            arr = np.array(getattr(self, name))
            arr.flags.writeable = False            # results cannot be edited in place
            object.__setattr__(self, name, arr)

    @property
    def shape(self):
        """``(len(y), len(x))``."""
        return self.peak.shape

    @property
    def f_peak(self):
        """Frequency of each peak in Hz (:attr:`omega_peak` / 2 pi), shape ``(len(y), len(x))``.

        Examples
        --------
        >>> from halfcar_isd.vehicles.cars import paper_model
        >>> m = response_map(paper_model, x=('c', [500.0, 1500.0]), y=('b', [50.0, 200.0]))
        >>> bool(np.allclose(m.f_peak * 2 * np.pi, m.omega_peak))
        True
        """
        return self.omega_peak / (2 * np.pi)

    def argmin(self):
        """The grid point of the smallest peak.

        Returns
        -------
        dict
            ``{x_name: value, y_name: value, 'peak': ..., 'omega_peak': ...}``.

        Examples
        --------
        >>> import numpy as np
        >>> from halfcar_isd.vehicles.cars import paper_model
        >>> m = response_map(paper_model, x=('k1', [20e3, 60e3]), y=('b', [20.0, 220.0]),
        ...                  fixed={'c': 1100.0})
        >>> best = m.argmin()
        >>> best['k1'], best['b']
        (60000.0, 220.0)
        """
        i, j = np.unravel_index(np.nanargmin(np.where(np.isfinite(self.peak), self.peak,
                                                      np.nan)), self.shape)
        return {self.x_name: float(self.x[j]), self.y_name: float(self.y[i]),
                "peak": float(self.peak[i, j]), "omega_peak": float(self.omega_peak[i, j])}

    def plot(self, kind="surface", ax=None, **kwargs):
        """Plot the map: 3-D surface with contour projection (Fig. 2), or contours.

        See :func:`halfcar_isd.plot_response_map` for the options: ``log``,
        ``vmin``/``vmax`` (one colour scale for side-by-side maps), ``mark_min``,
        ``colorbar``, and ``kind='frequency'`` with ``Hz=True`` for the peak frequency.

        Returns
        -------
        matplotlib.axes.Axes

        Examples
        --------
        >>> from halfcar_isd.vehicles.cars import paper_model
        >>> m = response_map(paper_model, x=('k1', [20e3, 60e3, 100e3]), y=('b', [20.0, 220.0]))
        >>> ax = m.plot(kind='contour')
        >>> ax.get_xlabel()
        'k1 (kN/m)'
        """
        from .plot import plot_response_map

        return plot_response_map(self, kind=kind, ax=ax, **kwargs)

    def to_pandas(self, Hz=False):
        """The map as a long :class:`pandas.DataFrame`, one row per grid point (needs pandas).

        Columns ``<x_name>``, ``<y_name>`` (SI units), ``peak`` (output units per input
        unit) and ``omega_peak`` (rad/s) or, with ``Hz=True``, ``f_peak`` (Hz); ``x``
        varies fastest, as in :meth:`to_csv`.

        Examples
        --------
        >>> from halfcar_isd.vehicles.cars import paper_model
        >>> m = response_map(paper_model, x=('k1', [20e3, 60e3]), y=('b', [20.0, 220.0]))
        >>> list(m.to_pandas(Hz=True).columns)      # doctest: +SKIP
        ['k1', 'b', 'peak', 'f_peak']
        """
        import pandas as pd

        X, Y = np.meshgrid(self.x, self.y)
        name, freq = ("f_peak", self.omega_peak / (2 * np.pi)) if Hz else ("omega_peak",
                                                                            self.omega_peak)
        return pd.DataFrame({self.x_name: X.ravel(), self.y_name: Y.ravel(),
                             "peak": self.peak.ravel(), name: np.asarray(freq).ravel()})

    # -- csv round trip -------------------------------------------------------------------
    def to_csv(self, path):
        """Write the map as CSV: a ``#`` metadata line, a column line, one row per point.

        Columns ``<x_name>, <y_name>, peak, omega_peak``, ``x`` varying fastest (row
        ``r`` holds ``x[r % nx]``, ``y[r // nx]``); values with 17 significant digits,
        so :meth:`from_csv` reads back the same numbers bit for bit. The metadata line
        (JSON) holds the names, ``nx``, ``ny``, the channel, the frequency interval,
        ``fixed`` (numbers, strings, booleans, ``None``; arrays as tagged lists), the
        row count, and a SHA-256 that covers the metadata and the data lines, which
        :meth:`from_csv` checks.

        The file is written atomically: to a temporary file in the same folder, renamed
        to ``path`` only once complete, so that an error never leaves a damaged file
        and an earlier file of that name stays as it was. A symbolic link is written
        through (its target is replaced, the link kept); a path naming a pipe, a device
        or another non-regular file is refused
        (:class:`~halfcar_isd._base.atomic.NotRegularFileError`). ``path`` may also be an
        open text file (written directly).

        Raises
        ------
        ValueError
            The map cannot be written so as to read back exactly (grid values not
            finite, array shapes that do not match the grid, names with a comma or a
            line break), or holds what no map can (a negative or ``nan`` peak with a
            frequency, a peak frequency outside ``[omega_min, omega_max]``, an invalid
            interval); or ``path`` is not a regular file.
        TypeError
            A ``fixed`` value other than a number, string, bool, ``None`` or numeric array.

        Examples
        --------
        >>> import os, tempfile
        >>> from halfcar_isd.vehicles.cars import paper_model
        >>> m = response_map(paper_model, x=('k1', [20e3, 60e3]), y=('b', [20.0, 220.0]))
        >>> path = os.path.join(tempfile.mkdtemp(), 'map.csv')
        >>> m.to_csv(path)
        >>> back = ResponseMap.from_csv(path)
        >>> bool(np.array_equal(back.peak, m.peak)), back.fixed
        (True, {})
        """
        from .._base.atomic import atomic_open

        text = _csv_text(self)
        if hasattr(path, "write"):
            path.write(text)
            return
        with atomic_open(path, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)

    @classmethod
    def from_csv(cls, path):
        """Read a map written by :meth:`to_csv`, checking it is complete, unedited and valid.

        The metadata line must hold every key with its type (``nx``, ``ny`` positive
        integers, ...); the column line must name the metadata's parameters; every
        data line must hold exactly 4 numbers; there must be ``nx * ny`` of them, on
        the grid (row ``r`` at ``x[r % nx]``, ``y[r // nx]``, exactly); the contents
        must be possible (peaks >= 0 or ``inf``, peak frequencies in the interval
        ``0 <= omega_min < omega_max``); and the SHA-256 of the metadata must match
        the metadata and the data lines, which catches any edit or truncation,
        including one that still leaves a number (``0.12`` cut from ``0.123``) or
        changes only the metadata (``fixed``, the channel). Files of versions 1 and 2
        (no checksum; a checksum of the data lines only) cannot be verified and are
        refused with that reason: recompute the map and write it again.

        Only a regular file is read (a pipe or a device is refused, not waited on),
        up to 1 GiB.

        ``fixed`` comes back with numbers as floats, strings, booleans and ``None`` as
        they were, and arrays as float arrays.

        Returns
        -------
        ResponseMap

        Raises
        ------
        ValueError
            Anything inconsistent; the message names the file, the line and the reason,
            e.g. ``map.csv line 7: x (k1) = 3e4 does not match the grid (expected 40000,
            as in line 4)``.
        OSError
            The file cannot be read.
        """
        doc = _MapFile(path)
        meta, fixed = doc.metadata()
        doc.columns(meta)
        grid = doc.grid(doc.values(meta), meta)
        doc.contents(grid, meta)
        doc.digest(meta)
        return cls(x_name=meta["x_name"], x=grid[0, :, 0].copy(), y_name=meta["y_name"],
                   y=grid[:, 0, 1].copy(), peak=grid[:, :, 2].copy(),
                   omega_peak=grid[:, :, 3].copy(), input=meta["input"],
                   output=meta["output"], omega_min=float(meta["omega_min"]),
                   omega_max=float(meta["omega_max"]), fixed=fixed)

    def __repr__(self):
        fin = self.peak[np.isfinite(self.peak)]
        rng = f"{fin.min():.4g} .. {fin.max():.4g}" if fin.size else "none finite"
        return (f"ResponseMap(|{self.output}/{self.input}| peak over "
                f"[{self.omega_min:g}, {self.omega_max:g}] rad/s; {self.x_name}: "
                f"{len(self.x)} values {self.x[0]:g} .. {self.x[-1]:g}, {self.y_name}: "
                f"{len(self.y)} values {self.y[0]:g} .. {self.y[-1]:g}; peak {rng})")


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


def _csv_text(m):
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


class _MapFile:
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


def _model_mck(model, where):
    return _as_mck(model, where, f"{where}: build must return a toolbox vehicle model "
                                 "(HalfCar, QuarterCar) or an MCK")


def _broadcast_mck(mck, shape):
    grid = np.broadcast_shapes(mck.shape, shape)     # raises ValueError if incompatible
    if grid != shape:
        raise ValueError(f"model grid {mck.shape} does not match the map grid {shape}")
    return replace(mck, **{f: np.broadcast_to(getattr(mck, f), shape + getattr(mck, f).shape[-2:])
                           for f in MCK._FIELDS})


class _GridBuilder:
    """The models of a map, one block of rows at a time (memory bounded by the block).

    The builder is probed once with scalars (to check its keywords and its model), then
    called with broadcast arrays for each block of rows (``x[None, :]``,
    ``y[rows, None]``); a block for which that fails is built one point at a time. The
    decision is taken per block, so that a block gives the same result wherever it is
    computed (:meth:`rows` makes the picklable description of one block).
    """

    where = "response_map"

    def __init__(self, build, xn, x, yn, y, fixed):
        self.build, self.xn, self.x, self.yn, self.y, self.fixed = build, xn, x, yn, y, fixed
        try:
            first = build(**{xn: float(x[0]), yn: float(y[0])}, **fixed)
        except TypeError as err:
            raise TypeError(f"{self.where}: build rejected the keywords "
                            f"{sorted({xn, yn, *fixed})}: {err}") from err
        self.probe = _model_mck(first, self.where)
        if self.probe.shape != ():
            raise ValueError(f"{self.where}: build returned a model with grid "
                             f"{self.probe.shape} for scalar parameters; the fixed values "
                             "must be scalars")

    def rows(self, r0, r1):
        """The builder of the rows ``y[r0:r1]`` only (a copy; the probe is shared)."""
        sub = copy.copy(self)
        sub.y = np.array(self.y[r0:r1])
        return sub

    def block(self, rows):
        """MCK of the grid rows ``rows`` (a slice of y), grid shape ``(len(rows), nx)``."""
        yb = self.y[rows]
        shape = (len(yb), len(self.x))
        try:
            mck = _broadcast_mck(_model_mck(
                self.build(**{self.xn: self.x[None, :], self.yn: yb[:, None]},
                           **self.fixed), self.where), shape)
            # the broadcast model is authoritative: its coordinates may differ from the
            # scalar probe's, which simplify() prunes (a b = 0 point has no inerter node)
            if mck.inputs == self.probe.inputs and mck.outputs == self.probe.outputs:
                return mck
        except (TypeError, ValueError, AttributeError, IndexError):
            pass
        return self._pointwise(yb, shape)

    def _pointwise(self, yb, shape):
        mck0 = self.probe
        mats = {f: np.empty(shape + getattr(mck0, f).shape) for f in MCK._FIELDS}
        for i, yv in enumerate(yb):
            for j, xv in enumerate(self.x):
                try:
                    m = _model_mck(self.build(**{self.xn: float(xv), self.yn: float(yv)},
                                              **self.fixed), self.where)
                except Exception as err:
                    add_note(err, f"{self.where}: build raised at {self.xn}={xv:g}, "
                                  f"{self.yn}={yv:g}{_fixed_text(self.fixed)}")
                    raise
                if m.dofs != mck0.dofs or m.M.shape != mck0.M.shape:
                    raise ValueError(
                        f"{self.where}: the model's coordinates change over the grid "
                        f"({mck0.dofs} at the first point, {m.dofs} at {self.xn}={xv:g}, "
                        f"{self.yn}={yv:g}); map each layout separately")
                for f in MCK._FIELDS:
                    mats[f][i, j] = getattr(m, f)
        return replace(mck0, **mats)


def _fixed_text(fixed):
    return "".join(f", {k}={v!r}" for k, v in fixed.items())


def _map_rows(task):
    """Peaks of one block of rows of a map: the unit of work of :func:`map_chunks`.

    ``task = (grid, ii, oo, wmin, wmax, chunk)`` with ``grid`` the block's
    :class:`_GridBuilder` (picklable: the build function, its rows of ``y``, ``x``,
    ``fixed``). Returns ``(peak, omega, undamped, light, unresolved)`` with flat indices
    local to the block.
    """
    grid, ii, oo, wmin, wmax, chunk = task
    block = grid.block(slice(None))
    out = _Peaks(len(grid.y) * len(grid.x))
    _peaks_mck(block, ii, oo, wmin, wmax, chunk=chunk, out=out)
    return out.peak, out.omega, out.undamped, out.light, out.unresolved


def _describe_rows(task):
    g = task[0]
    ys = f"{g.y[0]:g}" if len(g.y) == 1 else f"{g.y[0]:g} .. {g.y[-1]:g} ({len(g.y)} rows)"
    return (f"{g.yn}={ys}, {g.xn}={g.x[0]:g} .. {g.x[-1]:g} ({len(g.x)} values)"
            f"{_fixed_text(g.fixed)}")


def response_map(build, x, y, fixed=None, input="F_s", output="zs", omega_max=50.0,
                 omega_min=0.0, progress=None, chunk=CHUNK, scheduler=None, max_memory=None):
    r"""Exact FRF-peak response map over a grid of two parameters.

    .. math::
        P_{ij} = \max_{\omega_{min} \le \omega \le \omega_{max}} |H(i\omega;\ x_j, y_i)|

    Parameters
    ----------
    build : callable
        Takes the swept names (and ``fixed``) as keywords and returns a toolbox
        vehicle model, e.g. :func:`halfcar_isd.paper_model` or a user's own function
        returning ``HalfCar(params, strut_f, strut_r)``. It is first called once with
        scalars (to check the keywords), then once with broadcast grid arrays
        (``x[None, :]``, ``y[rows, None]``) for each block of about ``chunk`` points;
        if that fails for a block, once per grid point of the block. With a Dask
        ``scheduler`` it must be picklable (a module-level function; cloudpickle also
        sends closures and lambdas defined in ``__main__``).
    x, y : (str, array_like)
        Name and 1-D grid values (SI units) of the two parameters; ``x`` varies along
        the columns, ``y`` along the rows of the result.
    fixed : dict, optional
        Other keywords of ``build``, held constant (e.g. ``{'c': 1100.0}``).
    input, output : str
        Channel (any signal of the model). Default ``F_s`` to ``zs``: the paper's
        :math:`|[Z(\omega)^{-1}]_{00}|`, m/N.
    omega_max, omega_min : float
        Frequency interval, rad/s. Default 0 to 50.
    progress : bool, optional
        Progress bar on stderr: ``None`` (default) shows it when stderr is a terminal
        and the map is predicted to take more than about 2 s (a ``tqdm`` bar if tqdm is
        installed); ``True`` also when stderr is not a terminal, as whole lines at each
        quarter (no carriage returns in log files); ``False`` never.
    chunk : int
        Grid points per batch (default 2048). The grid is built and solved one block of
        rows at a time, so the memory beyond the two result arrays is bounded by the
        block, whatever the grid size.
    scheduler : None, str, distributed.Client or cluster
        Where the blocks are computed. ``None`` (default): here, one after the other.
        ``'threads'``, ``'processes'``, ``'synchronous'``: Dask's local schedulers; a
        ``distributed.Client``, a Dask cluster object, or an address
        ``'tcp://host:8786'``: a Dask cluster (see :mod:`halfcar_isd.distributed`;
        needs ``pip install "halfcar_isd[dask]"``). Each block of rows is one task
        carrying the build function and its rows of the grid; the result is identical
        bit for bit to the in-process one.
    max_memory : float, optional
        Memory budget in bytes (default :data:`halfcar_isd.analysis.response.MAX_MEMORY`, 2 GiB):
        the result arrays (32 bytes per grid point with their copies) plus the working
        memory of one block are estimated before anything is allocated, and a map over
        the budget is refused with what would fit.

    Returns
    -------
    ResponseMap
        ``peak`` and ``omega_peak`` of shape ``(len(y), len(x))``.

    Warns
    -----
    RuntimeWarning
        When undamped modes in the interval make peaks infinite (names the mode), and
        when a mode damped in exact arithmetic is too narrow for double precision to
        resolve (those peaks are NaN).

    Raises
    ------
    Exception
        Whatever ``build`` raises for some grid point, with a note naming the point
        (or the block of rows) whose parameters made it fail, also from a Dask worker.

    Examples
    --------
    >>> import numpy as np
    >>> from halfcar_isd.vehicles.cars import paper_model
    >>> m = response_map(paper_model, x=('k1', np.linspace(20e3, 100e3, 5)),
    ...                  y=('b', np.linspace(20, 220, 3)), fixed={'c': 1100.0},
    ...                  input='F_s', output='zs', omega_max=50.0)
    >>> m.peak.shape
    (3, 5)
    >>> round(float(m.peak[-1, 0]) * 1e6, 2)        # k1 = 20 kN/m, b = 220 kg: um/N
    133.26
    """
    fixed, xn, xv, yn, yv = grid_axes(x, y, fixed)
    if not callable(build):
        raise TypeError(f"build must be callable (e.g. halfcar_isd.paper_model); got {build!r}")
    wmin, wmax = _check_omega_range(omega_min, omega_max)
    if not (isinstance(chunk, (int, np.integer)) and chunk >= 1):
        raise ValueError(f"chunk must be a positive integer; got {chunk!r}")
    max_memory = memory_budget(max_memory)
    grid = _GridBuilder(build, xn, xv, yn, yv, fixed)
    ii = _signal(input, grid.probe.inputs, "input")
    oo = _signal(output, grid.probe.outputs, "output")
    shape = (len(yv), len(xv))
    nx = len(xv)
    rows = max(1, int(chunk) // nx)               # rows per block: about one chunk
    # peak and omega, and the ResponseMap's copies of both: 4 x 8 bytes per point
    map_budget("response_map", shape, grid.probe.ndof, int(chunk), max_memory, 32,
                FRF_BYTES)
    bar = Progress(f"response map {yn} x {xn}", progress)
    out = _Peaks(xv.size * yv.size)
    bounds = [(r0, min(r0 + rows, len(yv))) for r0 in range(0, len(yv), rows)]
    notes, done = {}, [0]

    def store(k, result):                         # results arrive in any order
        (r0, r1), (peak, omega, *lists) = bounds[k], result
        out.peak[r0 * nx:r1 * nx] = peak
        out.omega[r0 * nx:r1 * nx] = omega
        if any(lists):
            notes[k] = [[(f + r0 * nx, w, d) for f, w, d in notes_] for notes_ in lists]
        done[0] += (r1 - r0) * nx
        bar(done[0], out.peak.size)

    tasks = ((grid.rows(r0, r1), ii, oo, wmin, wmax, int(chunk)) for r0, r1 in bounds)
    map_chunks(_map_rows, tasks, scheduler, label="response_map", describe=_describe_rows,
               on_result=store, total=len(bounds), progress=progress)
    for k in sorted(notes):                       # the order of the in-process run
        out.undamped += notes[k][0]
        out.light += notes[k][1]
        out.unresolved += notes[k][2]

    def describe(flat):
        i, j = np.unravel_index(flat, shape)
        return f"{xn}={xv[j]:g}, {yn}={yv[i]:g}"

    _warn_undamped(out.undamped, input, output, wmin, wmax, "response_map", describe)
    _warn_light(out.light, input, output, "response_map", describe)
    _warn_unresolved(out.unresolved, input, output, "response_map", describe)
    return ResponseMap(x_name=xn, x=xv, y_name=yn, y=yv, peak=out.peak.reshape(shape),
                       omega_peak=out.omega.reshape(shape), input=input, output=output,
                       omega_min=wmin, omega_max=wmax, fixed=fixed)
