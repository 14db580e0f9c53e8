"""Standard output written as it is computed, a chunk of poses at a time.

:class:`JsonStream` writes one JSON document, ``{"key": value, ...,
"poses": [record, record, ...]}``, whose records come a chunk at a time:
the document is never held whole in memory.  The top level is indented, each
record is one line.  :func:`stdout_errors` names the standard output in an
:class:`OSError` that has no file name (a full disk under ``> file``).
"""

from __future__ import annotations

import contextlib
import json
import math
from collections.abc import Iterable, Iterator
from typing import Any, TextIO

__all__ = ["JsonStream", "cell", "stdout_errors"]

def cell(x: float) -> str:
    """A number in a 15-character column of a text table; ``-`` where it is NaN or infinite."""
    return f"{x:>15.6g}" if math.isfinite(x) else f"{'-':>15}"


#: records encoded into one string before it is written.
_BATCH = 1024


class JsonStream:
    """One JSON document written piece by piece to ``stream``.

    Parameters
    ----------
    stream
        Where to write (the standard output).
    head
        The document's first keys and their values, in order.
    key
        The key of the list that :meth:`write` extends.
    """

    def __init__(self, stream: TextIO, head: dict[str, Any], key: str = "poses"):
        self._stream = stream
        self._encode = json.JSONEncoder(allow_nan=False).encode
        lines = [f"  {json.dumps(k)}: {self._encode(v)}," for k, v in head.items()]
        self._stream.write("{\n" + "".join(line + "\n" for line in lines) + f"  {json.dumps(key)}: [")
        self._count = 0

    def write(self, records: Iterable[dict[str, Any]]) -> None:
        """Append ``records`` to the list."""
        encode, batch = self._encode, []
        for record in records:
            batch.append(("\n    " if self._count == 0 else ",\n    ") + encode(record))
            self._count += 1
            if len(batch) >= _BATCH:
                self._stream.write("".join(batch))
                batch = []
        if batch:
            self._stream.write("".join(batch))

    def close(self) -> None:
        """End the list and the document."""
        self._stream.write(("\n  " if self._count else "") + "]\n}\n")
        self._stream.flush()


@contextlib.contextmanager
def stdout_errors() -> Iterator[None]:
    """Give an :class:`OSError` raised while writing the standard output its name
    (a broken pipe is left as it is: the reader went away).
    """
    try:
        yield
    except BrokenPipeError:
        raise
    except OSError as exc:
        if exc.filename is None and exc.errno is not None:
            raise OSError(exc.errno, exc.strerror, "standard output") from None
        raise
