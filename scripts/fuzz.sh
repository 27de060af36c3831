#!/usr/bin/env bash
# Usage: fuzz.sh FUZZ_DIR SECONDS — run the libFuzzer harnesses make built in FUZZ_DIR for
# SECONDS each on their seed corpora (tests/fuzz/corpus/), keeping new inputs in FUZZ_DIR.
# Fails on any crash, sanitizer report or broken invariant.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=$1
seconds=$2
for h in node cli design; do
    mkdir -p "$dir/corpus-$h"
    "$dir/fuzz_$h" -max_total_time="$seconds" -close_fd_mask=2 -print_final_stats=1 \
        "$dir/corpus-$h" "tests/fuzz/corpus/$h"
done
