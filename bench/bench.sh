#!/usr/bin/env bash
# Run-time benchmark: apvt-solve against RTKLIB rnx2rtkp on whole-day files, same options as
# bench/compare_rtklib.sh (single point, L1/B1I, broadcast eph + Klobuchar, Saastamoinen,
# 10 deg mask). Data sets: USNO GPS C1 and ESBC BDS C2I.
#
# Fairness: .gz inputs are decompressed once into a temp folder before any timing; both
# engines read the same uncompressed files (warm page cache: one untimed warm-up run each).
# The two engines run in turn (bench/pairs.py: interleaved rounds, the order reversed every other
# round, so the machine's drift slows both alike); per run the wall time from spawn to exit and
# the process's own CPU time (wait4's rusage, microseconds, no wrapper inside the measurement);
# peak RSS from the warm-up run under GNU time. Medians decide the ratios. With hyperfine
# installed its mean +- sigma is reported as well.
#
# usage: bench/bench.sh [--bin DIR] [--data DIR] [--out DIR] [--runs N] [--only NAME[,NAME]]
#                       [--rnx2rtkp PATH] [--apvt-config FILE.ini] [--pin CPU]
#   --pin CPU: both engines run on that one CPU (taskset), so neither migrates between cores
#   mid-run (on a 2-core VM the spread of unpinned runs is as large as the effect measured)
#   NAME: usno, esbc-c2i (others from bench/lib.sh work too)
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=bench/lib.sh
source "$ROOT/bench/lib.sh"

BIN=$ROOT/build/bin
DATA=$ROOT/../shared/data
OUT=$ROOT/build/bench
RUNS=3
ONLY="usno,esbc-c2i"
RNX2RTKP=$(command -v rnx2rtkp || echo /usr/bin/rnx2rtkp)
APVT_CONFIG=""
PIN=""

usage() { sed -n '2,18p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }

while [[ $# -gt 0 ]]; do
  if bench_option "$1" "${2-}"; then shift 2; continue; fi
  case "$1" in
    --runs) RUNS=$2; shift 2 ;;
    --pin) PIN=$2; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) echo "bench: unknown argument $1" >&2; usage >&2; exit 2 ;;
  esac
done
[[ "$RUNS" =~ ^[1-9][0-9]*$ ]] || { echo "bench: --runs must be a positive integer" >&2; exit 2; }
[[ -z "$PIN" || "$PIN" =~ ^[0-9]+$ ]] || { echo "bench: --pin takes a CPU number" >&2; exit 2; }
[[ -x "$RNX2RTKP" ]] || { echo "bench: rnx2rtkp not found ($RNX2RTKP)" >&2; exit 2; }
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
TMP=$(mktemp -d "${TMPDIR:-/tmp}/apvt-bench.XXXXXX")
trap 'rm -rf "$TMP"' EXIT

command -v python3 >/dev/null || { echo "bench: python3 not found (bench/pairs.py times the runs)" >&2; exit 2; }
HYPERFINE=$(command -v hyperfine || true)

APVT_READY=0
if apvt_solve_ok "$BIN"; then
  APVT_READY=1
  # snapshot the binary so a rebuild during the benchmark cannot disturb it
  mkdir -p "$TMP/bin"
  cp "$BIN/apvt-solve" "$TMP/bin/apvt-solve"
  BIN=$TMP/bin
else
  echo "bench: warning: $BIN/apvt-solve --help fails; timing rnx2rtkp only" >&2
fi

echo "host: $(uname -srm), $(nproc) CPU(s); runs per engine: $RUNS (+1 warm-up), interleaved${PIN:+; pinned to CPU $PIN}"
echo "timer: bench/pairs.py (wall spawn to exit, CPU from wait4, peak RSS from GNU time on the warm-up)${HYPERFINE:+, plus $HYPERFINE}"
echo

