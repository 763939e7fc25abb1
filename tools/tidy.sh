#!/usr/bin/env bash
# clang-tidy (checks in .clang-tidy) over the project's code; exits non-zero on any finding.
#   tools/tidy.sh              the project's code: controllers/, engine/, experiments/,
#                              tools/cli/ (not the tests), committed files only
#   tools/tidy.sh --all        every committed .cpp of the project (several minutes on 2 cores)
#   tools/tidy.sh FILE...      just these files
# Uses build-tidy/compile_commands.json (configured here; nothing is compiled).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
((jobs > 2)) || jobs=2
cmake -S . -B build-tidy -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
  -DARMSCYE_BUILD_BENCHMARKS=OFF >/dev/null
if [ "${1:-}" = --all ]; then
  mapfile -t files < <(git ls-files -- '*.cpp' | grep -v '^test/consumer/')
elif (($#)); then
  files=("$@")
else
  # Files not committed yet are never in the list.
  mapfile -t files < <(git ls-files -- 'controllers/*.cpp' 'engine/*/*.cpp' 'experiments/*.cpp' \
    'tools/cli/*.cpp')
fi
((${#files[@]})) || exit 0
# run-clang-tidy takes regular expressions; anchor each file so only these are checked.
regex=()
for f in "${files[@]}"; do
  regex+=("$(realpath "$f" | sed 's/[.+]/\\&/g')\$")
done
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
# run-clang-tidy always asks for colour; strip it so the log can be searched.
run-clang-tidy-14 -quiet -p build-tidy -j "$jobs" "${regex[@]}" 2>&1 |
  sed 's/\x1b\[[0-9;]*m//g' >"$log" || status=$?
# Print the findings (not the per-file command lines and "N warnings generated" chatter).
grep -E 'warning:|error:|note:|^ ' "$log" | grep -v 'warnings generated' || true
if ((status != 0)) || grep -qE '(warning|error):' "$log"; then
  echo "clang-tidy: findings in ${#files[@]} files (see above)" >&2
  exit 1
fi
echo "clang-tidy: ${#files[@]} files, no findings"
