"""Platform poses: batches of positions and roll-pitch-yaw orientations.

A pose is the position of the platform reference point O_B in the fixed frame
[m] and its orientation as roll, pitch, yaw [rad] with
``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` mapping platform-frame vectors into the
fixed frame (the paper's Q).  Every computation takes a :class:`Poses`, whose
arrays have the poses on their leading axis; one pose is a batch of one.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ._jit import njit
from .exceptions import PoseError, WrenchsetError
from .pose_core import rotation_into

__all__ = ["Poses", "as_poses", "csv_error", "read_pose_rows", "read_poses_csv", "real_array", "rotation_matrices"]


@dataclass(frozen=True, eq=False)
class Poses:
    """A batch of P platform poses.

    Built from any real array_like of shape (P, 3) each: the constructor
    stores them as float64 C-contiguous arrays.  Non-finite values are kept:
    every computation gives such a pose its own status (``invalid``) and
    never raises for the other poses (see :attr:`finite`).

    Attributes
    ----------
    position : ndarray (P, 3)
        [m] O_B in the fixed frame.
    rpy : ndarray (P, 3)
        [rad] roll, pitch, yaw.

    Raises
    ------
    PoseError
        An array that is not real numbers of shape (P, 3) (a 1-D array, a
        complex one), or ``position`` and ``rpy`` with different numbers of
        rows.
    """

    position: np.ndarray
    rpy: np.ndarray

    def __post_init__(self) -> None:
        p = _rows(self.position, "position", one=False)
        r = _rows(self.rpy, "rpy", one=False)
        if r.shape[0] != p.shape[0]:
            raise PoseError(f"Poses: rpy has {r.shape[0]} rows but position has {p.shape[0]}: give one "
                            "orientation per position (as_poses repeats a single one)")
        object.__setattr__(self, "position", p)
        object.__setattr__(self, "rpy", r)

    @property
    def finite(self) -> np.ndarray:
        """(P,) bool: the pose's position and orientation are finite numbers."""
        return np.isfinite(self.position).all(axis=1) & np.isfinite(self.rpy).all(axis=1)

    def __len__(self) -> int:
        return int(self.position.shape[0])

    def __getitem__(self, index) -> Poses:
        idx = np.atleast_1d(np.arange(len(self))[index])
        return Poses(self.position[idx], self.rpy[idx])

    @property
    def rotation(self) -> np.ndarray:
        """(P, 3, 3) rotation matrices Q."""
        return rotation_matrices(self.rpy)


def as_poses(position, rpy=None) -> Poses:
    """Make a :class:`Poses` from one pose or a batch.

    Parameters
    ----------
    position : array_like (3,) or (P, 3), or Poses
        [m] platform position(s).  A :class:`Poses` is returned unchanged
        (``rpy`` must then be None).
    rpy : array_like (3,) or (P, 3), optional
        [rad] roll, pitch, yaw; zero when omitted.  A single orientation is
        used for every position.

    Raises
    ------
    PoseError
        Wrong shapes, or values that are not real numbers.  Non-finite
        values are accepted: such a pose gets its own status from every
        computation (``Poses.finite``).
    """
    if isinstance(position, Poses):
        if rpy is not None:
            raise PoseError("rpy given together with a Poses object: the orientation is already in it")
        return position
    p = _rows(position, "position", one=True)
    if rpy is None:
        r = np.zeros_like(p)
    else:
        r = _rows(rpy, "rpy", one=True)
        if r.shape[0] == 1 and p.shape[0] > 1:
            r = np.repeat(r, p.shape[0], axis=0)
        elif r.shape[0] != p.shape[0]:
            raise PoseError(f"rpy has {r.shape[0]} rows but position has {p.shape[0]}: "
                            "give one orientation, or one per position")
    return Poses(p, r)


def _rows(value, name: str, one: bool) -> np.ndarray:
    """``value`` as a float64 C-contiguous (P, 3) array; ``one``: a (3,) row is a batch of one.

    Raises
    ------
    PoseError
        Not real numbers (text, complex values, ragged rows) or the wrong shape.
    """
    shapes = "(3,) or (P, 3)" if one else "(P, 3)"
    a = real_array(value, name)
    if one and a is value:  # as_poses keeps its own copy; Poses keeps the float64 arrays it is given
        a = a.copy()
    if one and a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 3:
        raise PoseError(f"{name}: expected shape {shapes}, got {np.shape(value)}")
    a = np.ascontiguousarray(a)
    # a read-only array would make the compiled kernels compile again for its type: a copy is cheaper
    return a if a.flags.writeable else a.copy()


