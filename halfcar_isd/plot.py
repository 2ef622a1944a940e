r"""Plots: response maps (the paper's Fig. 2) and overlaid FRF magnitudes.

matplotlib is imported inside the functions; importing this module has no side
effects (no style, no rcParams).
"""

from __future__ import annotations

import numpy as np

__all__ = ["plot_frf", "plot_response_map"]

#: SI unit of each signal / parameter, for axis labels
SIGNAL_UNITS = {
    "zs": "m", "theta": "rad", "zu": "m", "zu_f": "m", "zu_r": "m",
    "body_acc": "m/s^2", "pitch_acc": "rad/s^2", "defl": "m", "defl_f": "m",
    "defl_r": "m", "tire": "N", "tire_f": "N", "tire_r": "N",
    "zr": "m", "zr_f": "m", "zr_r": "m", "F_s": "N", "M_s": "N m", "Fa": "N",
    "Fa_f": "N", "Fa_r": "N",
}
#: parameter name -> (display scale, display unit)
PARAM_UNITS = {
    "k": (1e-3, "kN/m"), "c": (1.0, "N s/m"), "b": (1.0, "kg"), "ms": (1.0, "kg"),
    "js": (1.0, "kg m^2"), "mu": (1.0, "kg"), "kt": (1e-3, "kN/m"), "ct": (1.0, "N s/m"),
    "lf": (1.0, "m"), "lr": (1.0, "m"),
}


def _param_unit(name):
    if name in PARAM_UNITS:
        return PARAM_UNITS[name]
    for prefix in ("kt", "ct", "mu", "k", "c", "b"):
        if name.startswith(prefix):
            return PARAM_UNITS[prefix]
    return (1.0, "")


def _axis_label(name):
    _, unit = _param_unit(name)
    return f"{name} ({unit})" if unit else name


def _ratio_unit(output, input):
    uo, ui = SIGNAL_UNITS.get(output, ""), SIGNAL_UNITS.get(input, "")
    if uo and ui:
        return f"{uo}/{ui}" if " " not in ui else f"{uo}/({ui})"
    return ""


def plot_response_map(m, kind="surface", ax=None, cmap="viridis", levels=12, log=False,
                      title=None):
    r"""Plot a :class:`~halfcar_isd.sweep.ResponseMap`.

    ``kind='surface'`` draws the peak :math:`\max_\omega |H|` as a 3-D surface with its
    contour lines projected onto the floor, as in the paper's Fig. 2;
    ``kind='contour'`` draws filled contours in the plane. Stiffnesses are shown
    in kN/m; infinite peaks (undamped modes) are left blank.

    Parameters
    ----------
    m : ResponseMap
    kind : {'surface', 'contour'}
    ax : matplotlib Axes, optional
        For ``'surface'`` a 3-D axes (``projection='3d'``). Default: a new figure.
    cmap : str
        Colormap (low peaks dark blue with the default).
    levels : int
        Number of contour levels.
    log : bool
        Plot :math:`\log_{10}` of the peak (useful when lightly damped corners
        dominate the scale).
    title : str, optional

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from halfcar_isd.vehicle import paper_model
    >>> from halfcar_isd.sweep import response_map
    >>> m = response_map(paper_model, x=('c', [50.0, 1000.0, 2000.0]), y=('b', [20.0, 220.0]))
    >>> ax = plot_response_map(m)
    >>> ax.name, ax.get_xlabel(), ax.get_ylabel()
    ('3d', 'c (N s/m)', 'b (kg)')
    """
    import matplotlib.pyplot as plt

    if kind not in ("surface", "contour"):
        raise ValueError(f"kind must be 'surface' or 'contour'; got {kind!r}")
    sx, _ = _param_unit(m.x_name)
    sy, _ = _param_unit(m.y_name)
    X, Y = np.meshgrid(m.x * sx, m.y * sy)
    Z = np.where(np.isfinite(m.peak), m.peak, np.nan)
    unit = _ratio_unit(m.output, m.input)
    zlabel = f"peak |{m.output}/{m.input}|" + (f" ({unit})" if unit else "")
    if log:
        Z = np.log10(Z)
        zlabel = f"log10 {zlabel}"
    if ax is None:
        fig = plt.figure(figsize=(6.4, 4.8))
        ax = fig.add_subplot(111, projection="3d" if kind == "surface" else None)
    if kind == "surface":
        if getattr(ax, "name", "") != "3d":
            raise ValueError("kind='surface' needs a 3-D axes (projection='3d')")
        zmin, zmax = np.nanmin(Z), np.nanmax(Z)
        floor = zmin - 0.25 * (zmax - zmin if zmax > zmin else 1.0)
        ax.plot_surface(X, Y, Z, cmap=cmap, rstride=1, cstride=1, linewidth=0.1,
                        edgecolor="k", alpha=0.9, antialiased=True)
        if len(m.x) > 1 and len(m.y) > 1 and zmax > zmin:
            ax.contour(X, Y, Z, levels=levels, zdir="z", offset=floor, cmap=cmap)
        ax.set_zlim(floor, zmax)
        ax.set_zlabel(zlabel)
    else:
        if len(m.x) > 1 and len(m.y) > 1:
            cs = ax.contourf(X, Y, Z, levels=levels, cmap=cmap)
            ax.contour(X, Y, Z, levels=cs.levels, colors="k", linewidths=0.4)
            ax.figure.colorbar(cs, ax=ax, label=zlabel)
        else:
            ax.scatter(X.ravel(), Y.ravel(), c=Z.ravel(), cmap=cmap)
    ax.set_xlabel(_axis_label(m.x_name))
    ax.set_ylabel(_axis_label(m.y_name))
    if title is not None:
        ax.set_title(title)
    return ax


