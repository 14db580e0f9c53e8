"""The pose arguments shared by the commands that work at given poses:
``(--position X Y Z [--rpy R P Y] | --poses FILE.csv)``, and the poses they
name, read a chunk at a time so that a command's memory does not grow with
the number of poses in the file.
"""

from __future__ import annotations

import argparse
import csv
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

from ..exceptions import PoseError

if TYPE_CHECKING:
    from ..poses import Poses

__all__ = ["add_pose_arguments", "poses_from_args", "pose_chunks_from_args", "CHUNK_POSES"]

#: poses read, computed and written at a time by the commands that take ``--poses``.
CHUNK_POSES = 16_384


def add_pose_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--position``/``--poses`` (one of them required) and ``--rpy`` to ``parser``."""
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--position", type=float, nargs=3, metavar=("X", "Y", "Z"), help="platform position [m]")
    where.add_argument("--poses", metavar="FILE.csv",
                       help="CSV file with a header and columns x, y, z [m], optionally roll, pitch, yaw [rad]")
    parser.add_argument("--rpy", type=float, nargs=3, metavar=("R", "P", "Y"),
                        help="roll, pitch, yaw [rad] with --position (default 0 0 0)")


def _check(args: argparse.Namespace) -> None:
    if args.poses is not None and args.rpy is not None:
        raise PoseError("--rpy goes with --position; with --poses give the orientation in the CSV's "
                        "roll, pitch, yaw columns")


def poses_from_args(args: argparse.Namespace) -> Poses:
    """All the poses that the arguments of :func:`add_pose_arguments` name, at once.

    Raises
    ------
    PoseError
        ``--rpy`` given with ``--poses``, a bad CSV file or non-finite numbers.
    """
    from ..poses import as_poses, read_poses_csv

    _check(args)
    if args.poses is not None:
        return read_poses_csv(args.poses)
    return as_poses(args.position, args.rpy)


def pose_chunks_from_args(args: argparse.Namespace, size: int = CHUNK_POSES) -> Iterator[Poses]:
    """The poses that the arguments of :func:`add_pose_arguments` name, at most
    ``size`` at a time, in file order.

    The CSV file is read as :func:`wrenchset.poses.read_poses_csv` reads it
    (same columns, same checks, same messages naming the line), one chunk at
    a time: a bad line is found when its chunk is read, after the chunks
    before it were given out.

    Raises
    ------
    PoseError
        ``--rpy`` given with ``--poses`` (before the first chunk), a bad CSV
        file or non-finite numbers.
    """
    from ..poses import as_poses

    _check(args)
    if args.poses is None:
        yield as_poses(args.position, args.rpy)
        return
    yield from _csv_chunks(Path(args.poses), size)


class _Rows:
    """What :func:`wrenchset.poses.read_pose_rows` reads as a whole file: the header, then
    the next ``limit`` non-blank rows of the real reader (``line_num`` is the real one,
    so that a message names the line of the file).
    """

    def __init__(self, reader, header: list[str], first: list[str] | None, limit: int):
        self._reader, self._header, self._first, self._left = reader, header, first, limit
        self._started = False

    @property
    def line_num(self) -> int:
        return self._reader.line_num

    def __iter__(self):
        return self

    def __next__(self) -> list[str]:
        if not self._started:
            self._started = True
            return self._header
        if self._left <= 0:
            raise StopIteration
        if self._first is not None:
            row, self._first = self._first, None
        else:
            row = next(self._reader)
        if any(cell.strip() for cell in row):
            self._left -= 1
        return row


def _csv_chunks(path: Path, size: int) -> Iterator[Poses]:
    from ..poses import csv_error, read_pose_rows

    try:
        handle = path.open(newline="", encoding="utf-8-sig")
    except OSError as exc:
        raise csv_error(path, exc) from None
    with handle:
        reader = csv.reader(handle)
        try:
            header = next(reader, [])
            chunk = read_pose_rows(_Rows(reader, header, None, size), path)
        except (OSError, UnicodeDecodeError, csv.Error) as exc:
            raise csv_error(path, exc) from None
        while True:
            yield chunk
            try:
                first = next((row for row in reader if any(c.strip() for c in row)), None)
                if first is None:
                    return
                chunk = read_pose_rows(_Rows(reader, header, first, size), path)
            except (OSError, UnicodeDecodeError, csv.Error) as exc:
                raise csv_error(path, exc) from None
