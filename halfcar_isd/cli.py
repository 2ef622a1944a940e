"""The ``halfcar-isd`` command (also ``python -m halfcar_isd``).

``halfcar-isd reproduce [--out DIR]`` reproduces the source paper on default settings:
modal summary of the paper's vehicle, FRF summary, and the paper's figures and tables
where available. ``halfcar-isd modes`` prints the modes of the ISD and conventional cars.

The output folder is checked (created if missing, writable) before anything is
computed; the files are written to temporary names and renamed into place only once
all are complete, so a failed or interrupted rerun leaves earlier results intact.
Errors are reported in one line on stderr with exit status 2 (``--debug``: the full
traceback).
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import traceback

import numpy as np

from .atomic import AtomicBatch, check_writable_dir, write_text_atomic

__all__ = ["main"]


def _print_modes(out):
    from .modes import modes
    from .vehicle import paper_model

    for suspension in ("isd", "conventional"):
        print(f"\nModes of paper_model({suspension!r}):", file=out)
        print(modes(paper_model(suspension)), file=out)


def _frf_summary(out):
    from .vehicle import paper_model

    w = np.linspace(0.0, 50.0, 5001)
    print("\nBody displacement receptance |[Z(w)^-1]_00| (F_s -> zs), 0-50 rad/s:", file=out)
    for suspension in ("isd", "conventional"):
        H = np.abs(paper_model(suspension).matrices().frf(w, "F_s", "zs")[:, 0, 0])
        i = int(np.argmax(H))
        print(f"  {suspension:>12}: peak {H[i]:.4e} m/N at {w[i]:.2f} rad/s "
              f"(static {H[0]:.4e} m/N; 0.01 rad/s grid)", file=out)


class CommandError(Exception):
    """An error the command reports in one line (``halfcar-isd: error: ...``)."""


class _Terminated(BaseException):
    """SIGTERM, raised as an exception so that temporary files are removed."""


#: the files ``reproduce`` writes
ARTEFACTS = ("figure2_map1.csv", "figure2_map2.csv", "figure2.png", "figure2_log_contour.png",
             "table2.md", "figure3.png")


def _output_folder(out_dir):
    """The output folder, created and proved writable before anything is computed."""
    try:
        folder = check_writable_dir(out_dir)
    except (OSError, ValueError) as err:
        raise CommandError(f"--out {str(out_dir)!r}: {err}") from err
    for name in ARTEFACTS:
        if (folder / name).is_dir():
            raise CommandError(f"--out {str(out_dir)!r}: {folder / name} is a folder; the "
                               f"command writes a file of that name")
    return folder


def reproduce(out_dir, stream=None):
    """Run the paper reproduction and write its artefacts into ``out_dir``.

    The folder is created if missing and checked to be writable before anything is
    computed. Every artefact goes to a temporary file beside its target; the targets are
    replaced only once all of them are complete, so a run that fails (or is
    interrupted) leaves the files of an earlier run exactly as they were.

    Raises
    ------
    CommandError
        The output folder is unusable, or an artefact could not be written.
    """
    stream = sys.stdout if stream is None else stream
    out_dir = _output_folder(out_dir)
    print("halfcar_isd: reproducing 'Use of the inerter device in automotive suspensions: "
          "parametric study'", file=stream)
    _print_modes(stream)
    _frf_summary(stream)
    batch = AtomicBatch()
    try:
        with batch:
            _figure2(out_dir, stream, batch)
            _table2_and_figure3(out_dir, stream, batch)
    except CommandError as err:
        raise CommandError(f"{err}; the files already in {out_dir} were left as they "
                           f"were") from err
    except OSError as err:          # renaming the complete files into place
        raise CommandError(f"cannot move the new files into {out_dir}: "
                           f"{err.strerror or err}") from err
    print(f"\nWrote the artefacts to {out_dir}/", file=stream)
    return 0


def _write(batch, target, writer):
    """``writer(path)`` into the batch's temporary file for ``target``."""
    try:
        writer(batch.path(target))
    except OSError as err:
        raise CommandError(f"cannot write {target}: {err.strerror or err}") from err


