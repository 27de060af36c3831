#!/usr/bin/env bash
# Usage: sanitize.sh SAN_DIR — the Unity suites make built with ASan+UBSan in SAN_DIR, then the
# sanitized flight node in a short faults_1d SIL run (scripts/sil_check.sh). One summary line.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=$1
exec scripts/run_tests.sh --no-pytest "$dir"/test_* \
    --check "sanitized node in the SIL=scripts/sil_check.sh sanitize $dir/gss-node"
