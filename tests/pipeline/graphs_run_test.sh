#!/usr/bin/env bash
# Every graph in graphs/ runs under `vtpipe run` as a user starts it: 1 s of simulated
# time (`--set clock=simulated`, so the realtime demo graph is covered too), from a
# scratch working directory with its own runs/ (the experiment graphs record there) and a
# DDS domain of its own. Each run must exit 0, report no failure, and every stage must
# have processed at least one message (a graph whose wiring starves a stage fails here).
# A graph with a line `# graphs_run: skip (why)` (one that needs a device) is skipped.
#
# Usage: graphs_run_test.sh VTPIPE SOURCE_DIR
#        graphs_run_test.sh --self-test   (the stats check on made-up stats, no vtpipe)
set -euo pipefail

# A JSON string as StatsReporter writes it: any name, `publish:vtp/twist` and escapes too.
json_string='"([^"\\]|\\.)*"'
stage_entry="\"name\":$json_string,\"kind\":$json_string,\"processed\":[0-9]+"

# check_stats FILE: the stats of one run are fine (no failure, every stage processed a
# message); otherwise says what is wrong and returns 1. Every stage must be parsed: a
# stage the pattern cannot read fails the check instead of passing unseen.
check_stats() {
  local json=$1 entries parsed stages idle
  if ! grep -q '"failure":null' "$json"; then
    echo "$(grep -o '"failure":[^}]*' "$json" || echo 'no "failure" field')"; return 1
  fi
  entries=$(grep -Eo "$stage_entry" "$json" || true)
  parsed=$(printf '%s' "$entries" | grep -c . || true)
  stages=$(grep -o '"processed":' "$json" | wc -l)
  if [ "$stages" -eq 0 ] || [ "$parsed" -ne "$stages" ]; then
    echo "read $parsed of $stages stages from $json (the stats layout changed?)"; return 1
  fi
  idle=$(printf '%s\n' "$entries" | grep -E '"processed":0$' | grep -Eo "^\"name\":$json_string" |
         sed 's/^"name"://' | tr '\n' ' ' || true)
  if [ -n "$idle" ]; then
    echo "stages that processed nothing: $idle"; return 1
  fi
}

self_test() {
  local dir failed=0 case_json want what
  dir=$(mktemp -d)
  trap 'rm -rf "$dir"' RETURN
  # expect NAME ok|fail WANT JSON: check_stats passes, or fails saying WANT.
  expect() {
    printf '%s\n' "$4" > "$dir/$1.json"
    if what=$(check_stats "$dir/$1.json"); then
      [ "$2" = ok ] && echo "ok   self-test $1" || { echo "FAIL self-test $1: passed"; failed=1; }
    elif [ "$2" = fail ] && [[ "$what" == *"$3"* ]]; then
      echo "ok   self-test $1 ($what)"
    else
      echo "FAIL self-test $1: $what"; failed=1
    fi
  }
  local head='{"graph":"g","clock":"simulated","elapsed_s":1,"failure":null,"stages":['
  local tail='],"edges":[{"name":"a.frames->b.frames","capacity":8,"pushed":5,"popped":5}]}'
  local busy='{"name":"array","kind":"TactileSim","processed":1000,"rate_hz":1000,"counters":{"x":0},"process_ns":{"count":1}}'
  expect busy ok "" "$head$busy$tail"
  expect idle_publisher fail 'publish:vtp/twist' \
    "$head$busy"',{"name":"publish:vtp/twist","kind":"DdsPublish","processed":0,"rate_hz":0}'"$tail"
  expect idle_publisher_escaped fail 'publish:vtp\/twist' \
    "$head$busy"',{"name":"publish:vtp\/twist","kind":"DdsPublish","processed":0,"rate_hz":0}'"$tail"
  expect idle_record fail '"record"' \
    "$head$busy"',{"name":"record","kind":"Record","processed":0,"rate_hz":0}'"$tail"
  expect idle_quoted_name fail 'say \"hi\"' \
    "$head$busy"',{"name":"say \"hi\"","kind":"FrameSink","processed":0}'"$tail"
  expect busy_publisher ok "" \
    "$head$busy"',{"name":"publish:vtp/twist","kind":"DdsPublish","processed":10}'"$tail"
  expect processed_10_is_not_0 ok "" \
    "$head"'{"name":"s","kind":"K","processed":10}'"$tail"
  expect unreadable_layout fail 'read 0 of 1 stages' \
    "$head"'{"kind":"DdsPublish","name":"publish:vtp/twist","processed":0}'"$tail"
  expect no_stages fail 'read 0 of 0 stages' "$head$tail"
  expect failed_run fail '"stage":"rec"' \
    '{"graph":"g","failure":{"stage":"rec","message":"disk full"},"stages":['"$busy$tail"
  return $failed
}

if [ "${1:-}" = "--self-test" ]; then
  self_test
  exit $?
fi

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
  if grep -q '^# graphs_run: skip' "$graph"; then
    echo "skip $name ($(grep -m1 '^# graphs_run: skip' "$graph" | sed 's/^# graphs_run: skip *//'))"
    continue
  fi
  if ! "$vtpipe" run "$graph" --duration 1 --set clock=simulated \
      --stats-json "$name.json" > "$name.log" 2>&1; then
    echo "FAIL $name: vtpipe run exited non-zero"; tail -20 "$name.log"; status=1; continue
  fi
  if ! what=$(check_stats "$name.json"); then
    echo "FAIL $name: $what"; status=1; continue
  fi
  stages=$(grep -o '"processed":' "$name.json" | wc -l)
  echo "ok   $name ($stages stages)"
done
[ "$count" -ge 10 ] || { echo "FAIL: only $count graphs found in $source_dir/graphs"; exit 1; }
exit $status
