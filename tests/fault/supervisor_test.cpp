// launch_scripts/supervise.sh through lc_start_stack (as train.sh starts it) and on its own: a killed
// SUMO and a killed bridge are restarted on the same ports and the log says what died and how; restarts
// are capped; a command that cannot start is not restarted; stopping the stack stops everything. Hangs:
// a child whose heartbeat stops, and one whose client reports a call to it overdue, are killed with their
// process group and restarted; a long call within its limit, a call begun before the child started and a
// client that stopped beating are not taken for a hang.
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <thread>

#include "env_client.hpp"
#include "fault_stack.hpp"

namespace lc::test {
namespace {

using Clock = std::chrono::steady_clock;

const std::string kScripts = std::string(LC_SOURCE_DIR) + "/launch_scripts";

// Reads a pid file (0 if missing or empty).
int read_pid(const std::filesystem::path& file) {
  const std::string text = read_text(file);
  return text.empty() ? 0 : std::atoi(text.c_str());
}

// Waits until pred() holds or timeout_s passes; returns pred().
template <class P>
bool eventually(P&& pred, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return pred();
}

bool alive(int pid) { return pid > 0 && ::kill(pid, 0) == 0; }

// Writes a heartbeat line as traci_bridge does (server/heartbeat.hpp): FILE.tmp, then renamed.
void write_heartbeat(const std::filesystem::path& file, int pid, long seq, const std::string& phase, long phase_ms,
                     long limit_ms, const std::string& what) {
  const auto tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << "pid=" << pid << " seq=" << seq << " phase=" << phase << " phase_ms=" << phase_ms << " limit_ms=" << limit_ms
        << " what=" << what << "\n";
  }
  std::filesystem::rename(tmp, file);
}

// Milliseconds since t0.
long ms_since(Clock::time_point t0) {
  return static_cast<long>(std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t0).count());
}

// Waits for a child to exit on its own and returns its exit status (-1000 if it did not within timeout_s).
int exit_status(ChildProcess& child, double timeout_s) {
  if (!eventually([&] { return !child.running(); }, timeout_s)) return -1000;
  return child.stop();
}

