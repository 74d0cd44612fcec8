#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace trimo::testing {

// The project's data/ folder, as the test binary was configured.
inline std::filesystem::path DataPath(const std::string& relative) {
  return std::filesystem::path(TRIMO_TEST_DATA_DIR) / relative;
}

// A fresh temporary folder for one test, removed by the caller.
inline std::filesystem::path TempDir(const std::string& name) {
  auto dir = std::filesystem::temp_directory_path() /
             ("trimo_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace trimo::testing
