// Reset fields at the edges of their documented ranges, through the real bridge over a real SUMO:
// values just inside are served (reset and steps), values just outside are bad_request naming the field,
// the value and the range, and a reset SUMO itself rejects is a sumo_error quoting SUMO; after each the
// same connection serves a normal episode.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "env_client.hpp"
#include "fault_stack.hpp"
#include "json_codec.hpp"
#include "raw_client.hpp"

namespace lc::test {
namespace {

using nlohmann::json;

// One reset request and what must come of it.
struct EdgeCase {
  const char* name;       // what it checks
  const char* request;    // the reset's fields, as JSON members
  const char* code;       // "ok", or the error code expected
  const char* mentions;   // a text the error message must contain ("" for ok)
};

// Sends hello on raw.
void greet(RawClient& raw) {
  raw.send_frame(R"({"type":"hello","protocol":1,"client":"edges"})");
  ASSERT_TRUE(raw.read_frame());
}

// Sends one request and parses its reply (null if none came).
json ask(RawClient& raw, const std::string& request, double timeout_s = 30.0) {
  raw.send_frame(request);
  const auto reply = raw.read_frame(timeout_s);
  return reply ? json::parse(*reply) : json();
}

class ResetEdges : public FaultStack {};

TEST_F(ResetEdges, ValuesJustInsideTheRangesAreServedAndJustOutsideAreBadRequests) {
  const EdgeCase cases[] = {
      {"seed 0", R"("seed":0)", "ok", ""},
      {"seed 2^64-1", R"("seed":18446744073709551615)", "ok", ""},
      {"seed 2^63", R"("seed":9223372036854775808)", "ok", ""},
      {"density 0", R"("density_veh_per_km":0)", "ok", ""},
      {"density denormal (no inflow)", R"("density_veh_per_km":1e-320)", "ok", ""},
      {"density whose inflow rounds to 0", R"("density_veh_per_km":2.9e-5)", "ok", ""},
      {"density whose inflow rounds up", R"("density_veh_per_km":3.1e-5)", "ok", ""},
      {"density per lane just under the fit limit", R"("density_veh_per_km":117.49)", "ok", ""},
      {"density per lane just under the fit limit, SUMO driving",
       R"("density_veh_per_km":117.49,"ego_driver":"sumo")", "ok", ""},
      {"density 200 over both lanes", R"("density_veh_per_km":200,"density_per_lane":false)", "ok", ""},
      {"density 200 over both lanes, SUMO driving",
       R"("density_veh_per_km":200,"density_per_lane":false,"ego_driver":"sumo")", "ok", ""},
      {"time limit denormal", R"("time_limit_s":5e-324)", "ok", ""},
      {"time limit below one step", R"("time_limit_s":0.05)", "ok", ""},
      {"time limit huge", R"("time_limit_s":1e308)", "ok", ""},
      {"density per lane at the fit limit", R"("density_veh_per_km":117.5)", "bad_request", "[0, 117.5)"},
      {"density per lane 200", R"("density_veh_per_km":200,"density_per_lane":true)", "bad_request",
       "117 vehicles per lane fit"},
      {"density over 200", R"("density_veh_per_km":200.0001,"density_per_lane":false)", "bad_request", "[0, 200]"},
      {"density negative", R"("density_veh_per_km":-1e-300)", "bad_request", "density_veh_per_km"},
      {"density infinite", R"("density_veh_per_km":Infinity)", "bad_request", "density_veh_per_km"},
      {"time limit 0", R"("time_limit_s":0)", "bad_request", "time_limit_s"},
      {"time limit negative", R"("time_limit_s":-5)", "bad_request", "time_limit_s"},
      {"time limit NaN", R"("time_limit_s":NaN)", "bad_request", "time_limit_s"},
      {"seed negative", R"("seed":-1)", "bad_request", "seed"},
      {"seed 2^64", R"("seed":18446744073709551616)", "bad_request", "seed"},
      {"seed fractional", R"("seed":1.5)", "bad_request", "seed"},
      {"ego driver unknown", R"("ego_driver":"human")", "bad_request", "ego_driver"},
      {"density_per_lane not a boolean", R"("density_per_lane":1)", "bad_request", "density_per_lane"},
  };
  RawClient raw(bridge_port_);
  greet(raw);
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const json reply = ask(raw, std::string(R"({"type":"reset",)") + c.request + "}");
    ASSERT_TRUE(reply.is_object()) << "no reply";
    if (std::string(c.code) == "ok") {
      ASSERT_EQ(reply["status"], "ok") << reply.dump();
      // Served: steps run (a time limit under one step ends the episode on the first).
      for (int i = 0; i < 5; ++i) {
        const json step = ask(raw, R"({"type":"step","accel":1.0,"lane_change":1})");
        ASSERT_EQ(step["status"], "ok") << step.dump();
        if (step["truncated"] == true || step["terminated"] == true) break;
      }
    } else {
      EXPECT_EQ(reply["code"], c.code) << reply.dump();
      EXPECT_NE(reply["message"].get<std::string>().find(c.mentions), std::string::npos) << reply.dump();
      // The error left the environment able to serve the next reset on the same connection.
      const json next = ask(raw, R"({"type":"reset","seed":1,"time_limit_s":2})");
      ASSERT_EQ(next["status"], "ok") << next.dump();
      ASSERT_EQ(ask(raw, R"({"type":"step","accel":0,"lane_change":0})")["status"], "ok");
    }
  }
  EXPECT_TRUE(sumo_->running()) << "no reset in the table made SUMO quit";
  EXPECT_TRUE(bridge_->running());
}

// The bridge loads a copy of the scenario that the test can break and repair.
class RejectedLoad : public FaultStack {
 protected:
  void SetUp() override {
    scenario_ = std::filesystem::temp_directory_path() / ("lc_fault_scenario_" + std::to_string(::getpid()));
    std::filesystem::remove_all(scenario_);
    std::filesystem::copy(LC_SUMO_NET_DIR, scenario_, std::filesystem::copy_options::recursive);
    FaultStack::SetUp();
  }
  void TearDown() override {
    FaultStack::TearDown();
    std::filesystem::remove_all(scenario_);
  }
  std::string sumocfg() const override { return (scenario_ / "lane_change.sumocfg").string(); }
  std::filesystem::path scenario_;  // the scenario copy
};

TEST_F(RejectedLoad, AResetSumoRejectsIsASumoErrorQuotingSumoAndTheNextResetServesAfterSumoIsBack) {
  EnvClient client;
  client.connect("127.0.0.1", bridge_port_);
  client.hello("fault_test");
  client.reset(ResetParams{});
  // SUMO reads the vehicle types again on every load: a broken file makes it quit on the next reset.
  const auto vtypes = scenario_ / "vtypes.add.xml";
  const std::string good = read_text(vtypes);
  std::ofstream(vtypes, std::ios::trunc) << "<additional><vType id=\"traffic\" accel=\"-1\"/></additional>\n";
  try {
    client.reset(ResetParams{});
    FAIL() << "a reset with a broken scenario must fail";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "sumo_error");
    const std::string message = e.what();
    EXPECT_NE(message.find("SUMO said \"Error:"), std::string::npos) << message;
    EXPECT_NE(message.find("accel"), std::string::npos) << "quotes SUMO's complaint: " << message;
    EXPECT_NE(message.find((dir_->path() / "sumo.log").string()), std::string::npos) << message;
  }
  std::ofstream(vtypes, std::ios::trunc) << good;
  for (int i = 0; i < 100 && sumo_->running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_FALSE(sumo_->running()) << "SUMO quits on a load it rejects";
  start_sumo();
  const EpisodeRun run = run_episode(client, ResetParams{}, 100);
  EXPECT_EQ(run.steps, 100);
  EXPECT_TRUE(bridge_->running());
}

}  // namespace
}  // namespace lc::test
