"""Report files written whole or not at all, inside the report folder.

Every file of a report is written to a temporary name in its own folder and
moved into place with :func:`os.replace`, as the sweep's chunks are
(:mod:`wrenchset.sweep.store`): a reader, or a report interrupted half-way,
sees the previous file or the new one, never part of one.  The rename
replaces a symbolic link at the target's name rather than writing through it,
and :func:`subfolder` refuses a sub-folder that is a link, so that nothing is
written outside the report folder.

Unlike the chunks, report files are not flushed to disk (``fsync``) before
the rename: a report is rebuilt from the stored chunks by running the same
command again, and flushing the table files would cost about as much as
writing them.
"""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from ..exceptions import SweepError

__all__ = ["atomic_path", "subfolder", "write_bytes", "write_text"]


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A new temporary file beside ``path`` for a writer to fill; moved onto
    ``path`` when the block ends without error, deleted when it raises.

    The temporary name ends in ``.tmp``: a writer that picks its format by the
    suffix must be told the format.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o644)  # mkstemp makes it private; outputs are as readable as any file
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; return ``path``."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return Path(path)


def write_text(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; return ``path``."""
    return write_bytes(path, text.encode("utf-8"))


def subfolder(folder: Path, name: str) -> Path:
    """``folder / name``, made when missing.

    Raises
    ------
    SweepError
        It is a symbolic link (or not a folder): the report would be written
        elsewhere than in its folder.
    """
    path = Path(folder) / name
    if path.is_symlink() or (path.exists() and not path.is_dir()):
        raise SweepError(f"{path}: is a symbolic link or not a folder; a report writes only inside its own "
                         f"folder: remove it, or choose another output folder (--out)")
    path.mkdir(exist_ok=True)
    return path
