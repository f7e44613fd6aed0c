#!/usr/bin/env bash
# The whole ctest suite under AddressSanitizer + UndefinedBehaviorSanitizer: sets up as
# setup.sh does, builds everything with APVT_SANITIZE=ON into build-asan/ and runs ctest there
# (arguments go to ctest, e.g. -E e2e). The first report stops the program that made it.
# Every instrumented program also writes its reports to build-asan/sanitizer/, so that one made
# by a process a test starts and whose exit status it does not read (a publisher, the node
# under the Python tests) still fails the run: the script lists them and exits 1.
#
# liblcm is the virtualenv's static library, not instrumented: its C code is not checked, the
# C++ binding (a header) is, as part of our code.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export APVT_BUILD="${APVT_ASAN_BUILD:-$here/../build-asan}"
export APVT_SANITIZE=1
# shellcheck source=scripts/setup.sh
source "$here/setup.sh"
apvt_setup

reports="$APVT_BUILD/sanitizer"
rm -rf "$reports"
mkdir -p "$reports"
# Leaks are reported too (detect_leaks is on by default on Linux x86-64).
export ASAN_OPTIONS="log_path=$reports/asan:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"
export UBSAN_OPTIONS="log_path=$reports/ubsan:print_stacktrace=1:halt_on_error=1"
status=0
ctest --test-dir "$APVT_BUILD" --output-on-failure -j2 "$@" || status=$?
found=("$reports"/*)
if [ -e "${found[0]}" ]; then
  for f in "${found[@]}"; do
    printf '\n[sanitize] %s\n' "$f" >&2
    cat "$f" >&2
  done
  log "sanitizer reports: ${#found[@]} (above)"
  exit 1
fi
log "no sanitizer report"
exit "$status"