TEST(Supervisor, RestartsAKilledSumoAndAKilledBridgeOnTheSamePortsAndStopsEverythingOnSigterm) {
  TestDir dir;
  const auto logs = dir.path() / "stack";
  ::setenv("LC_SUPERVISE", "1", 1);
  ::setenv("LC_SUMO_RECONNECT_TIMEOUT_S", "20", 1);
  ChildProcess driver({"bash", std::string(LC_SOURCE_DIR) + "/tests/fault/stack_driver.sh", LC_BUILD_DIR, logs.string()},
                      (dir.path() / "driver.log").string());
  ASSERT_TRUE(eventually([&] { return std::filesystem::exists(logs / "bridge.port"); }, 60.0))
      << read_text(dir.path() / "driver.log");
  const int bridge_port = std::atoi(read_text(logs / "bridge.port").c_str());
  const int sumo_pid = read_pid(logs / "sumo.pid");
  const int bridge_pid = read_pid(logs / "bridge.pid");
  ASSERT_TRUE(alive(sumo_pid));
  ASSERT_TRUE(alive(bridge_pid));

  EnvClient client;
  client.connect("127.0.0.1", bridge_port);
  client.hello("supervisor_test");
  ResetParams params;
  params.time_limit_s = 5.0;
  StepResult obs = client.reset(params);
  obs = client.step(Action{});

  // SUMO dies: the supervisor starts it again on the same TraCI port, the bridge reconnects on reset.
  ::kill(sumo_pid, SIGKILL);
  try {
    client.step(Action{});
    ADD_FAILURE() << "a step on a killed SUMO succeeded";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "sumo_error") << e.what();
  }
  EXPECT_TRUE(eventually([&] { return alive(read_pid(logs / "sumo.pid")) && read_pid(logs / "sumo.pid") != sumo_pid; },
                         15.0));
  EXPECT_EQ(run_episode(client, params).steps, 50) << "a full 5 s episode after SUMO's restart";
  const std::string sumo_restarted = "restarted sumo (pid " + std::to_string(read_pid(logs / "sumo.pid")) + ")";
  eventually([&] { return read_text(logs / "supervisor.log").find(sumo_restarted) != std::string::npos; }, 10.0);
  const std::string log1 = read_text(logs / "supervisor.log");
  EXPECT_NE(log1.find("sumo (pid " + std::to_string(sumo_pid) + ") on port"), std::string::npos) << log1;
  EXPECT_NE(log1.find("died: killed by signal 9 (SIGKILL)"), std::string::npos) << log1;
  EXPECT_NE(log1.find("restarted sumo (pid " + std::to_string(read_pid(logs / "sumo.pid")) + ")"), std::string::npos)
      << log1;
  client.close();

  // The bridge dies: it is started again on the same client port and serves a new connection.
  ::kill(bridge_pid, SIGKILL);
  ASSERT_TRUE(eventually([&] {
    const int now = read_pid(logs / "bridge.pid");
    return now != bridge_pid && alive(now) && port_is_listening(bridge_port);
  }, 30.0)) << read_text(logs / "supervisor.log");
  EnvClient again;
  again.connect("127.0.0.1", bridge_port);
  again.hello("supervisor_test again");
  EXPECT_EQ(run_episode(again, params).steps, 50);
  again.close();
  // The supervisor logs the restart once it has seen the port listen, which may be after the client got in.
  const std::string restarted_line = "restarted traci_bridge (pid " + std::to_string(read_pid(logs / "bridge.pid")) +
                                     "), listening on port " + std::to_string(bridge_port);
  eventually([&] { return read_text(logs / "supervisor.log").find(restarted_line) != std::string::npos; }, 10.0);
  const std::string log2 = read_text(logs / "supervisor.log");
  EXPECT_NE(log2.find("traci_bridge (pid " + std::to_string(bridge_pid) + ") on port " + std::to_string(bridge_port) +
                      " died: killed by signal 9 (SIGKILL)"),
            std::string::npos)
      << log2;
  EXPECT_NE(log2.find(restarted_line), std::string::npos) << log2;

  // SIGTERM to the launch script stops the supervisors and what they run.
  const int last_sumo = read_pid(logs / "sumo.pid");
  const int last_bridge = read_pid(logs / "bridge.pid");
  ::kill(driver.pid(), SIGTERM);
  EXPECT_NE(exit_status(driver, 20.0), -1000) << "the launch script did not exit on SIGTERM";
  EXPECT_TRUE(eventually([&] { return !alive(last_sumo) && !alive(last_bridge); }, 10.0))
      << "sumo or traci_bridge still running after the stack stopped";
  EXPECT_FALSE(port_is_listening(bridge_port));
}

