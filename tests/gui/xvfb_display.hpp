// Test support: a virtual X display (Xvfb) on a free display number, for sumo-gui.
#pragma once

#include <memory>
#include <string>

#include "child_process.hpp"

namespace lc::test {

// Starts Xvfb on the first free display number from 90 on and waits for its socket; stops it when destroyed.
class XvfbDisplay {
 public:
  // Starts it (screen WIDTHxHEIGHTxDEPTH); throws std::runtime_error when no Xvfb comes up within timeout_s.
  explicit XvfbDisplay(const std::string& log_path, const std::string& screen = "1280x800x24", double timeout_s = 10.0);
  // The display's name for DISPLAY, e.g. ":90".
  const std::string& name() const { return name_; }

 private:
  std::unique_ptr<ChildProcess> proc_;  // the Xvfb server
  std::string name_;                    // ":N"
};

}  // namespace lc::test
