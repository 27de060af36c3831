"""Processor in the loop: the flight node on QEMU's emulated Cortex-M7 (mps2-an500) instead of
this host (python -m sil.run --pil, make pil; docs/pil.md).

The runner starts build/bin/gss-pil-bridge where it would start gss-node, with gss-node's
command line: the bridge boots build/pil/gss-pil.elf on qemu-system-arm, hands it the command
line over the board's UART and relays the lockstep's messages byte for byte. Everything else,
the plant, the exchange, the outputs, is the SIL's. The board runs under `-icount`, so the
instruction counts it reports per message are exact and independent of this machine's load.
"""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BRIDGE = ROOT / "build" / "bin" / "gss-pil-bridge"
IMAGE = ROOT / "build" / "pil" / "gss-pil.elf"
QEMU = "qemu-system-arm"
BOARD = "QEMU mps2-an500: Cortex-M7 with FPv5-D16, -icount shift=5"
CYCLES = "pil_cycles.csv"  # one line per state message the board handled (gss-pil-bridge --pil-cycles)
MODE_NAMES = {0: "NOMINAL", 1: "DEGRADED", 2: "SAFE", -1: "no command"}
ACTION_NAMES = {0: "ignored", 1: "stepped", 2: "repeated"}


# A bare-metal image on the emulated board alone (no bridge): its UART on stdout, semihosting for
# its exit status, the instruction clock (what the tests and the bench run)
BOARD_ARGS = ["-M", "mps2-an500", "-cpu", "cortex-m7", "-nodefaults", "-net", "none", "-display", "none",
              "-monitor", "none", "-serial", "stdio", "-icount", "shift=5", "-semihosting-config",
              "enable=on,target=native"]
WCET_IMAGE = ROOT / "build" / "pil" / "wcet.elf"


def run_image(image: Path, timeout: float = 120) -> subprocess.CompletedProcess:
    """Boot a bare-metal image on the emulated board and wait for its exit (bounded by timeout)."""
    return subprocess.run([QEMU, *BOARD_ARGS, "-kernel", str(image)], capture_output=True, text=True, timeout=timeout)


def wcet_costs(timeout: float = 600) -> dict[tuple[str, int], int]:
    """targets/mps2-an500/wcet.c on the board: {(case, param): instructions} for each line
    "wcet CASE PARAM INSTRUCTIONS MODE" (docs/pil.md, "Time per cycle")."""
    proc = run_image(WCET_IMAGE, timeout)
    if proc.returncode != 0 or "wcet done" not in proc.stdout:
        raise RuntimeError(f"wcet.elf failed (status {proc.returncode}): {proc.stdout[-2000:]} {proc.stderr[-2000:]}")
    return {(name, int(p)): int(n) for name, p, n, _ in re.findall(r"wcet (\w+) (\d+) (\d+) (\d+)", proc.stdout)}


def missing() -> str | None:
    """Why a PIL run cannot start here, or None."""
    if shutil.which(QEMU) is None:
        return f"{QEMU} is not installed (Debian: apt-get install qemu-system-arm; scripts/bootstrap.sh does it)"
    for path, how in ((BRIDGE, "make pil-build"), (IMAGE, "make pil-build (needs arm-none-eabi-gcc)")):
        if not path.exists():
            return f"{path.relative_to(ROOT)} is missing: run `{how}` first"
    return None


def node_prefix(out: Path) -> list[str]:
    """The PIL node in place of gss-node (its flags follow)."""
    return [str(BRIDGE), "--pil-image", str(IMAGE), "--pil-cycles", str(out / CYCLES)]


def cycles(out: Path):
    """The rows of pil_cycles.csv (a structured array), or None without the file."""
    path = out / CYCLES
    return np.atleast_1d(np.genfromtxt(path, delimiter=",", names=True, dtype=np.int64)) if path.exists() else None


def init_label(s: dict) -> str:
    """What the board ran at its starts: "design load" (gss-node --design) or "init"."""
    return "design load" if s.get("init_kind") == ["design load"] else "init"


def _stats(x) -> dict | None:
    x = np.asarray(x, dtype=float)
    if not len(x):
        return None
    return {"messages": int(len(x)), "min": int(x.min()), "median": float(np.median(x)),
            "p99": float(np.percentile(x, 99)), "max": int(x.max())}


def message_figures(rows) -> dict:
    """The messages by action, their instructions, and the stepped ones' instructions by mode."""
    if not len(rows):
        return {"actions": {}, "instructions_per_message": None, "instructions_per_step_by_mode": {}}
    stepped = rows[rows["action"] == 1]
    return {
        "actions": {ACTION_NAMES.get(int(a), str(a)): int(np.sum(rows["action"] == a)) for a in np.unique(rows["action"])},
        "instructions_per_message": _stats(rows["instructions"]),
        "instructions_per_step_by_mode": {MODE_NAMES.get(int(m), str(m)): _stats(stepped["instructions"][stepped["mode"] == m])
                                          for m in np.unique(stepped["mode"])} if len(stepped) else {},
    }


