"""Progress of long computations on stderr (a bar on a terminal, whole lines in a log)."""

from __future__ import annotations

import sys
import time
from typing import Any

__all__ = ["Progress"]


class Progress:
    """Progress of a map on stderr, shown once a map is predicted to take > 2 s.

    On a terminal: a ``tqdm`` bar (or, without tqdm, one line redrawn in place). Not on
    a terminal (log files, pipes): silent unless asked for with ``enabled=True``, and
    then whole lines at each quarter, never carriage returns.
    """

    def __init__(self, label, enabled=None, after=2.0, stream=None):
        self.label, self.enabled, self.after = label, enabled, after
        self.stream = sys.stderr if stream is None else stream
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()
        self.shown = False
        self.bar: Any = None        # None: not started; False: plain lines; else tqdm
        self.next_quarter = 1

    def __call__(self, done, total):
        if self.enabled is False or (self.enabled is None and not self.tty):
            return
        el = time.perf_counter() - self.t0
        predicted = el * total / max(done, 1)
        if not self.shown and not (self.enabled or predicted > self.after):
            return
        self.shown = True
        if self.tty:
            self._terminal(done, total, el, predicted)
            return
        while self.next_quarter <= 4 and done >= self.next_quarter * total / 4:
            self.next_quarter += 1
        if done < total and self.next_quarter - 1 == getattr(self, "_printed", 0):
            return
        self._printed = self.next_quarter - 1
        self.stream.write(self._line(done, total, el, predicted) + "\n")
        self.stream.flush()

    def _line(self, done, total, el, predicted):
        frac = done / total
        bar = "#" * int(30 * frac)
        return (f"{self.label} [{bar:<30}] {100 * frac:5.1f}% {el:6.1f} s elapsed, "
                f"~{max(predicted - el, 0):.0f} s left")

    def _terminal(self, done, total, el, predicted):
        if self.bar is None:
            try:
                from tqdm.auto import tqdm
            except ImportError:
                tqdm = None
            self.bar = False if tqdm is None else tqdm(total=total, desc=self.label,
                                                       unit="pt", file=self.stream,
                                                       leave=False)
            self._n = 0
        if self.bar is False:
            end = "\n" if done >= total else ""
            self.stream.write("\r" + self._line(done, total, el, predicted) + end)
            self.stream.flush()
            return
        self.bar.update(done - self._n)
        self._n = done
        if done >= total:
            self.bar.close()
