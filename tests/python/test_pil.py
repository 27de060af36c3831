"""Processor in the loop (docs/pil.md): the flight node on QEMU's emulated Cortex-M7 gives the
SIL's trajectory byte for byte; the board's instruction counter counts instructions; the
bare-metal example computes on the board what it computes on this host; bad setups exit 2
naming the cause. Every QEMU run is bounded by a timeout."""
from __future__ import annotations

import functools
import json
import os
import re
import shutil
import subprocess
import sys
import zlib

import pytest
from conftest import ROOT

from sil import pil

BUILD = ROOT / "build"
QEMU = shutil.which("qemu-system-arm")
pytestmark = pytest.mark.skipif(QEMU is None or not (BUILD / "pil" / "gss-pil.elf").exists(),
                                reason="needs qemu-system-arm and `make pil-build` (the bootstrap installs both)")
# what differs between two runs of the same scenario: where and how fast they ran
TIMING = {"out", "wall_s", "throughput_sim_s_per_wall_s", "wall_split_s", "flight_node", "pil", "plots"}


board = pil.run_image


def run(tmp_path, name, *args, timeout=900):
    out = tmp_path / name
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--quiet", "--out", str(out), *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stderr
    return out, json.loads((out / "summary.json").read_text())


def test_the_board_counts_instructions():
    """A loop of exactly two instructions per iteration (subs, bne), timed for 1,000 and
    1,000,000 iterations: the difference of the counts is 2 x 999,000 instructions to within the
    timer's resolution (1.25 instructions per reading, two readings per count, two counts)."""
    proc = board(BUILD / "pil" / "icount_check.elf")
    assert proc.returncode == 0, proc.stderr
    n1, c1, n2, c2 = (int(x) for x in re.search(r"icount (\d+) (\d+) (\d+) (\d+)", proc.stdout).groups())
    assert abs((c2 - c1) - 2 * (n2 - n1)) <= 5
    assert 2 * n1 <= c1 + 3 <= 2 * n1 + 40  # plus the few instructions around the loop


def test_the_bare_metal_example_computes_what_the_host_does():
    """examples/baremetal/flight_loop_m7.c on the board and on this host: the same CRC of every
    cycle's command and bounds (bit for bit), a guaranteed bound at the end, exit 0 from both."""
    m7 = board(BUILD / "pil" / "flight_loop_m7.elf")
    host = subprocess.run([str(BUILD / "examples" / "flight_loop_m7_host")], capture_output=True, text=True, timeout=60)
    assert m7.returncode == 0 and host.returncode == 0, (m7.stdout, m7.stderr, host.stdout)
    crc = re.compile(r"2880 cycles, outputs crc32 ([0-9a-f]{8}), bound guaranteed")
    assert crc.search(m7.stdout).group(1) == crc.search(host.stdout).group(1)
    init, longest, stack = (int(x) for x in re.search(r"init (\d+) instructions, longest cycle (\d+) "
                                                      r"instructions, stack (\d+) B", m7.stdout).groups())
    assert 0 < longest < init and 0 < stack < 16 * 1024 - 64  # the painted stack was not used up
    # the library needs memcpy and memset only: nothing else is taken from the C library
    linked = re.findall(r"libc_nano\.a\(lib_a-(\w+)\.o\)", (BUILD / "pil" / "flight_loop_m7.map").read_text())
    assert set(linked) == {"memcpy", "memset"}


