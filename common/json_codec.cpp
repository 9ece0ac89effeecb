#include "json_codec.hpp"

#include <cmath>
#include <cstdlib>
#include <fmt/format.h>

namespace lc {

using nlohmann::json;

namespace {

// Rewrites bare non-finite tokens and out-of-range numbers (outside strings) as the strings
// "NaN" / "Infinity" / "-Infinity", leaving everything else untouched.
std::string quote_non_finite_tokens(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 16);
  bool in_string = false;
  for (std::size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (in_string) {
      out += c;
      if (c == '\\' && i + 1 < text.size()) {
        out += text[i + 1];
        i += 2;
        continue;
      }
      if (c == '"') in_string = false;
      ++i;
      continue;
    }
    if (c == '"') {
      in_string = true;
      out += c;
      ++i;
      continue;
    }
    if (text.substr(i, 3) == "NaN") {
      out += "\"NaN\"";
      i += 3;
      continue;
    }
    if (text.substr(i, 8) == "Infinity") {
      out += "\"Infinity\"";
      i += 8;
      continue;
    }
    if (text.substr(i, 9) == "-Infinity") {
      out += "\"-Infinity\"";
      i += 9;
      continue;
    }
    if (c == '-' || (c >= '0' && c <= '9')) {
      std::size_t end = i + 1;
      while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '.' ||
                                   text[end] == 'e' || text[end] == 'E' || text[end] == '+' || text[end] == '-'))
        ++end;
      const std::string token(text.substr(i, end - i));
      const double value = std::strtod(token.c_str(), nullptr);
      if (std::isinf(value))
        out += value > 0 ? "\"Infinity\"" : "\"-Infinity\"";
      else
        out += token;
      i = end;
      continue;
    }
    out += c;
    ++i;
  }
  return out;
}

bool is_non_finite_text(const std::string& s) {
  return s == "NaN" || s == "Infinity" || s == "-Infinity" || s == "nan" || s == "inf" || s == "-inf";
}

[[noreturn]] void bad_reply(const std::string& what) {
  throw EnvError("bad_reply", "malformed reply from the bridge: " + what);
}

const json& member(const json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end()) bad_reply(fmt::format("missing field '{}'", key));
  return *it;
}

double reply_number(const json& object, const char* key) {
  const json& v = member(object, key);
  if (!v.is_number()) bad_reply(fmt::format("field '{}' is not a number", key));
  return v.get<double>();
}

// A TTC on the wire: a number, or null for +infinity.
double reply_ttc(const json& object, const char* key) {
  const json& v = member(object, key);
  if (v.is_null()) return std::numeric_limits<double>::infinity();
  if (!v.is_number()) bad_reply(fmt::format("field '{}' is neither a number nor null", key));
  return v.get<double>();
}

bool reply_bool(const json& object, const char* key) {
  const json& v = member(object, key);
  if (!v.is_boolean()) bad_reply(fmt::format("field '{}' is not a boolean", key));
  return v.get<bool>();
}

int reply_int(const json& object, const char* key) {
  const json& v = member(object, key);
  if (!v.is_number_integer()) bad_reply(fmt::format("field '{}' is not an integer", key));
  constexpr auto lo = std::numeric_limits<int>::min(), hi = std::numeric_limits<int>::max();
  const bool in_range = v.is_number_unsigned() ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(hi)
                                               : v.get<std::int64_t>() >= lo && v.get<std::int64_t>() <= hi;
  if (!in_range) bad_reply(fmt::format("field '{}' is out of range ({})", key, v.dump()));
  return v.get<int>();
}

json ttc_to_json(double ttc_s) { return std::isfinite(ttc_s) ? json(ttc_s) : json(nullptr); }

}  // namespace

