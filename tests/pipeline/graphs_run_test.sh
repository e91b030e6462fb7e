#!/usr/bin/env bash
# Every graph in graphs/ runs under `vtpipe run` as a user starts it: 1 s of simulated
# time (`--set clock=simulated`, so the realtime demo graph is covered too), from a
# scratch working directory with its own runs/ (the experiment graphs record there) and a
# DDS domain of its own. Each run must exit 0, report no failure, and every stage must
# have processed at least one message (a graph whose wiring starves a stage fails here).
set -euo pipefail
vtpipe=$(realpath "$1")
source_dir=$(realpath "$2")
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
export VTP_DDS_DOMAIN=$(( 1 + $$ % 230 ))
mkdir -p "$scratch/runs"
cd "$scratch"
status=0
count=0
for graph in "$source_dir"/graphs/*.yaml; do
  name=$(basename "$graph" .yaml)
  count=$((count + 1))
  if ! "$vtpipe" run "$graph" --duration 1 --set clock=simulated \
      --stats-json "$name.json" > "$name.log" 2>&1; then
    echo "FAIL $name: vtpipe run exited non-zero"; tail -20 "$name.log"; status=1; continue
  fi
  if ! grep -q '"failure":null' "$name.json"; then
    echo "FAIL $name: $(grep -o '"failure":[^}]*' "$name.json")"; status=1; continue
  fi
  idle=$(grep -o '"name":"[A-Za-z_0-9]*","kind":"[A-Za-z0-9]*","processed":0,' "$name.json" || true)
  if [ -n "$idle" ]; then
    echo "FAIL $name: stages that processed nothing: $idle"; status=1; continue
  fi
  stages=$(grep -o '"processed":[0-9]*' "$name.json" | wc -l)
  echo "ok   $name ($stages stages)"
done
[ "$count" -ge 10 ] || { echo "FAIL: only $count graphs found in $source_dir/graphs"; exit 1; }
exit $status