def real_array(value, name: str, error: type[WrenchsetError] = PoseError) -> np.ndarray:
    """``value`` as a float64 array (``value`` itself when it is one), or an ``error`` naming
    ``name`` when it is not real numbers (text, complex values, ragged rows, None).
    """
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value
    try:
        raw = np.asarray(value)
        complex_ = raw.dtype.kind == "c" or (raw.dtype.kind == "O" and any(isinstance(v, complex) for v in raw.flat))
        if not complex_:
            return np.array(raw, dtype=float)
    except (TypeError, ValueError):
        raise error(f"{name}: expected numbers, got {_short(value)}") from None
    raise error(f"{name}: expected real numbers, got complex values ({_short(value)})")


def _short(value) -> str:
    """repr of a value cut to a few dozen characters, for messages."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


@njit
def _rotations(rpy: np.ndarray) -> np.ndarray:
    R = np.empty((rpy.shape[0], 3, 3))
    for p in range(rpy.shape[0]):
        rotation_into(rpy[p, 0], rpy[p, 1], rpy[p, 2], R[p])
    return R


def rotation_matrices(rpy: np.ndarray) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` for each row of ``rpy`` (P, 3) or (3,) [rad] -> (P, 3, 3).

    Raises
    ------
    PoseError
        ``rpy`` not of shape (3,) or (P, 3).
    """
    a = np.atleast_2d(np.asarray(rpy, dtype=float))
    if a.ndim != 2 or a.shape[1] != 3:
        raise PoseError(f"rpy: expected shape (3,) or (P, 3), got {np.shape(rpy)}")
    return _rotations(np.ascontiguousarray(a))


def read_poses_csv(path: str | Path) -> Poses:
    """Read poses from a CSV file with a header: columns x, y, z [m] and,
    optionally, roll, pitch, yaw [rad] (other columns are ignored).

    Raises
    ------
    PoseError
        An unreadable file, a header without x, y, z (or with only some of
        roll, pitch, yaw, or a column named twice), a missing or non-numeric
        value, or no poses at all; the message names the file and, for a
        bad value, its line and column.
    """
    path = Path(path)
    try:
        with path.open(newline="", encoding="utf-8-sig") as handle:
            return read_pose_rows(csv.reader(handle), path)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise csv_error(path, exc) from None


def csv_error(path: Path, exc: OSError | UnicodeDecodeError | csv.Error) -> PoseError:
    """The :class:`PoseError` of a poses file that cannot be read, decoded or parsed."""
    if isinstance(exc, OSError):
        return PoseError(f"{path}: cannot read the file: {exc.strerror or exc}")
    if isinstance(exc, UnicodeDecodeError):
        return PoseError(f"{path}: not a UTF-8 text file (byte {exc.start})")
    return PoseError(f"{path}: not a valid CSV file: {exc}")


def read_pose_rows(reader, path: Path) -> Poses:
    """The poses of the rows of a CSV reader: a header naming x, y, z (and optionally roll, pitch,
    yaw, in rad), then one pose per row; ``path`` names the file in the error messages.
    """
    header = [h.strip() for h in next(reader, [])]
    if not header:
        raise PoseError(f"{path}: the file is empty; it needs a header naming x, y, z "
                        "and optionally roll, pitch, yaw")
    twice = sorted({h for h in header if header.count(h) > 1 and h})
    if twice:
        raise PoseError(f"{path}: column(s) {', '.join(twice)} named twice in the header")
    missing = [c for c in ("x", "y", "z") if c not in header]
    if missing:
        raise PoseError(f"{path}: missing column(s) {', '.join(missing)} in the header "
                        f"(found {header}); the header must name x, y, z and optionally roll, pitch, yaw")
    angles = [c for c in ("roll", "pitch", "yaw") if c in header]
    if angles and len(angles) != 3:
        raise PoseError(f"{path}: give all of roll, pitch, yaw or none of them (found {angles})")
    columns = ("x", "y", "z") + tuple(angles)
    index = [header.index(c) for c in columns]
    rows = []
    for row in reader:
        if not any(cell.strip() for cell in row):
            continue  # blank lines separate blocks of poses in hand-written files
        rows.append([_number(row, k, name, path, reader.line_num) for k, name in zip(index, columns, strict=True)])
    if not rows:
        raise PoseError(f"{path}: no poses in the file, only a header")
    a = np.array(rows)
    return as_poses(a[:, :3], a[:, 3:6] if angles else None)


def _number(row: list[str], k: int, name: str, path: Path, line: int) -> float:
    """The finite number in cell ``k`` of a CSV row, or a PoseError naming line and column."""
    if k >= len(row) or not row[k].strip():
        raise PoseError(f"{path}: line {line}: column {name}: missing value")
    try:
        value = float(row[k])
    except ValueError:
        raise PoseError(f"{path}: line {line}: column {name}: expected a number, got {row[k]!r}") from None
    if not np.isfinite(value):
        raise PoseError(f"{path}: line {line}: column {name}: expected a finite number, got {row[k].strip()}")
    return value
