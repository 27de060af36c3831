"""Fault injection on the state messages (the scenario's [faults]): one draw per step from its
own random stream decides drop, duplicate, corrupt, delay, reorder or invalid."""
from __future__ import annotations

import time

import numpy as np

from sil.links import Link
from sil.scenario import Faults

FAULT_KINDS = Faults.KINDS


def corrupt_bytes(data: bytes, rng) -> bytes:
    """Flip 1-4 distinct random bits anywhere in the message (header, payload or CRC): distinct,
    so that the message always changes (a bit flipped twice would be no corruption)."""
    buf = bytearray(data)
    n = int(rng.integers(1, 5))
    for bit in rng.choice(8 * len(buf), size=n, replace=False):
        buf[int(bit) // 8] ^= 1 << (int(bit) % 8)
    return bytes(buf)


class FaultInjector:
    """The scenario's faults on the state messages: one draw per step (its own random stream,
    seeded by faults.seed) decides drop, duplicate, corrupt, delay, reorder or invalid."""

    def __init__(self, faults: Faults, link: Link):
        self.faults = faults
        self.link = link
        self.rng = np.random.default_rng(faults.seed)
        self.reordered = None
        self.log = {kind: {"injected": 0} for kind in FAULT_KINDS}
        self.log["corrupt"]["accepted_by_node"] = 0
        self.log["restart"] = {"injected": 0}
        self.active = faults.any()

    def draw(self) -> str | None:
        """This step's fault kind (None: none)."""
        if not self.active:
            return None
        draw = self.rng.random()
        edge = 0.0
        for name in FAULT_KINDS:
            edge += getattr(self.faults, name)
            if draw < edge:
                return name
        return None

    def deliver(self, data: bytes, kind: str | None) -> bool:
        """Send this step's state message as the fault says; True when a reply is expected."""
        publish = self.link.publish
        expect = True
        if kind is not None:
            self.log[kind]["injected"] += 1
        if kind == "drop":
            expect = False
        elif kind == "corrupt":
            publish("GSS_STATE", corrupt_bytes(data, self.rng))
            expect = False
        elif kind == "reorder":
            expect = False
        elif kind == "delay":
            time.sleep(self.faults.delay_s)
            publish("GSS_STATE", data)
        elif kind == "duplicate":
            publish("GSS_STATE", data)
            publish("GSS_STATE", data)
        else:
            publish("GSS_STATE", data)
        if self.reordered is not None:  # last step's held-back message arrives after this one
            publish("GSS_STATE", self.reordered)
            self.reordered = None
        if kind == "reorder":
            self.reordered = data
        return expect
