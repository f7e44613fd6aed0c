#!/usr/bin/env bash
# Fuzzing with libFuzzer (tests/fuzz/README.md). Builds the targets with clang, ASan and UBSan
# in their own folder (build-fuzz, or $APVT_FUZZ_BUILD), then runs them. A finding (crash,
# sanitizer report, broken invariant, timeout, leak) makes the exit code non-zero and leaves
# the input in build-fuzz/findings/TARGET/.
#   scripts/fuzz.sh --list              the target names, one a line
#   scripts/fuzz.sh TARGET SECONDS      one target for SECONDS
#   scripts/fuzz.sh --ci SECONDS        every target, SECONDS each, fixed seed (CI)
# Extra libFuzzer flags may follow TARGET SECONDS (e.g. -jobs=1 -only_ascii=1).
# New inputs the fuzzer finds go to build-fuzz/corpus/TARGET, never to the committed seeds
# (tests/fuzz/corpus/TARGET); a finding becomes tests/fuzz/regressions/TARGET/<name>, which
# ctest replays in the ordinary build (fuzz_replay_TARGET).
set -euo pipefail

APVT_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
FUZZ_DIR="$APVT_ROOT/tests/fuzz"
BUILD="${APVT_FUZZ_BUILD:-$APVT_ROOT/build-fuzz}"

targets() {
  local f
  for f in "$FUZZ_DIR"/fuzz_*.cpp; do
    f="$(basename "$f" .cpp)"
    echo "${f#fuzz_}"
  done
}

fuzz_log() { printf '[fuzz] %s\n' "$*" >&2; }

usage() {
  sed -n '2,13p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

build() {
  # The project's packages and virtualenv (LCM) as setup.sh installs them, and clang.
  # shellcheck source=scripts/setup.sh
  source "$APVT_ROOT/scripts/setup.sh"
  install_debian_packages
  if ! command -v clang++ >/dev/null || ! command -v clang >/dev/null; then
    local sudo=()
    [ "$(id -u)" -ne 0 ] && sudo=(sudo)
    fuzz_log "installing clang"
    "${sudo[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq clang >/dev/null
  fi
  install_venv
  if [ ! -f "$BUILD/build.ninja" ]; then
    fuzz_log "configuring $BUILD (clang, libFuzzer, ASan, UBSan)"
    # -O1 with assertions (no NDEBUG): Eigen's index checks and our own asserts are findings.
    CC=clang CXX=clang++ cmake -S "$APVT_ROOT" -B "$BUILD" -G Ninja -DAPVT_FUZZ=ON \
      -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_C_FLAGS_FUZZ="-O1 -g" -DCMAKE_CXX_FLAGS_FUZZ="-O1 -g" \
      -DCMAKE_PREFIX_PATH="$(lcm_prefix)" >/dev/null
  fi
  fuzz_log "building $*"
  cmake --build "$BUILD" --target "$@" -- -j"$(nproc)" | grep -Ev '^\[[0-9]+/[0-9]+\]' || true
  [ "${PIPESTATUS[0]}" -eq 0 ] || { fuzz_log "build failed"; return 1; }
}

# run TARGET SECONDS [libFuzzer flags...]: 0 when nothing was found.
run() {
  local t="$1" secs="$2"
  shift 2
  local work="$BUILD/${APVT_FUZZ_CORPUS:-corpus}/$t" found="$BUILD/findings/$t"
  mkdir -p "$work" "$found"
  local dict=()
  case "$t" in
    rinex_*) dict=(-dict="$FUZZ_DIR/dict/rinex.dict") ;;
    sp3) dict=(-dict="$FUZZ_DIR/dict/sp3.dict") ;;
    ini) dict=(-dict="$FUZZ_DIR/dict/ini.dict") ;;
  esac
  local seeds=("$FUZZ_DIR/corpus/$t")
  [ -d "$FUZZ_DIR/regressions/$t" ] && seeds+=("$FUZZ_DIR/regressions/$t")
  fuzz_log "$t: ${secs} s"
  # detect_leaks: a leak is a finding too. -timeout: an input taking 10 s is a hang.
  local rc=0
  ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}" \
    UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1}" \
    "$BUILD/bin/fuzz_$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$found/" "${dict[@]}" "$@" \
    "$work" "${seeds[@]}" >"$BUILD/findings/$t.log" 2>&1 || rc=$?
  grep -E '^(stat::number_of_executed_units|stat::new_units_added|#[0-9]+ *DONE)' \
    "$BUILD/findings/$t.log" | sed "s/^/[fuzz] $t: /" >&2 || true
  if [ "$rc" -ne 0 ]; then
    fuzz_log "$t: FINDING (exit $rc), log $BUILD/findings/$t.log, input in $found/"
    grep -m5 -E 'ERROR|runtime error|apvt fuzz finding|SUMMARY' "$BUILD/findings/$t.log" >&2 || true
  fi
  return "$rc"
}

[ $# -ge 1 ] || usage
case "$1" in
  --list)
    targets
    ;;
  --ci)
    [ $# -eq 2 ] || usage
    start=$SECONDS
    mapfile -t all < <(targets)
    build "${all[@]/#/fuzz_}"
    failed=()
    # A fixed seed: CI replays the same mutation sequence every time (a slower machine a
    # shorter prefix of it), so a clean run here says the same of CI, and CI never fails on a
    # draw that nobody can repeat. Open-ended fuzzing (TARGET SECONDS) draws its own seed.
    # The inputs of earlier runs are left out for the same reason (corpus-ci starts empty).
    rm -rf "$BUILD/corpus-ci"
    for t in "${all[@]}"; do
      APVT_FUZZ_CORPUS=corpus-ci run "$t" "$2" -seed=1 || failed+=("$t")
    done
    fuzz_log "$(( SECONDS - start )) s in all (build and runs)"
    if [ ${#failed[@]} -gt 0 ]; then
      fuzz_log "findings in: ${failed[*]}"
      exit 1
    fi
    fuzz_log "no findings in ${#all[@]} targets"
    ;;
  -*)
    usage
    ;;
  *)
    [ $# -ge 2 ] || usage
    t="$1"
    grep -qx "$t" <(targets) || { fuzz_log "unknown target '$t' (scripts/fuzz.sh --list)"; exit 2; }
    build "fuzz_$t"
    shift
    run "$t" "$@"
    ;;
esac
