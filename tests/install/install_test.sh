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
