"""Writes the fuzzers' seed corpora (tests/fuzz/corpus/*); rerun after changing state_t.

    .venv/bin/python tests/fuzz/make_corpus.py   (after `make`, which generates the LCM types)
"""
from __future__ import annotations

import math
import struct
import zlib
from pathlib import Path

from gss import state_t

ROOT = Path(__file__).resolve().parents[2]

R_S = (398600.4418 / 7.292115e-5 ** 2) ** (1.0 / 3.0)
STATION = [R_S * math.cos(math.radians(45.0)), R_S * math.sin(math.radians(45.0)), 0.0]


def encoded(step, t, fix_t, dr, v, valid=True):
    msg = state_t()
    msg.step, msg.t_s, msg.fix_t_s = step, t, fix_t
    msg.r_km = [s + d for s, d in zip(STATION, dr, strict=True)]
    msg.v_kmps = list(v)
    msg.valid = valid
    msg.crc = 0
    crc = zlib.crc32(msg.encode()[:-4])
    msg.crc = crc - (1 << 32) if crc >= (1 << 31) else crc
    return msg.encode()


def fields(step, t, fix_t, dr, v, valid=1):
    r = [s + d for s, d in zip(STATION, dr, strict=True)]
    return struct.pack("<qdd3d3dB", step, t, fix_t, *r, *v, valid)


def chunk(kind, payload):
    return bytes([kind, len(payload)]) + payload


def main():
    node = ROOT / "tests" / "fuzz" / "corpus" / "node"
    cli = ROOT / "tests" / "fuzz" / "corpus" / "cli"
    node.mkdir(parents=True, exist_ok=True)
    cli.mkdir(parents=True, exist_ok=True)
    z = [1.0, -2.0, 0.5]
    v = [1e-4, 0.0, -1e-4]
    seqs = {
        "nominal_raw": b"".join(chunk(0, encoded(k, 60.0 * k, 60.0 * k, z, v)) for k in range(6)),
        "nominal_fields": b"".join(chunk(1, fields(k, 60.0 * k, 60.0 * k, z, v)) for k in range(6)),
        "gap_and_duplicate": b"".join(chunk(1, fields(k, 60.0 * k, 60.0 * k, z, v)) for k in (0, 1, 2, 2, 7, 8)),
        "invalid_and_stale": b"".join(chunk(1, fields(k, 60.0 * k, 60.0 * k - (500.0 if k == 4 else 0.0), z, v,
                                                      0 if k == 3 else 1)) for k in range(7)),
        "outside_region": b"".join(chunk(1, fields(k, 60.0 * k, 60.0 * k, [300.0, 0.0, 0.0], v)) for k in range(5)),
        "corrupt": chunk(0, encoded(0, 0.0, 0.0, z, v)[:-1] + b"\x00") + chunk(0, b"\x01\x02\x03"),
    }
    for name, data in seqs.items():
        (node / name).write_bytes(data)
    args = {
        "defaults": b"",
        "period": b"--period-s\x0060",
        "equals": b"--alpha=1.2\x00--q-kmps2=3e-8",
        "gains": b"--s\x005e-4,2e-4,1.5e-4\x00--tau-s\x002500",
        "method": b"--method\x00paper\x00--lambda-deg\x00-120",
        "bad": b"--period-s\x00-1\x00--umax-kmps2\x00nan",
        "extra": b"--lcm-url\x00memq://\x00--verbose",
        "help": b"--help",
    }
    for name, data in args.items():
        (cli / name).write_bytes(data)
    # fuzz_design: flags (bit 0 reseal, bit 1 truncate), a 16-bit offset, the XOR-ed bytes
    design = ROOT / "tests" / "fuzz" / "corpus" / "design"
    design.mkdir(parents=True, exist_ok=True)
    edits = {
        "intact": b"\x00\x00\x00",
        "flip_unsealed": b"\x00\x00\x10\x04",
        "period_sealed": b"\x01\x40\x00\x00\x00\x00\x00\x00\x00\xf0\x80",  # the period's sign and exponent
        "rule_sealed": b"\x01\x50\x00\x07",
        "truncated": b"\x02\x00\x00\x01",
        "tail_sealed": b"\x01\x00\x21\xff\xff\xff\xff",
    }
    for name, data in edits.items():
        (design / name).write_bytes(data)
    print(f"make_corpus: {len(seqs)} node seeds, {len(args)} cli seeds, {len(edits)} design seeds")


if __name__ == "__main__":
    main()
