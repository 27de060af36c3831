"""Provenance of tests/unit/ref_vectors.h: rerunning the generator reproduces the committed
vectors (up to the last bits a different BLAS may change)."""
from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
from conftest import ROOT

NUMBER = re.compile(r"(?<![\w.])-?\d+\.\d*(?:e[+-]?\d+)?|(?<![\w.])-?\d+e[+-]?\d+")


def numbers(text: str) -> np.ndarray:
    body = text.split("static const", 1)[1]  # skip the header comment (library versions)
    return np.array([float(x) for x in NUMBER.findall(body)])


def test_generator_reproduces_committed_vectors(tmp_path):
    out = tmp_path / "ref_vectors.h"
    subprocess.run([sys.executable, str(ROOT / "tests" / "ref" / "gen_vectors.py"), "--out", str(out)],
                   check=True, capture_output=True, timeout=300)
    fresh = numbers(out.read_text())
    committed = numbers((ROOT / "tests" / "unit" / "ref_vectors.h").read_text())
    assert fresh.shape == committed.shape and fresh.size > 1000
    # Same seeds and algorithms; only BLAS summation order can differ: ~1e-15 relative to each
    # matrix's scale, so 1e-12 relative plus a tiny absolute floor for exact zeros.
    np.testing.assert_allclose(fresh, committed, rtol=1e-12, atol=1e-300)
