#!/usr/bin/env bash
# Runs clang-tidy (the project's .clang-tidy) on trimo's C++ files and
# fails if it warns about any of them.
#   scripts/tidy.sh            every .cc file (as CI runs it), except those
#                              whose inputs clang-tidy has found clean before:
#                              tools/tidy-clean.txt (tools/tidy_cache.py)
#   scripts/tidy.sh --record   the same, then, if clean, records every file's
#                              inputs in tools/tidy-clean.txt (commit it)
#   scripts/tidy.sh --all      every .cc file, whatever the record says
#                              (5-25 s a file; --all --record records too)
#   scripts/tidy.sh FILE...    those files
# Configures build-tidy/ for its compile commands (one per file, every
# test and fuzz target included, whatever the builds leave out) and
# generates the protobuf header the files include; compiles nothing else.
set -euo pipefail
cd "$(dirname "$0")/.."

all=0
record=0
files=()
for arg in "$@"; do
  case "$arg" in
    -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
    --all) all=1 ;;
    --record) record=1 ;;
    -*) echo "tidy: unknown option '$arg' (see --help)" >&2; exit 2 ;;
    *) files+=("$arg") ;;
  esac
done
if [ ${#files[@]} -gt 0 ] && [ "$record" -eq 1 ]; then
  echo "tidy: --record is for every file, not for FILE..." >&2
  exit 2
fi
cmake -S . -B build-tidy -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DTRIMO_BUILD_UNIT_TESTS=ON -DCMAKE_UNITY_BUILD=OFF -DTRIMO_TIDY=ON > /dev/null
cmake --build build-tidy --target src/trimo/protocol/trimo.pb.h > /dev/null

record_file=tools/tidy-clean.txt
keys=$(mktemp)
out=$(mktemp)
trap 'rm -f "$keys" "$out"' EXIT
if [ ${#files[@]} -eq 0 ]; then
  mapfile -t every < <(git ls-files 'src/*.cc' 'benchmark/*.cc')
  python3 tools/tidy_cache.py keys build-tidy "${every[@]}" > "$keys"
  if [ "$all" -eq 1 ] || [ ! -f "$record_file" ]; then
    files=("${every[@]}")
  else
    mapfile -t files < <(grep -v -x -F -f "$record_file" "$keys" | cut -d' ' -f2 || true)
    echo "tidy: ${#every[@]} files, $((${#every[@]} - ${#files[@]})) found clean before with the same inputs ($record_file)"
  fi
fi
if [ ${#files[@]} -gt 0 ]; then
  echo "tidy: ${#files[@]} files to check"
  printf '%s\n' "${files[@]}" |
    xargs -P "${TRIMO_JOBS:-2}" -n 1 clang-tidy -p build-tidy --quiet > "$out" 2>/dev/null || true
  # Only what is reported in trimo's own files counts.
  if grep -E "^$PWD/(src|benchmark)/.*(warning|error):" "$out" | sort -u; then
    echo "tidy: clang-tidy found the problems above" >&2
    exit 1
  fi
fi
if [ "$record" -eq 1 ]; then
  sort -k2 "$keys" > "$record_file"
  echo "tidy: recorded $(wc -l < "$record_file") clean files in $record_file"
fi
echo "tidy: clean"
