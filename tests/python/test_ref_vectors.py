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


def records(text: str) -> list[tuple[str, np.ndarray]]:
    """The numbers of each named case ({"name", ...} initializers), in order."""
    body = text.split("static const", 1)[1]
    parts = re.split(r'\{"([\w.+-]+)"', body)
    return [(parts[i], np.array([float(x) for x in NUMBER.findall(parts[i + 1])])) for i in range(1, len(parts), 2)]


def test_generator_reproduces_committed_vectors(tmp_path):
    out = tmp_path / "ref_vectors.h"
    subprocess.run([sys.executable, str(ROOT / "tests" / "ref" / "gen_vectors.py"), "--out", str(out)],
                   check=True, capture_output=True, timeout=300)
    fresh_text = out.read_text()
    committed_text = (ROOT / "tests" / "unit" / "ref_vectors.h").read_text()
    fresh, committed = numbers(fresh_text), numbers(committed_text)
    assert fresh.shape == committed.shape and fresh.size > 1000
    # Same seeds and algorithms; only the BLAS / LAPACK kernels (chosen by the CPU) can differ.
    # A dense eigensolver's results are accurate to ~eps times the matrix's norm, absolutely: the
    # small eigenvalues of the graded 1e-8..1e8 case move by ~1e-7 between kernels (and the zero
    # eigenvalue of the indefinite case is ~1e-15 noise). So each case is compared to 1e-12 of
    # its own largest value (a few thousand ulps of its scale), every entry of every case.
    cases_fresh, cases_committed = records(fresh_text), records(committed_text)
    assert [n for n, _ in cases_fresh] == [n for n, _ in cases_committed] and len(cases_fresh) >= 15
    for (name, f), (_, c) in zip(cases_fresh, cases_committed, strict=True):
        assert f.shape == c.shape, name
        np.testing.assert_allclose(f, c, rtol=0, atol=1e-12 * np.max(np.abs(c)), err_msg=name)
