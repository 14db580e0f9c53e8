"""Output files written whole or not at all, inside their own folder.

Every output of wrenchset (a report's files, a model comparison's, an
exported mesh, a sweep's stored chunks) is written to a temporary name in the
folder of its target and moved into place with :func:`os.replace`, which is
atomic: a reader, or a run interrupted half-way, sees the previous file or the
new one, never part of one.  The rename replaces a symbolic link at the
target's name rather than writing through it, so that nothing is written
outside the output folder; :func:`subfolder` refuses a sub-folder that is a
link.

``fsync=True`` also flushes the file to disk before the rename, so that the
file survives a power cut once the rename is done (a sweep's chunks, whose
computation is the costly part).  Report files are not flushed: the same
command rebuilds them from the stored chunks, and flushing the table files
would cost about as much as writing them.

An :class:`OSError` raised while writing (no space left, a read-only file
system, no permission) names the target path, not the temporary one, so that
the command line can say in one line which file could not be written and why.
"""

from __future__ import annotations

import os
import re
import tempfile
import unicodedata
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .exceptions import SweepError

__all__ = ["atomic_path", "write_bytes", "write_text", "subfolder", "nearest_existing", "check_folder", "output_folder",
           "output_file", "path_slug"]


def _named(exc: OSError, path: Path) -> OSError:
    """``exc`` as the same kind of OSError naming ``path`` (its errno and cause kept)."""
    if exc.errno is None:
        return exc
    return OSError(exc.errno, exc.strerror or os.strerror(exc.errno), str(path))


@contextmanager
def atomic_path(path: str | Path, *, fsync: bool = False) -> Iterator[Path]:
    """A new temporary file beside ``path`` for a writer to fill; moved onto
    ``path`` when the block ends without error, deleted when it raises.

    Parameters
    ----------
    path
        The target file.  A symbolic link there is replaced, not followed.
    fsync
        Flush the file's data to disk before the rename.

    The temporary name ends in ``.tmp``: a writer that picks its format by the
    suffix must be told the format.

    Raises
    ------
    OSError
        The folder cannot be written (``filename`` is ``path``).
    """
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
    except OSError as exc:
        raise _named(exc, path) from None
    try:
        yield Path(tmp)
        if fsync:
            fd = os.open(tmp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; outputs are as readable as any file
        os.replace(tmp, path)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        if isinstance(exc, OSError) and exc.filename in (None, tmp, str(tmp)):
            raise _named(exc, path) from None
        raise


def write_bytes(path: str | Path, data: bytes, *, fsync: bool = False) -> Path:
    """Write ``data`` to ``path`` atomically (:func:`atomic_path`); return ``path``."""
    with atomic_path(path, fsync=fsync) as tmp:
        with open(tmp, "wb") as handle:
            handle.write(data)
    return Path(path)


def write_text(path: str | Path, text: str, *, fsync: bool = False) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; return ``path``."""
    return write_bytes(path, text.encode("utf-8"), fsync=fsync)


def subfolder(folder: str | Path, name: str) -> Path:
    """``folder / name``, made when missing.

    Raises
    ------
    SweepError
        It is a symbolic link (or not a folder): the output would be written
        elsewhere than in its folder.
    """
    path = Path(folder) / name
    if path.is_symlink() or (path.exists() and not path.is_dir()):
        raise SweepError(f"{path}: is a symbolic link or not a folder; a report writes only inside its own "
                         f"folder: remove it, or choose another output folder (--out)")
    try:
        path.mkdir(exist_ok=True)
    except OSError as exc:
        raise _named(exc, path) from None
    return path


def _probe(folder: Path) -> None:
    """Create and delete a file in ``folder``: the one sure test that it can be written."""
    try:
        fd, tmp = tempfile.mkstemp(prefix=".wrenchset-probe.", suffix=".tmp", dir=folder)
        os.close(fd)
        os.unlink(tmp)
    except OSError as exc:
        raise _named(exc, folder) from None


def nearest_existing(path: str | Path) -> Path:
    """``path`` when it exists (a symbolic link counts, even a broken one), else the nearest of its
    parents that does (at worst the root of the file system).
    """
    path = Path(path)
    for existing in (path, *Path(os.path.abspath(path)).parents):
        if existing.exists() or existing.is_symlink():
            break
    return existing


def check_folder(folder: str | Path) -> Path:
    """Check, without making anything, that ``folder`` is a folder that can be
    written, or can be made in one: meant to run before any computation whose
    results go there.

    Raises
    ------
    OSError
        ``folder``, or the nearest of its parents that exists, is not a folder
        (:class:`NotADirectoryError`) or cannot be written (permission, a
        read-only file system...); ``filename`` names it.
    """
    folder = Path(folder)
    existing = nearest_existing(folder)
    if not existing.is_dir():
        raise NotADirectoryError(20, "exists and is not a folder", str(existing))
    _probe(existing)
    return folder


def output_folder(folder: str | Path) -> Path:
    """Make ``folder`` (and its parents) when missing and check that files can be written in it.

    Raises
    ------
    OSError
        As :func:`check_folder`, or the folder cannot be made.
    """
    folder = Path(folder)
    if not folder.is_dir():  # an existing folder is probed once, below
        check_folder(folder)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _named(exc, Path(exc.filename) if exc.filename else folder) from None
    _probe(folder)
    return folder


def output_file(path: str | Path) -> Path:
    """Check, before any computation, that the file ``path`` can be written.

    Its folder must exist (it is not made: a mistyped folder is an error) and
    be writable, and ``path`` must not be a folder.

    Raises
    ------
    OSError
        ``filename`` names the file or its folder, ``strerror`` the cause.
    """
    path = Path(path)
    parent = path.parent
    if path.is_dir():
        raise IsADirectoryError(21, "is a folder; give a file name", str(path))
    if not parent.exists():
        raise FileNotFoundError(2, "no such folder; make it first, or give another file name", str(parent))
    if not parent.is_dir():
        raise NotADirectoryError(20, "is not a folder", str(parent))
    _probe(parent)
    return path


#: characters kept in a path slug; every run of others becomes one "-".
_UNSAFE = re.compile(r"[^\w.-]+")


def path_slug(name: str, default: str = "robot", max_length: int = 80) -> str:
    """A name that is safe as one path component: ``name`` with every run of
    characters other than letters, digits, ``_``, ``.`` and ``-`` made one
    ``-``, leading and trailing dots and dashes removed, cut to ``max_length``
    characters; ``default`` when nothing is left.

    ``"../x"`` gives ``"x"``, ``"/abs/path"`` ``"abs-path"``, ``"a/b"``
    ``"a-b"``; ``""`` and ``".."`` give ``default``.  The slug never holds a
    path separator and is never ``.`` or ``..``.
    """
    text = unicodedata.normalize("NFC", str(name))
    slug = _UNSAFE.sub("-", text).strip(".-")[:max_length].strip(".-")
    return slug or default
