#!/usr/bin/env bash
# Usage: coverage.sh COV_DIR TEST_BINARY... — run the coverage builds of the Unity suites (make
# coverage builds them with --coverage at -O0), report fsw/'s line and branch coverage with gcovr,
# then the Python's under pytest with pytest-cov. Writes COV_DIR/fsw.txt, COV_DIR/fsw.json and
# COV_DIR/python.txt and prints both summaries.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=$1; shift
find "$dir" -name '*.gcda' -delete
for t in "$@"; do
    "$t" >/dev/null || { echo "coverage: $t failed" >&2; exit 1; }
done
.venv/bin/gcovr --root . --filter 'fsw/src/' --object-directory "$dir" --txt "$dir/fsw.txt" \
    --json-summary "$dir/fsw.json" --txt-metric branch --exclude-unreachable-branches "$dir" >/dev/null
.venv/bin/gcovr --root . --filter 'fsw/src/' --object-directory "$dir" --txt-metric line "$dir" > "$dir/fsw-lines.txt"
echo "coverage: fsw/ under the Unity suites (gcovr)"
tail -n 4 "$dir/fsw-lines.txt"
tail -n 4 "$dir/fsw.txt"
COVERAGE_FILE="$dir/.coverage" .venv/bin/python -m pytest tests/python -q -p no:cacheprovider --cov=sil --cov=tools --cov=gsscommon \
    --cov-report=term > "$dir/python.txt" 2>&1 || { tail -n 30 "$dir/python.txt" >&2; exit 1; }
echo "coverage: Python under pytest (pytest-cov)"
grep -E '^TOTAL' "$dir/python.txt"
