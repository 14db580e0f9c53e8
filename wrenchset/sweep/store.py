"""The on-disk store of a sweep: a manifest and one file per finished chunk.

Layout, under the report folder::

    sweep/manifest.json        fingerprint, robot file, settings, chunk plan
    sweep/chunk-000000.npz     the columns of chunk 0, written when it finished, with
                               its compute time and the compilation within it

Every file is written to a temporary name in the same folder and moved into
place with :func:`os.replace`, which is atomic: after a crash or a kill a
chunk file is either complete or absent, never half written.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from ..exceptions import SweepError

__all__ = ["ChunkStore", "atomic_write_bytes"]

#: keys of a chunk file that hold its times, not columns
_SECONDS, _COMPILE_SECONDS = "__seconds__", "__compile_seconds__"
_TIMES = (_SECONDS, _COMPILE_SECONDS)


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` so that readers see all of it or nothing."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o644)  # mkstemp makes it private; the result is as readable as any output
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class ChunkStore:
    """Finished chunks of one sweep in ``folder``.

    Parameters
    ----------
    folder
        The store's folder (``<report>/sweep``); created when missing.
    """

    MANIFEST = "manifest.json"

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)

    # ------------------------------------------------------------- manifest
    @property
    def manifest_path(self) -> Path:
        return self.folder / self.MANIFEST

    def read_manifest(self) -> dict | None:
        """The stored manifest, or None when the folder holds no sweep."""
        try:
            return json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as exc:
            raise SweepError(f"{self.manifest_path}: cannot read the sweep manifest ({exc}); "
                             f"delete {self.folder} to start the sweep again") from None

    def write_manifest(self, manifest: dict) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(self.manifest_path, json.dumps(manifest, indent=1, sort_keys=True).encode())

    # ------------------------------------------------------------- chunks
    def chunk_path(self, chunk: int) -> Path:
        return self.folder / f"chunk-{chunk:06d}.npz"

    def finished(self, chunks: int) -> list[int]:
        """Ids among ``range(chunks)`` whose file is present and readable."""
        return [c for c in range(chunks) if self._readable(self.chunk_path(c))]

    @staticmethod
    def _readable(path: Path) -> bool:
        if not path.is_file():
            return False
        try:
            with zipfile.ZipFile(path) as z:
                return z.testzip() is None
        except (OSError, zipfile.BadZipFile):
            return False

    def write_chunk(self, chunk: int, columns: dict[str, np.ndarray], seconds: float,
                    compile_seconds: float = 0.0) -> Path:
        """Store a finished chunk atomically.

        Parameters
        ----------
        chunk
            Chunk id.
        columns
            Its per-pose columns.
        seconds
            [s] time the chunk's evaluation took, compilation included.
        compile_seconds
            [s] of which compiling wrenchset's kernels.
        """
        import io

        buffer = io.BytesIO()
        np.savez(buffer, **{_SECONDS: np.float64(seconds), _COMPILE_SECONDS: np.float64(compile_seconds)},
                 **columns)
        path = self.chunk_path(chunk)
        atomic_write_bytes(path, buffer.getvalue())
        return path

    def read_chunk(self, chunk: int) -> tuple[dict[str, np.ndarray], float]:
        """The columns of a stored chunk and its compute time [s]."""
        with np.load(self.chunk_path(chunk), allow_pickle=False) as data:
            columns = {k: data[k] for k in data.files if k not in _TIMES}
            seconds = float(data[_SECONDS])
        return columns, seconds

    def read_chunk_times(self, chunk: int) -> tuple[float, float]:
        """[s] a stored chunk's compute time and the compilation within it.

        Only the two numbers are read, not the columns.  A chunk stored
        before compilation was recorded counts none.
        """
        with np.load(self.chunk_path(chunk), allow_pickle=False) as data:
            seconds = float(data[_SECONDS])
            compiled = float(data[_COMPILE_SECONDS]) if _COMPILE_SECONDS in data.files else 0.0
        return seconds, compiled