ROWS=()
for entry in "${APVT_DATASETS[@]}"; do
  IFS='|' read -r name obs nav systems signal navsys _truth _ref <<<"$entry"
  IFS=, read -ra want <<<"$ONLY"
  sel=0
  for w in "${want[@]}"; do [[ "$w" == "$name" ]] && sel=1; done
  [[ $sel == 1 ]] || continue
  echo "=== $name"
  missing_data "bench $name" "$(data_file "$obs")" "$(data_file "$nav")" || continue
  obs_t=$(stage_input "$(data_file "$obs")" "$TMP")
  nav_t=$(stage_input "$(data_file "$nav")" "$TMP")
  nepochs=$(count_epochs "$obs_t")
  echo "input (uncompressed): $(du -h "$obs_t" | cut -f1) obs, $(du -h "$nav_t" | cut -f1) nav, $nepochs epochs"
  dir=$OUT/$name
  mkdir -p "$dir"

  apvt_cmd=()
  if [[ $APVT_READY == 1 ]]; then
    apvt_cmd=("$BIN/apvt-solve" --obs "$obs_t" --nav "$nav_t" --systems "$systems"
      --signal "$signal" --elevation-mask "$APVT_ELMASK_DEG" --ephemeris all --out "$dir/apvt.csv" --format csv)
    [[ -n "$APVT_CONFIG" ]] && apvt_cmd+=(--config "$APVT_CONFIG")
  fi
  rtk_cmd=()
  if [[ "$navsys" != "n/a" ]]; then
    write_rtk_conf "$dir/rtklib.conf" "$navsys"
    rtk_cmd=("$RNX2RTKP" -k "$dir/rtklib.conf" -o "$dir/rtklib.pos" "$obs_t" "$nav_t")
  fi

  pair=()
  [[ ${#apvt_cmd[@]} -gt 0 ]] && pair+=("apvt-solve=$(printf '%q ' "${apvt_cmd[@]}")")
  [[ ${#rtk_cmd[@]} -gt 0 ]] && pair+=("rnx2rtkp=$(printf '%q ' "${rtk_cmd[@]}")")
  a_res="- - - - - - -"
  r_res="- - - - - - -"
  if [[ ${#pair[@]} -gt 0 ]]; then
    if res=$(python3 "$ROOT/bench/pairs.py" --runs "$RUNS" ${PIN:+--pin "$PIN"} --log "$dir" "${pair[@]}"); then
      while read -r n rest; do
        [[ $n == apvt-solve ]] && a_res=$rest
        [[ $n == rnx2rtkp ]] && r_res=$rest
      done <<<"$res"
    else
      echo "bench: $name: a run failed (logs in $dir)" >&2
    fi
  fi
  if [[ -n "$HYPERFINE" ]]; then
    hf=(--runs "$RUNS" --warmup 1 --export-json "$dir/hyperfine.json" --style basic)
    hcmds=()
    [[ "$a_res" != "- - - - - - -" ]] && hcmds+=(-n apvt-solve "$(printf '%q ' "${apvt_cmd[@]}")")
    [[ "$r_res" != "- - - - - - -" ]] && hcmds+=(-n rnx2rtkp "$(printf '%q ' "${rtk_cmd[@]}") 2>/dev/null")
    if [[ ${#hcmds[@]} -gt 0 ]]; then
      "$HYPERFINE" "${hf[@]}" "${hcmds[@]}" 2>&1 | grep -E 'Time|Range|±|faster|^Benchmark' || true
    fi
  fi

  read -r a_med a_mean a_min a_max a_cpu a_cpumean a_rss <<<"$a_res"
  read -r r_med r_mean r_min r_max r_cpu r_cpumean r_rss <<<"$r_res"
  row=$(awk -v n="$name" -v ep="$nepochs" -v am="$a_med" -v amin="$a_min" -v amax="$a_max" \
    -v ac="$a_cpu" -v ar="$a_rss" -v rm="$r_med" -v rmin="$r_min" -v rmax="$r_max" -v rc="$r_cpu" \
    -v rr="$r_rss" '
    function f(x, p) { return (x == "-" || x == "") ? "n/a" : sprintf(p, x) }
    function eps(t) { return (t == "-" || t + 0 <= 0) ? "n/a" : sprintf("%.0f", ep / t) }
    function mb(k) { return (k == "-" || k + 0 <= 0) ? "n/a" : sprintf("%.1f", k / 1024) }
    function ratio(a, r) { return (a == "-" || r == "-" || a + 0 <= 0) ? "n/a" : sprintf("%.2f", r / a) }
    BEGIN {
      printf "%-9s %-10s %8s %8s %8s %8s %8s %9s\n", n, "apvt-solve", f(am, "%.3f"), f(amin, "%.3f"), f(amax, "%.3f"), f(ac, "%.3f"), mb(ar), eps(am)
      printf "%-9s %-10s %8s %8s %8s %8s %8s %9s\n", n, "rnx2rtkp", f(rm, "%.3f"), f(rmin, "%.3f"), f(rmax, "%.3f"), f(rc, "%.3f"), mb(rr), eps(rm)
      printf "%-9s speed ratio rnx2rtkp/apvt (>1: apvt faster): wall %s, CPU %s", n, ratio(am, rm), ratio(ac, rc)
    }')
  ROWS+=("$row")
  echo
done

{
  echo "Summary: $RUNS interleaved runs per engine after 1 warm-up each: wall median/min/max and CPU median (s), peak RSS (MiB), epochs per second (by the wall median)"
  printf '%-9s %-10s %8s %8s %8s %8s %8s %9s\n' "data set" engine wall min max CPU "RSS MiB" epochs/s
  for r in "${ROWS[@]}"; do echo "$r"; done
  echo "(decompression of .gz inputs done once beforehand and not timed; both read the same files)"
} | tee "$OUT/summary.txt"