@pytest.mark.parametrize("scenario, design", [("paper", "onboard"), ("faults_1d", "ground")])
def test_pil_trajectory_is_the_sils(tmp_path, scenario, design):
    """The same scenario with the flight node on this host and on the emulated board: the
    trajectory file is identical byte for byte (every command was), and so is every figure of
    the summary but the timing. faults_1d restarts the node: a new board boots and goes on.
    faults_1d's board loads the design made on the ground (gss-design's blob, sent to the board
    at each start) while the host's node designs its own: the cycles are the same."""
    sil_out, sil = run(tmp_path, "sil", "--scenario", f"sil/scenarios/{scenario}.toml")
    pil_out, pil = run(tmp_path, "pil", "--pil", "--design", design, "--scenario", f"sil/scenarios/{scenario}.toml")
    assert (pil_out / "trajectory.csv").read_bytes() == (sil_out / "trajectory.csv").read_bytes()
    differ = TIMING | {"design"}
    assert {k: v for k, v in pil.items() if k not in differ} == {k: v for k, v in sil.items() if k not in differ}
    assert sil["flight_node"] == "host" and pil["flight_node"] == "pil"
    assert sil["design"] == {"made": "onboard"} and pil["design"]["made"] == design
    board_figures = pil["pil"]
    starts = pil["faults"]["restart"]["node_starts"] if pil["faults"] else 1
    assert board_figures["node_starts"] == starts == len(board_figures["init_instructions"])
    assert board_figures["init_kind"] == ["design load" if design == "ground" else "init"]
    if design == "ground":
        # the blob the board loaded is the one in the folder, with the CRC the summary names
        blob = (pil_out / pil["design"]["file"]).read_bytes()
        assert len(blob) == pil["design"]["bytes"] and int(pil["design"]["crc32"], 16) == zlib.crc32(blob[:-4])
        # the load (with the node's box computation) is well under a millisecond of a 216 MHz part
        assert max(board_figures["init_instructions"]) < 216_000
    # every step with a reply was stepped on the board; a step may be stepped there and its reply
    # lost (the node killed before it answered, a dropped command)
    replied = sum(pil["modes"].values()) - pil["modes"].get("no_reply", 0)
    assert replied <= board_figures["actions"]["stepped"] <= pil["steps"]
    assert board_figures["actions"]["stepped"] == replied or pil["faults"]
    per = board_figures["instructions_per_message"]
    assert 0 < per["min"] <= per["median"] <= per["max"] < min(board_figures["init_instructions"])
    assert "## Processor in the loop" in (pil_out / "report.md").read_text()
    assert (pil_out / "pil_instructions.png").exists()


