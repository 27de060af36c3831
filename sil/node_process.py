"""The flight node as the runner sees it: its command line from the scenario (the flight
configuration's flags), the ground design it may load, the preflight that asks it before any
run whether it accepts the scenario, and the child process of a run."""
from __future__ import annotations

import functools
import json
import os
import re
import signal
import subprocess
import tempfile
import time
from pathlib import Path

from gsscommon import names
from sil.errors import Fault, UsageError
from sil.links import LCM_URL
from sil.scenario import Scenario

ROOT = Path(__file__).resolve().parents[1]
# GSS_NODE_BIN overrides the node binary (make test-sanitize), GSS_NODE_PREFIX prefixes its
# command line (make valgrind: "valgrind --log-file=..."); both only for the test targets.
NODE = Path(os.environ.get("GSS_NODE_BIN", ROOT / "build" / "bin" / "gss-node"))
GSS_DESIGN = ROOT / "build" / "bin" / "gss-design"
NODE_PREFIX = os.environ.get("GSS_NODE_PREFIX", "").split()
MIN_NAV_POS_KM = 1e-6  # the node needs a nonzero initial-knowledge bound: 1 mm
MIN_NAV_VEL_KMPS = 1e-9  # and 1 micrometre/s
DESIGN_BLOB = "design.gssd"


def stop_process(proc: subprocess.Popen | None, timeout_s: float = 5.0) -> int | None:
    if proc is None or proc.poll() is not None:
        return None if proc is None else proc.returncode
    proc.send_signal(signal.SIGTERM)
    try:
        return proc.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.wait(timeout=timeout_s)


class NodeProcess:
    """The flight node as a child process; (re)started on demand, its log appended."""

    def __init__(self, cmd, log_path):
        self.cmd = cmd
        self.log_path = log_path
        self.log = open(log_path, "a")
        self.proc = None
        self.starts = 0

    def start(self, link, timeout_s=120.0):
        """Start the node and wait until it is ready and subscribed (link.await_subscriber)."""
        before = self.log_path.read_text().count("ready") if self.log_path.exists() else 0
        # its own session: a Ctrl-C at the terminal stops the runner, which then stops the node
        self.proc = subprocess.Popen(self.cmd, stdout=self.log, stderr=self.log, start_new_session=True)
        self.starts += 1
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise Fault(f"node exited at start with status {self.proc.returncode} (see node.log)")
            link.service(0.02)  # a tcpq hub accepts the node's connection meanwhile
            if self.log_path.read_text().count("ready") > before:
                if not link.await_subscriber(max(deadline - time.monotonic(), 0.0)):
                    raise Fault(f"node did not subscribe to GSS_STATE within {timeout_s:g} s")
                return
        raise Fault(f"node did not become ready within {timeout_s:g} s")

    def kill(self):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(timeout=5.0)

    def stop(self):
        status = stop_process(self.proc)
        self.log.close()
        return status


def flight_flags(sc: Scenario, alpha: float) -> list[str]:
    """The flight configuration's flags for this scenario and alpha (gss-node's and gss-design's)."""
    # The oldest fix the flight software accepts defaults to the scenario's navigation latency
    # (plus 1 us for the rounding of the fix time): its cost in q_eff grows with it.
    fix_age = [] if sc.flight.max_fix_age_s is not None else \
        ["--max-fix-age-s", repr(sc.nav_latency_s + 1e-6 if sc.nav_latency_s > 0 else 0.0)]
    return [*sc.control.node_flags(alpha), *sc.control.law_flags(sc.epoch, sc.forces), *sc.flight.node_flags(),
            *fix_age, "--nav-pos-err-km", repr(max(sc.nav_pos_err_km, MIN_NAV_POS_KM)),
            "--nav-vel-err-kmps", repr(max(sc.nav_vel_err_kmps, MIN_NAV_VEL_KMPS))]


