#!/bin/sh
# The Double-DQN learning step of agent_bench beside its PyTorch peer (dqn_step_torch.py), one
# thread each, for 5-64-64-27 and 5-128-128-125 at batch 64: prints both rates and their ratio.
#
#   tests/bench/compare_torch.sh [BUILD_DIR]        (BUILD_DIR defaults to build/)
#
# Needs Debian's python3-torch (apt-get install -y python3-torch) for /usr/bin/python3; nothing else
# in gaitlab uses it. Rates are per CPU second (agent_bench's CPU time, the peer's process time),
# medians of 5 repetitions, so that other work on the machine bends them less than wall time.
set -eu
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
python=/usr/bin/python3
bench=$build/tests/agent_bench
if ! "$python" -c 'import torch' 2>/dev/null; then
  echo "compare_torch.sh: $python has no torch module: apt-get install -y python3-torch" >&2
  exit 2
fi
if [ ! -x "$bench" ]; then
  echo "compare_torch.sh: no $bench: build it first (cmake --build $build)" >&2
  exit 2
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

echo "load: $(uptime)"
"$bench" --benchmark_filter='BM_LearnStep/width:(64/actions:27|128/actions:125)/double:1/batch:64$' \
  --benchmark_repetitions=5 --benchmark_format=json >"$out/gaitlab.json"
"$python" "$root/tests/bench/dqn_step_torch.py" --hidden 64 --actions 27 >"$out/torch_64.json"
"$python" "$root/tests/bench/dqn_step_torch.py" --hidden 128 --actions 125 >"$out/torch_128.json"

"$python" - "$out" <<'EOF'
import json, sys
out = sys.argv[1]
runs = json.load(open(f"{out}/gaitlab.json"))["benchmarks"]
gaitlab = {r["label"].split()[0]: r["updates_per_s"] for r in runs
           if r.get("aggregate_name") == "median"}
print(f"{'net, batch 64, 1 thread':<24}{'gaitlab /s':>12}{'µs':>8}{'PyTorch /s':>12}{'µs':>8}"
      f"{'ratio':>8}")
for width in (64, 128):
    torch = json.load(open(f"{out}/torch_{width}.json"))
    g, t = gaitlab[torch["net"]], torch["updates_per_s"]
    print(f"{torch['net']:<24}{g:>12.0f}{1e6 / g:>8.1f}{t:>12.0f}{1e6 / t:>8.0f}{g / t:>7.1f}×")
print(f"PyTorch {torch['torch']}; medians of 5 repetitions, per CPU second")
EOF