def plot_frf(models, input="zr_f", outputs=("body_acc",), omega=None, Hz=False, labels=None,
             dB=False, axes=None):
    r"""Overlaid Bode magnitude plots of several models, one panel per output.

    The FRFs are python-control's: ``ct.frequency_response(model.system(), omega)``,
    :math:`|H(i\omega)|` of each output per unit of ``input``.

    Parameters
    ----------
    models : model or list of models
        Toolbox vehicle models (anything with ``system()``) or python-control
        systems with named signals.
    input : str
        Input signal, e.g. ``'zr_f'`` (m) or ``'F_s'`` (N).
    outputs : str or list of str
        Output signals, e.g. ``['body_acc', 'tire_f']``.
    omega : array_like, optional
        Angular frequencies, rad/s (default: 400 points from 0.1 to 300 rad/s).
    Hz : bool
        Frequency axis in Hz (``omega`` is still given in rad/s).
    labels : list of str, optional
        Legend entries (default: the models' names).
    dB : bool
        Magnitude in dB instead of a logarithmic axis.
    axes : array of matplotlib Axes, optional
        One per output.

    Returns
    -------
    fig : matplotlib.figure.Figure
    axes : ndarray of Axes

    Examples
    --------
    >>> from halfcar_isd.vehicle import paper_model
    >>> fig, axes = plot_frf([paper_model('isd'), paper_model('conventional')], input='zr_f',
    ...                      outputs=['body_acc', 'tire_f'], Hz=True)
    >>> len(axes), [len(ax.lines) for ax in axes]
    (2, [2, 2])
    """
    import control as ct
    import matplotlib.pyplot as plt

    if not isinstance(models, (list, tuple)):
        models = [models]
    if len(models) == 0:
        raise ValueError("plot_frf() needs at least one model")
    if isinstance(outputs, str):
        outputs = [outputs]
    outputs = list(outputs)
    if not outputs:
        raise ValueError("plot_frf() needs at least one output")
    if omega is None:
        omega = np.geomspace(0.1, 300.0, 400)
    w = np.asarray(omega, dtype=float).reshape(-1)
    if w.size < 2 or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("omega must hold at least 2 finite frequencies > 0 rad/s")
    if labels is None:
        labels = [getattr(mdl, "name", None) or f"model {k}" for k, mdl in enumerate(models)]
    if len(labels) != len(models):
        raise ValueError(f"got {len(labels)} labels for {len(models)} models")
    systems = [mdl.system() if hasattr(mdl, "system") else mdl for mdl in models]
    if axes is None:
        fig, axes = plt.subplots(len(outputs), 1, sharex=True, squeeze=False,
                                 figsize=(6.4, 2.2 + 1.8 * len(outputs)))
        axes = axes[:, 0]
    else:
        axes = np.atleast_1d(axes)
        fig = axes[0].figure
    if len(axes) != len(outputs):
        raise ValueError(f"got {len(axes)} axes for {len(outputs)} outputs")
    f = w / (2 * np.pi) if Hz else w
    for sys, label in zip(systems, labels, strict=True):
        ins, outs = list(sys.input_labels), list(sys.output_labels)
        if input not in ins:
            raise ValueError(f"unknown input {input!r} of {label}; available: {', '.join(ins)}")
        fr = ct.frequency_response(sys, w, squeeze=False)
        for ax, out in zip(axes, outputs, strict=True):
            if out not in outs:
                raise ValueError(f"unknown output {out!r} of {label}; available: "
                                 f"{', '.join(outs)}")
            mag = fr.magnitude[outs.index(out), ins.index(input)]
            if dB:
                ax.semilogx(f, 20 * np.log10(mag), label=label)
            else:
                ax.loglog(f, mag, label=label)
    for ax, out in zip(axes, outputs, strict=True):
        unit = _ratio_unit(out, input)
        ax.set_ylabel(f"|{out}/{input}|" + (" (dB)" if dB else (f" ({unit})" if unit else "")))
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
    axes[-1].set_xlabel("frequency (Hz)" if Hz else "frequency (rad/s)")
    return fig, axes
