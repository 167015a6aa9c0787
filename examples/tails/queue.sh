#!/usr/bin/env bash
# queue.sh BENCH NAME [--set K=V ...] : one tuning variant on seeds 1-3 (2 jobs), into runs/tails/NAME
# (GAITLAB: the binary, default build/app/gaitlab; a queue should run a copy that a rebuild leaves alone)
bench=$1; name=$2; shift 2
mkdir -p runs/tails/$name
echo "$(date +%T) start $bench $name $*" >> runs/tails/queue.log
nice -n 10 ${GAITLAB:-build/app/gaitlab} run experiments/tails/$bench.yaml --jobs 2 --out runs/tails/$name "$@" > runs/tails/$name/$bench.log 2>&1
echo "$(date +%T) done $bench $name rc=$?" >> runs/tails/queue.log
