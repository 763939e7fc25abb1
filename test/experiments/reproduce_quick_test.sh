#!/usr/bin/env bash
# armscye-reproduce --quick into a fresh folder: every experiment must leave its results.json and
# report.md, each saying it is a smoke test, and the combined report must set our numbers next to
# the paper's.
#   reproduce_quick_test.sh <armscye-reproduce> <output folder> [more options]
set -euo pipefail
bin="$1"
out="$2"
shift 2
rm -rf "$out"
mkdir -p "$out"
start=$(date +%s)
"$bin" --quick --out "$out" "$@"
echo "armscye-reproduce --quick took $(($(date +%s) - start)) s"
status=0
for e in elbow-angle posture interactive tpgmm coordination; do
  for f in results.json report.md; do
    if [[ ! -s "$out/$e/$f" ]]; then
      echo "missing $out/$e/$f"
      status=1
    fi
  done
done
for f in results.json report.md; do
  if [[ ! -s "$out/$f" ]]; then
    echo "missing $out/$f"
    status=1
  fi
done
# A quick run says, in every report, that its rates are not the full run's.
for f in "$out"/*/report.md "$out/report.md"; do
  if [[ -s "$f" ]] && ! grep -q "SMOKE TEST (--quick)" "$f"; then
    echo "$f does not say it is a smoke test"
    status=1
  fi
done
# The tables name what they tabulate: no index columns, no -999 sentinels.
header_is() {  # header_is FILE EXPECTED_HEADER_PREFIX
  if ! head -n 1 "$1" | grep -q "^$2"; then
    echo "$1: header '$(head -n 1 "$1")' does not start with '$2'"
    status=1
  fi
}
header_is "$out/elbow-angle/strategies.csv" "psi_deg,strategy,"
header_is "$out/interactive/cells.csv" "human_mode,garment,arm,"
header_is "$out/tpgmm/methods.csv" "method,"
header_is "$out/tpgmm/cells.csv" "psi_deg,arm,method,"
header_is "$out/coordination/cells.csv" "garment,arm,psi_deg,condition,"
if grep -q -- "-999\|_index" "$out"/*/*.csv; then
  echo "an index column or a -999 sentinel in: $(grep -l -- "-999\|_index" "$out"/*/*.csv)"
  status=1
fi
if ! grep -q "^[0-9.]*,inner," "$out/elbow-angle/strategies.csv"; then
  echo "strategies.csv names no inner strategy"
  status=1
fi
# Every experiment that runs episodes reports the peak forces on the person, per condition.
for e in elbow-angle interactive tpgmm coordination; do
  if [[ -s "$out/$e/report.md" ]] && ! grep -q "peak forces on the person" "$out/$e/report.md"; then
    echo "$out/$e/report.md has no safety section"
    status=1
  fi
  if [[ -s "$out/$e/results.json" ]] && ! grep -q '"safety": {' "$out/$e/results.json"; then
    echo "$out/$e/results.json has no safety distribution"
    status=1
  fi
done
if [[ $status -eq 0 ]] && ! grep -q "paper" "$out/report.md"; then
  echo "$out/report.md does not show the paper's figures"
  status=1
fi
exit $status
