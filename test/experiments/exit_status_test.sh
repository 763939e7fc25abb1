#!/usr/bin/env bash
# armscye-dress tells its caller (a sweep, a script) why it did not run: exit 2 for a scenario
# that does not validate, exit 3 for a valid one whose scene cannot be built; neither writes
# results.json.
#   exit_status_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
bin=$(cd "$1" && pwd)/experiments/armscye-dress
src=$(cd "$2" && pwd)
policy="policy: {type: dressing-coordinate, file: $src/assets/policies/dressing_coordinate.json}"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
expect() {  # expect STATUS FRAGMENT SCENARIO_TEXT
  printf '%s\n' "$3" >"$tmp/s.yaml"
  set +e
  "$bin" --scenario "$tmp/s.yaml" --out "$tmp/out" --render none --quiet >"$tmp/log" 2>&1
  local rc=$?
  set -e
  if [ "$rc" != "$1" ]; then
    echo "expected exit $1, got $rc for: $3"; cat "$tmp/log"; exit 1
  fi
  grep -q -- "$2" "$tmp/log" || { echo "no '$2' in:"; cat "$tmp/log"; exit 1; }
  [ ! -e "$tmp/out/results.json" ] || { echo "results.json written for: $3"; exit 1; }
}
expect 2 "posture.elbow_angel_deg: unknown key" "posture: {elbow_angel_deg: 90}"
expect 2 "limits.duration_s: expected a number" "$policy
limits: {duration_s: long}"
# a grasp radius of 1 mm holds no node of the armscye ring: valid, but nothing to grasp
expect 3 "no armscye node within grasp_radius" "$policy
garment: {nodes: 450}
grasp: {radius_m: 0.001}"
echo "exit_status_test: passed"
