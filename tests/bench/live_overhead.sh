#!/usr/bin/env bash
# What a live page costs training (docs/design.md §13): the quick-start experiment trained without
# --live and with --live and a page open in headless Chromium, alternately, REPEATS times each;
# prints each run's train_wall_s (summary.json) and the mean slowdown. A benchmark, not a test: run
# it on an otherwise idle machine, from the repository's root:
#
#   bash tests/bench/live_overhead.sh [GAITLAB_BINARY] [REPEATS] [EXPERIMENT]
set -euo pipefail
bin=$(realpath "${1:-build/app/gaitlab}")
repeats=${2:-2}
experiment=${3:-experiments/quickstart.yaml}
command -v chromium >/dev/null || { echo "needs chromium (apt-get install chromium)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

wall() { sed -n 's/.*"train_wall_s": *\([0-9.e+-]*\).*/\1/p' "$1/summary.json"; }

plain=() live=()
for i in $(seq "$repeats"); do
  "$bin" run "$experiment" --out "$work/plain$i" --no-figures >/dev/null 2>"$work/plain$i.err"
  plain+=("$(wall "$work/plain$i"/*)")

  "$bin" run "$experiment" --out "$work/live$i" --no-figures --live 0 >/dev/null 2>"$work/live$i.err" &
  run=$!
  until url=$(grep -ao 'http://127\.0\.0\.1:[0-9]*/' "$work/live$i.err" | head -1) && [ -n "$url" ]; do
    sleep 0.1
  done
  # The page, open for the whole run; every other address goes to a dead proxy.
  chromium --headless=new --no-sandbox --disable-gpu --no-first-run --window-size=1280,900 \
    --user-data-dir="$work/profile$i" --disable-background-networking --disable-component-update \
    --proxy-server=127.0.0.1:9 --host-resolver-rules='MAP * ~NOTFOUND, EXCLUDE 127.0.0.1' \
    "$url" >"$work/chromium$i.log" 2>&1 &
  browser=$!
  wait "$run"
  kill "$browser" 2>/dev/null || true
  wait "$browser" 2>/dev/null || true
  live+=("$(wall "$work/live$i"/*)")
  echo "run $i: train_wall_s without a page ${plain[-1]} s, with a page open ${live[-1]} s"
done
awk -v p="${plain[*]}" -v l="${live[*]}" 'BEGIN {
  n = split(p, a, " "); split(l, b, " ");
  for (i = 1; i <= n; ++i) { sp += a[i]; sl += b[i] }
  printf "mean train_wall_s: %.2f s without, %.2f s with a page open: %+.1f %%\n", sp / n, sl / n, 100 * (sl - sp) / sp
}'
