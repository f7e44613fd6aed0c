#!/usr/bin/env bash
# Memory of apvt on this host.
#  1. Peak RSS (GNU time %M) of apvt-solve on each data set of bench/lib.sh plus ESBC with GPS
#     and BeiDou together, with each estimator (PVT.estimator=snapshot | filter).
#  2. apvt-node over several simulated days: apvt-sim makes a multi-day log (nominal
#     constellations generated for the whole span, so new ephemerides keep arriving, a static
#     receiver under the paper's blockage every 2 h: FULL and CLOCK_BARO), apvt-replay
#     publishes it live at --speed 0 (each epoch after the node's answer to the one before:
#     nothing dropped, as fast as the node goes), and the node's VmRSS is sampled from
#     /proc/PID/status. Prints RSS at start (after the first simulated hour), middle and end,
#     and the least-squares slope over the second half (after the stores have filled up) per
#     simulated day.
#
# usage: bench/memory.sh [--bin DIR] [--data DIR] [--out DIR] [--days N] [--interval S]
#                        [--skip-solve] [--skip-node] [--url URL]
#   --days: simulated days (default 7, which crosses a GPS week); --interval: epoch interval
#   of the simulation [s] (default 10). The default URL is a private port, ttl=0.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# shellcheck source=bench/lib.sh
source "$ROOT/bench/lib.sh"
BIN=$ROOT/build/bin
DATA=$ROOT/../shared/data
OUT=$ROOT/build/bench/memory
DAYS=7
INTERVAL_S=10
SKIP_SOLVE=0
SKIP_NODE=0
URL="udpm://239.255.76.67:$((9667 + $$ % 1000))?ttl=0"
while (($#)); do
  case "$1" in
    --bin) BIN=$2; shift ;;
    --data) DATA=$2; shift ;;
    --out) OUT=$2; shift ;;
    --days) DAYS=$2; shift ;;
    --interval) INTERVAL_S=$2; shift ;;
    --url) URL=$2; shift ;;
    --skip-solve) SKIP_SOLVE=1 ;;
    --skip-node) SKIP_NODE=1 ;;
    -h | --help)
      sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    *)
      echo "memory.sh: unknown option '$1'" >&2
      exit 2
      ;;
  esac
  shift
done
mkdir -p "$OUT"
echo "host: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"

if ((!SKIP_SOLVE)); then
  [[ -x /usr/bin/time ]] || { echo "memory.sh: GNU time (/usr/bin/time) is needed" >&2; exit 2; }
  for est in snapshot filter; do printf 'PVT.estimator=%s\n' "$est" >"$OUT/$est.ini"; done
  echo
  echo "apvt-solve peak RSS (inputs read in place, .gz included)"
  printf '%-12s %-9s %8s %9s %8s  %s\n' data estimator epochs rss_kb wall_s "load(1m)"
  # The lib.sh sets, then ESBC with both systems (GPS C1C and BDS C2I).
  entries=("${APVT_DATASETS[@]}")
  entries+=("esbc-g+c|esbc-2020-177/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz|esbc-2020-177/ESBC00DNK_R_20201770000_01D_MN.rnx.gz|G,C|G:C1C C:C2I|-|-|-")
  for entry in "${entries[@]}"; do
    IFS='|' read -r name obs nav systems signals _ <<<"$entry"
    [[ "$name" == esbc-c6i ]] && continue  # same files and work as esbc-c2i
    obs=$(data_file "$obs")
    nav=$(data_file "$nav")
    missing_data "$name" "$obs" "$nav" || continue
    sig=()
    for s in $signals; do sig+=(--signal "$s"); done
    met=()
    [[ "$name" == usno ]] && met=(--met "$ROOT/tests/data/usno-2005-020/usno0200.05m.gz")
    for est in snapshot filter; do
      load=$(cut -d' ' -f1 /proc/loadavg)
      t0=$(date +%s%N)
      /usr/bin/time -f %M -o "$OUT/rss" "$BIN/apvt-solve" --obs "$obs" --nav "$nav" "${met[@]}" \
        --systems "$systems" "${sig[@]}" --config "$OUT/$est.ini" \
        --out "$OUT/$name.$est.csv" --quiet 2>"$OUT/$name.$est.err"
      t1=$(date +%s%N)
      printf '%-12s %-9s %8s %9s %8.2f  %s\n' "$name" "$est" \
        "$(($(wc -l <"$OUT/$name.$est.csv") - 1))" "$(tail -1 "$OUT/rss")" \
        "$(awk -v a="$t0" -v b="$t1" 'BEGIN { print (b - a) / 1e9 }')" "$load"
    done
  done
