#!/usr/bin/env bash
# screen_best.sh RUN...: evaluates the screening's own choice (finalists.csv rank 1) of a run trained with
# train.finalists, beside the finalists' choice (policy.ckpt): a copy RUN.screen with rank 1's checkpoint as
# policy.ckpt (no last.ckpt: its suite runs once), `gaitlab eval` then `gaitlab eval --suite`. When rank 1
# was chosen, the copy's summary.json is the run's. GAITLAB: the binary (default build/app/gaitlab).
set -euo pipefail
for run in "$@"; do
  run=${run%/}
  [[ $run == *.screen ]] && continue
  if [[ -e $run.screen/done ]]; then echo "$run: done before"; continue; fi
  rank1=$(awk -F, 'NR == 2 { print $3 }' "$run/finalists.csv")
  chosen=$(awk -F, 'NR > 1 && $9 == 1 { print $3 }' "$run/finalists.csv")
  rm -rf "$run.screen" && mkdir -p "$run.screen"
  cp "$run/config.yaml" "$run/train.csv" "$run/$rank1" "$run.screen/"
  cp "$run/$rank1" "$run.screen/policy.ckpt"
  if [[ $rank1 == "$chosen" ]]; then
    cp "$run/summary.json" "$run.screen/summary.json"
    echo "$run: the screening's best was chosen"
  else
    cp "$run/summary.json" "$run.screen/summary.json"
    g=${GAITLAB:-build/app/gaitlab}
    nice -n 10 "$g" eval "$run.screen" --no-figures > "$run.screen/eval.log" 2>&1
    nice -n 10 "$g" eval "$run.screen" --suite >> "$run.screen/eval.log" 2>&1
    echo "$run: evaluated $rank1 (chosen: $chosen)"
  fi
  touch "$run.screen/done"
done
