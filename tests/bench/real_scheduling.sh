#!/usr/bin/env bash
# What SCHED_FIFO does for the real limb's loop (docs/design.md §8): `gaitlab real` on the reference
# run against `gaitlab emulate` over UDP on 127.0.0.1, CYCLES gait cycles, under the default
# scheduler and with real.realtime_priority=PRIORITY, each idle and beside BURNERS busy loops;
# prints what summary.json says of each run: the scheduling, the loop's step delay
# (loop_jitter_ms p99 and max) and the command-to-reply latency p99. SCHED_FIFO needs root or
# CAP_SYS_NICE; without it the FIFO rows say why not. A benchmark, not a test.
#
#   bash tests/bench/real_scheduling.sh [GAITLAB_BINARY] [PRIORITY] [CYCLES] [BURNERS]
set -euo pipefail
bin=$(realpath "${1:-build/app/gaitlab}")
priority=${2:-80}
cycles=${3:-10}
burners=${4:-4}
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT

one_run() {  # $1: real.realtime_priority, $2: busy loops beside the run
  local name="prio$1_burn$2" burn=()
  cp -r "$source_dir/assets/reference_run" "$work/$name"
  for ((i = 0; i < $2; i++)); do
    (while :; do :; done) &
    burn+=($!)
  done
  "$bin" emulate "$work/$name/config.yaml" --bus udp:47701@127.0.0.1:47702 >/dev/null \
    2>"$work/$name.emulator" &
  local emulator=$!
  until grep -q "ready:" "$work/$name.emulator"; do sleep 0.1; done
  "$bin" real "$work/$name" --bus udp:47702@127.0.0.1:47701 --cycles "$cycles" \
    --set output.figures=false --set real.realtime_priority="$1" >/dev/null 2>"$work/$name.err"
  kill "$emulator" "${burn[@]}" 2>/dev/null || true
  wait "$emulator" "${burn[@]}" 2>/dev/null || true
  python3 - "$work/$name/real/summary.json" "$2" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
j = s["loop_jitter_ms"]
print(f"{s['scheduling']:<40} busy loops {sys.argv[2]}  steps {j['count']:>5}  delay p99 {j['p99']:7.3f} ms"
      f"  max {j['max']:7.2f} ms  reply latency p99 {s['reply_latency_ms']['p99']:6.3f} ms")
EOF
}

for prio in 0 "$priority"; do
  for burn in 0 "$burners"; do one_run "$prio" "$burn"; done
done
