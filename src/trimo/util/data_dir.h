#pragma once

#include <filesystem>

namespace trimo {

// The folder of the project's data files (mocap clips, OpenSim references):
// $TRIMO_DATA_DIR if set; else share/trimo/data beside the installed
// executable (../share/trimo/data from its bin/), if there is one; else the
// source tree's data/ the build was configured with.
std::filesystem::path DataDir();
// The viewer's web page and its three.js: $TRIMO_WEB_DIR if set; else
// share/trimo/web beside the installed executable; else the source tree's
// web/ (three.js installed there by scripts/install-deps.sh).
std::filesystem::path WebDir();

}  // namespace trimo
