// Temporary folders of the tests, each removed with everything in it when its owner goes: a test that passes leaves
// nothing in the system's temp directory ($TMPDIR, else /tmp).
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace lc::test {

// A fresh folder <temp>/<prefix>XXXXXX (mkdtemp), removed with its content when the object goes, by the process
// that made it only (a forked child that exits leaves it to its parent).
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "lc_test_") : owner_(::getpid()) {
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("TempDir: cannot create " + pattern);
    path_ = pattern;
  }
  ~TempDir() {
    if (::getpid() != owner_) return;
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  pid_t owner_;                 // the process that made the folder
  std::filesystem::path path_;  // the folder
};

// The folder of this test process, made on first use and removed when the process exits: where the tests' helpers
// put the files they write. One per process, so that the tests ctest runs side by side never share a file.
inline const std::filesystem::path& process_temp_dir() {
  static const TempDir dir("lc_test_" + std::to_string(::getpid()) + "_");
  return dir.path();
}

}  // namespace lc::test
