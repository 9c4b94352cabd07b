"""The operator console in a terminal (stdlib only): live status, a stop key, the recording.

On a terminal it redraws a status screen with plain ANSI codes a few times a second and reads
single keys without Enter: SPACE or s latches a stop (the safety layer sends zero commands
until r resumes), q ends the trial, Ctrl-C aborts it. Without a terminal (a pipe, CI) it prints
every event and a status line every `log_every` seconds of trial time, and reads no keys.
"""

from __future__ import annotations

import math
import os
import select
import shutil
import sys
import time
from collections import deque
from collections.abc import Mapping
from typing import IO, Any

from agents.runner import EpisodeRunner
from agents.safety import SafetyLayer
from agents.types import Tick

KEYS_HELP = "keys: [space/s] stop   [r] resume   [q] end trial   [Ctrl-C] abort"


def _fmt(value: Any) -> str | None:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int | float):
        return f"{value:.3g}" if math.isfinite(value) else str(value)
    if isinstance(value, str) and len(value) <= 12:
        return value
    if isinstance(value, tuple | list) and 0 < len(value) <= 4:
        parts = [_fmt(v) for v in value]
        return None if None in parts else "(" + ", ".join(p for p in parts if p) + ")"
    return None


def agent_summary(info: Mapping[str, Any], limit: int = 6) -> str:
    """Small entries of a decision's info (belief, entropy, plan time), one line."""
    first = ("mode", "posterior", "entropy_bits", "winding", "plan_ms", "stopped")
    skip = ("profile", "strategies", "mode_index")
    keys = [k for k in first if k in info] + [k for k in info if k not in first + skip]
    out = []
    for k in keys:
        text = _fmt(info[k])
        if text is not None:
            out.append(f"{k} {text}")
        if len(out) >= limit:
            break
    return "   ".join(out) or "-"


