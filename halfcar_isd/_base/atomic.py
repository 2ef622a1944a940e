"""Atomic file writes: a file appears under its name complete, or not at all.

Every writer goes to a temporary file in the target's own folder (so that the final
:func:`os.replace` is a rename within one file system, atomic on POSIX and Windows);
the temporary file is flushed and ``fsync``-ed, then renamed over the target. On any
error, including ``KeyboardInterrupt``, the temporary file is removed and an earlier
file of that name is left untouched.

Only regular files are ever replaced. A symbolic link is written through: the new
file replaces the link's target (the temporary file is made beside the target, so the
rename stays atomic) and the link is kept; a dangling link creates its target. A path
that names anything else -- a named pipe, a device such as ``/dev/null``, a socket,
``/proc/self/fd/1`` opened on a terminal or a pipe -- is refused with
:class:`NotRegularFileError` before anything is written (:func:`check_target`).

* :func:`atomic_path` -- a temporary *path* for writers that want a file name
  (``matplotlib`` ``savefig``, ``np.savetxt``); the temporary name keeps the target's
  suffix, so writers that choose a format by suffix still do.
* :func:`atomic_open` -- an open file object, committed when the ``with`` block ends.
* :func:`write_text_atomic` -- one string.
* :class:`AtomicBatch` -- several files that replace their targets together, only
  once every one of them has been written completely.
* :func:`check_writable_dir` -- create a folder if needed and prove that files can be
  created in it (by creating and removing one: permission bits alone say nothing for
  root, nor for read-only mounts).
* :func:`check_target` -- the regular file a write to a path would replace (symbolic
  links followed), or :class:`NotRegularFileError`.
* :func:`read_regular` -- the bytes of a regular file, at most a given size: named
  pipes (which block), devices (``/dev/zero`` never ends) and oversized files are
  refused instead of read.

A process killed outright (``SIGKILL``, power loss) cannot clean up: it may leave a
hidden ``.<name>.<random>.tmp<suffix>`` file beside the target, never a damaged target.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import stat
from pathlib import Path

__all__ = ["AtomicBatch", "FileTooLargeError", "NotRegularFileError", "atomic_open",
           "atomic_path", "check_target", "check_writable_dir", "read_regular",
           "write_text_atomic"]

_TMP_TAG = ".tmp"


def _temp_name(target):
    # keep the suffix (savefig picks the format from it; np.savetxt compresses .gz);
    # bound the length so that a long target name does not exceed NAME_MAX
    name = target.name
    return f".{name[:100]}.{secrets.token_hex(6)}{_TMP_TAG}{target.suffix[:20]}"


def _create_temp(target):
    """Create an empty temporary file beside ``target``; return its path.

    The file is created with the usual permissions (``0o666`` less the umask), or the
    permissions of the file it will replace, rather than ``mkstemp``'s ``0o600``.
    """
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except OSError:
        mode = None
    for _ in range(100):
        tmp = target.with_name(_temp_name(target))
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        except FileExistsError:
            continue
        try:
            if mode is not None:
                os.chmod(fd if os.chmod in os.supports_fd else tmp, mode)
        except OSError:
            pass
        finally:
            os.close(fd)
        return tmp
    raise FileExistsError(f"cannot create a temporary file beside {target}")  # pragma: no cover


def _fsync_file(path):
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(folder):
    # makes the rename itself durable; not possible everywhere (Windows), so best effort
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _remove(path):
    with contextlib.suppress(FileNotFoundError):
        os.remove(path)


class NotRegularFileError(ValueError):
    """The path names something other than a regular file (a pipe, a device, ...)."""


class FileTooLargeError(ValueError):
    """A file larger than the reader's limit."""


def _kind(mode):
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a pipe (FIFO)"
    if stat.S_ISCHR(mode):
        return "a character device"
    if stat.S_ISBLK(mode):
        return "a block device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a regular file"         # pragma: no cover - doors, ports, whiteouts