def summarize(out: Path) -> dict | None:
    """The board's figures of a PIL run: init per node start, instructions per message (every
    message; the stepped ones per mode), the stack's high-water mark."""
    rows = cycles(out)
    if rows is None:
        return None
    log = (out / "node.log").read_text() if (out / "node.log").exists() else ""
    # per node start: "init" (designed on the board) or "design load" (gss-node --design)
    starts = re.findall(r"board (init|design load) (\d+) instructions", log)
    init = [int(x) for _, x in starts]
    init_stack = [int(x) for x in re.findall(r"instructions, stack (\d+) B", log)]
    sizes = re.search(r"gss_flight_t (\d+) B, work area (\d+) B", log)

    summary = {
        "board": BOARD,
        "node_starts": int(len(np.unique(rows["start"]))) if len(rows) else 0,
        "init_instructions": init,
        "init_kind": sorted({kind for kind, _ in starts}),
        "messages": int(len(rows)),
        **message_figures(rows),
        "stack_bytes_max": int(max([*rows["stack_bytes"].tolist(), *init_stack])) if len(rows) or init_stack else None,
        "explanation": "instructions the board executed for each state message (decode, CRC, flight step, "
                       "telemetry; not the UART transfer), counted by QEMU's -icount clock; init: "
                       "the instructions of gss_flight_init (init_kind 'init') or of gss_flight_design_load "
                       "('design load': the design made on the ground) at each node start",
    }
    if sizes:
        summary["gss_flight_t_bytes"], summary["work_area_bytes"] = int(sizes.group(1)), int(sizes.group(2))
    return summary


def plot(out: Path, s: dict, period_s: float) -> str | None:
    """pil_instructions.png: the instructions of every stepped message against time, by mode."""
    rows = cycles(out)
    if rows is None:
        return None
    stepped = rows[rows["action"] == 1] if len(rows) else rows
    if len(stepped) < 2:
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, hx) = plt.subplots(1, 2, figsize=(12, 4.2), gridspec_kw={"width_ratios": [3, 1]})
    th = stepped["step"] * period_s / 3600.0
    colors = {0: "tab:blue", 1: "gold", 2: "tab:orange"}
    top = stepped["instructions"].max() * 1.08
    bins = np.linspace(0.0, top, 60)
    for m in np.unique(stepped["mode"]):
        sel = stepped["mode"] == m
        ax.plot(th[sel], stepped["instructions"][sel], ".", ms=2.5, color=colors.get(int(m), "0.4"),
                label=f"{MODE_NAMES.get(int(m), m)} ({int(sel.sum())} steps)")
        hx.hist(stepped["instructions"][sel], bins=bins, orientation="horizontal", color=colors.get(int(m), "0.4"),
                alpha=0.7)
    hx.set_xscale("log")  # a few DEGRADED or SAFE steps beside a thousand NOMINAL ones
    ax.set_xlabel("time (h)")
    ax.set_ylabel("instructions per step")
    ax.set_ylim(0, top)
    hx.set_ylim(ax.get_ylim())
    hx.set_xlabel("steps (log)")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    inits = ", ".join(f"{x:.3g}" for x in s.get("init_instructions", []))
    ax.set_title(f"flight node on the emulated Cortex-M7: instructions per state message ({init_label(s)}: {inits})",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "pil_instructions.png", dpi=110)
    plt.close(fig)
    return "pil_instructions.png"


def report_lines(s: dict) -> list[str]:
    """The PIL section of report.md."""
    per = s.get("instructions_per_message") or {}
    modes = s.get("instructions_per_step_by_mode") or {}
    lines = ["", "## Processor in the loop", "",
             f"The flight node ran on {s['board']} (build/pil/gss-pil.elf), {s['node_starts']} start(s); "
             f"{init_label(s)} "
             f"{', '.join(f'{x:,}' for x in s['init_instructions'])} instructions; stack high-water mark "
             f"{s['stack_bytes_max']} B.", ""]
    if per:
        lines += [f"{per['messages']} state messages handled ({', '.join(f'{k} {v}' for k, v in s['actions'].items())}); "
                  f"instructions per message: median {per['median']:.0f}, p99 {per['p99']:.0f}, max {per['max']:,}.", "",
                  "| mode of the step | steps | median | p99 | max |", "|---|---|---|---|---|"]
        lines += [f"| {m} | {x['messages']} | {x['median']:.0f} | {x['p99']:.0f} | {x['max']:,} |"
                  for m, x in modes.items() if x]
        lines += ["", "![instructions per step](pil_instructions.png)"]
    return lines
