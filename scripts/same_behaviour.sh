#!/usr/bin/env bash
# make same-behaviour BASE=REV [DAYS=3]: a restructuring changes no behaviour. Builds revision REV
# in a temporary worktree (sharing this tree's .venv and fetched Unity), flies the same runs with
# both builds and compares their bytes: paper, faults_1d, station_keeping_1y for DAYS days (its box
# law) on the design made on board and on the ground (trajectory.csv, and every command and state
# message as sent, from the event logs), and the design blobs gss-design exports for the paper's
# configuration and for station_keeping_1y's. Each build's runs use its own LCM types. Exit status 0 when every file is
# identical, 1 when one differs (named), 2 for bad input.
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:?usage: scripts/same_behaviour.sh REV [DAYS]}
days=${2:-3}
git rev-parse --verify --quiet "$base^{commit}" > /dev/null || { echo "same_behaviour: no revision $base" >&2; exit 2; }
[ -x .venv/bin/python ] && [ -d build/third_party ] || { echo "same_behaviour: run make first" >&2; exit 2; }
work=$(mktemp -d -t gss-same-XXXXXX)
trap 'git worktree remove --force "$work/base" > /dev/null 2>&1 || true; rm -rf "$work"' EXIT
git worktree add --detach "$work/base" "$base" > /dev/null
# the base's tree borrows this tree's virtual environment and Unity (make mutation does the same)
ln -s "$PWD/.venv" "$work/base/.venv"
mkdir -p "$work/base/build"
ln -s "$PWD/build/third_party" "$work/base/build/third_party"
touch "$work/base/build/.bootstrap.stamp"
echo "same_behaviour: building $base"
make -C "$work/base" -s -j2 lib tools sil-build > "$work/base-build.log" 2>&1 || { tail -20 "$work/base-build.log"; exit 2; }

fly() { # tree out scenario [flags...]
    local tree=$1 out=$2 sc=$3
    shift 3
    (cd "$tree" && PYTHONPATH="$tree:$tree/build/lcmgen/python" .venv/bin/python -m sil.run --quiet --scenario "sil/scenarios/$sc.toml" \
        --out "$out" "$@" > /dev/null)
}
design() { # tree out [flags...]
    local tree=$1 out=$2
    shift 2
    "$tree/build/bin/gss-design" "$@" --export-design "$out" > /dev/null
}
box_flags() { # station_keeping_1y's box law in flags both builds know (the epoch's from the plant)
    .venv/bin/python -c 'from sil.scenario import load
sc = load("sil/scenarios/station_keeping_1y.toml")
f = sc.control.law_flags(sc.epoch, sc.forces)
keep = ["--epoch-jd-tt", "--theta0-rad", "--srp-k-km3ps2"]
print(" ".join(x for k in keep for x in (k, f[f.index(k) + 1])))'
    echo "--law box --umax-kmps2 1e-7 --q-kmps2 1.6e-10 --max-fix-age-s 0 --max-dev-pos-km 1 --max-dev-vel-kmps 1e-3"
}
status=0
for tree in "$work/base" "$PWD"; do
    side=$([ "$tree" = "$PWD" ] && echo now || echo base)
    mkdir -p "$work/$side"
    echo "same_behaviour: flying the $side build"
    fly "$tree" "$work/$side/paper" paper
    fly "$tree" "$work/$side/faults_1d" faults_1d
    fly "$tree" "$work/$side/box" station_keeping_1y --duration-days "$days"
    fly "$tree" "$work/$side/box_ground" station_keeping_1y --duration-days 1 --design ground
    design "$tree" "$work/$side/paper.gssd"
    # shellcheck disable=SC2046
    design "$tree" "$work/$side/box.gssd" $(box_flags | tr '\n' ' ') --predict-days 5
done
# The commands and states as sent, bit for bit (trajectory.csv has 12 digits): each run's
# GSS_COMMAND and GSS_STATE payloads from its event log, in step order.
payloads() { # run folder -> a file of its payloads
    .venv/bin/python -c 'import lcm, sys
log = lcm.EventLog(sys.argv[1] + "/sil.lcmlog", "r")
by = {"GSS_COMMAND": [], "GSS_STATE": []}
for e in log:
    if e.channel in by:
        by[e.channel].append(e.data)
out = open(sys.argv[1] + ".payloads", "wb")
for channel in sorted(by):
    for data in sorted(by[channel], key=lambda d: (d[8:16], d)):  # the step field, after the fingerprint
        out.write(data)' "$1"
}
for side in base now; do
    for run in paper faults_1d box box_ground; do
        payloads "$work/$side/$run"
    done
done
for f in paper/trajectory.csv faults_1d/trajectory.csv box/trajectory.csv box_ground/trajectory.csv \
         paper.payloads faults_1d.payloads box.payloads box_ground.payloads \
         box_ground/design.gssd paper.gssd box.gssd; do
    if cmp -s "$work/base/$f" "$work/now/$f"; then
        echo "same_behaviour: identical $f"
    else
        echo "same_behaviour: DIFFERENT $f" >&2
        status=1
        case $f in
        *trajectory.csv) # which columns: the motion (t, r, v, u, f, the errors, mode) or the bound's
            .venv/bin/python -c 'import csv, sys
a, b = (list(csv.DictReader(open(p))) for p in sys.argv[1:3])
cols = [c for c in a[0] if c in b[0]] if a and b else []
diff = sorted({c for c in cols for x, y in zip(a, b) if x[c] != y[c]} | ({"rows"} if len(a) != len(b) else set()))
print("same_behaviour:   the columns that differ: " + (", ".join(diff) or "none"))' "$work/base/$f" "$work/now/$f" >&2 ;;
        esac
    fi
done
echo "same_behaviour: $( [ $status -eq 0 ] && echo "every file byte-identical to $base" || echo "differences from $base" )"
exit $status
