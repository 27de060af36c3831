#!/usr/bin/env bash
# Usage: run_tests.sh [--no-pytest] [--check NAME=COMMAND]... UNITY_BINARY|RUNNER@UNITY_BINARY...
# Runs every Unity suite (RUNNER@BIN runs BIN under RUNNER, e.g. qemu-arm@build/x/test_geo),
# each --check command (one test each) and pytest (unless --no-pytest), then prints one summary
# line "N passed, N failed" over all of them. It runs what make built; it never runs make.
# Exit status 0 only if nothing failed.
set -uo pipefail
cd "$(dirname "$0")/.."
passed=0
failed=0
pytest=1
checks=()
bins=()
while [ $# -gt 0 ]; do
    case "$1" in
        --no-pytest) pytest=0 ;;
        --check) checks+=("$2"); shift ;;
        *) bins+=("$1") ;;
    esac
    shift
done

for spec in "${bins[@]+"${bins[@]}"}"; do
    runner=""
    bin=$spec
    if [[ "$spec" == *@* ]]; then runner=${spec%%@*}; bin=${spec#*@}; fi
    echo "== ${runner:+$runner }$bin"
    out=$($runner "$bin" 2>&1); rc=$?
    printf '%s\n' "$out"
    # Unity ends with "N Tests N Failures N Ignored".
    line=$(printf '%s\n' "$out" | grep -E '^[0-9]+ Tests [0-9]+ Failures [0-9]+ Ignored' | tail -n 1)
    if [ -z "$line" ]; then
        echo "run_tests: $bin ended without a Unity summary (exit $rc): counted as 1 failure"
        failed=$((failed + 1))
        continue
    fi
    read -r n _ f _ _ _ <<< "$line"
    passed=$((passed + n - f))
    failed=$((failed + f))
    if [ $rc -ne 0 ] && [ "$f" -eq 0 ]; then
        failed=$((failed + 1))
    fi
done

for c in "${checks[@]+"${checks[@]}"}"; do
    name=${c%%=*}
    cmd=${c#*=}
    echo "== $name"
    if bash -c "$cmd"; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "run_tests: $name failed"; fi
done

if [ $pytest -eq 1 ]; then
    echo "== pytest"
    out=$(.venv/bin/python -m pytest tests/python -q -p no:cacheprovider -m "not verify" 2>&1); rc=$?
    printf '%s\n' "$out"
    last=$(printf '%s\n' "$out" | grep -E '(passed|failed|error|no tests ran)' | tail -n 1)
    p=$(grep -oE '[0-9]+ passed' <<< "$last" | grep -oE '[0-9]+' || echo 0)
    f=$(grep -oE '[0-9]+ failed' <<< "$last" | grep -oE '[0-9]+' || echo 0)
    e=$(grep -oE '[0-9]+ errors?' <<< "$last" | grep -oE '[0-9]+' || echo 0)
    passed=$((passed + p))
    failed=$((failed + f + e))
    if [ $rc -ne 0 ] && [ $((f + e)) -eq 0 ]; then
        echo "run_tests: pytest exited $rc without reporting failures: counted as 1 failure"
        failed=$((failed + 1))
    fi
fi

echo "$passed passed, $failed failed"
[ $failed -eq 0 ]
