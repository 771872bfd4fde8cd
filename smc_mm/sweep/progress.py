"""Progress of a sweep on stderr: a tqdm bar on a terminal, plain lines otherwise.

The bar shows cases done, cases per second and the estimated time left; the plain form
prints one line per finished chunk (``sweep: 64/400 cases (16.0 %), 41.2 cases/s, ETA 8 s``)
so a log file stays readable.
"""

from __future__ import annotations

import sys
import time

__all__ = ["Progress"]


class Progress:
    """Counts finished cases of a sweep; ``stream`` is stderr by default.

    Args:
        total: Number of cases of the sweep.
        done: Cases already finished (a resumed sweep).
        stream: Where to write (a tty gets the bar).
        enabled: False to write nothing.
    """

    def __init__(self, total: int, done: int = 0, stream=None, enabled: bool = True) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.total, self.done, self.start_done = total, done, done
        self.start = time.perf_counter()
        self.enabled = enabled
        self.bar = None
        isatty = getattr(self.stream, "isatty", lambda: False)()
        if enabled and isatty:
            from tqdm import tqdm

            self.bar = tqdm(
                total=total,
                initial=done,
                unit="case",
                desc="sweep",
                file=self.stream,
                dynamic_ncols=True,
                smoothing=0.1,
            )
        elif enabled:
            resumed = f" ({done} done before, resuming)" if done else ""
            self._line(f"sweep: {total} cases{resumed}")

    def _line(self, text: str) -> None:
        print(text, file=self.stream, flush=True)

    def update(self, n: int) -> None:
        """Record ``n`` more finished cases."""
        self.done += n
        if self.bar is not None:
            self.bar.update(n)
            return
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.start
        rate = (self.done - self.start_done) / elapsed if elapsed > 0 else float("nan")
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        pct = 100.0 * self.done / self.total if self.total else 100.0
        self._line(
            f"sweep: {self.done}/{self.total} cases ({pct:.1f} %), {rate:.3g} cases/s, "
            f"ETA {left:.0f} s"
        )

    def close(self) -> None:
        """Finish the bar."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None
