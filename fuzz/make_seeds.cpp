// Writes the seed corpora of the fuzz targets from valid requests and replies made by the protocol's own
// codec, plus a few malformed ones and the regression inputs of past findings.
// Usage: make_seeds OUT_DIR   (writes OUT_DIR/bridge_request/* and OUT_DIR/client_reply/*)
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "env_types.hpp"
#include "frame.hpp"
#include "json_codec.hpp"
#include "step_reply_text.hpp"

namespace {

using nlohmann::json;
using namespace lc;
namespace fs = std::filesystem;

// Payloads framed one after another: a client's byte stream.
std::string stream(std::initializer_list<std::string> payloads) {
  std::string out;
  for (const auto& p : payloads) append_frame(out, p);
  return out;
}

// A raw frame header declaring n bytes.
std::string header(std::uint32_t n) {
  const auto h = encode_frame_header(n);
  return std::string(reinterpret_cast<const char*>(h.data()), h.size());
}

void write(const fs::path& dir, const std::string& name, const std::string& bytes) {
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

StepResult sample_step() {
  StepResult r;
  r.state = {12.5, 40.0, 11.0, 200.0, 13.1, 25.5, 9.0, 18.25, 12.0, -0.5};
  r.terms.r_spd = -0.31;
  r.terms.r_jerk = -0.0075;
  r.reward = r.terms.total();
  r.ttc_leader_s = 5.1;
  r.lane_change_allowed = false;
  r.accel_commanded_mps2 = 1.5;
  r.accel_executed_mps2 = 1.5;
  r.ego_pos_m = 123.4;
  r.ego_speed_mps = 9.1;
  r.sim_time_s = 12.3;
  r.episode_step = 41;
  return r;
}

void bridge_request_seeds(const fs::path& dir) {
  const std::string hello = dump_json(hello_request("fuzz"));
  const std::string reset = dump_json(reset_request(ResetParams{}));
  ResetParams sumo_driver;
  sumo_driver.seed = 4;
  sumo_driver.ego_driver = EgoDriver::kSumo;
  sumo_driver.time_limit_s = 0.5;
  ResetParams failing;
  failing.seed = 7;  // the scripted environment's failing reset
  std::string step;
  write_step_request(step, Action{1.5, 0});
  std::string change;
  write_step_request(change, Action{-2.0, 1});
  std::string nan_step;
  write_step_request(nan_step, Action{std::numeric_limits<double>::quiet_NaN(), 0});
  write(dir, "hello", stream({hello}));
  write(dir, "hello_spec_close", stream({hello, R"({"type":"spec"})", R"({"type":"close"})"}));
  write(dir, "episode", stream({hello, reset, step, change, step, step, nan_step, step, R"({"type":"close"})"}));
  write(dir, "sumo_driver", stream({hello, dump_json(reset_request(sumo_driver)), R"({"type":"step"})",
                                    R"({"type":"step"})", R"({"type":"step"})", R"({"type":"step"})",
                                    R"({"type":"step"})", R"({"type":"step"})"}));
  write(dir, "failing_reset", stream({hello, dump_json(reset_request(failing)), step, reset, step}));
  write(dir, "before_hello", stream({reset, step, R"({"type":"spec"})", hello}));
  write(dir, "bad_json", stream({hello, "{\"type\":", "[1,2]", "\"step\"", "{}", R"({"type":7})"}));
  write(dir, "unknown_type", stream({hello, R"({"type":"jump"})", reset}));
  write(dir, "bad_reset", stream({hello, R"({"type":"reset","seed":-1})", R"({"type":"reset","density_veh_per_km":"x"})",
                                  R"({"type":"reset","time_limit_s":0})", R"({"type":"reset","ego_driver":"me"})",
                                  R"({"type":"reset","density_per_lane":1})", R"({"type":"reset","seed":1e999})"}));
  write(dir, "bad_step", stream({hello, reset, R"({"type":"step","accel":"1","lane_change":0})",
                                 R"({"type":"step","accel":Infinity,"lane_change":0})",
                                 R"({"type":"step","accel":1,"lane_change":2})", R"({"type":"step","accel":1})"}));
  write(dir, "version_mismatch", stream({R"({"type":"hello","protocol":2})", hello}));
  write(dir, "empty_frame", stream({hello}) + header(0) + stream({hello}));
  write(dir, "oversized_frame", stream({hello}) + header(kMaxFramePayloadBytes + 1) + "{}");
  write(dir, "mid_frame", stream({hello}) + header(200) + R"({"type":"spec"})");
  write(dir, "mid_header", stream({hello}) + std::string("\0\0", 2));
}

void client_reply_seeds(const fs::path& dir) {
  const EnvSpec spec;
  const std::string hello_reply =
      dump_json(json{{"status", "ok"}, {"type", "hello"}, {"protocol", 1}, {"spec", env_spec_to_json(spec)}});
  const std::string spec_reply =
      dump_json(json{{"status", "ok"}, {"type", "spec"}, {"protocol", 1}, {"spec", env_spec_to_json(spec)}});
  StepResult first;
  first.state[kVEgo] = 8.33;
  std::string reset_reply;
  write_step_reply(reset_reply, first, "reset");
  std::string step_reply;
  write_step_reply(step_reply, sample_step(), "step");
  const std::string tree_step_reply = dump_json(step_result_to_json(sample_step(), "step"));
  // Framed by the harness ('f'), or raw bytes with the harness writing them as they are.
  write(dir, "hello", "hf" + hello_reply);
  write(dir, "spec", "sf" + spec_reply);
  write(dir, "reset", "rf" + reset_reply);
  write(dir, "step", "tf" + step_reply);
  write(dir, "step_tree_order", "tf" + tree_step_reply);
  write(dir, "step_raw", "tr" + stream({step_reply}));
  write(dir, "step_truncated", "tr" + stream({step_reply}).substr(0, 100));
  write(dir, "hello_raw_two_frames", "hr" + stream({hello_reply, step_reply}));
  for (const char* code : {"busy", "not_reset", "sumo_error", "bad_request", "version_mismatch", "frame_too_large"})
    write(dir, std::string("error_") + code, "tf" + error_reply_text(code, std::string("bridge says ") + code));
  write(dir, "error_no_code", "tf" + std::string(R"({"status":"error","message":"m"})"));
  // Regression: a bridge-sent error reply with the client's own code `connection` reached the caller as a
  // connection loss while the socket stayed open; it must give bad_reply (the fuzzer's input, byte for byte).
  write(dir, "regression_peer_connection_code",
        "tf" + std::string(R"({"code":"connection","message":"bridge sa{s sumo_err$r","status":"error"})"));
  write(dir, "regression_peer_bad_reply_code", "rf" + error_reply_text("bad_reply", "bridge says bad_reply"));
  write(dir, "status_other", "rf" + std::string(R"({"status":"maybe"})"));
  write(dir, "not_object", "hf[1,2,3]");
  write(dir, "oversized_header", "tr" + header(kMaxFramePayloadBytes + 1) + step_reply);
  write(dir, "empty_header", "sr" + header(0));
  write(dir, "short_header", "hr" + std::string("\0\0", 2));
  write(dir, "ttc_null", "tf" + dump_json(step_result_to_json(first, "step")));
  // Regressions: replies the one-pass reader accepted although they are malformed, and integers read
  // modulo 2^32; each must give bad_reply.
  const auto edit = [&](const std::string& from, const std::string& to) {
    std::string reply = step_reply;
    reply.replace(reply.find(from), from.size(), to);
    return "tf" + reply;
  };
  write(dir, "regression_state_not_numbers", edit(R"("state":[)", R"("state":["x",{},[],)"));
  write(dir, "regression_repeated_field", edit(R"("reward":)", R"("reward":1,"reward":"x","x":)"));
  write(dir, "regression_repeated_info", edit("}}", R"(},"info":7})"));
  write(dir, "regression_repeated_terms", edit(R"("cost":)", R"("reward_terms":{},"cost":)"));
  write(dir, "regression_int_overflow", edit(R"("episode_step":41)", R"("episode_step":4294967337)"));
  write(dir, "regression_negative_int_overflow", edit(R"("ego_lane":0)", R"("ego_lane":-4294967296)"));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds OUT_DIR\n");
    return 2;
  }
  const fs::path out(argv[1]);
  fs::create_directories(out / "bridge_request");
  fs::create_directories(out / "client_reply");
  bridge_request_seeds(out / "bridge_request");
  client_reply_seeds(out / "client_reply");
  return 0;
}
