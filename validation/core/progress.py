"""Progress of long commands on a terminal: one line on stderr, rewritten in place.

Shown only when both stdout and stderr are terminals and the command was not asked for
``--json`` (:func:`wanted`); otherwise :class:`Progress` writes nothing, so logs, pipes
and machine-read output stay as they are.
"""

from __future__ import annotations

import sys
import time


def wanted(json_output: bool = False) -> bool:
    """Show progress: not ``--json``, and stdout and stderr are terminals."""
    return not json_output and sys.stdout.isatty() and sys.stderr.isatty()


class Progress:
    """``label: done/total (elapsed) note`` on stderr, or nothing if not ``enabled``.

    ``total`` None: stages without a count (``label: note (elapsed)``)."""

    def __init__(self, label: str, total: int | None = None, enabled: bool = True):
        self.label, self.total, self.enabled = label, total, enabled
        self.done = 0
        self.t0 = time.monotonic()
        self._width = 0

    def advance(self, note: str = "", n: int = 1) -> None:
        """``n`` more done; ``note`` says what."""
        self.done += n
        self.show(note)

    def show(self, note: str = "") -> None:
        """Rewrite the line with ``note`` (the count unchanged)."""
        if not self.enabled:
            return
        count = f" {self.done}/{self.total}" if self.total else ""
        line = f"{self.label}:{count} ({time.monotonic() - self.t0:.0f} s) {note}"[:119]
        sys.stderr.write("\r" + line.ljust(self._width))
        sys.stderr.flush()
        self._width = len(line)

    def close(self) -> None:
        """End the line (the next output starts on a fresh one)."""
        if self.enabled and self._width:
            sys.stderr.write("\r" + " " * self._width + "\r")
            sys.stderr.flush()
            self._width = 0
