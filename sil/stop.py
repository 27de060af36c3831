"""SIGINT / SIGTERM during a run: recorded, and the lockstep ends at the next step."""
from __future__ import annotations

import signal


class StopRequest:
    """SIGINT / SIGTERM during a run: the handler only records the signal; the lockstep loop
    checks it once per step and ends the run there, so the outputs are those of whole steps."""

    def __init__(self):
        self.signum = None

    def __call__(self, signum, _frame):
        self.signum = signum

    def install(self) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self)


STOP = StopRequest()