def _name(path, what="file"):
    """``path`` as a str (``ValueError`` if empty or with a NUL, ``TypeError`` if no path)."""
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"expected a {what} path (str or os.PathLike); got {path!r}")
    s = os.fspath(path)
    if isinstance(s, bytes):
        s = os.fsdecode(s)
    if s == "":
        raise ValueError(f"empty {what} name")
    if "\0" in s:
        raise ValueError(f"the {what} name {s!r} contains a NUL character")
    return s


def _check_mode(s, mode, doing):
    """Refuse anything but a regular file: a folder (``IsADirectoryError``), or other."""
    if stat.S_ISDIR(mode):
        raise IsADirectoryError(f"{s} is a folder, not a file name")
    if not stat.S_ISREG(mode):
        raise NotRegularFileError(f"{s} is {_kind(mode)}, not a regular file: {doing}")


def check_target(path):
    """The file that a write to ``path`` replaces: symbolic links followed, checked.

    Returns the real path (absolute, every link resolved) of an existing regular file,
    or of a file to be created (``path`` is missing, or is a dangling link). Anything
    else is refused before anything is written.

    Raises
    ------
    NotRegularFileError
        ``path`` (or what its links lead to) is a named pipe, a device, a socket, or a
        ``/proc`` link to one (``/proc/self/fd/1`` on a terminal or a pipe), or its real
        name cannot be told (a link to a deleted file). A ``ValueError``.
    IsADirectoryError
        ``path`` is a folder.
    ValueError, TypeError
        An empty name, a NUL character in it, or no path at all.
    OSError
        A link loop, or a parent that is not a folder.

    Examples
    --------
    >>> import os, tempfile
    >>> folder = tempfile.mkdtemp()
    >>> os.symlink('real.csv', os.path.join(folder, 'link.csv'))
    >>> check_target(os.path.join(folder, 'link.csv')).name
    'real.csv'
    >>> check_target(os.devnull)
    Traceback (most recent call last):
    ...
    halfcar_isd._base.atomic.NotRegularFileError: /dev/null is a character device, ...
    """
    s = _name(path)
    doing = "a written file would replace it; give the name of a regular file"
    try:
        st = os.stat(s)                             # follows the links
    except FileNotFoundError:
        st = None
    real = os.path.realpath(s)
    if st is None:
        if os.path.lexists(real):                   # pragma: no cover - a race, or /proc
            raise NotRegularFileError(f"{s}: cannot tell which file it names ({real})")
        return Path(real)
    _check_mode(s, st.st_mode, doing)
    try:
        same = os.path.samestat(st, os.stat(real))
    except OSError:
        same = False
    if not same:                                    # /proc/self/fd/N of a deleted file
        raise NotRegularFileError(f"{s}: cannot tell which file it names (it leads to "
                                  f"{real!r})")
    return Path(real)


def _still_replaceable(target):
    """Just before the rename: the target is (still) a regular file, or absent."""
    try:
        mode = os.lstat(target).st_mode
    except FileNotFoundError:
        return
    _check_mode(target, mode, "it changed while the new file was written; not replaced")


