#!/usr/bin/env bash
# Installs what trimo needs, builds it, and runs every test:
#   1. the unit and end-to-end tests (ctest) on the release build,
#   2. clang-tidy on the C++ files changed in the last 8 commits
#      (scripts/tidy.sh; TRIMO_TIDY_COMMITS to change),
#   3. the Debian package: built, installed with apt-get, its trimo run from
#      an empty folder, removed (scripts/package-test.sh),
#   4. the decoder's libFuzzer target for a bounded time (TRIMO_FUZZ_SECONDS,
#      default 60),
#   5. the same tests again under AddressSanitizer + UndefinedBehaviorSanitizer.
#   scripts/test.sh --quick  runs only step 1.
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0
case "${1:-}" in
  "") ;;
  --quick) quick=1 ;;
  -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
  *) echo "test.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
esac

jobs="${TRIMO_JOBS:-2}"
start=$(date +%s)
bash scripts/install-deps.sh

echo "== release build and tests"
bash scripts/build.sh
ctest --test-dir build -j "$jobs" --output-on-failure
echo "release build and tests: $(( $(date +%s) - start )) s"
[ "$quick" -eq 1 ] && exit 0

echo "== clang-tidy"
bash scripts/tidy.sh

echo "== the Debian package"
bash scripts/package-test.sh build

echo "== fuzzing the frame decoder"
bash scripts/build.sh --fuzz
corpus=$(mktemp -d)
build-fuzz/src/trimo/protocol/trimo_frame_decoder_fuzzer \
  -max_total_time="${TRIMO_FUZZ_SECONDS:-60}" -rss_limit_mb=2048 \
  -print_final_stats=1 "$corpus" 2>&1 | tail -n 12
rm -rf "$corpus"
echo "fuzzing: done, no crash"

echo "== sanitizer build and tests"
bash scripts/build.sh --sanitize
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan -j "$jobs" --output-on-failure
echo "all test stages: $(( $(date +%s) - start )) s"
