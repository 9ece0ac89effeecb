#include "step_reply_text.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>

namespace lc {

namespace {

void put(std::string& out, double v) {
  if (std::isfinite(v))
    fmt::format_to(std::back_inserter(out), "{}", v);  // shortest form that reads back exactly
  else
    out += "null";
}

void put(std::string& out, bool v) { out += v ? "true" : "false"; }

void put(std::string& out, int v) { fmt::format_to(std::back_inserter(out), "{}", v); }

// Fields of a step reply, one bit each in the SAX reader's "seen" mask.
enum Field : int {
  kReward = kStateDim, kRLc, kRSpd, kRDis, kRCollision, kRJerk, kCost, kTtcLeader, kTtcFollower, kTerminated,
  kTruncated, kAllowed, kCollided, kLcExecuted, kLcCommanded, kAccelCommanded, kAccelExecuted, kEgoLane, kEgoPos,
  kEgoSpeed, kSimTime, kEpisodeStep, kStatusOk, kFieldCount
};
static_assert(kFieldCount <= 64);

// SAX handler filling a StepResult; any surprise makes it stop (return false).
class StepReplyReader {
 public:
  using json = nlohmann::json;
  explicit StepReplyReader(StepResult& r) : r_(r) {}
  bool complete() const { return seen_ == (std::uint64_t{1} << kFieldCount) - 1; }

  bool null() {
    if (skip_ > 0) return true;
    if (section_ != kTop) return false;
    if (key_ == "ttc_leader_s") return set(kTtcLeader, r_.ttc_leader_s, std::numeric_limits<double>::infinity());
    if (key_ == "ttc_follower_s") return set(kTtcFollower, r_.ttc_follower_s, std::numeric_limits<double>::infinity());
    return !is_known_key();  // unknown fields are ignored
  }
  bool boolean(bool v) {
    if (skip_ > 0) return true;
    if (section_ == kTop) {
      if (key_ == "terminated") return set(kTerminated, r_.terminated, v);
      if (key_ == "truncated") return set(kTruncated, r_.truncated, v);
      if (key_ == "lane_change_allowed") return set(kAllowed, r_.lane_change_allowed, v);
      return !is_known_key();
    }
    if (section_ == kInfo) {
      if (key_ == "collided") return set(kCollided, r_.collided, v);
      if (key_ == "lane_change_executed") return set(kLcExecuted, r_.lane_change_executed, v);
      return !is_known_key();
    }
    return false;
  }
  bool number_integer(json::number_integer_t v) { return skip_ > 0 || integer(v); }
  bool number_unsigned(json::number_unsigned_t v) {
    if (skip_ > 0) return true;
    if (v > static_cast<json::number_unsigned_t>(std::numeric_limits<int>::max())) return number(static_cast<double>(v));
    return integer(static_cast<std::int64_t>(v));
  }
  bool number_float(json::number_float_t v, const json::string_t&) {
    if (skip_ > 0) return true;
    if (section_ == kInfo && (key_ == "ego_lane" || key_ == "episode_step" || key_ == "lane_change_commanded"))
      return false;  // must be integers
    return number(v);
  }
  bool string(json::string_t& v) {
    if (skip_ > 0) return true;
    if (section_ == kTop && key_ == "status") {
      if (v != "ok") return false;
      seen_ |= std::uint64_t{1} << kStatusOk;
      return true;
    }
    return section_ != kState && !is_known_key();  // a string where a number or boolean belongs
  }
  bool binary(json::binary_t&) { return false; }
  bool start_object(std::size_t) {
    if (skip_ > 0 || (depth_ > 0 && !enter_section())) {
      if (skip_ == 0 && (section_ == kState || is_known_key())) return false;  // an object in a field's place
      ++skip_;  // an object this reader does not know: ignored with all it holds
      return true;
    }
    ++depth_;
    return true;
  }
  bool end_object() {
    if (skip_ > 0) {
      --skip_;
      return true;
    }
    if (--depth_ == 1) section_ = kTop;
    return true;
  }
  bool start_array(std::size_t) {
    if (skip_ > 0 || section_ != kTop || key_ != "state") {
      if (skip_ == 0 && (section_ == kState || is_known_key())) return false;  // an array in a field's place
      ++skip_;
      return true;
    }
    if (index_ != 0) return false;  // a repeated state: left to the tree decoder
    section_ = kState;
    return true;
  }
  bool end_array() {
    if (skip_ > 0) {
      --skip_;
      return true;
    }
    section_ = kTop;
    return index_ == kStateDim;
  }
  bool key(json::string_t& k) {
    key_ = k;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) { return false; }

