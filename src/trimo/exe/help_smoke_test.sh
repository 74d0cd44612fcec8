#!/usr/bin/env bash
# Runs `trimo --help`, `trimo --version` and `--help` of every subcommand
# that `trimo --help` lists; each must exit 0 and print a usage line.
set -euo pipefail
trimo="$1"

# Checked from variables, not through pipes: with pipefail, grep -q
# leaving early could fail the writer of a long text.
version=$("$trimo" --version)
grep -q '^trimo [0-9]' <<< "$version"
top=$("$trimo" --help)
grep -q 'Usage:' <<< "$top"
subcommands=$(echo "$top" | awk '/^Subcommands:|^SUBCOMMANDS:/{on=1; next} on && NF {print $1}')
if [ -z "$subcommands" ]; then
  echo "no subcommands listed in trimo --help" >&2
  exit 1
fi
for sub in $subcommands; do
  out=$("$trimo" "$sub" --help) || { echo "trimo $sub --help failed" >&2; exit 1; }
  grep -q 'Usage:' <<< "$out" || {
    echo "trimo $sub --help printed no usage; it printed:" >&2; echo "$out" >&2; exit 1; }
  echo "ok: trimo $sub --help"
  # One level down (trimo eval solver ...).
  nested=$(echo "$out" | awk '/^Subcommands:|^SUBCOMMANDS:/{on=1; next} on && NF {print $1}')
  for inner in $nested; do
    inner_out=$("$trimo" "$sub" "$inner" --help) &&
      grep -q 'Usage:' <<< "$inner_out" || {
      echo "trimo $sub $inner --help failed; it printed:" >&2; echo "$inner_out" >&2; exit 1; }
    echo "ok: trimo $sub $inner --help"
  done
done
# A bad option is an error (exit non-zero) with a message, not a crash.
if "$trimo" info --no-such-option >/dev/null 2>&1; then
  echo "trimo accepted an unknown option" >&2
  exit 1
fi
# A waving limit shorter than the waving: exit 2, both options named.
set +e
limit_out=$("$trimo" calibrate --port 0 --token t --seconds 10 --max-seconds 5 2>&1)
limit_rc=$?
set -e
if [ "$limit_rc" -ne 2 ] || [[ "$limit_out" != *"--max-seconds 5 is shorter than --seconds 10"* ]]; then
  echo "calibrate --max-seconds 5 --seconds 10: exit $limit_rc, printed: $limit_out" >&2
  exit 1
fi
# A folder where a file is expected: exit 2 and a message that says so,
# from every command that reads one.
folder=$(mktemp -d)
trap 'rm -rf "$folder"' EXIT
readers=("info $folder" "export $folder --format csv --out $folder/x.csv"
         "fuse $folder --method trimo --out $folder/y.trec"
         "calibrate $folder --method wand --out $folder/c.json"
         "report $folder --out $folder/r.html")
# The sanitizer build has no evaluations.
if "$trimo" eval --help 2>/dev/null | grep -q realism; then
  readers+=("eval realism $folder")
fi
for args in "${readers[@]}"; do
  set +e
  # shellcheck disable=SC2086
  err=$("$trimo" $args 2>&1 >/dev/null)
  code=$?
  set -e
  if [ "$code" -ne 2 ] || ! grep -q "is a folder, not a file" <<< "$err"; then
    echo "trimo $args: exit $code, said: $err" >&2
    exit 1
  fi
  echo "ok: trimo ${args%% *} refuses a folder"
done
# Bytes of a bad file in an error message reach the terminal escaped.
printf '1\n\033[31mred\n' > "$folder/bad.skeleton"
err=$("$trimo" info "$folder/bad.skeleton" 2>&1 >/dev/null) && {
  echo "trimo info read a bad file" >&2; exit 1; }
if grep -q $'\033' <<< "$err" || ! grep -qF '\x1b[31mred' <<< "$err"; then
  echo "the error message was not escaped: $err" >&2
  exit 1
fi
echo "ok: control characters of a bad file are escaped"
# A .trec that is not a recording says so.
echo "not a recording" > "$folder/x.trec"
err=$("$trimo" info "$folder/x.trec" 2>&1 >/dev/null) || true
grep -q "is not a trimo recording" <<< "$err" || {
  echo "trimo info x.trec said: $err" >&2; exit 1; }
echo "ok: a .trec without the magic is not a trimo recording"
