"""The flight-symbol check must be able to fail: an object that calls malloc or printf
is rejected, a clean one accepted."""
from __future__ import annotations

import subprocess

from conftest import ROOT

SCRIPT = ROOT / "scripts" / "check_symbols.sh"


def build(tmp_path, name, body):
    src = tmp_path / f"{name}.c"
    src.write_text(body)
    obj = tmp_path / f"{name}.o"
    subprocess.run(["gcc", "-c", str(src), "-o", str(obj)], check=True)
    return obj


def test_forbidden_symbols_are_reported(tmp_path):
    bad = build(tmp_path, "bad", "#include <stdlib.h>\n#include <stdio.h>\n"
                "void *f(int n) { printf(\"%d\", n); return malloc(4); }\n")
    good = build(tmp_path, "good", "double g(double x) { return 2.0 * x; }\n")
    proc = subprocess.run([str(SCRIPT), "nm", str(good), str(bad)], capture_output=True, text=True)
    assert proc.returncode == 1
    assert "malloc" in proc.stderr and "printf" in proc.stderr
    proc = subprocess.run([str(SCRIPT), "nm", str(good)], capture_output=True, text=True)
    assert proc.returncode == 0
