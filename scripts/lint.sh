#!/usr/bin/env bash
# make lint: clang-tidy and cppcheck on the project's C, cppcheck's MISRA C:2012 addon on fsw/
# (the deviations: inline ones and fsw/misra-suppressions.txt), the clang-format check of every C
# file of ours, ruff on the Python, and the size rule (scripts/complexity.py: no function over 80
# lines or complexity 15 but the numerical kernels it names). Reads LINT_C, FORMAT_C, LCMGEN_DIR and LCM_SP from make.
set -euo pipefail
cd "$(dirname "$0")/.."
: "${LINT_C:?run through make lint}" "${FORMAT_C:?}" "${LCMGEN_DIR:?}" "${LCM_SP:?}"
inc=(-Ifsw/include -Ifsw/include/internal -Icli -Inode -Itools/gss_design)
# shellcheck disable=SC2086
clang-tidy --quiet $LINT_C -- -std=c99 -D_POSIX_C_SOURCE=200809L "${inc[@]}" \
    -isystem "$LCMGEN_DIR/c" -isystem "$LCM_SP/include"
# cppcheck: every check on our C (not the tests: Unity's macros defeat its data flow), then
# "unused function" over the whole project, tests included, so that it means unused anywhere.
# Third-party (LCM, Unity) and generated code is not ours to lint.
cppcheck --enable=warning,style,performance,portability --std=c99 --quiet --inline-suppr \
    --error-exitcode=1 "${inc[@]}" -Inode -Itargets/mps2-an500 fsw/src node sil/node sil/plant cli tools/gss_design \
    scripts/bench examples targets
# (sil/plant is not in the unused-function pass: its API is called from Python through ctypes;
# nor is targets/: newlib and the start-up code call its system calls and handlers.)
cppcheck --enable=unusedFunction --std=c99 --quiet --inline-suppr --error-exitcode=1 \
    "${inc[@]}" -Itests/unit -Inode -Itargets/mps2-an500 fsw/src node sil/node cli tools/gss_design scripts/bench \
    examples tests/unit
cppcheck --std=c99 --quiet --addon=misra --inline-suppr --error-exitcode=1 \
    --suppressions-list=fsw/misra-suppressions.txt \
    --suppress=missingIncludeSystem -Ifsw/include -Ifsw/include/internal fsw/src
# shellcheck disable=SC2086
.venv/bin/clang-format --dry-run -Werror $FORMAT_C
.venv/bin/ruff check --quiet .
# functions at most 80 lines and complexity 15, but the numerical kernels it names
.venv/bin/python scripts/complexity.py
echo "lint: clang-tidy, cppcheck, MISRA C:2012 (fsw/), clang-format, ruff and the size rule found nothing"
