"""Progress of long runs on the command line.

The library reports progress through a callback, ``progress(done, total)``;
this module turns it into a tqdm bar with rate and ETA on a terminal, and
into plain periodic lines otherwise (logs, CI, pipes).
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

from .._optional import require

__all__ = ["ProgressReporter"]


class ProgressReporter:
    """A ``progress(done, total)`` callback that draws itself on ``stream``.

    Parameters
    ----------
    what
        What is counted (``"poses"``).
    stream
        Default ``sys.stderr``.
    interval
        [s] least time between two plain lines (not on a terminal).
    bar
        Force the bar (True) or the plain lines (False); default: a bar
        exactly when ``stream`` is a terminal.
    """

    def __init__(self, what: str = "poses", stream: TextIO | None = None, interval: float = 5.0,
                 bar: bool | None = None):
        self.what = what
        self.stream = stream or sys.stderr
        self.interval = interval
        self.bar = self.stream.isatty() if bar is None else bar
        self._tqdm = None
        self._t0 = time.perf_counter()
        self._start: int | None = None
        self._last_line = -float("inf")
        self._last_done: int | None = None

    def __call__(self, done: int, total: int) -> None:
        """Report ``done`` of ``total`` items finished."""
        if self._start is None:
            self._start = done  # poses already stored by an earlier run do not count in the rate
        if self.bar:
            self._draw_bar(done, total)
        else:
            self._line(done, total)
        self._last_done = done

    def _draw_bar(self, done: int, total: int) -> None:
        if self._tqdm is None:
            tqdm = require("tqdm", "report", "the progress bar").tqdm
            self._tqdm = tqdm(total=total, initial=done, unit=f" {self.what}", unit_scale=True,
                              file=self.stream, dynamic_ncols=True, smoothing=0.1)
        else:
            self._tqdm.update(done - self._tqdm.n)

    def _line(self, done: int, total: int) -> None:
        now = time.perf_counter()
        if done < total and now - self._last_line < self.interval and self._last_done is not None:
            return
        self._last_line = now
        elapsed = now - self._t0
        assert self._start is not None  # set by the first call
        new = done - self._start
        rate = new / elapsed if elapsed > 0 and new > 0 else 0.0
        eta = f", ETA {(total - done) / rate:.0f} s" if rate > 0 and done < total else ""
        pct = 100.0 * done / total if total else 100.0
        print(f"{done:,}/{total:,} {self.what} ({pct:.0f} %), {rate:,.0f} {self.what}/s{eta}",
              file=self.stream, flush=True)

    def close(self) -> None:
        """Finish the bar (no-op for plain lines)."""
        if self._tqdm is not None:
            self._tqdm.close()
            self._tqdm = None
