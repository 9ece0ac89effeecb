// JSON codec of the bridge protocol (PROTOCOL.md): requests, replies, env spec, error replies.
// Decoders throw lc::EnvError with the PROTOCOL.md code ("bad_json", "bad_request",
// "non_finite_action", ...) and a message naming the offending field.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "env_types.hpp"

namespace lc {

// Names of the five reward terms, in RewardTerms order.
inline constexpr std::array<const char*, 5> kRewardTermNames = {"r_lc", "r_spd", "r_dis", "r_collision",
                                                                "r_jerk"};

// Units of the state variables, in StateIndex order.
inline constexpr std::array<const char*, kStateDim> kStateUnits = {"m/s", "m", "m/s", "m", "m/s",
                                                                    "m",   "m/s", "m", "m/s", "m/s^2"};

// Parses a payload into a JSON object. Accepts the bare tokens NaN, Infinity, -Infinity (as Python's
// json.dumps writes them) and numbers beyond double range, read as strings "NaN"/"Infinity"/"-Infinity"
// so that number fields report them as non-finite. Throws EnvError("bad_json") otherwise.
nlohmann::json parse_payload(std::string_view payload);

// Reads object[key] as a finite number; throws "non_finite_action" (when non_finite_code says so) or
// "bad_request" naming context and key. Used for every numeric request field.
double read_finite_number(const nlohmann::json& object, const char* key, const char* context,
                          const char* non_finite_code = "bad_request");

// Lower bounds of the state variables for scaling (not clipping), StateIndex order.
std::array<double, kStateDim> state_low(const EnvSpec& spec);
// Upper bounds of the state variables for scaling (speeds: the speed limit; gaps: missing_gap_m).
std::array<double, kStateDim> state_high(const EnvSpec& spec);

// Spec as sent in the hello/spec reply's "spec" member.
nlohmann::json env_spec_to_json(const EnvSpec& spec);
// Spec from a "spec" member; throws EnvError("bad_reply") when fields are missing or the state layout
// differs from this build's (names, dimension).
EnvSpec env_spec_from_json(const nlohmann::json& j);

// Request {"type":"hello","protocol":1,"client":name}.
nlohmann::json hello_request(const std::string& client_name, int protocol = kProtocolVersion);

// Request {"type":"reset",...} with every field.
nlohmann::json reset_request(const ResetParams& params);
// Reset parameters from a reset request (absent fields take their defaults).
ResetParams reset_params_from_request(const nlohmann::json& request);

// Request {"type":"step","accel":..,"lane_change":..}.
nlohmann::json step_request(const Action& action);
// Step request as text, written without building a JSON tree (the hot path of a client).
// Non-finite accel is written as NaN / Infinity / -Infinity.
void write_step_request(std::string& out, const Action& action);
// Action from a step request. accel: finite number ("non_finite_action" if not finite);
// lane_change: 0 or 1. Both may be omitted (0) only when actions_optional (ego driven by SUMO).
Action action_from_request(const nlohmann::json& request, bool actions_optional);

// Reply {"status":"ok","type":type, ...step fields...}.
nlohmann::json step_result_to_json(const StepResult& result, const char* type);
// Step fields of an ok reset/step reply; TTC null reads as +infinity. Throws EnvError("bad_reply").
StepResult step_result_from_json(const nlohmann::json& reply);

// Reply {"status":"error","code":code,"message":message}.
nlohmann::json error_reply(const std::string& code, const std::string& message);
// The same reply as JSON text; invalid UTF-8 in the message (e.g. echoed garbage) becomes U+FFFD.
std::string error_reply_text(const std::string& code, const std::string& message);
// JSON text of j, invalid UTF-8 replaced by U+FFFD (never throws on bad strings).
std::string dump_json(const nlohmann::json& j);
// Throws EnvError(code, message) when reply is an error reply; EnvError("bad_reply") when it has no
// valid status, or is an error reply without a code string.
void throw_if_error_reply(const nlohmann::json& reply);

// Text of the ego driver on the wire: "agent" or "sumo".
const char* ego_driver_name(EgoDriver driver);

}  // namespace lc
