#!/usr/bin/env bash
# Configures and builds trimo.
#   scripts/build.sh            Release build in build/
#   scripts/build.sh --sanitize AddressSanitizer + UBSan build in build-asan/
#   scripts/build.sh --fuzz     libFuzzer targets (clang) in build-fuzz/
# The release build takes two settings from the environment (what
# scripts/test.sh sets for CI): TRIMO_UNIT_TESTS=OFF leaves the unit tests
# out (the sanitizer build runs them), TRIMO_UNITY=ON compiles each
# library's files as one.
set -euo pipefail
cd "$(dirname "$0")/.."

mode=release
case "${1:-}" in
  "") ;;
  --sanitize) mode=sanitize ;;
  --fuzz) mode=fuzz ;;
  -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
  *) echo "build.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
esac

jobs="${TRIMO_JOBS:-2}"
# Paths relative to the checkout, so ccache serves another clone of it too.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
case "$mode" in
  release)
    # Release: without debug information the build takes half the time
    # (docs/measurements.md); the standard build type users build.
    cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DTRIMO_WERROR=ON \
      -DTRIMO_BUILD_UNIT_TESTS="${TRIMO_UNIT_TESTS:-ON}" \
      -DCMAKE_UNITY_BUILD="${TRIMO_UNITY:-OFF}"
    cmake --build build -j "$jobs"
    ;;
  sanitize)
    # -O1 with line tables only: a third of the time of -O2 -g on 2 cores
    # (docs/measurements.md), the tests as long, and stack traces keep
    # their file:line. Without the benchmarks and the evaluations (offline
    # tables over the simulator, whose code the unit tests cover): what
    # reads files and the network, fuses and calibrates is all here. A
    # unity build (each library's files compiled as one): two thirds of the
    # time on 2 cores (docs/measurements.md).
    cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTRIMO_WERROR=ON \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
      -DTRIMO_SANITIZE=ON -DTRIMO_BUILD_BENCHMARKS=OFF -DTRIMO_BUILD_EVALS=OFF \
      -DCMAKE_UNITY_BUILD=ON
    cmake --build build-asan -j "$jobs"
    ;;
  fuzz)
    # A unity build: the readers' libraries compile in half the time. -O1
    # with line tables, as the sanitizer build: 130 s against 157 s for
    # -O2 -g from scratch, for 17 % fewer inputs a second
    # (docs/measurements.md).
    CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTRIMO_WERROR=ON \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
      -DTRIMO_FUZZ=ON -DTRIMO_BUILD_TESTS=OFF -DTRIMO_BUILD_BENCHMARKS=OFF \
      -DTRIMO_BUILD_EVALS=OFF -DCMAKE_UNITY_BUILD=ON
    cmake --build build-fuzz -j "$jobs" --target trimo_frame_decoder_fuzzer \
      trimo_reader_fuzzer trimo_http_request_fuzzer
    ;;
esac
