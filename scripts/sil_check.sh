#!/usr/bin/env bash
# Usage: sil_check.sh sanitize|valgrind NODE_BINARY
# A short faults_1d SIL run (0.05 day: 72 steps with drops, duplicates, corruption, delays,
# reordering and invalid fixes) with the flight node built with ASan+UBSan (sanitize) or run
# under valgrind memcheck (valgrind). Fails unless the run completes without errors, crashes or
# non-finite commands and the tool reports nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=$1
node=$2
out=build/check/$mode
rm -rf "$out"
mkdir -p "$out"
case "$mode" in
    sanitize)
        export GSS_NODE_BIN=$node
        # halt_on_error: the first report ends the node, so the run fails visibly.
        export ASAN_OPTIONS=halt_on_error=1:abort_on_error=0:detect_leaks=1
        export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ;;
    valgrind)
        command -v valgrind >/dev/null || { echo "sil_check: valgrind not found" >&2; exit 1; }
        export GSS_NODE_BIN=$node
        export GSS_NODE_PREFIX="valgrind --tool=memcheck --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite --log-file=$out/valgrind.%p.log" ;;
    *) echo "sil_check: mode must be sanitize or valgrind" >&2; exit 2 ;;
esac
.venv/bin/python -m sil.run --scenario sil/scenarios/faults_1d.toml --duration-days 0.05 --out "$out/run" \
    --reply-timeout-s 30 --quiet
.venv/bin/python - "$out/run/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
bad = [k for k in ("errors",) if s[k]] + [k for k in ("crashes", "nonfinite_commands") if s[k]]
print(f"sil_check: {s['steps']} steps, errors {s['errors']}, crashes {s['crashes']}, "
      f"non-finite commands {s['nonfinite_commands']}, node exit status {s['node_exit_status']}")
sys.exit(1 if bad or s["steps"] == 0 or s["node_exit_status"] not in (0, None) else 0)
PY
if [ "$mode" = sanitize ]; then
    if grep -E "ERROR: (Address|Leak)Sanitizer|runtime error:" "$out/run/node.log"; then
        echo "sil_check: the sanitizers reported errors (see $out/run/node.log)" >&2
        exit 1
    fi
    echo "sil_check: no AddressSanitizer or UndefinedBehaviorSanitizer report from the node"
else
    logs=("$out"/valgrind.*.log)
    for f in "${logs[@]}"; do
        grep -q "ERROR SUMMARY: 0 errors" "$f" || { echo "sil_check: valgrind errors in $f" >&2; cat "$f" >&2; exit 1; }
    done
    echo "sil_check: valgrind memcheck: ERROR SUMMARY: 0 errors in ${#logs[@]} node process(es)"
fi