json parse_payload(std::string_view payload) {
  json j = json::parse(payload.begin(), payload.end(), nullptr, false);
  if (j.is_discarded()) {
    const std::string quoted = quote_non_finite_tokens(payload);
    j = json::parse(quoted, nullptr, false);
    if (j.is_discarded()) {
      std::string reason = "not valid JSON";
      try {
        const json reparsed = json::parse(payload.begin(), payload.end());
        reason = reparsed.dump();  // not reached: the first parse failed
      } catch (const json::exception& e) {
        reason = e.what();
      }
      throw EnvError("bad_json", "payload is not valid JSON: " + reason);
    }
  }
  if (!j.is_object()) throw EnvError("bad_json", std::string("payload is JSON but not an object (got ") +
                                                     j.type_name() + ")");
  return j;
}

double read_finite_number(const json& object, const char* key, const char* context,
                          const char* non_finite_code) {
  const auto it = object.find(key);
  if (it == object.end()) throw EnvError("bad_request", fmt::format("{}: missing field '{}'", context, key));
  if (it->is_number()) {
    const double v = it->get<double>();
    if (!std::isfinite(v))
      throw EnvError(non_finite_code, fmt::format("{}: {} is not a finite number (got {})", context, key, v));
    return v;
  }
  if (it->is_string() && is_non_finite_text(it->get_ref<const std::string&>()))
    throw EnvError(non_finite_code, fmt::format("{}: {} is not a finite number (got {})", context, key,
                                                it->get_ref<const std::string&>()));
  throw EnvError("bad_request",
                 fmt::format("{}: field '{}' must be a number (got {} {})", context, key, it->type_name(),
                             it->dump()));
}

std::array<double, kStateDim> state_low(const EnvSpec& spec) {
  std::array<double, kStateDim> low{};
  low[kAEgo] = spec.accel_low_mps2;
  return low;
}

std::array<double, kStateDim> state_high(const EnvSpec& spec) {
  std::array<double, kStateDim> high{};
  for (int i : {kVF1, kVR1, kVF0, kVR0, kVEgo}) high[i] = spec.speed_limit_mps;
  for (int i : {kDF1, kDR1, kDF0, kDR0}) high[i] = spec.missing_gap_m;
  high[kAEgo] = spec.accel_high_mps2;
  return high;
}

json env_spec_to_json(const EnvSpec& spec) {
  json j;
  j["protocol"] = spec.protocol;
  j["sumo_version"] = spec.sumo_version;
  j["bridge_version"] = spec.bridge_version;
  j["state_names"] = kStateNames;
  j["state_units"] = kStateUnits;
  j["state_low"] = state_low(spec);
  j["state_high"] = state_high(spec);
  j["accel_low"] = spec.accel_low_mps2;
  j["accel_high"] = spec.accel_high_mps2;
  j["lane_change_actions"] = spec.lane_change_actions;
  j["step_length_s"] = spec.step_length_s;
  j["decision_period_steps"] = spec.decision_period_steps;
  j["reward_terms"] = kRewardTermNames;
  j["ttc_threshold_s"] = spec.ttc_threshold_s;
  j["missing_gap_m"] = spec.missing_gap_m;
  j["speed_limit_mps"] = spec.speed_limit_mps;
  j["sublane"] = spec.sublane;
  j["road_length_m"] = spec.road_length_m;
  j["lanes"] = spec.lanes;
  return j;
}

