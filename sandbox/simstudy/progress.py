"""A progress line for long runs: trials done/total, trials per second, time left, failures.

`Progress.update(row)` counts one finished trial; on a terminal the line is redrawn in place,
otherwise (a log file, CI) a line is written every tenth of the run and at least every 30 s.
"""

from __future__ import annotations

import math
import sys
import time
from typing import IO

from sandbox.analysis.rows import TrialRow

Row = TrialRow


class Progress:
    """A one-line progress bar on a stream: trials done/total, trials per second, time left,
    failures so far (redrawn with \\r on a terminal; otherwise a line every tenth of the run
    and at least every `every_s` seconds)."""

    def __init__(
        self,
        total: int,
        stream: IO[str] | None = None,
        label: str = "trials",
        *,
        every_s: float = 30.0,
    ) -> None:
        self.total, self.label, self.every_s = total, label, every_s
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.done, self.failed = 0, 0
        self.t0 = time.perf_counter()
        self._last_line, self._last_t = -1, self.t0

    def line(self) -> str:
        """The progress line as it stands."""
        elapsed = time.perf_counter() - self.t0
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else math.inf
        width = 28
        filled = int(width * self.done / max(self.total, 1))
        bar = "#" * filled + "." * (width - filled)
        return (
            f"[{bar}] {self.done}/{self.total} {self.label}  {rate:.2f}/s  "
            f"elapsed {clock(elapsed)}  left {clock(eta)}  failed {self.failed}"
        )

    def update(self, row: Row) -> None:
        """Count one finished trial and redraw."""
        self.done += 1
        self.failed += row.get("outcome") == "error"
        text = self.line()
        if self.tty:
            self.stream.write("\r" + text)
            if self.done == self.total:
                self.stream.write("\n")
        else:
            step = max(1, self.total // 10)
            now = time.perf_counter()
            due = self.done // step != self._last_line or now - self._last_t >= self.every_s
            if self.done == self.total or due:
                self._last_line, self._last_t = self.done // step, now
                self.stream.write(text + "\n")
        self.stream.flush()


def clock(seconds: float) -> str:
    """A duration as `42 s`, `12:05` (min:s) or `2:03:07` (h:min:s); `?` when unknown."""
    if not math.isfinite(seconds):
        return "?"
    s = int(round(seconds))
    if s < 60:
        return f"{s} s"
    h, rest = divmod(s, 3600)
    return f"{h}:{rest // 60:02d}:{rest % 60:02d}" if h else f"{rest // 60}:{rest % 60:02d}"