def read_regular(path, limit, what="file"):
    """The bytes of the regular file ``path``, refused if larger than ``limit`` bytes.

    Never blocks and never reads without end: a named pipe (which would wait for a
    writer), a device (``/dev/zero`` and ``/dev/urandom`` never end) or a folder is
    refused before it is read; a file is read with a cap of ``limit + 1`` bytes, so a
    file that grows while read, or a pseudo-file that reports size 0, is bounded too.

    Raises
    ------
    NotRegularFileError, FileTooLargeError
        ``ValueError`` subclasses naming the path.
    ValueError, TypeError
        An empty name, a NUL character in it, or no path.
    OSError
        The file cannot be opened or read (missing, no permission).

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), 'a.toml')
    >>> write_text_atomic(path, 'x = 1\\n')
    >>> read_regular(path, 100)
    b'x = 1\\n'
    """
    s = _name(path, what)
    doing = f"only a regular file is read as a {what}"
    _check_mode(s, os.stat(s).st_mode, doing)       # before opening: no device is opened
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    fd = os.open(s, flags)
    try:
        st = os.fstat(fd)                           # what was opened, not what was named
        _check_mode(s, st.st_mode, doing)
        if st.st_size > limit:
            raise FileTooLargeError(f"{s}: {st.st_size} bytes; a {what} is at most "
                                    f"{limit} bytes")
        parts, n = [], 0
        while True:
            part = os.read(fd, min(1 << 20, limit + 1 - n))
            if not part:
                break
            parts.append(part)
            n += len(part)
            if n > limit:
                raise FileTooLargeError(f"{s}: more than {limit} bytes; a {what} is at "
                                        f"most {limit} bytes")
    finally:
        os.close(fd)
    return b"".join(parts)


@contextlib.contextmanager
def atomic_path(path):
    """Context manager: a temporary path beside ``path``, renamed to ``path`` on success.

    The writer in the ``with`` block writes the complete file to the yielded path (and
    closes it); when the block ends without error the file is ``fsync``-ed and renamed
    to ``path`` with :func:`os.replace`. If the block raises (anything, including
    ``KeyboardInterrupt``), the temporary file is removed, ``path`` is left as it was
    and the exception propagates.

    Parameters
    ----------
    path : str or os.PathLike
        The target file. Its folder must exist.

    Yields
    ------
    pathlib.Path
        The temporary file (exists, empty), in the same folder, with the same suffix.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> target = os.path.join(tempfile.mkdtemp(), 'values.txt')
    >>> with atomic_path(target) as tmp:
    ...     np.savetxt(tmp, [1.0, 2.0])
    >>> np.loadtxt(target).tolist()
    [1.0, 2.0]
    """
    target = check_target(path)
    tmp = _create_temp(target)
    try:
        yield tmp
        _fsync_file(tmp)
        _still_replaceable(target)
        os.replace(tmp, target)
    except BaseException:
        _remove(tmp)
        raise
    _fsync_dir(target.parent)


@contextlib.contextmanager
def atomic_open(path, mode="w", **kwargs):
    """Context manager: :func:`open` a temporary file, renamed to ``path`` on success.

    ``mode`` is ``'w'``, ``'wt'`` or ``'wb'`` (optionally with ``+``); other
    keywords go to :func:`open` (``encoding``, ``newline``, ...). The file is flushed,
    ``fsync``-ed, closed and renamed when the block ends without error; on error it is
    removed and ``path`` keeps its earlier content.

    Examples
    --------
    >>> import os, tempfile
    >>> target = os.path.join(tempfile.mkdtemp(), 'notes.txt')
    >>> with atomic_open(target, encoding='utf-8') as fh:
    ...     _ = fh.write('complete or nothing\\n')
    >>> open(target).read()
    'complete or nothing\\n'
    """
    if mode.replace("+", "") not in ("w", "wb", "wt"):
        raise ValueError(f"atomic_open writes a new file: mode must be 'w' or 'wb'; got "
                         f"{mode!r}")
    with atomic_path(path) as tmp, open(tmp, mode, **kwargs) as fh:
        yield fh
        fh.flush()      # closed here, fsync-ed and renamed by atomic_path


