#!/bin/sh
# Installs the packages of tests/view/node (package-lock.json, exact versions) with
# `npm ci`, only when node_modules is missing or older than package-lock.json.
# scripts/setup calls it; safe to run again.
set -eu
cd "$(dirname "$0")"
stamp=node_modules/.package-lock.json  # npm writes it on every install
if [ -f "$stamp" ] && [ ! package-lock.json -nt "$stamp" ]; then
  echo "tests/view/node: node_modules up to date (npm ci not needed)"
  exit 0
fi
if ! command -v npm >/dev/null 2>&1; then
  echo "tests/view/node: npm not found; install Debian's nodejs (it brings npm; Debian's npm package conflicts with it)" >&2
  exit 1
fi
if [ -d node_modules ]; then why="older than package-lock.json"; else why="missing"; fi
echo "tests/view/node: node_modules $why: npm ci --no-audit --no-fund"
npm ci --no-audit --no-fund
touch "$stamp"
