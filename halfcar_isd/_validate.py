"""Input validation shared by elements, parameter classes and analyses.

Every check raises an error whose message names the parameter, the offending
value and the unit, e.g. ``ValueError: damping c must be >= 0 N s/m; got -1``.
"""

from __future__ import annotations

import numbers

import numpy as np

__all__ = ["check_value", "reject_unknown"]


def _fmt(value):
    arr = np.asarray(value)
    if arr.ndim == 0:
        return f"{arr.item()!r}" if not isinstance(value, numbers.Real) else f"{value:g}"
    return np.array2string(arr, threshold=6)


def check_value(label, value, unit, *, positive=False, finite=True, signed=False):
    """Validate a physical parameter and return it as a float or float array.

    Parameters
    ----------
    label : str
        Human-readable name used in the message, e.g. ``"damping c"``.
    value : float or array_like
        The value. Arrays are allowed so that parameters broadcast over grids.
    unit : str
        SI unit used in the message, e.g. ``"N s/m"``.
    positive : bool
        Require ``value > 0`` instead of ``value >= 0``.
    finite : bool
        Reject ``inf``.
    signed : bool
        Accept any sign (only finiteness is checked).

    Returns
    -------
    float or numpy.ndarray
        A Python float for scalars, a float array otherwise.

    Examples
    --------
    >>> check_value("damping c", 1100, "N s/m")
    1100.0
    >>> check_value("damping c", -1, "N s/m")
    Traceback (most recent call last):
    ...
    ValueError: damping c must be >= 0 N s/m; got -1
    """
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):  # ragged sequences
        raw = np.asarray(None)
    if raw.dtype.kind not in "iuf" or isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{label} must be a real number in {unit}; got {value!r}")
    arr = raw.astype(float)
    if arr.size == 0:
        raise ValueError(f"{label} must not be empty ({unit}); got {_fmt(value)}")
    if np.any(np.isnan(arr)) or (finite and np.any(np.isinf(arr))):
        raise ValueError(f"{label} must be finite ({unit}); got {_fmt(value)}")
    if not signed and positive and np.any(arr <= 0):
        raise ValueError(f"{label} must be > 0 {unit}; got {_fmt(value)}")
    if not signed and not positive and np.any(arr < 0):
        raise ValueError(f"{label} must be >= 0 {unit}; got {_fmt(value)}")
    return float(arr) if arr.ndim == 0 else arr


def reject_unknown(where, kwargs, allowed=(), context=""):
    """Raise ``TypeError`` for keywords not in *allowed*.

    Examples
    --------
    >>> reject_unknown("paper_model", {"kk": 1}, ["k1", "c"])
    Traceback (most recent call last):
    ...
    TypeError: paper_model() got an unexpected keyword 'kk'; allowed: c, k1
    """
    unknown = sorted(set(kwargs) - set(allowed))
    if unknown:
        names = ", ".join(repr(u) for u in unknown)
        raise TypeError(
            f"{where}() got an unexpected keyword {names}{context}; "
            f"allowed: {', '.join(sorted(allowed))}"
        )