 private:
  enum Section { kTop, kTerms, kInfo, kState };

  // Enters reward_terms or info from the top level; false for any other object.
  bool enter_section() {
    if (depth_ != 1 || section_ != kTop) return false;
    const int bit = key_ == "reward_terms" ? 1 : key_ == "info" ? 2 : 0;
    if (bit == 0 || (sections_entered_ & bit)) return false;  // not a section, or a repeated one
    sections_entered_ |= bit;
    section_ = bit == 1 ? kTerms : kInfo;
    return true;
  }

  template <typename T>
  bool set(int field, T& slot, T v) {
    if (seen_ & (std::uint64_t{1} << field)) return false;  // a repeated field: left to the tree decoder
    slot = v;
    seen_ |= std::uint64_t{1} << field;
    return true;
  }
  // True when key_ is a field of a step reply in the current section (its value must have the field's type).
  bool is_known_key() const {
    switch (section_) {
      case kTop:
        return key_ == "status" || key_ == "state" || key_ == "reward" || key_ == "reward_terms" || key_ == "cost" ||
               key_ == "ttc_leader_s" || key_ == "ttc_follower_s" || key_ == "terminated" || key_ == "truncated" ||
               key_ == "lane_change_allowed" || key_ == "info";
      case kTerms:
        return key_ == "r_lc" || key_ == "r_spd" || key_ == "r_dis" || key_ == "r_collision" || key_ == "r_jerk";
      case kInfo:
        return key_ == "collided" || key_ == "lane_change_executed" || key_ == "lane_change_commanded" ||
               key_ == "accel_commanded_mps2" || key_ == "accel_executed_mps2" || key_ == "ego_lane" ||
               key_ == "ego_pos_m" || key_ == "ego_speed_mps" || key_ == "sim_time_s" || key_ == "episode_step";
      case kState:
        return false;
    }
    return false;
  }
  bool integer(std::int64_t v) {
    if (section_ == kInfo && (key_ == "ego_lane" || key_ == "episode_step" || key_ == "lane_change_commanded") &&
        (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()))
      return false;  // an integer field out of int range
    if (section_ == kInfo) {
      if (key_ == "ego_lane") return set(kEgoLane, r_.ego_lane, static_cast<int>(v));
      if (key_ == "episode_step") return set(kEpisodeStep, r_.episode_step, static_cast<int>(v));
      if (key_ == "lane_change_commanded") return set(kLcCommanded, r_.lane_change_commanded, static_cast<int>(v));
    }
    return number(static_cast<double>(v));
  }
  bool number(double v) {
    switch (section_) {
      case kState:
        if (index_ >= kStateDim) return false;
        r_.state[index_] = v;
        seen_ |= std::uint64_t{1} << index_;
        ++index_;
        return true;
      case kTop:
        if (key_ == "reward") return set(kReward, r_.reward, v);
        if (key_ == "cost") return set(kCost, r_.cost, v);
        if (key_ == "ttc_leader_s") return set(kTtcLeader, r_.ttc_leader_s, v);
        if (key_ == "ttc_follower_s") return set(kTtcFollower, r_.ttc_follower_s, v);
        return !is_known_key();
      case kTerms:
        if (key_ == "r_lc") return set(kRLc, r_.terms.r_lc, v);
        if (key_ == "r_spd") return set(kRSpd, r_.terms.r_spd, v);
        if (key_ == "r_dis") return set(kRDis, r_.terms.r_dis, v);
        if (key_ == "r_collision") return set(kRCollision, r_.terms.r_collision, v);
        if (key_ == "r_jerk") return set(kRJerk, r_.terms.r_jerk, v);
        return true;
      case kInfo:
        if (key_ == "accel_commanded_mps2") return set(kAccelCommanded, r_.accel_commanded_mps2, v);
        if (key_ == "accel_executed_mps2") return set(kAccelExecuted, r_.accel_executed_mps2, v);
        if (key_ == "ego_pos_m") return set(kEgoPos, r_.ego_pos_m, v);
        if (key_ == "ego_speed_mps") return set(kEgoSpeed, r_.ego_speed_mps, v);
        if (key_ == "sim_time_s") return set(kSimTime, r_.sim_time_s, v);
        return !is_known_key();
    }
    return false;
  }

