"""The private network namespace a SIL run lives in (docs/sil.md, "Network safety"): LCM's UDP
multicast never leaves it. The runner re-runs itself under `unshare -n` (its environment says so:
NETNS_ENV), checks that lo is the only interface, and brings lo up with multicast and a
224.0.0.0/4 route."""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys

NETNS_ENV = "GSS_SIL_NETNS"


def in_private_netns() -> bool:
    """True if the only network interface here is lo (a namespace made by unshare -n).
    Asks netlink (ip), not /sys, which still shows the parent's interfaces."""
    res = subprocess.run(["ip", "-o", "link", "show"], capture_output=True, text=True)
    names = [line.split(":")[1].strip().split("@")[0] for line in res.stdout.splitlines() if ":" in line]
    return res.returncode == 0 and names == ["lo"]


def enter_netns(argv: list[str]) -> int:
    """Re-run this command inside a new network namespace; return its exit status."""
    if shutil.which("unshare") is None:
        print("sil.run: unshare not found (util-linux); refusing to use multicast in this namespace",
              file=sys.stderr)
        return 2
    cmd = ["unshare", "-n"] if os.geteuid() == 0 else ["unshare", "-r", "-n"]
    env = dict(os.environ, **{NETNS_ENV: "1"})
    # Ctrl-C reaches the run itself (same terminal process group); SIGTERM sent to this process
    # is passed on. Either way the run ends its step, writes its outputs and exits 130 / 143.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # (the same working folder: relative --scenario and --out paths mean what they meant here)
    proc = subprocess.Popen(cmd + [sys.executable, "-m", "sil.run", *argv], env=env)
    signal.signal(signal.SIGTERM, lambda signum, _frame: proc.send_signal(signum))
    status = proc.wait()
    return 128 - status if status < 0 else status  # killed by signal n (before its handler): 128 + n


def setup_loopback() -> None:
    for args in (["link", "set", "lo", "up"], ["link", "set", "lo", "multicast", "on"],
                 ["route", "add", "224.0.0.0/4", "dev", "lo"]):
        res = subprocess.run(["ip", *args], capture_output=True, text=True)
        if res.returncode != 0 and "File exists" not in res.stderr:
            raise RuntimeError(f"ip {' '.join(args)} failed: {res.stderr.strip()}")