EnvSpec env_spec_from_json(const json& j) {
  if (!j.is_object()) bad_reply("spec is not an object");
  EnvSpec spec;
  spec.protocol = reply_int(j, "protocol");
  const json& names = member(j, "state_names");
  if (!names.is_array() || names.size() != kStateDim)
    bad_reply(fmt::format("spec has {} state names, this client expects {}", names.size(), kStateDim));
  for (int i = 0; i < kStateDim; ++i)
    if (!names[i].is_string() || names[i].get<std::string>() != kStateNames[i])
      bad_reply(fmt::format("spec state {} is {}, this client expects {}", i, names[i].dump(), kStateNames[i]));
  const json& terms = member(j, "reward_terms");
  if (!terms.is_array() || terms.size() != kRewardTermNames.size())
    bad_reply("spec reward_terms differ from this client's");
  const json& sumo_version = member(j, "sumo_version");
  const json& bridge_version = member(j, "bridge_version");
  if (!sumo_version.is_string() || !bridge_version.is_string()) bad_reply("spec versions are not strings");
  spec.sumo_version = sumo_version.get<std::string>();
  spec.bridge_version = bridge_version.get<std::string>();
  spec.accel_low_mps2 = reply_number(j, "accel_low");
  spec.accel_high_mps2 = reply_number(j, "accel_high");
  spec.lane_change_actions = reply_int(j, "lane_change_actions");
  spec.step_length_s = reply_number(j, "step_length_s");
  spec.decision_period_steps = reply_int(j, "decision_period_steps");
  spec.ttc_threshold_s = reply_number(j, "ttc_threshold_s");
  spec.missing_gap_m = reply_number(j, "missing_gap_m");
  spec.sublane = reply_bool(j, "sublane");
  spec.road_length_m = reply_number(j, "road_length_m");
  spec.lanes = reply_int(j, "lanes");
  // speed_limit_mps is newer than the first spec layout: fall back to state_high's ego speed entry.
  if (j.contains("speed_limit_mps")) {
    spec.speed_limit_mps = reply_number(j, "speed_limit_mps");
  } else {
    const json& high = member(j, "state_high");
    if (!high.is_array() || high.size() != kStateDim || !high[kVEgo].is_number())
      bad_reply("spec state_high is not an array of 10 numbers");
    spec.speed_limit_mps = high[kVEgo].get<double>();
  }
  return spec;
}

json hello_request(const std::string& client_name, int protocol) {
  return json{{"type", "hello"}, {"protocol", protocol}, {"client", client_name}};
}

const char* ego_driver_name(EgoDriver driver) { return driver == EgoDriver::kSumo ? "sumo" : "agent"; }

json reset_request(const ResetParams& params) {
  return json{{"type", "reset"},
              {"seed", params.seed},
              {"density_veh_per_km", params.density_veh_per_km},
              {"density_per_lane", params.density_per_lane},
              {"ego_driver", ego_driver_name(params.ego_driver)},
              {"time_limit_s", params.time_limit_s},
              {"ego_lane_change_mode", params.ego_lane_change_mode},
              {"accel_lag_alpha", params.accel_lag_alpha},
              {"jerk_weight", params.jerk_weight}};
}

namespace {

// Reads request[key] as a number accepted by `ok`; anything else (another type, non-finite, out of range) is
// bad_request naming the field, the accepted range and the value received.
template <class Accept>
double read_ranged_number(const json& value, const char* key, const char* range, Accept ok) {
  if (value.is_number() && std::isfinite(value.get<double>()) && ok(value.get<double>())) return value.get<double>();
  const std::string got = value.is_number() ? fmt::format("{}", value.get<double>()) : value.dump();
  throw EnvError("bad_request", fmt::format("reset: field '{}' must be {} (got {})", key, range, got));
}

}  // namespace

