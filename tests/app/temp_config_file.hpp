// A config file in the temp folder, for the config tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "temp_dir.hpp"

namespace lc::app {

// Writes text to <this process's temp folder>/<name> (removed when the test process exits); returns the path.
inline std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = lc::test::process_temp_dir() / name;
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace lc::app
