"""Atomic outputs: write beside the target, flush to disk, rename on success.

A file is written to a hidden temporary file in the target's folder, synced
(``fsync``) and renamed over the target in one step, and the folder is
synced, so a reader sees the old file or the complete new one and never a
part.  A folder (PNG frames) is written as a fresh hidden sibling folder and
then renamed into place, or swapped with the old folder in one step
(``renameat2(RENAME_EXCHANGE)`` where Linux has it) before the old one is
removed.  On any exception, including ``KeyboardInterrupt``, the temporary
file or folder is removed and the target is left as it was.

A Ctrl-C can also land where no clean-up of the block runs: at the very
start of the ``with`` statement's ``__exit__`` (CPython checks for signals
on entering a function) or as ``__enter__`` returns.  The writer's generator
then cleans up only once it is collected, which a saved traceback (a
debugger, an error report) or a reference cycle can put off past the end of
the process.  So every temporary output is also listed while it is written,
and those still listed when the interpreter exits are removed then
(:func:`atexit`); only an uncatchable end (SIGKILL, a power cut) leaves one,
for :func:`leftovers` to find.
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import ctypes.util
import errno
import os
import secrets
import shutil
from collections.abc import Callable, Iterator
from pathlib import Path

from shapemorph.errors import InputFileError

__all__ = ["atomic_folder", "atomic_path", "cannot_write", "check_output_folder", "check_output_path", "leftovers"]

_TEMP_SUFFIX = ".part"
_TEMP_TOKEN_BYTES = 6  # random part of a temporary name: 12 hex digits


# Temporary outputs being written, each with the process writing it (a forked child inherits the list).
_PENDING: dict[Path, int] = {}


def _remove_pending() -> None:
    """Remove this process's temporary outputs whose writers never finished nor cleaned up (at exit)."""
    me = os.getpid()
    for tmp, pid in list(_PENDING.items()):
        if pid == me:
            if tmp.is_dir() and not tmp.is_symlink():
                shutil.rmtree(tmp, ignore_errors=True)
            else:
                with contextlib.suppress(OSError):
                    tmp.unlink()
            _PENDING.pop(tmp, None)


atexit.register(_remove_pending)


def cannot_write(target: str | os.PathLike[str], exc: OSError) -> InputFileError:
    """The one-line error for an output that could not be written (disk full, too large, read-only...)."""
    reason = exc.strerror or str(exc) or type(exc).__name__
    if exc.errno == errno.EFBIG:
        reason += " (the file size limit was reached)"
    return InputFileError(f"{target}: cannot be written ({reason})")


def _parent(p: Path) -> Path:
    return p.parent if str(p.parent) else Path(".")