ResetParams reset_params_from_request(const json& request) {
  ResetParams params;
  if (const auto it = request.find("seed"); it != request.end()) {
    if (!it->is_number_unsigned())
      throw EnvError("bad_request", "reset: field 'seed' must be an integer in [0, 2^64-1] (got " + it->dump() + ")");
    params.seed = it->get<std::uint64_t>();
  }
  if (request.contains("density_veh_per_km")) {
    params.density_veh_per_km = read_finite_number(request, "density_veh_per_km", "reset");
    if (params.density_veh_per_km < 0 || params.density_veh_per_km > 200)
      throw EnvError("bad_request", fmt::format("reset: density_veh_per_km must be in [0, 200] (got {})",
                                                params.density_veh_per_km));
  }
  if (const auto it = request.find("density_per_lane"); it != request.end()) {
    if (!it->is_boolean())
      throw EnvError("bad_request", "reset: field 'density_per_lane' must be a boolean (got " + it->dump() + ")");
    params.density_per_lane = it->get<bool>();
  }
  if (const auto it = request.find("ego_driver"); it != request.end()) {
    if (*it == "agent")
      params.ego_driver = EgoDriver::kAgent;
    else if (*it == "sumo")
      params.ego_driver = EgoDriver::kSumo;
    else
      throw EnvError("bad_request", "reset: ego_driver must be \"agent\" or \"sumo\" (got " + it->dump() + ")");
  }
  if (request.contains("time_limit_s")) {
    params.time_limit_s = read_finite_number(request, "time_limit_s", "reset");
    if (params.time_limit_s <= 0)
      throw EnvError("bad_request", fmt::format("reset: time_limit_s must be > 0 (got {})", params.time_limit_s));
  }
  if (const auto it = request.find("ego_lane_change_mode"); it != request.end()) {
    const bool in_range = it->is_number_unsigned() && it->get<std::uint64_t>() <= kMaxLaneChangeMode;
    if (!in_range)
      throw EnvError("bad_request", fmt::format("reset: field 'ego_lane_change_mode' must be an integer in [0, {}] "
                                                "(a SUMO lane-change mode) (got {})",
                                                kMaxLaneChangeMode, it->dump()));
    params.ego_lane_change_mode = static_cast<int>(it->get<std::uint64_t>());
  }
  if (const auto it = request.find("accel_lag_alpha"); it != request.end())
    params.accel_lag_alpha = read_ranged_number(*it, "accel_lag_alpha", "a number in (0, 1] (1: no lag)",
                                                [](double x) { return x > 0.0 && x <= 1.0; });
  if (const auto it = request.find("jerk_weight"); it != request.end())
    params.jerk_weight = read_ranged_number(*it, "jerk_weight", "a finite number >= 0",
                                            [](double x) { return x >= 0.0; });
  return params;
}

json step_request(const Action& action) {
  return json{{"type", "step"}, {"accel", action.accel_mps2}, {"lane_change", action.lane_change}};
}

void write_step_request(std::string& out, const Action& action) {
  out += R"({"type":"step","accel":)";
  const double a = action.accel_mps2;
  if (std::isnan(a))
    out += "NaN";
  else if (std::isinf(a))
    out += a > 0 ? "Infinity" : "-Infinity";
  else
    fmt::format_to(std::back_inserter(out), "{}", a);  // shortest round-trip form
  fmt::format_to(std::back_inserter(out), R"(,"lane_change":{}}})", action.lane_change);
}

Action action_from_request(const json& request, bool actions_optional) {
  Action action;
  if (!actions_optional || request.contains("accel"))
    action.accel_mps2 = read_finite_number(request, "accel", "step", "non_finite_action");
  if (const auto it = request.find("lane_change"); it != request.end()) {
    if (!it->is_number_integer() || (it->get<std::int64_t>() != 0 && it->get<std::int64_t>() != 1))
      throw EnvError("bad_request", "step: lane_change must be 0 (keep) or 1 (change) (got " + it->dump() + ")");
    action.lane_change = static_cast<int>(it->get<std::int64_t>());
  } else if (!actions_optional) {
    throw EnvError("bad_request", "step: missing field 'lane_change'");
  }
  return action;
}

json step_result_to_json(const StepResult& r, const char* type) {
  json j;
  j["status"] = "ok";
  j["type"] = type;
  j["state"] = r.state;
  j["reward"] = r.reward;
  j["reward_terms"] = json{{"r_lc", r.terms.r_lc},
                           {"r_spd", r.terms.r_spd},
                           {"r_dis", r.terms.r_dis},
                           {"r_collision", r.terms.r_collision},
                           {"r_jerk", r.terms.r_jerk}};
  j["cost"] = r.cost;
  j["ttc_leader_s"] = ttc_to_json(r.ttc_leader_s);
  j["ttc_follower_s"] = ttc_to_json(r.ttc_follower_s);
  j["terminated"] = r.terminated;
  j["truncated"] = r.truncated;
  j["lane_change_allowed"] = r.lane_change_allowed;
  j["info"] = json{{"collided", r.collided},
                   {"lane_change_executed", r.lane_change_executed},
                   {"lane_change_commanded", r.lane_change_commanded},
                   {"accel_commanded_mps2", r.accel_commanded_mps2},
                   {"accel_executed_mps2", r.accel_executed_mps2},
                   {"ego_lane", r.ego_lane},
                   {"ego_pos_m", r.ego_pos_m},
                   {"ego_speed_mps", r.ego_speed_mps},
                   {"sim_time_s", r.sim_time_s},
                   {"episode_step", r.episode_step}};
  return j;
}

