"""Progress on stderr for work that takes more than about a second."""

from __future__ import annotations

import sys
import time
from typing import IO


class Progress:
    """Reports a fraction done, at most twice a second and only once the
    work has run for ``delay`` seconds; silent for short jobs."""

    def __init__(self, label: str, stream: IO[str] | None = None, delay: float = 1.0) -> None:
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.start = time.monotonic()
        self.delay = delay
        self.last = 0.0
        self.shown = False

    def update(self, fraction: float, detail: str = "") -> None:
        now = time.monotonic()
        if now - self.start < self.delay or now - self.last < 0.5:
            return
        self.last = now
        self.shown = True
        end = "\r" if self.stream.isatty() else "\n"
        self.stream.write(f"{self.label}: {100 * min(fraction, 1.0):5.1f} % {detail}{end}")
        self.stream.flush()

    def done(self, detail: str = "") -> None:
        if self.shown:
            elapsed = time.monotonic() - self.start
            self.stream.write(f"{self.label}: done in {elapsed:.1f} s {detail}\n")
            self.stream.flush()


def stage(message: str, stream: IO[str] | None = None) -> None:
    """Announces one stage of a multi-stage job."""
    out = stream if stream is not None else sys.stderr
    out.write(message + "\n")
    out.flush()