  StepResult& r_;              // filled in place
  std::string key_;            // the last key read
  Section section_ = kTop;     // where the reader is
  int depth_ = 0;              // object nesting depth (known objects only)
  int skip_ = 0;               // nesting depth inside an ignored object or array
  int index_ = 0;              // next state index
  std::uint64_t seen_ = 0;     // fields read (bit per Field)
  int sections_entered_ = 0;   // reward_terms (bit 0) and info (bit 1) already read
};

}  // namespace

void write_step_reply(std::string& out, const StepResult& r, const char* type) {
  out += R"({"status":"ok","type":")";
  out += type;
  out += R"(","state":[)";
  for (int i = 0; i < kStateDim; ++i) {
    if (i) out += ',';
    put(out, r.state[i]);
  }
  out += R"(],"reward":)";
  put(out, r.reward);
  out += R"(,"reward_terms":{"r_lc":)";
  put(out, r.terms.r_lc);
  out += R"(,"r_spd":)";
  put(out, r.terms.r_spd);
  out += R"(,"r_dis":)";
  put(out, r.terms.r_dis);
  out += R"(,"r_collision":)";
  put(out, r.terms.r_collision);
  out += R"(,"r_jerk":)";
  put(out, r.terms.r_jerk);
  out += R"(},"cost":)";
  put(out, r.cost);
  out += R"(,"ttc_leader_s":)";
  put(out, r.ttc_leader_s);
  out += R"(,"ttc_follower_s":)";
  put(out, r.ttc_follower_s);
  out += R"(,"terminated":)";
  put(out, r.terminated);
  out += R"(,"truncated":)";
  put(out, r.truncated);
  out += R"(,"lane_change_allowed":)";
  put(out, r.lane_change_allowed);
  out += R"(,"info":{"collided":)";
  put(out, r.collided);
  out += R"(,"lane_change_executed":)";
  put(out, r.lane_change_executed);
  out += R"(,"lane_change_commanded":)";
  put(out, r.lane_change_commanded);
  out += R"(,"accel_commanded_mps2":)";
  put(out, r.accel_commanded_mps2);
  out += R"(,"accel_executed_mps2":)";
  put(out, r.accel_executed_mps2);
  out += R"(,"ego_lane":)";
  put(out, r.ego_lane);
  out += R"(,"ego_pos_m":)";
  put(out, r.ego_pos_m);
  out += R"(,"ego_speed_mps":)";
  put(out, r.ego_speed_mps);
  out += R"(,"sim_time_s":)";
  put(out, r.sim_time_s);
  out += R"(,"episode_step":)";
  put(out, r.episode_step);
  out += "}}";
}

bool try_read_step_reply(std::string_view payload, StepResult& result) {
  StepResult r;
  StepReplyReader reader(r);
  const bool ok = nlohmann::json::sax_parse(payload.begin(), payload.end(), &reader,
                                            nlohmann::json::input_format_t::json, true);
  if (!ok || !reader.complete()) return false;
  result = r;
  return true;
}

}  // namespace lc
