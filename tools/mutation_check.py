"""Mutation check of the guarantee's tests: each hole closed for issue 11, reopened on purpose.

For every mutation below, a copy of the tracked tree (in a temporary folder, never the work
tree) gets the one edit that undoes a fix; the copy is built and the tests written for that hole
are run. Each of them must fail: a test that still passes with its fix removed tests nothing.

    python -m tools.mutation_check [--only M1 M4 ...] [--keep]

Exit status 0 when every mutation is caught, 1 otherwise. `make mutation` runs it (a few minutes).
"""
from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FLIGHT = "fsw/src/gss_flight.c"
FDIR = "fsw/src/gss_fdir.c"
BUDGET = "fsw/src/gss_budget.c"
BOUNDS = "fsw/src/gss_ellipsoid.c"

# name -> (edits [(file, old, new)], Unity suites, pytest node ids)
MUTATIONS = {
    "M1 aged fixes used as current (no propagation, no age cost)": (
        [(FDIR, "    } else if (age > 0.0) {\n        gss_budget_propagate_fix(",
          "    } else if (age > 1e99) {\n        gss_budget_propagate_fix("),
         (BUDGET, "    *out = 0.0;\n    if (!(age_max > 0.0)) {", "    *out = 0.0;\n    if (1) {")],
        ["test_flight"],
        ["tests/python/test_guarantee.py::test_aged_fixes",
         "tests/python/test_sil.py::test_navigation_latency_is_guaranteed"]),
    "M2 tight family ignores extras under the forward rules": (
        [(BOUNDS, "    if (extra_kmps2 > 0.0) {\n        /* The extra one-step",
          "    if ((extra_kmps2 > 0.0) && (d->cfg.rule == GSS_BOUND_NORMALIZED)) {\n        /* The extra one-step")],
        ["test_bounds"],
        ["tests/python/test_guarantee.py::test_every_rule_and_family_under_faults"]),
    "M3 geography linearized only": (
        [(BOUNDS, "    return GSS_OK;\n}\n\n/* Extent of output k",
          "    rem[0] = 0.0;\n    rem[1] = 0.0;\n    rem[2] = 0.0;\n    return GSS_OK;\n}\n\n/* Extent of output k")],
        ["test_bounds"],
        ["tests/python/test_guarantee.py::test_geography_from_the_region_edge"]),
    "M4 inhibited thrust still claims a guarantee": (
        [(FLIGHT, "} else if (in->thrust_inhibited != 0) {", "} else if (in->thrust_inhibited == 12345) {")],
        ["test_flight"],
        ["tests/python/test_guarantee.py::test_zero_thrust_claims_no_guarantee",
         "tests/python/test_sil.py::test_free_drift_claims_no_guarantee"]),
    "M5 linearization term at the region's edge, not its one-period reach": (
        [(BUDGET, "    f->q_lin_kmps2 = lin_bound(f, x);", "    f->q_lin_kmps2 = lin_bound(f, f->cfg.max_dev_pos_km);")],
        ["test_flight"],
        ["tests/python/test_guarantee.py::test_linearization_term_covers_the_whole_period"]),
    "M6 the guaranteed set not checked against the region": (
        [(FLIGHT, "    return ((x <= f->cfg.max_dev_pos_km) && (v <= f->cfg.max_dev_vel_kmps)) ? 1 : 0;",
          "    return ((x <= 1e9) && (v <= 1e9)) ? 1 : 0;")],
        ["test_flight"], []),
    "M7 timing slack treated as whole periods": (
        [(FLIGHT, "        } else if (timing == 2) {", "        } else if (timing == 99) {")],
        ["test_flight"], []),
    "M8 a fix taken before the previous cycle propagated with the last command": (
        [(FDIR, "        if ((first != 0) || !(in->fix_t_s < held_since_s)) {",
          "        if ((first != 0) || !(in->fix_t_s < held_since_s - 1e99)) {")],
        ["test_flight"], []),
}


def copy_tree(dest: Path) -> None:
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    for rel in files.decode().split("\0"):
        if not rel:
            continue
        src = ROOT / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    # The project's virtual environment and fetched Unity, shared read-only with the copy.
    os.symlink(ROOT / ".venv", dest / ".venv")
    (dest / "build").mkdir()
    os.symlink(ROOT / "build" / "third_party", dest / "build" / "third_party")
    (dest / "build" / ".bootstrap.stamp").touch()


def run(name: str, edits, suites, pytests, keep: bool) -> bool:
    tmp = Path(tempfile.mkdtemp(prefix="gss-mutation-"))
    try:
        copy_tree(tmp)
        for rel, old, new in edits:
            p = tmp / rel
            text = p.read_text()
            if old not in text:
                print(f"{name}: the code to mutate is gone from {rel} (update this tool)", file=sys.stderr)
                return False
            p.write_text(text.replace(old, new))
        build = subprocess.run(["make", "-s", "-j2", "lib", "tests", "tools", "sil-build"], cwd=tmp,
                               capture_output=True, text=True)
        if build.returncode != 0:
            print(f"{name}: the mutant does not build:\n{build.stderr[-2000:]}", file=sys.stderr)
            return False
        results = []
        caught = True
        for suite in suites:
            r = subprocess.run([str(tmp / "build" / "tests" / suite)], cwd=tmp, capture_output=True, text=True,
                               timeout=900)
            failed = [line.split(":")[2] for line in r.stdout.splitlines() if ":FAIL" in line]
            results.append(f"{suite}: " + (f"fails ({', '.join(failed)})" if failed else "PASSES"))
            caught &= bool(failed)
        for node in pytests:
            # The copy's packages ahead of the editable install (which points at this tree).
            env = dict(os.environ, PYTHONPATH=str(tmp))
            r = subprocess.run([str(ROOT / ".venv" / "bin" / "python"), "-m", "pytest", "-q", "-x", "-p",
                                "no:cacheprovider", node], cwd=tmp, env=env, capture_output=True, text=True,
                               timeout=900)
            results.append(f"{node.split('::')[1]}: " + ("fails" if r.returncode else "PASSES"))
            caught &= r.returncode != 0
        print(f"{'caught' if caught else 'MISSED'}  {name}: " + "; ".join(results), flush=True)
        return caught
    finally:
        if keep:
            print(f"  (kept {tmp})")
        else:
            shutil.rmtree(tmp, ignore_errors=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m tools.mutation_check", description=__doc__.split("\n\n")[0])
    ap.add_argument("--only", nargs="+", metavar="M", help="run only these mutations (M1 .. M8)")
    ap.add_argument("--keep", action="store_true", help="keep each mutant's folder")
    args = ap.parse_args(argv)
    names = [n for n in MUTATIONS if not args.only or n.split()[0] in args.only]
    if not names:
        ap.error(f"--only: none of {args.only} is one of {', '.join(n.split()[0] for n in MUTATIONS)}")
    if not (ROOT / "build" / "third_party").is_dir() or not (ROOT / ".venv").is_dir():
        print("mutation_check: run `make` first (it needs the .venv and the fetched Unity)", file=sys.stderr)
        return 1
    t0 = time.monotonic()
    missed = [n for n in names if not run(n, *MUTATIONS[n], keep=args.keep)]
    print(f"{len(names) - len(missed)} of {len(names)} mutations caught in {time.monotonic() - t0:.0f} s")
    return 1 if missed else 0


if __name__ == "__main__":
    from gsscommon.cli import guarded

    sys.exit(guarded("python -m tools.mutation_check", main))
