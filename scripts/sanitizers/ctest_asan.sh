#!/usr/bin/env bash
# The ctest suite of a sanitizer build (ASan + UBSan + LeakSanitizer), with the
# options every test process and every sehdr it spawns inherits.
#   scripts/sanitizers/ctest_asan.sh BUILD_DIR [more ctest arguments]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="${1:?usage: $0 BUILD_DIR [ctest args]}"
shift
# detect_leaks: the suite must pass under LeakSanitizer. abort_on_error=0 and
# exitcode: a finding ends the process with an error (the test fails) and a report.
export ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=0:${ASAN_OPTIONS:-}"
export LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0:${LSAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$here/ubsan.supp:${UBSAN_OPTIONS:-}"
jobs=$(nproc)
exec ctest --test-dir "$build" -j"$jobs" --output-on-failure "$@"
