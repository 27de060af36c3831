"""Resource report of the cross-built flight library (run by `make cross`).

For each target: .text/.data/.bss of the library and of each module (binutils size), the
worst-case stack depth of every public entry point, the platform symbols the library needs,
and the per-cycle budget on cortex-m7. Writes build/cross/report.md and report.json; exits 1
if a forbidden symbol appears, if the call graph has a cycle or an unbounded frame, or if a
cortex-m7 budget (one cycle's code and stack, the library's flash) is exceeded.

Stack method: GCC's -fstack-usage gives each function's own frame (static, i.e. fixed size,
or it is reported as unbounded), and -fcallgraph-info=su gives its direct calls. fsw/ has no
recursion and no calls through pointers, so the worst case of an entry point is the maximum
over its call paths of the sum of frames: a static bound. Calls leaving the library (sqrt on
the PowerPC 750, memcpy/memset if the compiler emits them) are counted as 0 bytes and listed.
"""
from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from pathlib import Path

FORBIDDEN = re.compile(r"^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|printf|fprintf|sprintf|"
                       r"snprintf|vprintf|vfprintf|vsprintf|vsnprintf|puts|fputs|putchar|fwrite|exit|_exit|"
                       r"abort|atexit|system)$")
# The GNC task's share of a rad-tolerant Cortex-M7 flight part (about 2 MB of flash and 384 KB of
# SRAM): one flight cycle (gss_flight_step, which includes the bound update and the box law's
# plan) at most 48 KiB of code and 4 KiB of stack, the whole library at most 128 KiB of flash
# (.text + .data). make cross fails when one is exceeded.
BUDGET_TARGET = "cortex-m7"
BUDGET_ENTRY = "gss_flight_step"
BUDGET_CODE_BYTES = 48 * 1024
BUDGET_STACK_BYTES = 4 * 1024
BUDGET_LIBRARY_BYTES = 128 * 1024


def run(cmd: list[str]) -> str:
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def sizes(prefix: str, objs: list[Path]) -> dict:
    out = run([f"{prefix}size", "--format=berkeley", *map(str, objs)])
    res = {}
    for line in out.splitlines()[1:]:
        parts = line.split()
        res[Path(parts[5]).stem] = {"text": int(parts[0]), "data": int(parts[1]), "bss": int(parts[2])}
    return res


def function_sizes(prefix: str, objs: list[Path]) -> dict:
    res = {}
    for obj in objs:
        for line in run([f"{prefix}nm", "-S", "--defined-only", str(obj)]).splitlines():
            parts = line.split()
            if len(parts) == 4 and parts[2] in "TtWw":
                res[parts[3]] = int(parts[1], 16)
    return res