class Console:
    """Status and keys for one `EpisodeRunner`; pass `on_tick` to `runner.run`."""

    def __init__(
        self,
        runner: EpisodeRunner,
        safety: SafetyLayer,
        title: str,
        *,
        stream: IO[str] | None = None,
        keys: IO[str] | None = None,
        refresh: float = 0.2,
        log_every: float = 5.0,
    ) -> None:
        self.runner, self.safety, self.title = runner, safety, title
        self.out = stream or sys.stdout
        self.keys = keys if keys is not None else (sys.stdin if sys.stdin.isatty() else None)
        self.live = self.out.isatty() and self.keys is not None
        self.refresh, self.log_every = refresh, log_every
        self.events: deque[str] = deque(maxlen=8)
        self._saved: Any = None
        self._last_draw = 0.0
        self._next_log = 0.0
        self._ticks: deque[float] = deque(maxlen=60)

    def __enter__(self) -> Console:
        if self.live and self.keys is not None:
            import termios
            import tty

            fd = self.keys.fileno()
            self._saved = termios.tcgetattr(fd)
            tty.setcbreak(fd)  # keys without Enter; Ctrl-C still interrupts
            self.out.write("\x1b[?25l")
        return self

    def __exit__(self, *exc: object) -> None:
        if self._saved is not None and self.keys is not None:
            import termios

            termios.tcsetattr(self.keys.fileno(), termios.TCSADRAIN, self._saved)
            self._saved = None
        if self.live:
            self.out.write("\x1b[?25h\n")
            self.out.flush()

    # -- per tick ---------------------------------------------------------------------------
    def on_tick(self, tick: Tick) -> None:
        """Read keys, note events, redraw (at most every `refresh` s of wall time)."""
        now = time.monotonic()
        self._ticks.append(now)
        for e in tick.events:
            line = f"{e.t:7.2f} s  {e.kind}: {e.cause}"
            self.events.append(line)
            if not self.live:
                self.out.write(line + "\n")
        self._read_keys()
        if self.live and now - self._last_draw >= self.refresh:
            self._last_draw = now
            width = shutil.get_terminal_size().columns
            lines = (
                line if len(line) <= width else line[: width - 1] for line in self.screen(tick)
            )
            self.out.write("\x1b[H\x1b[J" + "\n".join(lines) + "\n")
            self.out.flush()
        elif not self.live and tick.t >= self._next_log:
            self._next_log = tick.t + self.log_every
            self.out.write(self.status_line(tick) + "\n")
            self.out.flush()

    def _read_keys(self) -> None:
        if not self.live or self.keys is None:
            return
        while select.select([self.keys], [], [], 0.0)[0]:
            key = os.read(self.keys.fileno(), 1).decode(errors="ignore").lower()
            self.press(key)

    def press(self, key: str) -> None:
        """Act on one key (also used by tests)."""
        if key in (" ", "s"):
            self.safety.request_stop("operator stop key")
        elif key == "r":
            self.safety.resume()
        elif key == "q":
            self.runner.abort("aborted", "operator ended the trial (q)")

    # -- text -------------------------------------------------------------------------------
    def rate(self) -> float:
        """Measured loop rate over the last ticks, Hz of wall time."""
        if len(self._ticks) < 2 or self._ticks[-1] <= self._ticks[0]:
            return 0.0
        return (len(self._ticks) - 1) / (self._ticks[-1] - self._ticks[0])

    def status_line(self, tick: Tick) -> str:
        """One line: time, data ages, command, stops."""
        o, c = tick.obs, tick.robot_cmd
        stops = ", ".join(self.safety.active) or "none"
        return (
            f"{tick.t:7.2f} s  mocap {o.mocap_age:.3f} s  odom {o.odom_age:.3f} s  "
            f"cmd v {c.v:.3f} m/s w {c.omega:+.3f} rad/s  stops: {stops}"
        )

    def screen(self, tick: Tick) -> list[str]:
        """The live screen's lines."""
        o, c, s = tick.obs, tick.robot_cmd, self.safety
        rec = getattr(self.runner.recorder, "path", None)
        rate = self.rate()
        speed = rate / self.runner.driver.tick_hz if rate else 0.0
        limit = s.config.max_data_age
        stops = ", ".join(f"{k} ({v})" for k, v in s.active.items())
        st = s.stats
        return [
            f"\x1b[1m{self.title}\x1b[0m",
            f"recording  {rec or '(none)'}",
            "",
            f"time       {tick.t:7.2f} s   tick {tick.i}   loop {rate:5.1f} Hz wall "
            f"({speed:.1f}x real time)",
            f"data age   mocap {o.mocap_age:6.3f} s   odometry {o.odom_age:6.3f} s   "
            f"(limit {limit:.2f} s)",
            f"robot      ({o.tf_map_robot[0]:+.2f}, {o.tf_map_robot[1]:+.2f}) m "
            f"{math.degrees(o.tf_map_robot[2]):+6.1f} deg   odom v {o.v_robot[0]:.3f} m/s "
            f"w {o.v_robot[1]:+.3f} rad/s   wrist {math.degrees(o.wrist_yaw):+6.1f} deg",
            f"person     ({o.tf_map_human[0]:+.2f}, {o.tf_map_human[1]:+.2f}) m   "
            f"v ({o.v_map_human[0]:+.2f}, {o.v_map_human[1]:+.2f}) m/s",
            f"agent      {agent_summary(tick.info)}",
            f"command    v {c.v:.3f} m/s   w {c.omega:+.3f} rad/s   "
            + (f"\x1b[31mSTOPPED: {stops}\x1b[0m" if stops else "moving"),
            f"safety     clamped {st.get('clamped', 0)}  wheel-scaled {st.get('wheel_scaled', 0)}"
            f"  accel-limited {st.get('accel_limited', 0)}  stopped {st.get('stopped', 0)}"
            f"  turned at the fence {st.get('fence_turns', 0)} ticks",
            "",
            "events",
            *(f"  {e}" for e in self.events),
            "",
            KEYS_HELP,
        ]
