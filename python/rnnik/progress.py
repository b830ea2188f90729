"""A progress bar with an ETA for long batch work, drawn on a terminal's stderr.

It draws only when it is enabled and its stream is a terminal (``isatty()``), so logs, pipes and
test runs stay clean. ``update`` is thread-safe and cheap when called often: the bar is redrawn at
most every ``min_interval`` seconds (and once more when the work is done), so it may be called per
item from worker threads or from native code.

Example:
    >>> bar = ProgressBar(total=1000, label="solve_many", enabled=True)
    >>> for done in range(0, 1001, 100):
    ...     bar.update(done)
    >>> bar.close()
"""

from __future__ import annotations

import math
import sys
import threading
import time
from types import TracebackType
from typing import Optional, TextIO

__all__ = ["ProgressBar", "format_duration"]


def format_duration(seconds: float) -> str:
    """``seconds`` as ``"42s"``, ``"3m05s"`` or ``"2h07m"`` (``"?"`` when not finite)."""
    if not math.isfinite(seconds) or seconds < 0.0:
        return "?"
    whole = int(round(seconds))
    if whole < 60:
        return f"{whole}s"
    if whole < 3600:
        return f"{whole // 60}m{whole % 60:02d}s"
    return f"{whole // 3600}h{(whole % 3600) // 60:02d}m"


class ProgressBar:
    """Progress over ``total`` units of work (targets, chunks, cells) with the rate and an ETA.

    Args:
        total: number of units when done, >= 0.
        label: a short name shown before the bar, e.g. ``"solve_many"``.
        enabled: False draws nothing (``update`` and ``close`` still work).
        stream: where to draw; None: ``sys.stderr``. Nothing is drawn unless ``stream.isatty()``.
        width: characters of the bar itself.
        min_interval: least time between two redraws, s.

    Raises:
        ValueError: ``total`` is negative.
    """

    def __init__(
        self,
        total: int,
        label: str = "",
        enabled: bool = True,
        *,
        stream: Optional[TextIO] = None,
        width: int = 30,
        min_interval: float = 0.1,
    ) -> None:
        if total < 0:
            raise ValueError(f"total must be >= 0, got {total}")
        self.total = int(total)
        self.label = label
        self._stream = sys.stderr if stream is None else stream
        isatty = getattr(self._stream, "isatty", None)
        self.active = bool(enabled) and callable(isatty) and bool(isatty())
        self._width = max(1, int(width))
        self._min_interval = float(min_interval)
        self._lock = threading.Lock()
        self._start = time.monotonic()
        self._last_draw = -math.inf
        self._done = 0
        self._closed = False

    @property
    def done(self) -> int:
        """Units done so far (the largest value given to ``update``)."""
        return self._done

    def line(self, done: int, elapsed: float) -> str:
        """The text of the bar after ``done`` units in ``elapsed`` seconds (no redraw)."""
        fraction = 1.0 if self.total == 0 else min(1.0, done / self.total)
        filled = int(fraction * self._width)
        bar = "#" * filled + "-" * (self._width - filled)
        rate = done / elapsed if elapsed > 0.0 else math.inf
        eta = (self.total - done) / rate if done > 0 and rate > 0.0 else math.inf
        tail = f"elapsed {format_duration(elapsed)}" if done >= self.total else f"ETA {format_duration(eta)}"
        label = f"{self.label} " if self.label else ""
        speed = f"{rate:,.0f}/s" if math.isfinite(rate) else "-/s"
        return f"{label}[{bar}] {done:,}/{self.total:,} {100.0 * fraction:5.1f}% {speed} {tail}"

    def update(self, done: int) -> None:
        """Records that ``done`` units are finished (a count, not an increment; a smaller value
        than before is ignored) and redraws if due. Safe from any thread."""
        with self._lock:
            if self._closed:
                return
            done = min(max(int(done), self._done), self.total)
            changed = done != self._done
            self._done = done
            if not self.active:
                return
            now = time.monotonic()
            if not changed and math.isfinite(self._last_draw):
                return
            if now - self._last_draw < self._min_interval and self._done < self.total:
                return
            self._last_draw = now
            self._draw(now - self._start, end="")

    def close(self) -> None:
        """Draws the final state and ends the line; later calls do nothing."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            if self.active:
                self._draw(time.monotonic() - self._start, end="\n")

    def _draw(self, elapsed: float, end: str) -> None:
        # "\r" and the erase-to-end-of-line sequence redraw the same terminal line.
        self._stream.write("\r" + self.line(self._done, elapsed) + "\x1b[K" + end)
        self._stream.flush()

    def __enter__(self) -> ProgressBar:
        return self

    def __exit__(
        self,
        exc_type: Optional[type[BaseException]],
        exc: Optional[BaseException],
        traceback: Optional[TracebackType],
    ) -> None:
        self.close()