def frames_and_calls(objs: list[Path]):
    frames, calls, qualifiers = {}, {}, {}
    for obj in objs:
        for line in obj.with_suffix(".su").read_text().splitlines():
            loc, size, qual = line.split("\t")
            name = loc.split(":")[-1]
            if name in frames:
                raise RuntimeError(f"function name {name} appears twice: the stack analysis needs unique names")
            frames[name] = int(size)
            qualifiers[name] = qual
        # static functions appear as "file:name" in the graph: keep the name (they are unique
        # across fsw/, checked below)
        for m in re.finditer(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', obj.with_suffix(".ci").read_text()):
            calls.setdefault(m.group(1).split(":")[-1], set()).add(m.group(2).split(":")[-1])
    return frames, calls, qualifiers


def worst_stack(entry, frames, calls, external):
    """Max over call paths of the frame sum (DFS with memo; a cycle is an error)."""
    memo, active = {}, set()

    def depth(fn):
        if fn in memo:
            return memo[fn]
        if fn in active:
            raise RuntimeError(f"recursion through {fn}: no static stack bound")
        if fn not in frames:
            external.add(fn)
            return 0, [fn]
        active.add(fn)
        best, path = 0, []
        for callee in sorted(calls.get(fn, ())):
            d, p = depth(callee)
            if d > best or not path:
                best, path = d, p
        active.discard(fn)
        memo[fn] = (frames[fn] + best, [fn] + path)
        return memo[fn]

    return depth(entry)


def reachable(entry, calls):
    seen, todo = set(), [entry]
    while todo:
        fn = todo.pop()
        if fn not in seen:
            seen.add(fn)
            todo.extend(calls.get(fn, ()))
    return seen


def report_target(name: str, prefix: str, build: Path) -> dict:
    lib = build / name / "libgssfsw.a"
    # The library's own members (the object directory may hold objects of removed sources).
    members = run([f"{prefix}ar", "t", str(lib)]).split()
    objs = sorted(build / name / "obj" / m for m in members)
    mod = sizes(prefix, objs)
    total = {k: sum(m[k] for m in mod.values()) for k in ("text", "data", "bss")}
    fsizes = function_sizes(prefix, objs)
    frames, calls, qual = frames_and_calls(objs)
    unbounded = sorted(f for f, q in qual.items() if q != "static")
    public = sorted(f for f in fsizes if f.startswith("gss_"))
    external: set[str] = set()
    stacks = {}
    for fn in public:
        d, path = worst_stack(fn, frames, calls, external)
        stacks[fn] = {"bytes": d, "path": path}
    undefined = sorted({line.split()[-1] for line in run([f"{prefix}nm", "-u", str(lib)]).splitlines()
                        if line.strip() and not line.split()[-1].startswith("gss_")})
    forbidden = [s for s in undefined if FORBIDDEN.match(s)]
    step_fns = reachable(BUDGET_ENTRY, calls)
    step_code = sum(fsizes.get(f, 0) for f in step_fns)
    return {"target": name, "library": total, "modules": mod, "stack": stacks, "undefined": undefined,
            "forbidden": forbidden, "unbounded_frames": unbounded, "external_calls": sorted(external),
            "cycle_code_bytes": step_code, "cycle_stack_bytes": stacks.get(BUDGET_ENTRY, {}).get("bytes")}


def target_lines(r: dict) -> list[str]:
    lib = r["library"]
    lines = [f"## {r['target']}", "",
             f"Library: .text {lib['text']} B, .data {lib['data']} B, .bss {lib['bss']} B.", "",
             "| module | .text | .data | .bss |", "|---|---|---|---|"]
    lines += [f"| {m} | {v['text']} | {v['data']} | {v['bss']} |" for m, v in sorted(r["modules"].items())]
    lines += ["", "| entry point | worst-case stack (B) | deepest path |", "|---|---|---|"]
    lines += [f"| {fn} | {s['bytes']} | {' > '.join(s['path'][:6])}{' ...' if len(s['path']) > 6 else ''} |"
              for fn, s in sorted(r["stack"].items())]
    lines += ["", f"Platform symbols needed: {', '.join(r['undefined']) or 'none'}."]
    if r["external_calls"]:
        lines.append(f"Calls leaving the library (counted as 0 B of stack): {', '.join(r['external_calls'])}.")
    lines.append(f"One flight cycle ({BUDGET_ENTRY} and all it calls): {r['cycle_code_bytes']} B of code, "
                 f"{r['cycle_stack_bytes']} B of stack.")
    return lines + [""]


def budget(r: dict) -> tuple[bool, str]:
    """The cortex-m7 budgets against the target's figures: (met, the report's line)."""
    flash = r["library"]["text"] + r["library"]["data"]
    met = (r["cycle_code_bytes"] <= BUDGET_CODE_BYTES and r["cycle_stack_bytes"] <= BUDGET_STACK_BYTES
           and flash <= BUDGET_LIBRARY_BYTES)
    line = (f"**Budget ({BUDGET_TARGET}): one flight cycle <= {BUDGET_CODE_BYTES} B of code and <= "
            f"{BUDGET_STACK_BYTES} B of stack, the library <= {BUDGET_LIBRARY_BYTES} B of flash: "
            f"{r['cycle_code_bytes']} B, {r['cycle_stack_bytes']} B and {flash} B — {'met' if met else 'EXCEEDED'}.**\n")
    return met, line


def problems(r: dict) -> list[str]:
    out = []
    if r["forbidden"]:
        out.append(f"forbidden symbols {r['forbidden']}")
    if r["unbounded_frames"]:
        out.append(f"frames not static: {r['unbounded_frames']}")
    if r["target"] == BUDGET_TARGET and not budget(r)[0]:
        out.append("cortex-m7 budget exceeded")
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", required=True, help="build/cross directory")
    parser.add_argument("--target", action="append", required=True, help="NAME=TOOLPREFIX, e.g. rv32=riscv64-unknown-elf-")
    args = parser.parse_args(argv)
    build = Path(args.build)
    if any("=" not in spec for spec in args.target):
        print(f"cross_report: --target: expected NAME=PREFIX, got {args.target!r}", file=sys.stderr)
        return 2
    reports = [report_target(*spec.split("=", 1), build) for spec in args.target]
    lines = ["# Onboard resource report", "",
             "Generated by `make cross` (scripts/cross_report.py): fsw/ built with the project's warning set,",
             "-Werror, -O2, -ffreestanding, -fno-math-errno, -ffunction-sections -fdata-sections.",
             "Stack: own frames from -fstack-usage summed along the call graph from -fcallgraph-info",
             "(no recursion, no indirect calls: a static bound).", ""]
    lines += [budget(r)[1] for r in reports if r["target"] == BUDGET_TARGET]
    for r in reports:
        lines += target_lines(r)
    found = [(r["target"], p) for r in reports for p in problems(r)]
    for target, p in found:
        print(f"cross_report: {target}: {p}", file=sys.stderr)
    (build / "report.md").write_text("\n".join(lines) + "\n")
    (build / "report.json").write_text(json.dumps({"budget": {"target": BUDGET_TARGET, "entry": BUDGET_ENTRY,
                                                              "code_bytes": BUDGET_CODE_BYTES,
                                                              "stack_bytes": BUDGET_STACK_BYTES,
                                                              "library_bytes": BUDGET_LIBRARY_BYTES},
                                                   "targets": reports}, indent=1))
    for r in reports:
        print(f"cross: {r['target']:<10s} lib .text {r['library']['text']:6d} B  cycle code {r['cycle_code_bytes']:6d} B  "
              f"stack {r['cycle_stack_bytes']} B  needs: {', '.join(r['undefined']) or 'nothing'}")
    print(f"cross: wrote {build / 'report.md'}")
    return 0 if not found else 1


if __name__ == "__main__":
    sys.exit(main())
