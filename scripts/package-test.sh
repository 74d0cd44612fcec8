#!/usr/bin/env bash
# Builds the Debian package from a build folder (default build/), installs
# it with apt-get, runs the installed trimo from an empty folder (its
# version, a 5 s demo without the viewer), and removes the package again.
#   scripts/package-test.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir="${1:-build}"
case "$build_dir" in
  -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
esac
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  echo "package-test.sh: $build_dir is not a configured build folder" \
       "(run scripts/build.sh first)" >&2
  exit 2
fi
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  sudo_cmd=(sudo)
fi
if dpkg-query -W -f='${Status}' trimo 2>/dev/null | grep -q "install ok installed"; then
  echo "package-test.sh: a trimo package is installed already; remove it first" >&2
  exit 2
fi

rm -f "$build_dir"/trimo_*.deb
(cd "$build_dir" && cpack -G DEB > cpack.log) || {
  cat "$build_dir/cpack.log" >&2; exit 1; }
deb=$(ls "$build_dir"/trimo_*.deb)
echo "package: $deb"
dpkg-deb --field "$deb" Package Version Depends

work=$(mktemp -d)
cleanup() {
  "${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive \
    apt-get remove -y -q trimo > /dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
"${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y -q --no-install-recommends "$(realpath "$deb")" > "$work/apt.log" 2>&1 || {
  cat "$work/apt.log" >&2; exit 1; }

cd "$work"
installed=$(command -v trimo)
[ "$installed" = /usr/bin/trimo ] || { echo "trimo on PATH is $installed" >&2; exit 1; }
trimo --version
# From an empty folder, with no source tree to fall back on: the data and
# the client processes come from the installation.
env -u TRIMO_DATA_DIR -u TRIMO_WEB_DIR trimo demo --no-viewer --seconds 5 --json > demo.json
python3 - <<'PY'
import json
d = json.load(open("demo.json"))
assert d["fused_frames"] > 0, d
assert d["mean_mae_m"] < 0.3, d
print(f"installed demo: {d['fused_frames']} fused frames, MAE {100 * d['mean_mae_m']:.1f} cm")
PY
for f in session.trec session.trc calibration.json; do
  [ -s "out/demo/$f" ] || { echo "the installed demo wrote no out/demo/$f" >&2; exit 1; }
done
# The report inlines the installed uPlot.
env -u TRIMO_DATA_DIR -u TRIMO_WEB_DIR trimo report out/demo/session.trec \
  --out report.html --quiet > /dev/null
grep -q "uPlot" report.html || { echo "the installed report has no uPlot" >&2; exit 1; }
echo "installed report: $(wc -c < report.html) bytes"
"${sudo_cmd[@]}" env DEBIAN_FRONTEND=noninteractive apt-get remove -y -q trimo > /dev/null
if [ -e /usr/bin/trimo ]; then echo "trimo still installed after removal" >&2; exit 1; fi
echo "package test passed"
