#!/usr/bin/env bash
# make plant-peer [DAYS=30]: the plant against an independent propagator (Basilisk). Builds
# build/peer-venv from requirements-peer.txt once, runs tools/peer_basilisk.py without a network
# (unshare -n) on the DE421 file skyfield-data bundles, then tools/plant_accuracy.py --peer.
set -euo pipefail
cd "$(dirname "$0")/.."
days=${DAYS:-30}
venv=build/peer-venv
if [ ! -x "$venv/bin/python" ] || [ requirements-peer.txt -nt "$venv/.stamp" ]; then
    python3.11 -m venv "$venv"
    "$venv/bin/pip" install --quiet -r requirements-peer.txt
    touch "$venv/.stamp"
fi
spk=$(.venv/bin/python -W ignore -c 'import os, skyfield_data; print(os.path.join(skyfield_data.get_skyfield_data_path(), "de421.bsp"))')
out=build/report/plant
mkdir -p "$out"
netns=(unshare -n)
[ "$(id -u)" -eq 0 ] || netns=(unshare -r -n)
"${netns[@]}" env PYTHONPATH="$PWD" "$venv/bin/python" -m tools.peer_basilisk --spk "$spk" --kernels build/peer/kernels \
    --days "$days" --out "$out/basilisk.csv"
.venv/bin/python -m tools.plant_accuracy --days "$days" --peer "$out/basilisk.csv" --out "$out"
