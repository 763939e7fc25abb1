#!/usr/bin/env bash
# armscye set-up and entry point.
#   tools/setup.sh main   install what is missing, build, run the main job (default scenario)
#   tools/setup.sh test   install what is missing, build, run the whole test suite
#   tools/setup.sh build  install what is missing and build
#   tools/setup.sh tidy   install what is missing, clang-tidy over the code and the tests
# Idempotent: packages already installed are not touched, build folders are reused.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-build}
jobs=$(nproc)

packages=(build-essential cmake pkg-config git clang clang-format clang-tidy
  libeigen3-dev libbullet-dev libassimp-dev libfcl-dev libopencv-dev libyaml-cpp-dev
  libcli11-dev nlohmann-json3-dev liburdfdom-dev liborocos-kdl-dev
  libgtest-dev libgmock-dev libbenchmark-dev slurm-wlm munge libclang-rt-14-dev lld python3-numpy
  python3-dev pybind11-dev python3-pytest)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "armscye: installing ${missing[*]}"
  if [ "$(id -u)" != 0 ]; then
    echo "armscye: run as root (or install these packages) first" >&2
    exit 1
  fi
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
fi

build() {  # build DIR [cmake args...]
  local dir=$1
  shift
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DARMSCYE_WERROR=ON -DARMSCYE_UNIT_TESTS=ON "$@" \
    >/dev/null
  cmake --build "$dir" -j "$jobs"
}

case "$mode" in
  build)
    build build
    ;;
  main)
    build build
    ./build/experiments/armscye-dress --scenario assets/scenarios/default.yaml --out out/main
    ;;
  test)
    # CI (2 cores, <= 30 min) runs every test once: the unit tests of controllers/ and engine/
    # (physics included) under ASan + UBSan in the clang build, the programs', tools' and
    # Python tests against the Release build users run. Benchmarks are left to
    # `tools/setup.sh build` (which builds the unit tests in Release too), clang-tidy to
    # `tools/setup.sh tidy`.
    build build -DARMSCYE_BUILD_BENCHMARKS=OFF -DARMSCYE_UNIT_TESTS=OFF
    echo "== format check"
    bash tools/format.sh --check
    echo "== programs, tools and Python (Release)"
    ctest --test-dir build --output-on-failure -j "$jobs" --timeout 600
    echo "== fuzzing every loader, then the unit tests under ASan + UBSan"
    # One clang build (build-fuzz, libraries -O1 -g1) serves both: the fuzz targets cover every
    # loader, then the unit tests run against the same instrumented libraries (the tests' own
    # code -O0, see test/CMakeLists.txt). Tests labelled no_sanitize time real processes.
    bash tools/fuzz.sh 15
    mapfile -t san_tests < <(cd test && ls controllers/*_test.cpp engine/*/*_test.cpp |
      sed -E 's|\.cpp$||; s|/|_|g')
    cmake --build build-fuzz -j "$jobs" --target "${san_tests[@]}"
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
      ctest --test-dir build-fuzz --output-on-failure -j "$jobs" --timeout 900 \
      -R "^(controllers|engine)\." -LE no_sanitize
    echo "== installed package consumed by a separate project"
    rm -rf build/install build/consumer
    cmake --install build --prefix build/install >/dev/null
    cmake -S test/consumer -B build/consumer -DCMAKE_PREFIX_PATH="$PWD/build/install" >/dev/null
    cmake --build build/consumer -j "$jobs"
    ./build/consumer/armscye-consumer
    bash test/consumer/installed_programs_test.sh build/install
    if [ -d build/install/lib/python3/dist-packages/armscye ]; then
      echo "== installed Python package imports"
      PYTHONPATH="$PWD/build/install/lib/python3/dist-packages" /usr/bin/python3 -c \
        "import armscye; print('armscye', armscye.scenario(armscye.default_scenario_dict()).source)"
    fi
    echo "== all checks passed"
    ;;
  tidy)
    # clang-tidy over the code and the tests (about 20 min on 2 cores): run before a change
    # lands; it does not fit CI's 30 minutes beside the builds, the suite and the fuzzers.
    bash tools/tidy.sh
    ;;
  *)
    echo "usage: tools/setup.sh main|test|build|tidy" >&2
    exit 2
    ;;
esac
