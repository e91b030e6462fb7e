#!/usr/bin/env bash
# Installs the build into a scratch prefix, builds examples/graph_runner against it with
# find_package(vtpipe), and runs it on the demo graph.
set -euo pipefail
build_dir=$1
source_dir=$2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build_dir" --prefix "$scratch/prefix" > /dev/null
cmake -S "$source_dir/examples/graph_runner" -B "$scratch/build" -G Ninja \
  -DCMAKE_PREFIX_PATH="$scratch/prefix" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$scratch/build" > /dev/null
out=$("$scratch/build/graph_runner" "$scratch/prefix/share/vtpipe/graphs/demo.yaml" 200)
echo "$out"
# The source sends every frame; the sink gets all but the calibration tare.
grep -q "left_array processed 200" <<< "$out"
grep -qE "left_sink processed [1-9][0-9]+" <<< "$out"

# The installed Python package (lib/python3.X/dist-packages under the prefix) reads a
# recording that the installed vtpipe makes.
site=$(ls -d "$scratch"/prefix/lib/python3*/dist-packages)
cat > "$scratch/record.yaml" <<YAML
name: install_record
clock: simulated
stages:
  left_array: {kind: TactileSim, params: {rows: 8, cols: 8, pitch_m: 0.005, rate_hz: 100}}
  sink: {kind: FrameSink}
connections:
  - {from: left_array.frames, to: sink.frames}
record: {path: $scratch/frames.vtlog, streams: [left_array.frames]}
YAML
"$scratch/prefix/bin/vtpipe" run "$scratch/record.yaml" --duration 1 > /dev/null
py_out=$(cd "$scratch" && PYTHONPATH="$site" /usr/bin/python3 -c "
import vtpipe
log = vtpipe.Log('$scratch/frames.vtlog')
print(vtpipe.__file__.startswith('$site'), log.stream('left_array.frames').count)")
echo "python: $py_out"
[ "$py_out" = "True 100" ]

# examples/subscriber (the subscriber API, vtp::dds::Subscriber) against a running
# `vtpipe run` of the installed binary that publishes contact sets, on a domain of its own.
cmake -S "$source_dir/examples/subscriber" -B "$scratch/subscriber" -G Ninja \
  -DCMAKE_PREFIX_PATH="$scratch/prefix" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$scratch/subscriber" > /dev/null
export VTP_DDS_DOMAIN=$(( 20 + $$ % 200 ))
topic="vtp_install_test/$$/contacts"
"$scratch/prefix/bin/vtpipe" run "$source_dir/tests/install/publish_contacts.yaml" \
  --duration 60 --set "contacts_out.topic=$topic" > "$scratch/graph.log" 2>&1 &
graph_pid=$!
trap 'kill "$graph_pid" 2> /dev/null || true; rm -rf "$scratch"' EXIT
sub_out=$("$scratch/subscriber/contact_subscriber" "$topic" 200 40) || {
  echo "contact_subscriber got too few samples:"; echo "$sub_out"; cat "$scratch/graph.log"; exit 1; }
kill -INT "$graph_pid"
wait "$graph_pid" || { echo "vtpipe run exited $?:"; cat "$scratch/graph.log"; exit 1; }
echo "$sub_out" | tail -n 3
# 200 samples, each from the graph's contact stage; the sphere presses within the first
# half second, so some of them hold a contact with a positive force.
lines=$(grep -c '^contact set seq [0-9]* from left_contacts.contacts: sensor' <<< "$sub_out" || true)
touching=$(grep -E ', [1-9] contacts, force ' <<< "$sub_out" | grep -vcE 'force 0\.000 N' || true)
echo "contact_subscriber: $lines samples from left_contacts.contacts, $touching with force"
[ "$lines" -eq 200 ] && [ "$touching" -gt 0 ]
