#!/usr/bin/env bash
# Usage: check_symbols.sh NM OBJECT...
# Fails (exit 1) if any flight object needs a forbidden platform symbol: allocation,
# stdio, process control. Prints the undefined symbols each object needs.
set -euo pipefail
nm_tool=$1; shift
forbidden='^(malloc|calloc|realloc|free|aligned_alloc|posix_memalign|printf|fprintf|sprintf|snprintf|vprintf|vfprintf|vsprintf|vsnprintf|puts|fputs|putchar|fwrite|exit|_exit|abort|atexit|system)$'
bad=0
for obj in "$@"; do
    undefined=$("$nm_tool" -u "$obj" | awk '{print $NF}')
    hits=$(printf '%s\n' "$undefined" | grep -E "$forbidden" || true)
    if [ -n "$hits" ]; then
        echo "check-symbols: $obj needs forbidden symbols: $(echo $hits)" >&2
        bad=1
    fi
done
if [ $bad -ne 0 ]; then
    exit 1
fi
echo "check-symbols: $# objects, no allocation/stdio/exit symbols"
