#!/usr/bin/env bash
# libFuzzer targets of the loaders (test/fuzz) under ASan + UBSan + LeakSanitizer.
#   tools/fuzz.sh [SECONDS]   build build-fuzz (clang), run each target SECONDS (default 30) on a
#                             copy of its seed corpus, then each regression input once
# Exits non-zero on any finding: a crash, a sanitizer report, a leak, an uncaught exception of
# an undocumented type, an input running over 10 s or 2 GB. The failing input is kept and its
# path printed; add it to test/fuzz/regressions/<loader>/ once fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
jobs=$(nproc)
((jobs <= 2)) || jobs=2  # two fuzzers at a time: the budget is per target, not per core
# -O1 -g1 keeps the build short while reports keep line numbers; only the fuzz targets are built
# here (CI builds the controllers and I/O tests in the same folder). fuzzer-no-link instruments
# the libraries for coverage.
# lld links an instrumented test or fuzzer in a fifth of GNU ld's time (0.7 s against 3.4 s for
# one engine test); used where it is installed (tools/setup.sh installs it).
linker=()
if command -v ld.lld >/dev/null; then
  linker=(-DCMAKE_EXE_LINKER_FLAGS=-fuse-ld=lld -DCMAKE_SHARED_LINKER_FLAGS=-fuse-ld=lld)
fi
cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link" \
  -DARMSCYE_SANITIZE=ON -DARMSCYE_WERROR=ON -DARMSCYE_BUILD_FUZZERS=ON \
  -DARMSCYE_BUILD_TESTS=ON -DARMSCYE_BUILD_BENCHMARKS=OFF "${linker[@]}" >/dev/null
cmake --build build-fuzz -j "$jobs" --target armscye_fuzzers

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Leaks inside system libraries we cannot fix (each entry names its finding).
export LSAN_OPTIONS=suppressions=$PWD/test/fuzz/lsan.supp:print_suppressions=0
flags=(-timeout=10 -rss_limit_mb=2048 -detect_leaks=1 -print_final_stats=0)

mapfile -t targets < <(find build-fuzz/test/fuzz -maxdepth 1 -type f -name '*_fuzz' | sort)
((${#targets[@]})) || { echo "fuzz: no targets built" >&2; exit 1; }

fuzz_one() {  # fuzz_one BINARY: log and artifacts under $work/<loader>/
  local bin=$1 name
  name=$(basename "$bin" _fuzz)
  mkdir -p "$work/$name/corpus" "$work/$name/artifacts"
  cp -r "test/fuzz/corpus/$name/." "$work/$name/corpus/"
  local regressions=()
  if [ -d "test/fuzz/regressions/$name" ]; then
    mapfile -t regressions < <(find "test/fuzz/regressions/$name" -type f | sort)
  fi
  local status=0
  # Regression inputs once each, then the time-bounded run on the corpus copy.
  if ((${#regressions[@]})); then
    "$bin" "${flags[@]}" -artifact_prefix="$work/$name/artifacts/" "${regressions[@]}" \
      >"$work/$name/log" 2>&1 || status=$?
  fi
  if ((status == 0)); then
    "$bin" "${flags[@]}" -max_total_time="$seconds" -artifact_prefix="$work/$name/artifacts/" \
      "$work/$name/corpus" >>"$work/$name/log" 2>&1 || status=$?
  fi
  echo "$status" >"$work/$name/status"
}

for bin in "${targets[@]}"; do
  while (($(jobs -rp | wc -l) >= jobs)); do
    wait -n || true
  done
  fuzz_one "$bin" &
done
wait
failed=()
for bin in "${targets[@]}"; do
  name=$(basename "$bin" _fuzz)
  if [ "$(cat "$work/$name/status" 2>/dev/null)" = 0 ]; then
    echo "fuzz: $name: ok ($(grep -oE '#[0-9]+' "$work/$name/log" | tail -1 | tr -d '#') runs)"
  else
    failed+=("$name")
    echo "fuzz: $name: FINDING" >&2
    tail -n 60 "$work/$name/log" >&2
    for a in "$work/$name"/artifacts/*; do
      [ -e "$a" ] || continue
      mkdir -p build-fuzz/findings/"$name"
      cp "$a" build-fuzz/findings/"$name"/
      echo "fuzz: input kept as build-fuzz/findings/$name/$(basename "$a")" >&2
    done
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: findings in: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: ${#targets[@]} targets, ${seconds} s each, no findings"
