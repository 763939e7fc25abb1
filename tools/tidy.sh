#!/usr/bin/env bash
# clang-tidy (checks in .clang-tidy) over the project's code; exits non-zero on any finding.
#   tools/tidy.sh              the project's code and its tests: controllers/, engine/,
#                              experiments/, tools/cli/, test/ (committed files; about 20 min
#                              on 2 cores)
#   tools/tidy.sh --code       the project's code without the tests (what CI runs: the tests
#                              would add about 10 min to CI's 30-minute budget)
#   tools/tidy.sh FILE...      just these files
# Uses build-tidy/compile_commands.json (configured here; nothing is compiled).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
((jobs > 2)) || jobs=2
cmake -S . -B build-tidy -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
  -DARMSCYE_BUILD_BENCHMARKS=OFF >/dev/null
# Files not committed yet are never in the lists. (Benchmarks and fuzz targets are not in
# build-tidy's compile database: they are built only with their options on.)
code=('controllers/*.cpp' 'engine/*/*.cpp' 'experiments/*.cpp' 'tools/cli/*.cpp')
if [ "${1:-}" = --code ]; then
  mapfile -t files < <(git ls-files -- "${code[@]}")
elif (($#)); then
  files=("$@")
else
  mapfile -t files < <(git ls-files -- "${code[@]}" 'test/*.cpp' | grep -v '^test/consumer/')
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
