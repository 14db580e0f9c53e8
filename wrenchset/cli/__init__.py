"""The ``wrenchset`` command line.

One module per command in this package; each defines ``add_parser(subparsers)``
which registers its sub-command and sets ``func(args) -> int`` on it.  Errors
of the user's making (a bad robot file, bad poses) are printed as one line,
``wrenchset: error: ...``, with exit status 2; never a traceback.  So are
the errors of the environment (:class:`OSError`: no permission, a read-only
file system, no space left; running out of memory or out of recursion depth):
:func:`main` is the one place that turns them into that line, naming the path
and the cause.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import logging
import os
import sys
from typing import NoReturn

from ..exceptions import WrenchsetError, one_line

__all__ = ["main", "build_parser", "environment_error"]

#: sub-command modules, in the order ``--help`` lists them.
COMMANDS = ("check", "statics", "compare", "distribute", "aws", "report", "warmup")


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line, as every other error of the command line."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of every command, or of ``command`` alone (its module is then the only one imported:
    some commands import large libraries that the others do not need).
    """
    from .. import __version__

    parser = _Parser(
        prog="wrenchset",
        description="Static analysis of cable-driven parallel robots with heavy cables.",
    )
    parser.add_argument("--version", action="version", version=f"wrenchset {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (repeatable)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMANDS if command is None else (command,):
        importlib.import_module(f"{__name__}.{name}").add_parser(sub)
    return parser


def _command_of(argv: list[str]) -> str | None:
    """The command named in ``argv`` when the rest of it needs no other command's parser, else None."""
    for arg in argv:
        if arg in ("-h", "--help", "--version"):
            return None
        if not arg.startswith("-"):
            return arg if arg in COMMANDS else None
    return None


class _StderrHandler(logging.StreamHandler):
    """A handler that writes to the ``sys.stderr`` of the moment (it may be replaced between calls)."""

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value) -> None:
        pass


def _show_compilations() -> None:
    """Print the library's notice of a compilation at run time (logger ``wrenchset.jit``, level INFO)
    on stderr as one plain line, at the default verbosity too (``-v`` shows it with the other logs).
    """
    jit = logging.getLogger("wrenchset.jit")
    if any(getattr(h, "_wrenchset_notice", False) for h in jit.handlers):
        return
    handler = _StderrHandler()
    handler.setFormatter(logging.Formatter("wrenchset: %(message)s"))
    handler.setLevel(logging.INFO)
    handler._wrenchset_notice = True  # type: ignore[attr-defined]
    jit.setLevel(logging.INFO)
    jit.addHandler(handler)
    jit.propagate = False


#: what to do about an OSError, by errno.
_HINTS = {
    errno.ENOSPC: "free some disk space, or write elsewhere",
    errno.EDQUOT: "free some of your disk quota, or write elsewhere",
    errno.EROFS: "the file system is read-only: write elsewhere",
    errno.EACCES: "check the permissions, or write elsewhere",
    errno.EPERM: "check the permissions, or write elsewhere",
    errno.ENOTDIR: "a part of the path is a file, not a folder",
    errno.EISDIR: "give a file name, not a folder",
    errno.ENOENT: "check the path",
}


#: [characters] the longest line an environment error is cut to
_LINE = 300


def environment_error(exc: BaseException) -> str:
    """The one line (without the ``wrenchset: error:`` prefix) that describes an
    :class:`OSError`, a :class:`MemoryError` or a :class:`RecursionError`: the path, the cause, what to do.
    """
    if isinstance(exc, MemoryError):
        return ("out of memory; ask for less at once (a lower --resolution, fewer orientations or poses, "
                "a smaller --chunk-size)")
    if isinstance(exc, RecursionError):
        return "an input is nested too deeply to handle (Python's recursion limit): give a flatter one"
    if not isinstance(exc, OSError):
        return one_line(str(exc), _LINE)
    cause = exc.strerror or str(exc) or type(exc).__name__
    where = exc.filename if exc.filename is not None else None
    if exc.filename2 is not None:
        where = f"{exc.filename} -> {exc.filename2}"
    hint = _HINTS.get(exc.errno) if exc.errno is not None else None
    text = f"{where}: {cause}" if where is not None else cause
    return one_line(text + (f" ({hint})" if hint else ""), _LINE)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``wrenchset`` command; returns the exit status."""
    parser = build_parser(_command_of(sys.argv[1:] if argv is None else argv))
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING - 10 * min(args.verbose, 2),
                        format="%(asctime)s %(name)s: %(message)s", stream=sys.stderr)
    if args.verbose == 0:
        _show_compilations()
    try:
        return int(args.func(args) or 0)
    except WrenchsetError as exc:
        msg = str(exc).replace("\n", "\n  ")
        print(f"wrenchset: error: {msg}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("wrenchset: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (``wrenchset ... | head``): stop quietly, as Unix tools do.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except (OSError, MemoryError, RecursionError) as exc:
        print(f"wrenchset: error: {environment_error(exc)}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
