#!/usr/bin/env bash
# Runs clang-tidy (the project's .clang-tidy) on trimo's C++ files and
# fails if it warns about any of them.
#   scripts/tidy.sh                 the .cc files changed in the last
#                                   TRIMO_TIDY_COMMITS commits (default 4, as
#                                   CI runs it: 10-20 s a file; give the
#                                   length of a longer series before pushing it)
#   scripts/tidy.sh --all           every .cc file
#   scripts/tidy.sh FILE...         those files
# Configures build-tidy/ for its compile commands (one per file, every
# test included, whatever the builds leave out) and generates the protobuf
# header the files include; compiles nothing else.
set -euo pipefail
cd "$(dirname "$0")/.."

case "${1:-}" in
  -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
esac
cmake -S . -B build-tidy -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DTRIMO_BUILD_UNIT_TESTS=ON -DCMAKE_UNITY_BUILD=OFF > /dev/null
cmake --build build-tidy --target src/trimo/protocol/trimo.pb.h > /dev/null
if [ "${1:-}" = "--all" ]; then
  mapfile -t files < <(git ls-files 'src/*.cc' 'benchmark/*.cc')
elif [ $# -gt 0 ]; then
  files=("$@")
else
  commits="${TRIMO_TIDY_COMMITS:-4}"
  total=$(git rev-list --count HEAD)
  [ "$commits" -ge "$total" ] && commits=$((total - 1))
  mapfile -t files < <(git diff --name-only --diff-filter=d "HEAD~$commits" -- \
    'src/*.cc' 'benchmark/*.cc' | grep -v '_fuzzer\.cc$' || true)
fi
if [ ${#files[@]} -eq 0 ]; then
  echo "tidy: no C++ files to check"
  exit 0
fi
echo "tidy: ${#files[@]} files"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
printf '%s\n' "${files[@]}" |
  xargs -P "${TRIMO_JOBS:-2}" -n 1 clang-tidy -p build-tidy --quiet > "$out" 2>/dev/null || true
# Only what is reported in trimo's own files counts.
if grep -E "^$PWD/(src|eval|benchmark)/.*(warning|error):" "$out" | sort -u; then
  echo "tidy: clang-tidy found the problems above" >&2
  exit 1
fi
echo "tidy: clean"
