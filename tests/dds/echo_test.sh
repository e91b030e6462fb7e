#!/usr/bin/env bash
# `vtpipe echo` and `vtpipe topics` against a `vtpipe run` in another process that
# publishes contact sets (tests/install/publish_contacts.yaml), on a domain of its own.
set -euo pipefail
vtpipe=$1
source_dir=$2
scratch=$(mktemp -d)
export VTP_DDS_DOMAIN=$(( 1 + $$ % 230 ))
topic="vtp_echo_test/$$/contacts"
"$vtpipe" run "$source_dir/tests/install/publish_contacts.yaml" --duration 60 \
  --set "contacts_out.topic=$topic" > "$scratch/graph.log" 2>&1 &
graph_pid=$!
trap 'kill "$graph_pid" 2> /dev/null || true; rm -rf "$scratch"' EXIT

# The type comes from discovery; 5 samples as protobuf JSON, one a line.
json=$(timeout 60 "$vtpipe" echo "$topic" --json --count 5 --wait 30)
echo "$json"
[ "$(grep -c '^{"header":{.*"source":"left_contacts.contacts"' <<< "$json")" -eq 5 ]
# Text format with the type given.
text=$(timeout 60 "$vtpipe" echo "$topic" --type ContactSet --count 3)
[ "$(grep -c '^header {.*source: "left_contacts.contacts"' <<< "$text")" -eq 3 ]
# topics lists it with its DDS type and one writer.
topics=$(timeout 60 "$vtpipe" topics --wait 8)
echo "$topics"
grep -qE "^$topic +vtp::ContactSet +1 " <<< "$topics"
# An unknown type is a usage error naming the known ones.
if "$vtpipe" echo "$topic" --type Banana --count 1 2> "$scratch/err"; then exit 1; fi
grep -q "ContactSet" "$scratch/err"
kill -INT "$graph_pid"
wait "$graph_pid" || { echo "vtpipe run exited $?:"; cat "$scratch/graph.log"; exit 1; }
