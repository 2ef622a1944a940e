"""Notes on exceptions: what was being computed when an error was raised."""

from __future__ import annotations

__all__ = ["add_note", "chunk_failed"]


def add_note(err, text):
    """Attach ``text`` to the exception ``err`` (PEP 678 note, shown under its message).

    The exception keeps its type and traceback, so callers that catch ``ValueError``
    still do; Python 3.10 (no ``add_note``) stores the note in ``__notes__`` without
    showing it.
    """
    if hasattr(err, "add_note"):
        err.add_note(text)
    else:                                             # pragma: no cover - Python 3.10
        err.__notes__ = [*getattr(err, "__notes__", []), text]


def chunk_failed(err, label, index, chunk, describe, total=None, where=""):
    """Annotate ``err`` raised by chunk ``index`` with the chunk's parameters."""
    of = f" of {total}" if total is not None else ""
    what = f" ({describe(chunk)})" if describe is not None else ""
    add_note(err, f"{label or 'map_chunks'}: raised while computing chunk {index + 1}{of}"
                  f"{what}{where}")
