"""Shared test utilities."""

import numpy as np


def assert_frf_close(H, ref, rtol=1e-9):
    """Compare FRF arrays (..., nw, p, m) channel by channel.

    The tolerance of each channel is ``rtol`` times its own peak over frequency;
    channels that are identically zero in theory (a symmetric car's front wheel does
    not feel the rear road), recognised by a peak below 1e-8 of their output row's,
    are compared against ``rtol`` times the peak of that row.
    """
    H, ref = np.asarray(H), np.asarray(ref)
    assert H.shape == ref.shape
    chan = np.max(np.abs(ref), axis=-3, keepdims=True)
    row = np.max(chan, axis=-1, keepdims=True)
    scale = np.where(chan < 1e-8 * row, row, chan)
    err = np.abs(H - ref) / scale
    assert np.all(np.isfinite(err)), "non-finite FRF values"
    assert err.max() <= rtol, f"max scaled FRF error {err.max():.3g} > {rtol:g}"


def frf_ss(sys, omega):
    """FRF of a python-control system as (nw, p, m)."""
    import control as ct

    return np.moveaxis(ct.frequency_response(sys, np.asarray(omega)).complex, -1, 0)
