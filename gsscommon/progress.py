"""A progress indicator for long runs: a bar on a terminal, a line per 10 % in a log."""
from __future__ import annotations

import sys


def progress(label: str, done: int, total: int, extra: str = "") -> None:
    width = 30
    total = max(total, 1)
    if sys.stderr.isatty():
        filled = int(width * done / total)
        sys.stderr.write(f"\r{label:<28s} [{'#' * filled}{'.' * (width - filled)}] {done}/{total} {extra}")
        if done >= total:
            sys.stderr.write("\n")
    elif done == total or (10 * done) // total != (10 * (done - 1)) // total:
        sys.stderr.write(f"{label}: {100 * done // total}% {extra}\n")
    sys.stderr.flush()