fi

if ((!SKIP_NODE)); then
  for t in apvt-node apvt-replay apvt-sim; do
    [[ -x "$BIN/$t" ]] || { echo "memory.sh: $BIN/$t is missing (build first)" >&2; exit 2; }
  done
  log=$OUT/sim_${DAYS}d_${INTERVAL_S}s.lcmlog
  if [[ ! -s "$log" ]]; then
    "$BIN/apvt-sim" --route static --canyon none --nav generate --start 2020-06-25T00:00:00 \
      --duration "$((DAYS * 24))h" --interval "$INTERVAL_S" \
      --keep open=30m,blocked=60m,start=00:00:00,keep=highest2 --keep-every 2h \
      --log "$log" --quiet
  fi
  printf 'PVT.systems=G,C\n' >"$OUT/node.ini"
  "$BIN/apvt-node" --config "$OUT/node.ini" --lcm-url "$URL" --quiet 2>"$OUT/node.err" &
  NODE_PID=$!
  trap 'kill -TERM "$NODE_PID" 2>/dev/null || true' EXIT
  sleep 1
  load0=$(cut -d' ' -f1 /proc/loadavg)
  "$BIN/apvt-replay" --log "$log" --lcm-url "$URL" --speed 0 --config "$OUT/node.ini" \
    >"$OUT/replay_node.txt" 2>&1 &
  REPLAY_PID=$!
  # Wall time and VmRSS every 0.2 s while the replay runs.
  : >"$OUT/rss_samples.txt"
  t0=$(date +%s%N)
  while kill -0 "$REPLAY_PID" 2>/dev/null; do
    rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$NODE_PID/status" 2>/dev/null || true)
    [[ -n "$rss" ]] && echo "$((($(date +%s%N) - t0) / 1000000)) $rss" >>"$OUT/rss_samples.txt"
    sleep 0.2
  done
  rc=0
  wait "$REPLAY_PID" || rc=$?
  load1=$(cut -d' ' -f1 /proc/loadavg)
  end_rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$NODE_PID/status")
  hwm=$(awk '/^VmHWM:/ { print $2 }' "/proc/$NODE_PID/status")
  kill -TERM "$NODE_PID"
  wait "$NODE_PID" || true
  trap - EXIT
  echo
  echo "apvt-node over $DAYS simulated days (apvt-sim static, GPS+BDS, ${INTERVAL_S} s epochs," \
    "blockage every 2 h; load $load0 at start, $load1 at end)"
  grep '^apvt-replay: published' "$OUT/replay_node.txt" || {
    echo "memory.sh: apvt-replay failed (exit $rc): see $OUT/replay_node.txt" >&2
    exit 1
  }
  # The replay's wall time runs with the simulated time (each epoch answered before the next:
  # a nearly constant cost per epoch), so sample k of n is at simulated day DAYS * k / n.
  awk -v days="$DAYS" -v end_rss="$end_rss" -v hwm="$hwm" '
    { t[NR] = $1; r[NR] = $2 }
    END {
      n = NR; T = t[n]
      for (i = 1; i <= n; ++i) d[i] = days * t[i] / T
      # start: first sample after the first simulated hour; middle; end.
      for (i = 1; i <= n && d[i] < 1 / 24; ++i) ;
      s = i; m = int((s + n) / 2)
      printf "%-8s %10s %10s\n", "point", "sim_day", "rss_kb"
      printf "%-8s %10.2f %10d\n", "start", d[s], r[s]
      printf "%-8s %10.2f %10d\n", "middle", d[m], r[m]
      printf "%-8s %10.2f %10d\n", "end", d[n], r[n]
      # Least squares over the second half: kB per simulated day.
      for (i = m; i <= n; ++i) { k++; sx += d[i]; sy += r[i]; sxx += d[i] * d[i]; sxy += d[i] * r[i] }
      slope = (k * sxy - sx * sy) / (k * sxx - sx * sx)
      printf "slope (second half): %.1f kB per simulated day; samples %d over %.1f s; " \
        "after the replay: VmRSS %d kB, VmHWM %d kB\n", slope, n, T / 1000, end_rss, hwm
    }' "$OUT/rss_samples.txt"
  exit "$rc"
fi
