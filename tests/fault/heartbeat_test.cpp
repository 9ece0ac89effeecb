// The bridge's heartbeat file (traci_bridge --heartbeat-file) over a real SUMO: it names the TraCI call a
// stopped SUMO leaves unanswered, with how long it has waited and its limit, while the bridge keeps beating;
// once SUMO is killed the call ends as a sumo_error and the next reset serves on a restarted SUMO. A stopped
// bridge stops beating; a bridge that exits removes its file.
#include <signal.h>

#include <chrono>
#include <cstdlib>
#include <future>
#include <regex>
#include <thread>

#include "env_client.hpp"
#include "fault_stack.hpp"

namespace lc::test {
namespace {

using Clock = std::chrono::steady_clock;

// One heartbeat line, parsed.
struct Beat {
  bool ok = false;        // the file held a heartbeat line
  long pid = 0;           // the bridge's pid
  long seq = 0;           // write counter
  std::string phase;      // idle, request, sumo_call, waiting_for_sumo
  long phase_ms = 0;      // how long the phase has lasted, ms
  long limit_ms = 0;      // its limit, ms (0: none)
  std::string what;       // the request or call
};

Beat read_beat(const std::filesystem::path& file) {
  static const std::regex line(R"(^pid=(\d+) seq=(\d+) phase=([a-z_]+) phase_ms=(\d+) limit_ms=(\d+) what=(.*)\n$)");
  const std::string text = read_text(file);
  std::smatch m;
  Beat b;
  if (!std::regex_match(text, m, line)) return b;
  b.ok = true;
  b.pid = std::atol(m[1].str().c_str());
  b.seq = std::atol(m[2].str().c_str());
  b.phase = m[3];
  b.phase_ms = std::atol(m[4].str().c_str());
  b.limit_ms = std::atol(m[5].str().c_str());
  b.what = m[6];
  return b;
}

// Waits until pred(beat) holds or timeout_s passes; returns the last beat read.
template <class P>
Beat beat_when(const std::filesystem::path& file, P&& pred, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  Beat b = read_beat(file);
  while (!pred(b) && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    b = read_beat(file);
  }
  return b;
}

class Heartbeat : public FaultStack {
 protected:
  std::vector<std::string> extra_bridge_args() const override {
    return {"--heartbeat-file", beat_file().string(), "--heartbeat-interval-s", "0.1", "--sumo-call-limit-s", "1.5",
            "--sumo-load-limit-s", "8"};
  }
  std::filesystem::path beat_file() const { return dir_->path() / "bridge.heartbeat"; }
};

TEST_F(Heartbeat, NamesTheCallAStoppedSumoLeavesUnansweredAndTheBridgeGoesOnOnceSumoIsKilled) {
  // The bridge's first beats may still show its connection to SUMO (a call, under load for a while): wait for idle.
  Beat idle = beat_when(beat_file(), [](const Beat& b) { return b.ok && b.phase == "idle"; }, 10.0);
  ASSERT_TRUE(idle.ok) << read_text(beat_file());
  EXPECT_EQ(idle.pid, bridge_->pid());
  EXPECT_EQ(idle.phase, "idle") << read_text(beat_file());
  EXPECT_EQ(idle.limit_ms, 0);

  EnvClient client;
  client.connect("127.0.0.1", bridge_port_);
  client.hello("heartbeat_test");
  ResetParams params;
  params.time_limit_s = 20.0;
  client.reset(params);
  client.step(Action{});
  ::kill(sumo_->pid(), SIGSTOP);
  auto step = std::async(std::launch::async, [&] {
    try {
      client.step(Action{});
      return std::string("ok");
    } catch (const EnvError& e) {
      return e.code;
    }
  });
  const Beat overdue = beat_when(beat_file(), [](const Beat& b) { return b.phase == "sumo_call" && b.phase_ms > 1600; },
                                 10.0);
  EXPECT_EQ(overdue.phase, "sumo_call") << read_text(beat_file());
  EXPECT_EQ(overdue.limit_ms, 1500);
  EXPECT_GT(overdue.phase_ms, overdue.limit_ms);
  EXPECT_EQ(overdue.what.rfind("step: ", 0), 0u) << overdue.what;
  // The bridge itself is alive: its heartbeat goes on while it waits.
  const Beat later = beat_when(beat_file(), [&](const Beat& b) { return b.seq >= overdue.seq + 3; }, 5.0);
  EXPECT_GE(later.seq, overdue.seq + 3);
  EXPECT_EQ(later.phase, "sumo_call");

  // SUMO killed (what its supervisor does): the waiting step ends as a sumo_error, the next reset serves.
  kill_sumo();
  ASSERT_EQ(step.wait_for(std::chrono::seconds(10)), std::future_status::ready);
  EXPECT_EQ(step.get(), "sumo_error");
  start_sumo();
  EXPECT_GT(run_episode(client, params, 30).steps, 0);
  const Beat after = beat_when(beat_file(), [](const Beat& b) { return b.phase == "idle"; }, 5.0);
  EXPECT_EQ(after.phase, "idle") << read_text(beat_file());
  client.close();
}

TEST_F(Heartbeat, AStoppedBridgeStopsBeatingAndAnExitingOneRemovesItsFile) {
  ASSERT_TRUE(beat_when(beat_file(), [](const Beat& b) { return b.ok; }, 5.0).ok);
  ::kill(bridge_->pid(), SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const Beat stopped = read_beat(beat_file());
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  EXPECT_EQ(read_beat(beat_file()).seq, stopped.seq) << "a stopped bridge went on beating";
  ::kill(bridge_->pid(), SIGKILL);
  bridge_->stop(1.0);

  // A bridge that exits on SIGTERM takes its heartbeat file with it.
  kill_sumo();
  start_sumo();
  const auto other_file = dir_->path() / "other.heartbeat";
  const int port = free_tcp_port();
  ChildProcess other({std::string(LC_BIN_DIR) + "/traci_bridge", "--sumo-port", std::to_string(sumo_port_), "--port",
                      std::to_string(port), "--sumocfg", sumocfg(), "--work-dir", (dir_->path() / "work2").string(),
                      "--heartbeat-file", other_file.string()},
                     (dir_->path() / "other.log").string());
  ASSERT_TRUE(other.wait_listening(port, 30.0));
  ASSERT_TRUE(beat_when(other_file, [](const Beat& b) { return b.ok; }, 5.0).ok);
  other.stop();
  EXPECT_FALSE(std::filesystem::exists(other_file));
}

}  // namespace
}  // namespace lc::test