StepResult step_result_from_json(const json& reply) {
  StepResult r;
  const json& state = member(reply, "state");
  if (!state.is_array() || state.size() != kStateDim)
    bad_reply(fmt::format("'state' is not an array of {} numbers", kStateDim));
  for (int i = 0; i < kStateDim; ++i) {
    if (!state[i].is_number()) bad_reply(fmt::format("state[{}] is not a number", i));
    r.state[i] = state[i].get<double>();
  }
  r.reward = reply_number(reply, "reward");
  const json& terms = member(reply, "reward_terms");
  if (!terms.is_object()) bad_reply("'reward_terms' is not an object");
  r.terms.r_lc = reply_number(terms, "r_lc");
  r.terms.r_spd = reply_number(terms, "r_spd");
  r.terms.r_dis = reply_number(terms, "r_dis");
  r.terms.r_collision = reply_number(terms, "r_collision");
  r.terms.r_jerk = reply_number(terms, "r_jerk");
  r.cost = reply_number(reply, "cost");
  r.ttc_leader_s = reply_ttc(reply, "ttc_leader_s");
  r.ttc_follower_s = reply_ttc(reply, "ttc_follower_s");
  r.terminated = reply_bool(reply, "terminated");
  r.truncated = reply_bool(reply, "truncated");
  r.lane_change_allowed = reply_bool(reply, "lane_change_allowed");
  const json& info = member(reply, "info");
  if (!info.is_object()) bad_reply("'info' is not an object");
  r.collided = reply_bool(info, "collided");
  r.lane_change_executed = reply_bool(info, "lane_change_executed");
  r.lane_change_commanded = reply_int(info, "lane_change_commanded");
  r.accel_commanded_mps2 = reply_number(info, "accel_commanded_mps2");
  r.accel_executed_mps2 = reply_number(info, "accel_executed_mps2");
  r.ego_lane = reply_int(info, "ego_lane");
  r.ego_pos_m = reply_number(info, "ego_pos_m");
  r.ego_speed_mps = reply_number(info, "ego_speed_mps");
  r.sim_time_s = reply_number(info, "sim_time_s");
  r.episode_step = reply_int(info, "episode_step");
  return r;
}

json error_reply(const std::string& code, const std::string& message) {
  return json{{"status", "error"}, {"code", code}, {"message", message}};
}

std::string dump_json(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string error_reply_text(const std::string& code, const std::string& message) {
  return dump_json(error_reply(code, message));
}

void throw_if_error_reply(const json& reply) {
  const auto status = reply.find("status");
  if (status == reply.end() || !status->is_string()) bad_reply("no 'status' string");
  if (*status == "ok") return;
  if (*status != "error") bad_reply("status is " + status->dump());
  const auto code = reply.find("code");
  const auto message = reply.find("message");
  const std::string text = message != reply.end() && message->is_string() ? message->get<std::string>()
                                                                          : "bridge reported an error without message";
  if (code == reply.end() || !code->is_string()) bad_reply("error reply without a 'code' string: " + text);
  const std::string name = code->get<std::string>();
  // `connection` and `bad_reply` are the client's own findings (PROTOCOL.md): a bridge never sends them, so one
  // that does breaks the protocol, and its connection is still open.
  if (name == "connection" || name == "bad_reply")
    bad_reply("error reply with the client-side code '" + name + "', which a bridge never sends: " + text);
  throw EnvError(name, text);
}

}  // namespace lc
