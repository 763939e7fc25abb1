#!/usr/bin/env bash
# armscye-reproduce --quick into a fresh folder: every experiment must leave its results.json and
# report.md, and the combined report must set our numbers next to the paper's.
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
for e in elbow-angle posture interactive tpgmm; do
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
if [[ $status -eq 0 ]] && ! grep -q "paper" "$out/report.md"; then
  echo "$out/report.md does not show the paper's figures"
  status=1
fi
exit $status
