#!/usr/bin/env bash
# The main job: installs what trimo needs, builds it and runs `trimo demo`,
# a whole simulated session: the server and four client processes over TCP
# on loopback, clock sync, wand calibration from rendered depth frames, live
# fusion of a real CMU walk, the live viewer (its address is printed), the
# recording, TRC/CSV/JSON/BVH exports in out/demo/ and the accuracy against
# the ground truth. Options after the script's name go to `trimo demo`
# (e.g. --no-viewer, --seconds 30, --json).
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
bash scripts/build.sh
./build/trimo demo --out out/demo "$@"
