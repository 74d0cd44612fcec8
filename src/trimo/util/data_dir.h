#pragma once

#include <filesystem>

namespace trimo {

// The folder of the project's data files (mocap clips, OpenSim references):
// $TRIMO_DATA_DIR if set, else the folder the build was configured with.
std::filesystem::path DataDir();
// The viewer's web page and its three.js (installed by
// scripts/install-deps.sh): $TRIMO_WEB_DIR if set, else the source tree's
// web/ folder.
std::filesystem::path WebDir();

}  // namespace trimo
