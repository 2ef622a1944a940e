r"""The paper's Fig. 2: FRF-peak response maps of the ISD half car.

Both maps show :math:`\max_{0 \le \omega \le 50} |[Z(\omega)^{-1}]_{00}|` (body
displacement per unit force on the body, m/N) of :func:`~halfcar_isd.paper_model`
(Table 1 parameters, ``k2 = 10 kN/m``):

- map 1: main stiffness ``k1`` from 20 to 100 kN/m by inertance ``b`` from 20 to
  220 kg, damping ``c = 1100 N s/m``;
- map 2: damping ``c`` from 50 to 2000 N s/m by inertance ``b``, ``k1 = 22 kN/m``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.sweep import response_map
from ..vehicles.cars import paper_model

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..analysis.sweep import ResponseMap

__all__ = ["paper_figure2", "paper_figure2_maps"]


def paper_figure2_maps(n: int | tuple[int, int] = 41, omega_max: float = 50.0,
                       progress: bool | None = None, build: Callable[..., Any] | None = None
                       ) -> tuple[ResponseMap, ResponseMap]:
    """Compute the two response maps of the paper's Fig. 2.

    Parameters
    ----------
    n : int or (int, int)
        Grid points per axis (``(nx, ny)`` for different counts). Default 41.
    omega_max : float
        Upper end of the frequency interval, rad/s. Default 50 (the paper's).
    progress : bool, optional
        Progress bar (default: automatic, see :func:`~halfcar_isd.response_map`).
    build : callable, optional
        Model builder taking ``k1``, ``c``, ``b`` as keywords (default
        :func:`~halfcar_isd.paper_model`; e.g. ``CarSetup.builder('isd')`` of a parameter
        file, :mod:`halfcar_isd.vehicles.paramfile`).

    Returns
    -------
    map1, map2 : ResponseMap
        ``k1 x b`` at ``c = 1100`` and ``c x b`` at ``k1 = 22e3``.

    Examples
    --------
    >>> m1, m2 = paper_figure2_maps(n=5)
    >>> m1.x_name, m1.y_name, m2.x_name, m1.peak.shape
    ('k1', 'b', 'c', (5, 5))
    """
    nx: Any
    ny: Any
    nx, ny = (n, n) if np.ndim(n) == 0 else tuple(n)  # type: ignore[arg-type]
    if int(nx) < 2 or int(ny) < 2:
        raise ValueError(f"n must be >= 2 grid points per axis; got {n!r}")
    b = np.linspace(20.0, 220.0, int(ny))
    build = paper_model if build is None else build
    m1 = response_map(build, x=("k1", np.linspace(20e3, 100e3, int(nx))), y=("b", b),
                      fixed={"c": 1100.0}, input="F_s", output="zs", omega_max=omega_max,
                      progress=progress)
    m2 = response_map(build, x=("c", np.linspace(50.0, 2000.0, int(nx))), y=("b", b),
                      fixed={"k1": 22e3}, input="F_s", output="zs", omega_max=omega_max,
                      progress=progress)
    return m1, m2


def paper_figure2(maps: tuple[ResponseMap, ResponseMap] | None = None,
                  n: int | tuple[int, int] = 41,
                  kind: str = "surface", log: bool = False, cmap: str = "viridis") -> Figure:
    r"""Both response maps of the paper's Fig. 2 in one figure.

    Left: peak of :math:`|[Z(\omega)^{-1}]_{00}|` over ``k1`` (kN/m) and ``b`` (kg) at
    ``c = 1100 N s/m``; right: over ``c`` (N s/m) and ``b`` at ``k1 = 22 kN/m``;
    ``0 <= omega <= 50 rad/s``.

    Parameters
    ----------
    maps : (ResponseMap, ResponseMap), optional
        Precomputed maps (from :func:`paper_figure2_maps`); computed if omitted.
    n : int
        Grid points per axis when computing. Default 41.
    kind : {'surface', 'contour'}
        3-D surfaces with contour projections (as in the paper) or filled contours.
    log : bool
        Plot log10 of the peaks.
    cmap : str
        Colormap.

    Returns
    -------
    matplotlib.figure.Figure
        With the maps attached as ``fig.maps``.

    Examples
    --------
    >>> fig = paper_figure2(n=5)
    >>> len(fig.axes) >= 2, fig.maps[0].shape
    (True, (5, 5))
    """
    import matplotlib.pyplot as plt

    from ..analysis.plot import plot_response_map

    m1, m2 = paper_figure2_maps(n) if maps is None else maps
    proj = "3d" if kind == "surface" else None
    fig: Any = plt.figure(figsize=(12.0, 5.0), layout=None if proj else "constrained")
    ax1 = fig.add_subplot(1, 2, 1, projection=proj)
    ax2 = fig.add_subplot(1, 2, 2, projection=proj)
    plot_response_map(m1, kind=kind, ax=ax1, log=log, cmap=cmap,
                      title="inertance and stiffness (c = 1100 N s/m)")
    plot_response_map(m2, kind=kind, ax=ax2, log=log, cmap=cmap,
                      title="inertance and damping (k1 = 22 kN/m)")
    fig.suptitle(r"Peak of $|[Z(\omega)^{-1}]_{00}|$ over $0 \leq \omega \leq 50$ rad/s")
    fig.maps = (m1, m2)
    return fig