def _figure2(out_dir, out, batch, n=101):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .paper_fig2 import paper_figure2, paper_figure2_maps

    maps = paper_figure2_maps(n=n)
    for i, m in enumerate(maps, start=1):
        _write(batch, out_dir / f"figure2_map{i}.csv", m.to_csv)
        j, k = np.unravel_index(np.argmin(m.peak), m.peak.shape)
        print(f"\nFig. 2 map {i} ({m.x_name} x {m.y_name}, {n}x{n}, exact peaks over "
              f"0-50 rad/s): peak {m.peak.min():.4g} .. {m.peak.max():.4g} m/N; "
              f"minimum at {m.x_name} = {m.x[k]:.4g}, {m.y_name} = {m.y[j]:.4g}", file=out)
    for kind in ("surface", "contour"):
        fig = paper_figure2(maps=maps, kind=kind, log=kind == "contour")
        name = "figure2.png" if kind == "surface" else "figure2_log_contour.png"
        try:
            _write(batch, out_dir / name, lambda p, fig=fig: fig.savefig(p, dpi=120))
        finally:
            plt.close(fig)
        print(f"Fig. 2 ({kind}) -> {out_dir / name}", file=out)


def _table2_and_figure3(out_dir, out, batch):
    import matplotlib

    matplotlib.use("Agg")  # files only; the CLI never opens a window
    import matplotlib.pyplot as plt

    from .paper_fig3 import paper_figure3, paper_table2

    table = paper_table2()
    _write(batch, out_dir / "table2.md",
           lambda p: write_text_atomic(p, table.to_markdown() + "\n"))
    print("\nTable 2 (ours beside the paper's; the paper's road and conventional suspension "
          "are unspecified, see docs/road_responses.rst):\n", file=out)
    print(table.to_markdown(), file=out)
    fig = paper_figure3()
    try:
        _write(batch, out_dir / "figure3.png", lambda p: fig.savefig(p, dpi=120))
    finally:
        plt.close(fig)
    print(f"Fig. 3 -> {out_dir / 'figure3.png'}", file=out)


def _parser():
    parser = argparse.ArgumentParser(
        prog="halfcar-isd",
        description="Inerter-spring-damper half-car toolbox: reproduce the source paper "
                    "(Fig. 2 maps, Table 2, Fig. 3) or print the vehicles' modes.")
    debug = dict(action="store_true", help="on an error, show the full traceback")
    parser.add_argument("--debug", default=False, **debug)
    sub = parser.add_subparsers(dest="command")
    rep = sub.add_parser("reproduce", help="reproduce the paper (default)")
    rep.add_argument("--out", default="results",
                     help="output folder, created if missing (default: results)")
    # SUPPRESS: a subcommand's default must not undo ``halfcar-isd --debug reproduce``
    rep.add_argument("--debug", default=argparse.SUPPRESS, **debug)
    modes = sub.add_parser("modes", help="print the modes of the paper's vehicles")
    modes.add_argument("--debug", default=argparse.SUPPRESS, **debug)
    return parser


def _one_line(err):
    if isinstance(err, CommandError):
        msg = str(err)
    elif isinstance(err, OSError) and err.strerror:
        msg = err.strerror + (f": {err.filename}" if err.filename else "")
    else:
        msg = f"{type(err).__name__}: {err}" if str(err) else type(err).__name__
    return " ".join(part.strip() for part in msg.splitlines() if part.strip())


def _on_sigterm(signum, frame):
    raise _Terminated


def _report(line, debug):
    try:
        sys.stdout.flush()
    except (OSError, ValueError):
        pass
    if debug:
        traceback.print_exc()
    else:
        print(f"halfcar-isd: {line}", file=sys.stderr)


def main(argv=None):
    """Entry point of the ``halfcar-isd`` command; returns the exit status.

    0 on success; 2 on an error, reported in one line on stderr (``--debug`` shows the
    traceback instead); 130 when interrupted (Ctrl-C), 143 on SIGTERM. Files written
    before are never left damaged (see :func:`reproduce`).
    """
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:                    # --help, or a usage error (status 2)
        return exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    debug = bool(getattr(args, "debug", False))
    handle_term = threading.current_thread() is threading.main_thread()
    if handle_term:
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        if args.command == "modes":
            _print_modes(sys.stdout)
            return 0
        return reproduce(getattr(args, "out", "results"))
    except KeyboardInterrupt:
        _report("interrupted", debug)
        return 130
    except _Terminated:
        _report("terminated (SIGTERM)", debug)
        return 128 + int(signal.SIGTERM)
    except Exception as err:
        _report(f"error: {_one_line(err)}", debug)
        return 2
    finally:
        if handle_term:
            signal.signal(signal.SIGTERM, signal.SIG_DFL if previous is None else previous)