def test_the_board_refuses_a_bad_flag_as_gss_node_does(tmp_path):
    """The command line is parsed on the board by gss-node's parser: its message reaches the log
    and the bridge exits with gss-node's status."""
    bridge = [str(BUILD / "bin" / "gss-pil-bridge"), "--pil-image", str(BUILD / "pil" / "gss-pil.elf")]
    proc = subprocess.run([*bridge, "--alpha", "5"], capture_output=True, text=True, timeout=120)
    host = subprocess.run([str(BUILD / "bin" / "gss-node"), "--alpha", "5", "--pipe"], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == host.returncode == 2
    want = [ln for ln in host.stderr.splitlines() if "--alpha" in ln]
    assert want and all(ln in proc.stderr for ln in want)


def test_pil_without_qemu_exits_2_naming_it(tmp_path):
    env = dict(os.environ, PATH=str(ROOT / ".venv" / "bin"))
    proc = subprocess.run([sys.executable, "-m", "sil.run", "--pil", "--quiet", "--scenario", "sil/scenarios/paper.toml",
                           "--out", str(tmp_path / "x")], cwd=ROOT, capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 2 and "--pil: qemu-system-arm is not installed" in proc.stderr
    assert not (tmp_path / "x").exists()


wcet_rows = functools.lru_cache(maxsize=1)(pil.wcet_costs)  # one run of wcet.elf for the tests below


def test_the_boards_design_is_the_grounds_and_loads_in_well_under_a_millisecond(tmp_path):
    """wcet.c designs on the board (gss_flight_init), exports the design and loads it back: the
    board's blob carries the CRC of the blob gss-design writes on this host for the same
    configuration (the design is bit for bit the same on both processors), and its load takes
    a few hundredths of a percent of the on-board design's instructions: under 1 ms of a 216 MHz
    Cortex-M7 (216,000 instructions; QEMU's -icount count is exact, not a timing)."""
    cost = wcet_rows()
    nbytes = next(p for (name, p) in cost if name == "blob_crc")
    path = tmp_path / "wcet.gssd"
    proc = subprocess.run([str(BUILD / "bin" / "gss-design"), "--max-fix-age-s", "0", "--max-propagated-cycles", "1000",
                           "--export-design", str(path)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    host = path.read_bytes()
    assert nbytes == len(host) and cost["blob_crc", nbytes] == zlib.crc32(host[:-4])  # zlib: an independent CRC
    assert cost["design_load", nbytes] < 216_000 and cost["design_load", nbytes] * 100 < cost["init", 0]


def test_a_cycles_work_is_bounded_by_its_gap():
    """targets/mps2-an500/wcet.c on the board (the paper's configuration, the gap limit at its
    maximum): a gap's cost is linear in its length, the loop of propagate_bound (one bound
    prediction per missed period, at most max_propagated_cycles of them) being the only loop
    whose count depends on the input; every other path costs no more than a short gap."""
    cost = wcet_rows()
    nominal = cost["nominal", 100]
    per_gap = (cost["gap", 100] - cost["gap", 10]) / 90.0
    # linear: the increments over 1..10 and 10..100 missed periods agree to 1 %
    assert (cost["gap", 10] - cost["gap", 1]) / 9.0 == pytest.approx(per_gap, rel=0.01)
    for g in (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000):  # the bound W(g) = W(0) + g x per-gap
        assert cost["gap", g] <= nominal + 1.01 * per_gap * g + 1000
    for case in ("no_fix_max", "safe", "recover", "outside", "nonfinite"):
        assert max(n for (name, _), n in cost.items() if name == case) <= cost["gap", 1]
    # the self-check's search (a fix at the set's edge or outside it): a fixed count of small
    # solves, bounded like a gap of 25 periods, and costlier than the nominal cycle's single solve
    assert nominal < cost["inconsistent", 1] <= nominal + 25 * per_gap
    assert cost["box_steady", 1] < cost["box_inconsistent", 1] <= cost["box_gap", 1]
    # the box law (its default gap limit, 10): each missed period adds the reference's RK4 step
    # and a bound prediction, linearly; the cycles without a fix, in SAFE and leaving it cost
    # less than a one-period gap; the longest steady cycle (the day's averaging) is bounded
    box_gap = (cost["box_gap", 10] - cost["box_gap", 5]) / 5.0
    assert (cost["box_gap", 5] - cost["box_gap", 1]) / 4.0 == pytest.approx(box_gap, rel=0.01)
    assert box_gap > per_gap  # the reference's step is the larger part
    for g in range(1, 11):
        assert cost["box_gap", g] <= cost["box_steady", 1] + 1.01 * box_gap * g + 1000
    for case in ("box_no_fix_max", "box_safe", "box_recover"):
        assert max(n for (name, _), n in cost.items() if name == case) <= cost["box_gap", 1]
    assert cost["box_steady", 1] <= cost["box_nominal", 2880] < 1_000_000


def test_the_board_loads_a_design_given_either_way_and_checks_its_flags(tmp_path):
    """gss-node --design on the board: the bridge sends the blob (named as --design FILE or
    --design=FILE; the last one given counts, as gss-node's parser has it), the board refuses a
    flag that differs from the design's with gss-node's message, and a missing file is refused
    before the board boots."""
    blob = tmp_path / "t60.gssd"
    assert subprocess.run([str(BUILD / "bin" / "gss-design"), "--export-design", str(blob)], capture_output=True,
                          timeout=120).returncode == 0
    bridge = [str(BUILD / "bin" / "gss-pil-bridge"), "--pil-image", str(BUILD / "pil" / "gss-pil.elf")]
    host = subprocess.run([str(BUILD / "bin" / "gss-node"), f"--design={blob}", "--period-s", "120", "--pipe"],
                          capture_output=True, text=True, timeout=60)
    want = "--design: the design was made with --period-s 60, not 120 on this command line"
    assert host.returncode == 2 and want in host.stderr
    for args in ([f"--design={blob}"], ["--design", str(tmp_path / "missing.gssd"), "--design", str(blob)]):
        proc = subprocess.run([*bridge, *args, "--period-s", "120"], capture_output=True, text=True, timeout=120)
        assert proc.returncode == 2 and want in proc.stderr, proc.stderr  # the board loaded it, then refused
    proc = subprocess.run([*bridge, "--design", str(tmp_path / "missing.gssd")], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 2 and "cannot open" in proc.stderr
