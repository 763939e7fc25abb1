#!/usr/bin/env bash
# armscye-coordination refuses bad options with exit 2 and a message naming the option, before
# it runs any episode or writes any output.
#   coordination_input_test.sh <armscye-coordination>
set -euo pipefail
bin="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
expect() {  # expect FRAGMENT ARGS...
  local fragment="$1"
  shift
  set +e
  "$bin" --out "$tmp/out" "$@" >"$tmp/log" 2>&1
  local rc=$?
  set -e
  if [ "$rc" != 2 ]; then
    echo "expected exit 2, got $rc for: $*"; cat "$tmp/log"; exit 1
  fi
  grep -q -- "$fragment" "$tmp/log" || { echo "no '$fragment' in:"; cat "$tmp/log"; exit 1; }
  [ ! -e "$tmp/out/results.json" ] || { echo "results.json written for: $*"; exit 1; }
}
expect "--psi-step" --psi-step 0
expect "--psi-step" --psi-max 200
expect "--psi-cap" --psi-cap 180
expect "--gate-psi" --gate-psi -3
expect "unknown garment preset 'silk'" --garments long_rigid_sleeve,silk
expect "unknown arm preset 'giant'" --arms giant
expect "--trials" --trials -1
expect "--reuse: expected an earlier run's folder other than --out" --reuse "$tmp/out"
mkdir -p "$tmp/empty"
expect "results.json: cannot read" --reuse "$tmp/empty"
echo "coordination_input_test: passed"
