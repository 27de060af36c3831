"""The rig's two kinds of failure: bad input (exit 2, the message names the field or flag) and
a fault of the lockstep (a recorded error that ends the run: exit 1)."""
from __future__ import annotations


class UsageError(Exception):
    """Bad input: exit 2 with this message (it names the field or flag)."""


class Fault(Exception):
    """The lockstep failed (a node that exits, hangs or speaks garbage): the run ends there."""