TEST(Supervisor, GivesUpAfterTooManyRestartsWithinAMinute) {
  TestDir dir;
  const int port = free_tcp_port();
  const auto pid_file = dir.path() / "sumo.pid";
  ChildProcess sup({"bash", kScripts + "/supervise.sh", "--name", "sumo", "--port", std::to_string(port),
                    "--max-restarts-per-min", "2", "--backoff-s", "0.1", "--log", (dir.path() / "sumo.log").string(),
                    "--supervisor-log", (dir.path() / "supervisor.log").string(), "--pid-file", pid_file.string(),
                    "--", "sumo", "-c", std::string(LC_SUMO_NET_DIR) + "/lane_change.sumocfg", "--remote-port",
                    std::to_string(port)},
                   (dir.path() / "console.log").string());
  int last = 0;
  for (int kill_number = 1; kill_number <= 3; ++kill_number) {
    // Killed once the supervisor has seen it listen (one that dies before its first listen is not restarted).
    ASSERT_TRUE(eventually([&] {
      const int pid = read_pid(pid_file);
      const std::string log = read_text(dir.path() / "supervisor.log");
      return pid != last && alive(pid) && log.find("sumo (pid " + std::to_string(pid) + "), listening") != std::string::npos;
    }, 20.0)) << "start " << kill_number << ": " << read_text(dir.path() / "supervisor.log");
    last = read_pid(pid_file);
    ::kill(last, SIGKILL);
  }
  EXPECT_EQ(exit_status(sup, 20.0), 1);
  const std::string log = read_text(dir.path() / "supervisor.log");
  EXPECT_NE(log.find("error: sumo died 3 times within 60 s (limit --max-restarts-per-min 2): giving up"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("restarting in 0.100 s"), std::string::npos) << log;
  EXPECT_NE(log.find("restarting in 0.200 s"), std::string::npos) << "the backoff doubles: " << log;
  EXPECT_NE(read_text(dir.path() / "console.log").find("giving up"), std::string::npos) << "said on the console too";
  EXPECT_FALSE(alive(read_pid(pid_file)));
}

TEST(Supervisor, ACommandThatCannotStartIsNotRestarted) {
  TestDir dir;
  const int port = free_tcp_port();
  ChildProcess sup({"bash", kScripts + "/supervise.sh", "--name", "sumo", "--port", std::to_string(port), "--log",
                    (dir.path() / "sumo.log").string(), "--", "sumo", "-c", (dir.path() / "missing.sumocfg").string(),
                    "--remote-port", std::to_string(port)},
                   (dir.path() / "console.log").string());
  EXPECT_EQ(exit_status(sup, 20.0), 1);
  const std::string console = read_text(dir.path() / "console.log");
  EXPECT_NE(console.find("before it listened on port " + std::to_string(port) + ": not restarting"), std::string::npos)
      << console;
  EXPECT_EQ(console.find("restarted"), std::string::npos) << console;
}

TEST(SupervisorHangs, AChildWhoseHeartbeatStopsIsKilledWithItsProcessGroupAndRestarted) {
  TestDir dir;
  const auto beat = dir.path() / "child.heartbeat";
  const auto pid_file = dir.path() / "child.pid";
  const auto grandchild_file = dir.path() / "grandchild.pid";
  const auto sup_log = dir.path() / "supervisor.log";
  // The child starts a process of its own: the hang kill must take it too.
  ChildProcess sup({"bash", kScripts + "/supervise.sh", "--name", "fake_bridge", "--supervisor-log", sup_log.string(),
                    "--pid-file", pid_file.string(), "--heartbeat-file", beat.string(), "--heartbeat-timeout-s", "1",
                    "--check-interval-s", "0.1", "--start-timeout-s", "2", "--backoff-s", "0.1", "--",
                    "bash", "-c", "sleep 1000 & echo $! >" + grandchild_file.string() + "; wait"},
                   (dir.path() / "console.log").string());
  ASSERT_TRUE(eventually([&] { return alive(read_pid(pid_file)) && read_pid(grandchild_file) > 0; }, 10.0));
  const int first = read_pid(pid_file);
  const int grandchild = read_pid(grandchild_file);
  // Beating for 2.5 s (longer than the timeout): alive all along.
  const auto t0 = Clock::now();
  for (long seq = 1; ms_since(t0) < 2500; ++seq) {
    write_heartbeat(beat, first, seq, "sumo_call", 100 * seq, 0, "reset: loading");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_EQ(read_pid(pid_file), first) << read_text(sup_log);
  EXPECT_TRUE(alive(first));
  // The supervisor itself stopped for 2 s (a suspended machine) while no heartbeat came: it cannot tell
  // how long the child was silent, so it does not take it for hung once it runs again and beats come.
  ::kill(sup.pid(), SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(2000));
  ::kill(sup.pid(), SIGCONT);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));  // a few checks see no new heartbeat
  const auto t1 = Clock::now();
  for (long seq = 1000; ms_since(t1) < 1500; ++seq) {
    write_heartbeat(beat, first, seq, "idle", 100, 0, "");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  EXPECT_TRUE(alive(first)) << "killed after the supervisor's own pause: " << read_text(sup_log);
  // Silent: killed within the timeout and a check, with its process group, and restarted.
  const auto silent_from = Clock::now();
  ASSERT_TRUE(eventually([&] { return !alive(first); }, 5.0)) << read_text(sup_log);
  const double silent_s = std::chrono::duration<double>(Clock::now() - silent_from).count();
  EXPECT_GT(silent_s, 0.7);
  EXPECT_LT(silent_s, 2.5);
  EXPECT_TRUE(eventually([&] { return !alive(grandchild); }, 2.0)) << "the child's process group was not killed";
  ASSERT_TRUE(eventually([&] { return alive(read_pid(pid_file)) && read_pid(pid_file) != first; }, 5.0))
      << read_text(sup_log);
  std::string log = read_text(sup_log);
  EXPECT_NE(log.find("fake_bridge (pid " + std::to_string(first) + ") hung: no heartbeat in " + beat.string() + " for "),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("(limit --heartbeat-timeout-s 1; the last one said: phase idle for 0.100 s)"), std::string::npos)
      << log;
  EXPECT_NE(log.find("killing its process group " + std::to_string(first) + " (SIGKILL)"), std::string::npos) << log;
  EXPECT_NE(log.find("died: killed by signal 9 (SIGKILL) by the supervisor (hung for "), std::string::npos) << log;
  // A child that never beats is hung once --start-timeout-s has passed.
  const int second = read_pid(pid_file);
  ASSERT_TRUE(eventually([&] { return !alive(second); }, 6.0)) << read_text(sup_log);
  log = read_text(sup_log);
  EXPECT_NE(log.find("fake_bridge (pid " + std::to_string(second) + ") hung: no heartbeat in " + beat.string() +
                     " in the 2."),
            std::string::npos)
      << log;
  ::kill(sup.pid(), SIGTERM);
  EXPECT_NE(exit_status(sup, 10.0), -1000);
}

TEST(SupervisorHangs, AChildIsKilledWhenItsClientWaitsPastTheCallsLimitAndOnlyThen) {
  TestDir dir;
  const auto beat = dir.path() / "bridge.heartbeat";
  const auto pid_file = dir.path() / "sumo.pid";
  const auto sup_log = dir.path() / "supervisor.log";
  ChildProcess sup({"bash", kScripts + "/supervise.sh", "--name", "fake_sumo", "--supervisor-log", sup_log.string(),
                    "--pid-file", pid_file.string(), "--client-heartbeat-file", beat.string(), "--heartbeat-timeout-s",
                    "1", "--check-interval-s", "0.1", "--backoff-s", "0.1", "--", "sleep", "1000"},
                   (dir.path() / "console.log").string());
  ASSERT_TRUE(eventually([&] { return alive(read_pid(pid_file)); }, 10.0));
  const int first = read_pid(pid_file);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the call below begins after the child started
  const int client = static_cast<int>(::getpid());
  long seq = 0;
  // A call that lasts 3 s within its limit of 30 s (a load): not a hang.
  auto t0 = Clock::now();
  while (ms_since(t0) < 3000) {
    write_heartbeat(beat, client, ++seq, "sumo_call", ms_since(t0), 30000, "reset: loading the scenario");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(alive(first)) << read_text(sup_log);
  // A client that stopped beating during an overdue call judges nothing.
  write_heartbeat(beat, client, ++seq, "sumo_call", 5000, 1000, "step: simulation step");
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  EXPECT_TRUE(alive(first)) << "a stale heartbeat was taken as fresh: " << read_text(sup_log);
  // A step call past its limit of 1 s: killed and restarted.
  t0 = Clock::now();
  while (alive(first) && ms_since(t0) < 5000) {
    write_heartbeat(beat, client, ++seq, "sumo_call", ms_since(t0), 1000, "step: simulation step");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  const long killed_after_ms = ms_since(t0);
  EXPECT_FALSE(alive(first)) << read_text(sup_log);
  EXPECT_GT(killed_after_ms, 900);
  EXPECT_LT(killed_after_ms, 2000);
  ASSERT_TRUE(eventually([&] { return alive(read_pid(pid_file)) && read_pid(pid_file) != first; }, 5.0))
      << read_text(sup_log);
  const int second = read_pid(pid_file);
  // The same call, still reported for a moment after the kill, began before the new child: not about it.
  const long old_call_ms = ms_since(t0);
  for (int i = 0; i < 15; ++i) {
    write_heartbeat(beat, client, ++seq, "sumo_call", old_call_ms + 100 * i, 1000, "step: simulation step");
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(alive(second)) << read_text(sup_log);
  const std::string log = read_text(sup_log);
  EXPECT_NE(log.find("fake_sumo (pid " + std::to_string(first) + ") hung: its client (pid " + std::to_string(client) +
                     ") has waited 1."),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("for its reply to \"step: simulation step\" (limit 1.000 s); killing its process group " +
                     std::to_string(first) + " (SIGKILL)"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("reset: loading the scenario"), std::string::npos) << "the long load was taken for a hang: " << log;
  EXPECT_EQ(log.find("(pid " + std::to_string(second) + ") hung"), std::string::npos) << log;
  ::kill(sup.pid(), SIGTERM);
  EXPECT_NE(exit_status(sup, 10.0), -1000);
}

}  // namespace
}  // namespace lc::test
