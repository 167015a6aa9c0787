#!/usr/bin/env bash
# What a live page costs the real limb's loop (docs/design.md §13): `gaitlab real` on the reference
# run against `gaitlab emulate` over UDP on 127.0.0.1, CYCLES gait cycles, without --live and with
# --live and its page open (PAGE: `chromium`, headless Chromium on the same machine, or `curl`, the
# page's requests without a browser: the event stream and a frame every 200 ms), alternately,
# REPEATS times each; prints the loop jitter and command-to-reply latency p99 of each run
# (summary.json). A benchmark, not a test.
#
#   bash tests/bench/live_jitter.sh [GAITLAB_BINARY] [REPEATS] [CYCLES] [PAGE]
set -euo pipefail
bin=$(realpath "${1:-build/app/gaitlab}")
repeats=${2:-2}
cycles=${3:-10}
page=${4:-chromium}
command -v chromium >/dev/null || { echo "needs chromium (apt-get install chromium)" >&2; exit 2; }
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$work"' EXIT

p99() { sed -n "/\"$2\"/,/}/s/.*\"p99\": *\([0-9.e+-]*\).*/\1/p" "$1/real/summary.json" | head -1; }

# The page's requests without a browser, until killed.
curl_page() {
  curl -sN "${1}events" >/dev/null &
  while true; do curl -s -o /dev/null "${1}frame.jpg"; sleep 0.2; done
}

one_run() {  # $1: name, $2: the page ("" for no --live)
  cp -r "$source_dir/assets/reference_run" "$work/$1"
  "$bin" emulate "$work/$1/config.yaml" --bus udp:47601@127.0.0.1:47602 >/dev/null 2>"$work/$1.emulator" &
  local emulator=$!
  until grep -q "ready:" "$work/$1.emulator"; do sleep 0.1; done
  local flags="" browser=""
  [ -n "$2" ] && flags="--live 0"
  "$bin" real "$work/$1" --bus udp:47602@127.0.0.1:47601 --cycles "$cycles" \
    --set output.figures=false $flags >/dev/null 2>"$work/$1.err" &
  local real=$!
  if [ -n "$2" ]; then
    local url=""
    until url=$(grep -ao 'http://127\.0\.0\.1:[0-9]*/' "$work/$1.err" | head -1) && [ -n "$url" ]; do
      sleep 0.1
    done
    if [ "$2" = curl ]; then
      curl_page "$url" &
    else
      chromium --headless=new --no-sandbox --disable-gpu --no-first-run --window-size=1280,900 \
        --user-data-dir="$work/$1.profile" --disable-background-networking \
        --disable-component-update --proxy-server=127.0.0.1:9 \
        --host-resolver-rules='MAP * ~NOTFOUND, EXCLUDE 127.0.0.1' "$url" >/dev/null 2>&1 &
    fi
    browser=$!
  fi
  wait "$real" || true
  if [ -n "$browser" ]; then
    pkill -P "$browser" 2>/dev/null || true  # curl_page's children
    kill "$browser" 2>/dev/null || true
    wait "$browser" 2>/dev/null || true
  fi
  kill -INT "$emulator"; wait "$emulator" || true
  echo "$1: loop jitter p99 $(p99 "$work/$1" loop_jitter_ms) ms, latency p99 $(p99 "$work/$1" reply_latency_ms) ms$(grep -q '"stopped"' "$work/$1/real/summary.json" && echo ', stopped')"
}

for i in $(seq "$repeats"); do
  one_run "plain$i" ""
  one_run "$page$i" "$page"
done
