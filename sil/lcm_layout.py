"""The byte layout of the project's LCM messages, read from their definitions (sil/lcm/*.lcm), for
decoding many messages at once (a numpy structured dtype) or one without building a Python object
per field (a struct format).

LCM encodes a message as its 8-byte type fingerprint followed by the fields in declaration
order, big-endian, booleans as one byte, fixed-size arrays inline (the project's types have only
fixed-size fields). The generated decoders (lcm-gen -p) stay the reference:
tests/python/test_sil.py checks that both agree on random messages.
"""
from __future__ import annotations

import re
import struct
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np

LCM_DIR = Path(__file__).resolve().parent / "lcm"
# LCM primitive -> (numpy big-endian code, struct code)
PRIMITIVES = {"int8_t": ("i1", "b"), "int16_t": (">i2", "h"), "int32_t": (">i4", "i"), "int64_t": (">i8", "q"),
              "float": (">f4", "f"), "double": (">f8", "d"), "boolean": ("i1", "b"), "byte": ("u1", "B")}
FIELD = re.compile(r"^\s*(\w+)\s+(\w+)\s*(?:\[(\d+)\])?\s*;")


@dataclass(frozen=True)
class Layout:
    name: str
    fields: tuple  # (name, lcm type, count or None)
    dtype: np.dtype  # the whole message, fingerprint first (field "fingerprint")
    struct: struct.Struct  # the same, for one message; arrays flattened in order

    @property
    def size(self) -> int:
        return self.dtype.itemsize

    def struct_before(self, field: str) -> struct.Struct:
        """The fingerprint and the fields before `field`: the part of the message a trailing
        checksum field covers (state_t's CRC)."""
        names = [name for name, _, _ in self.fields]
        return struct.Struct(_format(self.fields[:names.index(field)]))

    def unpack(self, data: bytes) -> dict:
        """One message as {field: value}, arrays as tuples (no fingerprint check)."""
        vals = self.struct.unpack(data)
        out = {}
        i = 1  # vals[0] is the fingerprint
        for name, _, count in self.fields:
            if count is None:
                out[name] = vals[i]
                i += 1
            else:
                out[name] = vals[i:i + count]
                i += count
        return out


@cache
def layout(type_name: str) -> Layout:
    """The layout of gss.<type_name> (e.g. "telemetry_t") from sil/lcm/gss_<type_name>.lcm."""
    text = (LCM_DIR / f"gss_{type_name}.lcm").read_text()
    body = text[text.index("{") + 1:text.rindex("}")]
    fields = []
    for line in body.splitlines():
        line = line.split("//")[0]
        if not line.strip():
            continue
        m = FIELD.match(line)
        if m is None or m.group(1) not in PRIMITIVES:
            raise ValueError(f"gss_{type_name}.lcm: not a fixed-size primitive field: {line.strip()!r}")
        fields.append((m.group(2), m.group(1), int(m.group(3)) if m.group(3) else None))
    dt = [("fingerprint", "V8")]
    for name, typ, count in fields:
        code = PRIMITIVES[typ][0]
        dt.append((name, code, (count,)) if count is not None else (name, code))
    return Layout(type_name, tuple(fields), np.dtype(dt), struct.Struct(_format(fields)))


def _format(fields) -> str:
    """The struct format of the fingerprint and these fields (big-endian, arrays inline)."""
    fmt = ">8s"
    for _, typ, count in fields:
        scode = PRIMITIVES[typ][1]
        fmt += f"{count}{scode}" if count is not None else scode
    return fmt
