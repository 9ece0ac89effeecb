// Test support: start real child processes (sumo, traci_bridge) on free ports and stop them.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace lc::test {

// A free TCP port on 127.0.0.1 (bound once, then released), for a child to listen on.
int free_tcp_port();

// True when some process listens on 127.0.0.1:port (read from /proc/net/tcp; never connects,
// because SUMO would take a connection as its TraCI client).
bool port_is_listening(int port);

// A child process started with execvp; stopped (SIGTERM, then SIGKILL) when destroyed.
class ChildProcess {
 public:
  // Starts argv[0] with argv; stdout/stderr go to log_path ("" keeps the test's own).
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_path = "");
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  // Waits until the child listens on port; false if it exited or timeout_s passed.
  bool wait_listening(int port, double timeout_s = 10.0);
  // True while the child has not exited.
  bool running();
  // Sends SIGTERM, waits up to grace_s, then SIGKILL; returns the exit status (or -signal).
  int stop(double grace_s = 3.0);
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool exited_ = false;
};

// A standalone sumo on a free TraCI port, loading sumocfg (extra args appended).
struct SumoProcess {
  int port;           // TraCI port sumo listens on
  ChildProcess proc;  // the sumo process
  explicit SumoProcess(const std::string& sumocfg, const std::vector<std::string>& extra_args = {},
                       const std::string& log_path = "");
};

}  // namespace lc::test
