"""The on-disk store of a sweep: a manifest and one file per finished chunk.

Layout, under the report folder::

    sweep/manifest.json        fingerprint, robot file, settings, code version, chunk plan,
                               and the SHA-256 of every chunk file stored
    sweep/chunk-000000.npz     the columns of chunk 0, written when it finished, with
                               its compute time, the compilation within it, the
                               sweep's fingerprint and its pose range

Every file is written to a temporary name in the same folder, flushed to
disk, and moved into place with :func:`os.replace`, which is atomic
(:mod:`wrenchset._files`): after a crash or a kill a chunk file is either
complete or absent, never half written.

A chunk describes itself (the fingerprint of the sweep it belongs to and the
poses it holds) and the manifest holds its content hash, recorded when it was
stored: :meth:`ChunkStore.read_chunk` gives back a chunk only when its bytes
are the ones recorded and it says it is the chunk asked for, and raises
:class:`BadChunk`, saying why, otherwise.
"""

from __future__ import annotations

import hashlib
import io
import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._files import write_bytes
from ..exceptions import SweepError

__all__ = ["BadChunk", "ChunkStore", "StoredChunk", "atomic_write_bytes"]

#: keys of a chunk file that describe it, not columns
_SECONDS, _COMPILE_SECONDS = "__seconds__", "__compile_seconds__"
_FINGERPRINT, _FIRST, _STOP = "__fingerprint__", "__first__", "__stop__"
_META = (_SECONDS, _COMPILE_SECONDS, _FINGERPRINT, _FIRST, _STOP)
_CHUNK_NAME = re.compile(r"chunk-\d{6}\.npz")


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` so that readers see all of it or nothing, flushed to disk before the
    rename (:func:`wrenchset._files.write_bytes` with ``fsync=True``).
    """
    write_bytes(path, data, fsync=True)


class BadChunk(SweepError):
    """A stored chunk file that is not the chunk asked for; the message says why, in a few words."""


@dataclass(frozen=True, eq=False)
class StoredChunk:
    """A chunk read back from the store.

    Attributes
    ----------
    columns : dict of str to ndarray
        Its per-pose columns.
    seconds : float
        [s] time its evaluation took, compilation included.
    compile_seconds : float
        [s] of which compiling wrenchset's kernels.
    """

    columns: dict[str, np.ndarray]
    seconds: float
    compile_seconds: float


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
        """The manifest file in the folder."""
        return self.folder / self.MANIFEST

    def read_manifest(self) -> dict | None:
        """The stored manifest, or None when the folder holds none.

        Raises
        ------
        SweepError
            The manifest is not a JSON object.
        """
        try:
            manifest = json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError) as exc:
            raise SweepError(f"{self.manifest_path}: cannot read the sweep manifest ({str(exc)[:80]}); "
                             f"delete {self.folder} to start the sweep again") from None
        if not isinstance(manifest, dict):
            raise SweepError(f"{self.manifest_path}: the sweep manifest is a JSON {type(manifest).__name__}, "
                             f"not an object; delete {self.folder} to start the sweep again")
        return manifest

    def write_manifest(self, manifest: dict) -> None:
        """Write ``manifest`` as the folder's manifest (JSON, by atomic replace), making the folder."""
        self.folder.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(self.manifest_path, json.dumps(manifest, indent=1, sort_keys=True).encode())

    # ------------------------------------------------------------- chunks
    def chunk_path(self, chunk: int) -> Path:
        """The file of chunk number ``chunk``, ``chunk-NNNNNN.npz``."""
        return self.folder / f"chunk-{chunk:06d}.npz"

    def chunk_files(self) -> list[Path]:
        """The chunk files in the folder (``chunk-NNNNNN.npz``), sorted."""
        if not self.folder.is_dir():
            return []
        return sorted(p for p in self.folder.iterdir() if _CHUNK_NAME.fullmatch(p.name))

    def discard_chunks(self) -> int:
        """Delete every chunk file of the folder; returns how many there were."""
        files = self.chunk_files()
        for path in files:
            path.unlink(missing_ok=True)
        return len(files)

    def write_chunk(self, chunk: int, columns: dict[str, np.ndarray], seconds: float,
                    compile_seconds: float = 0.0, *, fingerprint: str, first: int,
                    record: Callable[[str], None] | None = None) -> str:
        """Store a finished chunk atomically; returns the SHA-256 (hex) of its file, for the manifest.

        Parameters
        ----------
        chunk
            Chunk id.
        columns
            Its per-pose columns; ``columns["pose"]`` holds the P poses' ids.
        seconds
            [s] time the chunk's evaluation took, compilation included.
        compile_seconds
            [s] of which compiling wrenchset's kernels.
        fingerprint
            The sweep's fingerprint (:func:`wrenchset.sweep.fingerprint`).
        first
            Id of its first pose: it holds the poses ``first`` to ``first + P - 1``.
        record : callable, optional
            Called as ``record(sha256)`` before the file is written (to put the hash in the
            manifest): after a kill in between, the chunk's file is absent, or an older one
            whose hash is another, never there with its hash unrecorded.
        """
        buffer = io.BytesIO()
        arrays: dict[str, Any] = {_SECONDS: np.float64(seconds), _COMPILE_SECONDS: np.float64(compile_seconds),
                                  _FINGERPRINT: np.str_(fingerprint), _FIRST: np.int64(first),
                                  _STOP: np.int64(first + len(columns["pose"])), **columns}
        np.savez(buffer, **arrays)
        data = buffer.getvalue()
        digest = hashlib.sha256(data).hexdigest()
        if record is not None:
            record(digest)
        atomic_write_bytes(self.chunk_path(chunk), data)
        return digest

    def read_chunk(self, chunk: int, *, sha256: str | None, fingerprint: str, first: int, stop: int
                   ) -> StoredChunk:
        """A stored chunk, when it is the one asked for.

        Parameters
        ----------
        chunk
            Chunk id.
        sha256
            The content hash the manifest recorded for it (None: none recorded).
        fingerprint
            The sweep's fingerprint, which the chunk must carry.
        first, stop
            The pose range it must say it holds: ``first`` to ``stop - 1``.

        Raises
        ------
        FileNotFoundError
            No file of that chunk.
        BadChunk
            Its hash is not recorded or not its bytes', it cannot be read, it says it belongs to
            another sweep or holds other poses, or its times are not times.
        """
        try:
            data = self.chunk_path(chunk).read_bytes()
        except FileNotFoundError:
            raise
        except OSError as exc:
            raise BadChunk(f"cannot be read ({exc.strerror or type(exc).__name__})") from None
        if sha256 is None:
            raise BadChunk("not recorded in the manifest (stored after the manifest's last update, or put there)")
        if hashlib.sha256(data).hexdigest() != sha256:
            raise BadChunk("its content differs from what was stored (SHA-256 not the manifest's)")
        try:
            with np.load(io.BytesIO(data), allow_pickle=False) as npz:
                meta = {k: npz[k] for k in _META if k in npz.files}
                columns = {k: npz[k] for k in npz.files if k not in _META}
        except Exception as exc:  # noqa: BLE001 - whatever a damaged archive raises, it is recomputed
            raise BadChunk(f"cannot be read as a chunk file ({type(exc).__name__}: {str(exc)[:60]})") from None
        missing = [k for k in _META if k not in meta]
        if missing:
            raise BadChunk(f"does not say {', '.join(missing)} (stored by an earlier version)")
        if meta[_FINGERPRINT].shape != () or str(meta[_FINGERPRINT]) != fingerprint:
            raise BadChunk(f"belongs to another sweep (fingerprint {str(meta[_FINGERPRINT])[:12]}..., "
                           f"this sweep's is {fingerprint[:12]}...)")
        try:
            held = (int(meta[_FIRST]), int(meta[_STOP]))
            times = float(meta[_SECONDS]), float(meta[_COMPILE_SECONDS])
        except (TypeError, ValueError):
            raise BadChunk("its pose range or times are not numbers") from None
        if held != (first, stop):
            raise BadChunk(f"holds the poses {held[0]} to {held[1] - 1}, not {first} to {stop - 1}")
        if not all(np.isfinite(t) and t >= 0 for t in times) or times[1] > times[0]:
            raise BadChunk(f"its times are not times: {times[0]:.3g} s, of which {times[1]:.3g} s compiling")
        return StoredChunk(columns, *times)
