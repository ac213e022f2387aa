"""Progress for long work only: a tqdm bar on a terminal, after the work has run for a second.

`Progress()` is a callback `(done, total)`. Short runs (under `delay` seconds) and output that is
not a terminal (a pipe, a file, CI) show nothing at all.
"""
from __future__ import annotations

import sys
import time
from typing import Any, TextIO


class Progress:
    def __init__(self, unit: str = "steps", delay: float = 1.0, stream: TextIO | None = None) -> None:
        self.unit = unit
        self.delay = delay
        self.stream = stream if stream is not None else sys.stderr
        self._t0 = time.perf_counter()
        self._bar: Any = None
        self._shown = 0
        self._enabled = bool(getattr(self.stream, "isatty", lambda: False)())

    def __call__(self, done: int, total: int) -> None:
        if not self._enabled:
            return
        if self._bar is None:
            if time.perf_counter() - self._t0 < self.delay or done >= total:
                return
            from tqdm import tqdm
            self._bar = tqdm(total=total, unit=self.unit, file=self.stream, leave=False, dynamic_ncols=True)
        self._bar.update(done - self._shown)
        self._shown = done
        if done >= total:
            self.close()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None
