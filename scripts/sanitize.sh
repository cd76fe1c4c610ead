#!/usr/bin/env bash
# Builds everything with AddressSanitizer + UndefinedBehaviorSanitizer (MFCALIB_SANITIZE=ON, into
# build-asan/) and runs the whole test suite under it. Any report fails the test it happens in:
# UBSan halts on the first error, ASan (and its leak checker) exit with code 86.
#
#   scripts/sanitize.sh                 # the whole suite
#   scripts/sanitize.sh -L core         # extra arguments go to ctest (here: only the core tests)
#
# Not part of CI: it takes longer than CI's budget allows (docs/reliability.md has the figures).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${SANITIZE_BUILD_DIR:-build-asan}
JOBS=${JOBS:-$(nproc)}
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release -DMFCALIB_SANITIZE=ON
cmake --build "$BUILD" --parallel "$JOBS"
export ASAN_OPTIONS="exitcode=86:detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:exitcode=87${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
[ -f tests/hardening/lsan.supp ] && export LSAN_OPTIONS="suppressions=$PWD/tests/hardening/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
ctest --test-dir "$BUILD" --output-on-failure --parallel "$JOBS" --timeout 1800 "$@"
