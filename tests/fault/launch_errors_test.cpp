// Launch-script errors: a port in use, SUMO not installed, a missing scenario file, bad arguments. Each
// ends with one line naming the problem and the fix, a non-zero exit, and nothing started.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <sstream>
#include <thread>

#include "fault_stack.hpp"

namespace lc::test {
namespace {

const std::string kScripts = std::string(LC_SOURCE_DIR) + "/launch_scripts";

// What a script printed and how it ended.
struct ScriptRun {
  int status = -1000;  // exit status (-1000: still running after the timeout, then stopped)
  std::string output;  // stdout and stderr
};

ScriptRun run_script(const TestDir& dir, const std::vector<std::string>& argv, double timeout_s = 20.0) {
  const auto log = dir.path() / "script.log";
  ChildProcess child(argv, log.string());
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (child.running() && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ScriptRun run;
  const bool finished = !child.running();
  const int status = child.stop();
  run.status = finished ? status : -1000;
  run.output = read_text(log);
  return run;
}

// The non-empty lines of text.
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

// Expects exactly one line, an error naming every one of the given texts.
void expect_one_error_line(const ScriptRun& run, const std::vector<std::string>& mentions) {
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.status, -1000) << "the script did not end";
  const auto lines = lines_of(run.output);
  ASSERT_EQ(lines.size(), 1u) << run.output;
  EXPECT_NE(lines[0].find("error: "), std::string::npos) << lines[0];
  for (const auto& m : mentions) EXPECT_NE(lines[0].find(m), std::string::npos) << "'" << m << "' in: " << lines[0];
}

// Listens on a free port for the test's lifetime.
class Listener {
 public:
  Listener() {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr);
    ::listen(fd_, 1);
    socklen_t len = sizeof addr;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port = ntohs(addr.sin_port);
  }
  ~Listener() { ::close(fd_); }
  int port = 0;  // the port listened on

 private:
  int fd_ = -1;  // the listening socket
};

class LaunchErrors : public ::testing::Test {
 protected:
  void SetUp() override { ::setenv("LC_BUILD_DIR", LC_BUILD_DIR, 1); }
  TestDir dir_;  // logs
};

TEST_F(LaunchErrors, StartSumoOnAPortInUseNamesThePortAndItsUser) {
  Listener taken;
  const auto run = run_script(dir_, {"bash", kScripts + "/start_sumo.sh", "--port", std::to_string(taken.port)});
  expect_one_error_line(run, {"port " + std::to_string(taken.port), "already in use by", "choose another one"});
}

TEST_F(LaunchErrors, StartSumoWithAMissingScenarioNamesTheFile) {
  const std::string missing = (dir_.path() / "nope.sumocfg").string();
  const auto run = run_script(dir_, {"bash", kScripts + "/start_sumo.sh", "--port", std::to_string(free_tcp_port()),
                                     "--sumocfg", missing});
  expect_one_error_line(run, {missing, "not found"});
}

TEST_F(LaunchErrors, StartSumoWithBadArgumentsNamesThem) {
  expect_one_error_line(run_script(dir_, {"bash", kScripts + "/start_sumo.sh", "--frobnicate"}),
                        {"unknown argument --frobnicate", "--help"});
  expect_one_error_line(run_script(dir_, {"bash", kScripts + "/start_sumo.sh", "--port"}), {"--port needs a value"});
  expect_one_error_line(run_script(dir_, {"bash", kScripts + "/start_sumo.sh", "--port", "70000"}),
                        {"--port must be a TCP port 1..65535", "70000"});
}

TEST_F(LaunchErrors, StartSumoWithoutSumoInstalledSaysHowToInstallIt) {
  // A PATH with the tools the script needs but no sumo.
  const auto bin = dir_.path() / "bin";
  std::filesystem::create_directories(bin);
  for (const char* tool : {"bash", "dirname", "basename", "ss", "sed", "grep", "head", "tail", "date", "seq", "sleep",
                           "cat", "mkdir", "awk"}) {
    for (const char* where : {"/usr/bin/", "/bin/", "/usr/sbin/", "/sbin/"}) {
      const std::filesystem::path p = std::string(where) + tool;
      if (std::filesystem::exists(p)) {
        std::filesystem::create_symlink(p, bin / tool);
        break;
      }
    }
  }
  const auto run = run_script(dir_, {"/usr/bin/env", "PATH=" + bin.string(), "bash", kScripts + "/start_sumo.sh",
                                     "--port", std::to_string(free_tcp_port())});
  expect_one_error_line(run, {"sumo not found", "install_deps.sh"});
}

TEST_F(LaunchErrors, StartBridgeWithBadArgumentsOrNoSumoSaysSo) {
  const int sumo_port = free_tcp_port();
  expect_one_error_line(run_script(dir_, {"bash", kScripts + "/start_bridge.sh", "--sumo-port",
                                          std::to_string(sumo_port), "--frobnicate"}),
                        {"bad traci_bridge argument", "--frobnicate"});
  expect_one_error_line(run_script(dir_, {"bash", kScripts + "/start_bridge.sh", "--sumo-port",
                                          std::to_string(sumo_port), "--sumo-reconnect-timeout-s", "-3"}),
                        {"bad traci_bridge argument", "--sumo-reconnect-timeout-s"});
  expect_one_error_line(run_script(dir_, {"bash", kScripts + "/start_bridge.sh", "--sumo-port",
                                          std::to_string(sumo_port), "--port", std::to_string(free_tcp_port())}),
                        {"nothing listens on SUMO port " + std::to_string(sumo_port), "start_sumo.sh"});
  Listener taken;
  Listener sumo;
  expect_one_error_line(run_script(dir_, {"bash", kScripts + "/start_bridge.sh", "--sumo-port",
                                          std::to_string(sumo.port), "--port", std::to_string(taken.port)}),
                        {"port " + std::to_string(taken.port), "already in use"});
}

TEST_F(LaunchErrors, SupervisorWithBadArgumentsSaysSo) {
  expect_one_error_line(run_script(dir_, {"bash", kScripts + "/supervise.sh", "--name", "x"}),
                        {"no command to supervise"});
  expect_one_error_line(run_script(dir_, {"bash", kScripts + "/supervise.sh", "--max-restarts-per-min", "0", "--",
                                          "sumo"}),
                        {"--max-restarts-per-min"});
  expect_one_error_line(run_script(dir_, {"bash", kScripts + "/supervise.sh", "--", "no_such_program_here"}),
                        {"no_such_program_here not found"});
}

}  // namespace
}  // namespace lc::test
