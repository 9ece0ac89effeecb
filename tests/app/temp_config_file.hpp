// A config file in the temp folder, for the config tests.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace lc::app {

// Writes text to <temp>/<pid>_<name> (one file per process: ctest -j runs a binary's tests side by side); returns the path.
inline std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / (std::to_string(::getpid()) + "_" + name);
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace lc::app