def write_text_atomic(path, text, encoding="utf-8", newline=None):
    """Write ``text`` to ``path`` atomically (see :func:`atomic_open`).

    Examples
    --------
    >>> import os, tempfile
    >>> target = os.path.join(tempfile.mkdtemp(), 'table.md')
    >>> write_text_atomic(target, '| a |\\n')
    >>> open(target).read()
    '| a |\\n'
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str; got {type(text).__name__}")
    with atomic_open(path, "w", encoding=encoding, newline=newline) as fh:
        fh.write(text)


class AtomicBatch:
    """Several files that replace their targets together, once all are complete.

    :meth:`path` returns a temporary file beside each target; write the targets'
    content there. :meth:`commit` (called when a ``with`` block ends without error)
    ``fsync``-s every temporary file and renames each over its target; on error (or
    :meth:`abort`) every temporary file is removed and no target is touched. A rerun
    that fails half-way therefore leaves the earlier set of files exactly as it was.

    The renames of :meth:`commit` are atomic one by one, not as a set: should one
    of them fail (it practically never does within one folder), the targets renamed
    before it hold the new content and the others the old, each file complete.

    Examples
    --------
    >>> import os, tempfile
    >>> folder = tempfile.mkdtemp()
    >>> with AtomicBatch() as batch:
    ...     for name in ('a.txt', 'b.txt'):
    ...         with open(batch.path(os.path.join(folder, name)), 'w') as fh:
    ...             _ = fh.write(name)
    ...     sorted(os.listdir(folder)) == ['a.txt', 'b.txt']     # not yet in place
    False
    >>> sorted(os.listdir(folder))
    ['a.txt', 'b.txt']
    """

    def __init__(self):
        self._pending = []          # (temporary path, target)
        self._done = False

    def path(self, target):
        """A new temporary file (empty) beside ``target``, renamed to it on commit."""
        if self._done:
            raise RuntimeError("this AtomicBatch has already been committed or aborted")
        target = check_target(target)
        if any(t == target for _, t in self._pending):
            raise ValueError(f"{target} is already part of this batch")
        tmp = _create_temp(target)
        self._pending.append((tmp, target))
        return tmp

    def commit(self):
        """Make every file durable, then rename each over its target."""
        if self._done:
            raise RuntimeError("this AtomicBatch has already been committed or aborted")
        folders = {t.parent for _, t in self._pending}
        try:
            for tmp, _ in self._pending:
                _fsync_file(tmp)
            for _, target in self._pending:
                _still_replaceable(target)
            while self._pending:
                tmp, target = self._pending[0]
                os.replace(tmp, target)
                self._pending.pop(0)
        except BaseException:
            self.abort()
            raise
        self._done = True
        for folder in folders:
            _fsync_dir(folder)

    def abort(self):
        """Remove every temporary file; the targets stay as they were."""
        for tmp, _ in self._pending:
            _remove(tmp)
        self._pending.clear()
        self._done = True

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.commit()
        else:
            self.abort()
        return False


def check_writable_dir(path):
    """Create the folder ``path`` if missing (with its parents); check files can be made.

    The check creates and removes an empty file in the folder: permission bits say
    nothing for root, nor for read-only mounts or pseudo file systems.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    ValueError
        ``path`` is empty (or blank).
    NotADirectoryError
        ``path`` exists and is not a folder.
    OSError
        The folder cannot be created (a parent is a file, no permission, ``/proc``), or
        a file cannot be created in it. The message says which, and why.
    """
    s = os.fspath(path)
    if isinstance(s, bytes):
        s = os.fsdecode(s)
    if not isinstance(s, str) or s.strip() == "":
        raise ValueError(f"the folder name is {'blank' if s else 'empty'} ({s!r})")
    folder = Path(s)
    if folder.exists() and not folder.is_dir():
        raise NotADirectoryError(f"{folder} exists and is not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise type(err)(f"cannot create the folder {folder}: "
                        f"{err.strerror or err}") from err
    if not folder.is_dir():     # pragma: no cover - mkdir succeeded, yet no folder
        raise NotADirectoryError(f"{folder} is not a folder")
    try:
        probe = _create_temp(folder / "write-test")
        _remove(probe)
    except OSError as err:
        raise type(err)(f"cannot create files in the folder {folder}: "
                        f"{err.strerror or err}") from err
    return folder