def check_output_path(path: str | os.PathLike[str]) -> Path:
    """Fail early, with a clear message, if ``path`` cannot be written.

    Raises
    ------
    InputFileError
        If the folder does not exist, is not writable, or ``path`` is a folder.
    """
    p = Path(path)
    parent = _parent(p)
    if p.is_dir():
        raise InputFileError(f"{p}: is a folder, expected a file name")
    if not parent.is_dir():
        raise InputFileError(f"{p}: the folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise InputFileError(f"{p}: the folder {parent} is not writable")
    return p


def check_output_folder(path: str | os.PathLike[str], replaceable: Callable[[str], bool]) -> Path:
    """Fail early if the folder ``path`` cannot be written or replaced as a whole.

    Parameters
    ----------
    path : str or path-like
    replaceable : callable
        ``replaceable(name)`` tells whether a file already in the folder may
        be dropped with the old folder (e.g. an old frame).

    Raises
    ------
    InputFileError
        If ``path`` is a file, its parent is missing or not writable, or the
        folder holds anything else (replacing it would delete that).
    """
    target = Path(path)
    parent = _parent(target)
    if target.exists() and not target.is_dir():
        raise InputFileError(f"{target}: exists and is not a folder")
    if not parent.is_dir():
        raise InputFileError(f"{target}: the folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise InputFileError(f"{target}: the folder {parent} is not writable")
    if target.is_dir():
        others = sorted(e.name for e in os.scandir(target) if not (e.is_file() and replaceable(e.name)))
        if others:
            shown = ", ".join(others[:3]) + (", ..." if len(others) > 3 else "")
            raise InputFileError(f"{target}: holds other files ({shown}); the frames replace the folder as a "
                                 "whole, so write them into a new or empty folder")
    return target


def _fsync_path(path: Path, *, folder: bool = False) -> None:
    fd = os.open(path, os.O_RDONLY | (getattr(os, "O_DIRECTORY", 0) if folder else 0))
    try:
        os.fsync(fd)
    except OSError as exc:  # some file systems cannot sync folders; the data itself was synced
        if not folder or exc.errno not in (errno.EINVAL, errno.ENOTSUP, errno.EBADF):
            raise
    finally:
        os.close(fd)


def _temp_name(target: Path) -> Path:
    return _parent(target) / f".{target.name}.{secrets.token_hex(_TEMP_TOKEN_BYTES)}{_TEMP_SUFFIX}"


def leftovers(path: str | os.PathLike[str]) -> list[Path]:
    """The temporary files and folders a writer of ``path`` killed outright (SIGKILL, power cut) left beside it.

    Every writer works in ``.NAME.<12 hex digits>.part`` in the target's
    folder; a caught error or signal removes it, only an uncatchable end
    leaves it.  A batch runner retrying ``path`` sweeps these first.
    """
    target = Path(os.fspath(path).rstrip("/\\") or ".")
    prefix, digits = f".{target.name}.", 2 * _TEMP_TOKEN_BYTES
    try:
        names = os.listdir(_parent(target))
    except OSError:
        return []
    return [_parent(target) / name for name in names
            if name.startswith(prefix) and name.endswith(_TEMP_SUFFIX)
            and len(name) == len(prefix) + digits + len(_TEMP_SUFFIX)
            and all(c in "0123456789abcdef" for c in name[len(prefix):len(prefix) + digits])]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path in the destination folder; sync and rename it to ``path`` on success.

    The temporary file exists (empty, with the permissions a plain
    ``open()`` would give) when the block starts; the block writes it.

    Raises
    ------
    InputFileError
        If the file cannot be created or written (a read-only folder, a full
        disk, the file size limit...): one line naming ``path``.
    """
    target = check_output_path(path)
    tmp = _temp_name(target)
    _PENDING[tmp] = os.getpid()
    try:
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))  # 0o666 & ~umask
        except OSError as exc:  # e.g. /proc, a read-only mount: os.access cannot tell
            raise cannot_write(target, exc) from None
        try:
            yield tmp
            _fsync_path(tmp)
            os.replace(tmp, target)
            _fsync_path(_parent(target), folder=True)
        except OSError as exc:
            raise cannot_write(target, exc) from exc
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    finally:
        _PENDING.pop(tmp, None)


def _exchange_function() -> Callable[[Path, Path], bool] | None:
    """``exchange(a, b)`` swapping two paths in one step (Linux ``renameat2``), or None."""
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError, TypeError):
        return None
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    at_fdcwd, rename_exchange = -100, 2

    def exchange(a: Path, b: Path) -> bool:
        if renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
            return True
        code = ctypes.get_errno()
        if code in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
            return False  # not supported here: the caller falls back to two renames
        raise OSError(code, os.strerror(code), str(b))

    return exchange


_EXCHANGE = _exchange_function() if os.name == "posix" else None


def _put_in_place(tmp: Path, target: Path) -> Path | None:
    """Move the folder ``tmp`` to ``target``; returns the old folder to remove, if any."""
    try:
        os.rename(tmp, target)  # a new folder: one step; fails if one exists meanwhile
        return None
    except OSError as exc:
        if exc.errno not in (errno.EEXIST, errno.ENOTEMPTY, errno.EISDIR, errno.ENOTDIR):
            raise
    if _EXCHANGE is not None and _EXCHANGE(tmp, target):
        return tmp  # tmp now holds the old folder
    old = _temp_name(target)
    os.rename(target, old)
    try:
        os.rename(tmp, target)
    except BaseException:
        os.rename(old, target)
        raise
    return old


def _remove_tree(path: Path) -> None:
    """Remove a temporary folder, finishing the job if interrupted once."""
    try:
        shutil.rmtree(path, ignore_errors=True)
    except BaseException:
        shutil.rmtree(path, ignore_errors=True)
        raise


@contextlib.contextmanager
def atomic_folder(path: str | os.PathLike[str], replaceable: Callable[[str], bool]) -> Iterator[Path]:
    """Yield a fresh temporary folder beside ``path``; put it in place of ``path`` on success.

    An existing folder at ``path`` (which may hold only files for which
    ``replaceable(name)`` is true, see :func:`check_output_folder`) is
    replaced as a whole.  Every file in the new folder, the folder and its
    parent are synced first.  Two writers racing for the same folder leave
    one of their folders, complete.

    Raises
    ------
    InputFileError
        See :func:`check_output_folder`; and if the folder cannot be written.
    """
    target = check_output_folder(path, replaceable)
    tmp = _temp_name(target)
    _PENDING[tmp] = os.getpid()
    old: Path | None = None
    try:
        try:
            os.mkdir(tmp)  # default mode honours the umask, like any new folder
        except OSError as exc:
            raise cannot_write(target, exc) from None
        try:
            yield tmp
            for entry in os.scandir(tmp):
                _fsync_path(Path(entry.path))
            _fsync_path(tmp, folder=True)
            old = _put_in_place(tmp, target)
            _fsync_path(_parent(target), folder=True)
        except OSError as exc:
            raise cannot_write(target, exc) from exc
    except BaseException:
        _remove_tree(tmp)
        raise
    finally:
        if old is not None:
            _remove_tree(old)
        _PENDING.pop(tmp, None)
