#!/usr/bin/env bash
# tools/check_layers.sh passes on this checkout and fails on trees with an upward include or a
# forbidden library.
set -euo pipefail
check=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

bash "$check" "$src"

mkdir -p "$tmp/up/engine/sim" "$tmp/up/engine/episode"
printf '#pragma once\n' >"$tmp/up/engine/episode/episode.hpp"
printf '#include "engine/episode/episode.hpp"\n' >"$tmp/up/engine/sim/cloth.cpp"
if out=$(bash "$check" "$tmp/up"); then
  echo "an upward include passed"; exit 1
fi
grep -q 'engine/sim/cloth.cpp:1: engine/sim includes engine/episode/episode.hpp' <<<"$out"

# the simulator runs no child processes: engine/batch is for the studies floor and up
mkdir -p "$tmp/pool/engine/sim" "$tmp/pool/engine/batch"
printf '#pragma once\n' >"$tmp/pool/engine/batch/process_pool.hpp"
printf '#include "engine/batch/process_pool.hpp"\n' >"$tmp/pool/engine/sim/calibrate.cpp"
if out=$(bash "$check" "$tmp/pool"); then
  echo "engine/batch in engine/sim passed"; exit 1
fi
grep -q 'engine/sim/calibrate.cpp:1: engine/sim includes engine/batch/process_pool.hpp' <<<"$out"

mkdir -p "$tmp/lib/controllers"
printf '#include <opencv2/core.hpp>\n' >"$tmp/lib/controllers/model.hpp"
if bash "$check" "$tmp/lib"; then
  echo "OpenCV in controllers/ passed"; exit 1
fi

mkdir -p "$tmp/ok/engine/report" "$tmp/ok/engine/io"
printf '#pragma once\n' >"$tmp/ok/engine/io/csv.hpp"
printf '#include "engine/io/csv.hpp"\n#include <opencv2/core.hpp>\n' >"$tmp/ok/engine/report/a.cpp"
bash "$check" "$tmp/ok"
echo "check_layers_test: passed"
