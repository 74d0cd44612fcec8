#!/usr/bin/env bash
# Installs what trimo needs, builds it, and runs every test:
#   1. the end-to-end tests and the evaluations' (ctest) on the release
#      build (a unity build; its unit tests run in step 4, under the
#      sanitizers: each test runs once where it tells most),
#   2. clang-tidy on every C++ file, but for those whose inputs (the
#      file, the trimo headers it includes, its flags, the configuration,
#      clang-tidy's version) it found clean before: tools/tidy-clean.txt,
#      written by scripts/tidy.sh --record,
#   3. the libFuzzer targets (the wire's frame decoder, every file reader,
#      the viewer's HTTP requests) for a bounded time (TRIMO_FUZZ_SECONDS,
#      default 90 in all), and beside it the Debian package: built, installed with
#      apt-get, its trimo run from an empty folder, removed
#      (scripts/package-test.sh),
#   4. the unit tests and the end-to-end tests again under
#      AddressSanitizer + UndefinedBehaviorSanitizer (all but the
#      evaluations', which that build leaves out).
#   scripts/test.sh --quick  runs only step 1, with the unit tests in it
#                            (one object per file: quick to rebuild).
set -euo pipefail
cd "$(dirname "$0")/.."

quick=0
case "${1:-}" in
  "") ;;
  --quick) quick=1 ;;
  -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
  *) echo "test.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
esac

jobs="${TRIMO_JOBS:-2}"
start=$(date +%s)
stage_start=$start
# Prints how long the stage took, and the whole script so far.
stage_done() {
  local now
  now=$(date +%s)
  echo "$1: $((now - stage_start)) s (all stages so far: $((now - start)) s)"
  stage_start=$now
}
bash scripts/install-deps.sh
stage_done "installing what trimo needs"

echo "== release build and tests"
if [ "$quick" -eq 1 ]; then
  TRIMO_UNIT_TESTS=ON TRIMO_UNITY=OFF bash scripts/build.sh
else
  TRIMO_UNIT_TESTS=OFF TRIMO_UNITY=ON bash scripts/build.sh
fi
ctest --test-dir build -j "$jobs" --output-on-failure
stage_done "release build and tests"
[ "$quick" -eq 1 ] && exit 0

echo "== clang-tidy"
bash scripts/tidy.sh
stage_done "clang-tidy"

echo "== fuzzing the wire, every file reader and the viewer's requests, and the Debian package beside it"
# The fuzzers run one after another on one core, each from its corpus in
# fuzz/corpus (kept read-only: what they find goes to a scratch folder);
# the package test (cpack, apt-get, a 5 s demo) mostly waits on the disk
# and the network on loopback.
bash scripts/build.sh --fuzz
fuzz_dir=$(mktemp -d)
fuzz_seconds="${TRIMO_FUZZ_SECONDS:-90}"
(
  set -e
  for target in protocol/trimo_frame_decoder_fuzzer:frames:3 \
                formats/trimo_reader_fuzzer:readers:5 net/trimo_http_request_fuzzer:http:1; do
    IFS=: read -r binary corpus share <<< "$target"
    mkdir -p "$fuzz_dir/$corpus"
    echo "fuzzing $binary for $((fuzz_seconds * share / 9)) s" >> "$fuzz_dir.log"
    "build-fuzz/src/trimo/$binary" -max_total_time=$((fuzz_seconds * share / 9)) \
      -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
      "$fuzz_dir/$corpus" "fuzz/corpus/$corpus" >> "$fuzz_dir.log" 2>&1
  done
) &
fuzz_pid=$!
trap 'kill "$fuzz_pid" 2> /dev/null || true' EXIT
bash scripts/package-test.sh build
if ! wait "$fuzz_pid"; then
  tail -n 40 "$fuzz_dir.log" >&2
  echo "fuzzing: a fuzz target crashed, hung or ran out of memory (above)" >&2
  exit 1
fi
trap - EXIT
grep -E "^fuzzing|stat::number_of_executed_units|stat::peak_rss_mb" "$fuzz_dir.log"
rm -rf "$fuzz_dir" "$fuzz_dir.log"
echo "fuzzing: done, no crash"
stage_done "fuzzing and the package"

echo "== sanitizer build and tests"
bash scripts/build.sh --sanitize
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --test-dir build-asan -j "$jobs" --output-on-failure
stage_done "sanitizer build and tests"
