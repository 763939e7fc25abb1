#!/usr/bin/env bash
# The episode program and the sweep load no image or video encoder at start-up (OpenCV's imgcodecs
# and videoio bring some 220 libraries; the report layer opens them in its codec module when a
# picture is written), and a run that writes pictures still gets them: the snapshots are PNGs.
#   startup_libraries_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for prog in "$build/experiments/armscye-dress" "$build/tools/armscye-sweep"; do
  if ldd "$prog" | grep -E 'libopencv_(imgcodecs|videoio)'; then
    echo "$prog loads an encoder library at start-up (above)"
    exit 1
  fi
done
"$build/experiments/armscye-dress" --render snapshots --no-geometry --quiet --out "$tmp/out" \
  --set limits.duration_s=0.05 --set garment.nodes=400 >"$tmp/log" 2>&1 || {
  cat "$tmp/log"
  exit 1
}
for f in start.png end.png; do
  head -c 8 "$tmp/out/$f" | od -An -c | grep -q 'P   N   G' || {
    echo "$tmp/out/$f is not a PNG"
    exit 1
  }
done
echo "startup libraries: no encoder at start-up, pictures written through the module"
