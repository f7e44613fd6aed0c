#!/usr/bin/env bash
# Bus latency of apvt-node on this host: from an observation epoch published to its APVT_PVT
# received, over LCM UDP multicast, at several epoch rates. For each rate a fresh apvt-node is
# started; apvt-replay (live mode) publishes a USNO log made by apvt-log-make (ephemerides and
# ionosphere first, the station's met sensor as barometer) at the pace that gives the rate
# (the data is at 30 s, so 10 epochs/s is --speed 300: the data's time runs faster than the
# wall clock), listens for the node's answers and measures the latency; this script only
# tabulates what apvt-replay prints.
#
# usage: bench/latency.sh [--bin DIR] [--out DIR] [--rates 1,10,100] [--seconds S]
#                         [--url udpm://239.255.76.67:PORT?ttl=0]
#   --seconds: epochs published per rate = rate x S (default 60; capped by the day's 2880).
#   The default URL is a private port (7667 + 1000 + this shell's PID mod 1000), ttl=0 so
#   nothing leaves the host. Exit 1 when an epoch went unanswered.
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
BIN=$ROOT/build/bin
OUT=$ROOT/build/bench/latency
RATES=1,10,100
SECONDS_PER_RATE=60
URL="udpm://239.255.76.67:$((8667 + $$ % 1000))?ttl=0"
while (($#)); do
  case "$1" in
    --bin) BIN=$2 ;;
    --out) OUT=$2 ;;
    --rates) RATES=$2 ;;
    --seconds) SECONDS_PER_RATE=$2 ;;
    --url) URL=$2 ;;
    -h | --help)
      sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'
      exit 0
      ;;
    *)
      echo "latency.sh: unknown option '$1'" >&2
      exit 2
      ;;
  esac
  shift 2
done
for t in apvt-node apvt-replay apvt-log-make; do
  [[ -x "$BIN/$t" ]] || { echo "latency.sh: $BIN/$t is missing (build first)" >&2; exit 2; }
done
mkdir -p "$OUT"
DATA=$ROOT/tests/data/usno-2005-020
DATA_INTERVAL_S=30
DAY_EPOCHS=2880
INI=$OUT/node.ini
printf 'PVT.systems=G\n' >"$INI"

NODE_PID=
stop_node() {
  if [[ -n "$NODE_PID" ]]; then
    kill -TERM "$NODE_PID" 2>/dev/null || true
    wait "$NODE_PID" 2>/dev/null || true
    NODE_PID=
  fi
}
trap stop_node EXIT

echo "host: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "url: $URL; data: USNO 2005-01-20 (GPS C1C, 30 s epochs), fresh apvt-node per rate"
printf '%-8s %7s %7s %9s %9s %9s %9s %10s  %s\n' rate_hz speed epochs answered lost p50_ms \
  p99_ms max_ms "load(1m)"
status=0
IFS=, read -r -a rate_list <<<"$RATES"
for rate in "${rate_list[@]}"; do
  n=$(awk -v r="$rate" -v s="$SECONDS_PER_RATE" -v d="$DAY_EPOCHS" \
    'BEGIN { n = int(r * s + 0.5); print (n > d ? d : n) }')
  speed=$(awk -v r="$rate" -v i="$DATA_INTERVAL_S" 'BEGIN { print r * i }')
  log=$OUT/usno_$n.lcmlog
  [[ -s "$log" ]] || "$BIN/apvt-log-make" --obs "$DATA/usno0200.05o.gz" \
    --nav "$DATA/brdc0200.05n.gz" --met "$DATA/usno0200.05m.gz" --systems G --max-epochs "$n" \
    --out "$log" --quiet
  "$BIN/apvt-node" --config "$INI" --lcm-url "$URL" --quiet 2>"$OUT/node_$rate.err" &
  NODE_PID=$!
  sleep 1  # subscribed long before this; nothing published yet would be lost otherwise
  load=$(cut -d' ' -f1 /proc/loadavg)
  rc=0
  "$BIN/apvt-replay" --log "$log" --lcm-url "$URL" --speed "$speed" --config "$INI" \
    >"$OUT/replay_$rate.txt" 2>&1 || rc=$?
  stop_node
  line=$(grep '^apvt-replay: published' "$OUT/replay_$rate.txt" || true)
  if [[ -z "$line" ]]; then
    echo "latency.sh: apvt-replay failed at $rate Hz (exit $rc): see $OUT/replay_$rate.txt" >&2
    status=1
    continue
  fi
  ((rc == 0)) || status=1
  # "... (N epochs) at speed X; A epochs answered, U unanswered; latency ... p50 P ms, p99 Q
  # ms, max M ms; ..."
  awk -v rate="$rate" -v speed="$speed" -v load="$load" '{
    for (i = 1; i <= NF; ++i) {
      if ($(i+1) == "epochs)") epochs = $i
      if ($(i+1) == "epochs" && $(i+2) == "answered,") answered = $i
      if ($(i+1) == "unanswered;") lost = $i
      if ($i == "p50") p50 = $(i+1)
      if ($i == "p99") p99 = $(i+1)
      if ($i == "max") mx = $(i+1)
    }
    sub(/^\(/, "", epochs)
    printf "%-8s %7s %7s %9s %9s %9s %9s %10s  %s\n", rate, speed, epochs, answered, lost, \
      p50, p99, mx, load
  }' <<<"$line"
done
exit "$status"
