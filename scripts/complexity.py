"""make lint's size rule: no function over 80 lines or cyclomatic complexity 15 in the project's
C and Python, except the numerical kernels named below (each with why it is one piece).

    .venv/bin/python scripts/complexity.py [--list]

Lines are lizard's "length" (the function's lines, comments included); complexity is lizard's
CCN (1 + each if, loop, case, && and ||). Exit status 1 with one line per function over either
limit; --list prints every function's figures, largest first.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import lizard

ROOT = Path(__file__).resolve().parents[1]
MAX_LINES = 80
MAX_CCN = 15
# What is measured: every C and Python file of ours (not generated, not third-party, not tests:
# a test's length is its list of cases).
SOURCES = ("fsw", "cli", "node", "sil", "tools", "gsscommon", "scripts", "targets", "examples")
# Numerical kernels: one algorithm each, whose steps share state that splitting would pass
# around (the textbook form is the reviewable one). (file, function) -> why.
EXEMPT = {
    ("fsw/src/gss_matfun.c", "gss_expm"): "scaling and squaring with a [13/13] Pade (Higham 2005)",
    ("fsw/src/gss_matfun.c", "gss_eig"): "Hessenberg reduction and the shifted QR iteration",
    ("fsw/src/gss_matfun.c", "gss_balance"): "Parlett-Reinsch balancing",
    ("fsw/src/gss_matfun.c", "gss_lyap6"): "Bartels-Stewart on the Kronecker form of a 6x6 Lyapunov equation",
    ("fsw/src/gss_linalg.c", "gss_sym6_eig"): "cyclic Jacobi eigenvalue iteration",
    ("fsw/src/gss_linalg.c", "gss_dense_solve"): "Gaussian elimination with partial pivoting, several right sides",
    ("fsw/src/gss_bound_design.c", "gss_bound_design"): "the limits of every bound rule by one shared iteration",
    ("tools/gss_design/reference_bounds.c", "gss_lyap_limit"): "the ground Lyapunov estimate's iteration",
    ("fsw/src/gss_status.c", "gss_status_name"): "a table: one case per status code",
}


def functions():
    files = [str(p) for d in SOURCES for p in sorted((ROOT / d).rglob("*")) if p.suffix in (".c", ".h", ".py")]
    for info in lizard.analyze_files(files, exts=lizard.get_extensions([])):
        rel = str(Path(info.filename).relative_to(ROOT))
        for fn in info.function_list:
            yield rel, fn


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="scripts/complexity.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", action="store_true", help="every function's lines and complexity, largest first")
    args = ap.parse_args(argv)
    found = sorted(functions(), key=lambda x: (-x[1].cyclomatic_complexity, -x[1].length))
    if args.list:
        for rel, fn in found:
            print(f"{fn.cyclomatic_complexity:4d} {fn.length:5d}  {rel}:{fn.start_line} {fn.name}")
        return 0
    over = [(rel, fn) for rel, fn in found
            if (fn.length > MAX_LINES or fn.cyclomatic_complexity > MAX_CCN) and (rel, fn.name) not in EXEMPT]
    stale = sorted(set(EXEMPT) - {(rel, fn.name) for rel, fn in found})
    for rel, fn in over:
        print(f"{rel}:{fn.start_line}: {fn.name}: {fn.length} lines, complexity {fn.cyclomatic_complexity} "
              f"(at most {MAX_LINES} and {MAX_CCN}: split it)", file=sys.stderr)
    for rel, name in stale:
        print(f"scripts/complexity.py: EXEMPT names {rel}:{name}, which is gone", file=sys.stderr)
    if over or stale:
        return 1
    print(f"complexity: {len(found)} functions within {MAX_LINES} lines and complexity {MAX_CCN} "
          f"({len(EXEMPT)} numerical kernels exempt)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