def node_command(sc: Scenario, alpha: float, url: str = LCM_URL, spin_us: int = 0,
                 node: list[str] | None = None, design: Path | None = None) -> list[str]:
    """The flight node's command line for this scenario and alpha (node: the program and its own
    flags in place of gss-node's, e.g. the PIL bridge; the flags that follow are gss-node's;
    design: a design blob to load instead of designing at start)."""
    return [*(node if node is not None else [*NODE_PREFIX, str(NODE)]), *flight_flags(sc, alpha),
            "--lcm-url", url, *(["--spin-us", str(spin_us)] if spin_us else []),
            *(["--design", str(design)] if design is not None else [])]


def export_design(sc: Scenario, alpha: float, out: Path) -> dict:
    """Design on the ground: gss-design --export-design writes out/design.gssd for the node to
    load. Returns what the summary records (the blob's CRC-32, as gss-design printed it)."""
    path = out / DESIGN_BLOB
    # the box law's check flies the plan for a month (gss-design's default is a year: 7 s)
    predict = ["--predict-days", "30"] if sc.control.law == "box" else []
    proc = subprocess.run([str(GSS_DESIGN), *flight_flags(sc, alpha), *predict, "--export-design", str(path), "--json"],
                          capture_output=True, text=True, timeout=600)
    if proc.returncode != 0 or not path.exists():
        msg = proc.stderr.strip().replace("gss-design: ", "") or f"exit status {proc.returncode}"
        raise UsageError(f"the ground design (gss-design --export-design) refuses the scenario: "
                         f"{node_field_message(msg)}")
    blob = json.loads(proc.stdout)["design_blob"]
    return {"file": DESIGN_BLOB, "bytes": blob["bytes"], "format": blob["format"], "crc32": blob["crc32"]}


@functools.cache
def flag_fields() -> dict[str, str]:
    """The node's flags and the scenario fields they come from (the parameters' declarations,
    gss-design --names), so that a preflight refusal names the field; the runner's own notes on
    the two it may set itself."""
    fields = {"--" + p["flag"]: p["scenario"] for p in names.params() if p["scenario"]}
    fields["--period-s"] += " (or --period-s)"
    fields["--max-fix-age-s"] += " (default: navigation.latency_s)"
    return fields


def node_field_message(text: str) -> str:
    """The node's refusal with each of its flags followed by the scenario field it comes from."""
    fields = flag_fields()
    for flag in sorted(fields, key=len, reverse=True):
        text = re.sub(rf"(?<![\w-]){re.escape(flag)}(?![\w-])", f"{fields[flag]} [{flag}]", text)
    return text.replace("gss-node: ", "").strip()


def preflight(sc: Scenario, design: str = "onboard") -> None:
    """Ask the flight software whether it accepts the scenario's design, before any run: the node
    initializes with the run's flags and exits (--pipe, no input); with the ground design,
    gss-design exports it first and the node loads it. UsageError names the field."""
    for alpha in sc.control.alphas:
        with tempfile.TemporaryDirectory(prefix="gss-preflight-") as tmp:
            if design == "ground":
                export_design(sc, alpha, Path(tmp))
            _preflight_node(sc, alpha, Path(tmp) / DESIGN_BLOB if design == "ground" else None)


def _preflight_node(sc: Scenario, alpha: float, blob: Path | None) -> None:
    cmd = [str(NODE), *node_command(sc, alpha, design=blob)[len(NODE_PREFIX) + 1:], "--pipe"]
    try:
        res = subprocess.run(cmd, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=120)
    except subprocess.TimeoutExpired:
        raise UsageError("the flight software's design did not finish within 120 s") from None
    if res.returncode != 0:
        lines = [ln for ln in res.stderr.splitlines() if ln.strip()] or [f"exit status {res.returncode}"]
        where = f" (alpha = {alpha:g})" if len(sc.control.alphas) > 1 else ""
        raise UsageError(f"the flight software refuses the scenario{where}: "
                         + "; ".join(node_field_message(ln) for ln in lines))
