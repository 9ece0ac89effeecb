#include "request_handler.hpp"

#include <fmt/format.h>

#include "activity.hpp"
#include "json_codec.hpp"
#include "step_reply_text.hpp"

namespace lc {

using nlohmann::json;

namespace {

Reply error(const std::string& code, const std::string& message, bool close = false) {
  return Reply{error_reply_text(code, message), close, true};
}

json spec_reply(const char* type, const EnvSpec& spec) {
  return json{{"status", "ok"}, {"type", type}, {"protocol", kProtocolVersion}, {"spec", env_spec_to_json(spec)}};
}

}  // namespace

RequestHandler::RequestHandler(Environment& env) : env_(env) {}

Reply RequestHandler::handle(std::string_view payload) {
  try {
    try {
      return dispatch(payload);
    } catch (const EnvError& e) {
      return error(e.code, e.what());
    } catch (const std::exception& e) {
      return error("bad_request", std::string("request failed: ") + e.what());
    }
  } catch (const std::exception&) {
    // Building the error reply failed (e.g. out of memory): a fixed reply still answers the request.
    return Reply{R"({"code":"bad_request","message":"request failed","status":"error"})", false, true};
  }
}

Reply RequestHandler::dispatch(std::string_view payload) {
  const json request = parse_payload(payload);
  const auto type_it = request.find("type");
  if (type_it == request.end()) throw EnvError("bad_request", "request has no 'type' field");
  if (!type_it->is_string())
    throw EnvError("bad_request", "request field 'type' must be a string (got " + type_it->dump() + ")");
  const std::string& type = type_it->get_ref<const std::string&>();
  // The heartbeat shows the request while it is served (TraCI calls inside it show as their own phase).
  const auto serving = BridgeActivity::instance().enter(BridgePhase::kRequest, type + " request");

  if (type == "hello") {
    const auto protocol = request.find("protocol");
    if (protocol == request.end()) throw EnvError("bad_request", "hello: missing field 'protocol'");
    if (!protocol->is_number_integer())
      throw EnvError("bad_request", "hello: field 'protocol' must be an integer (got " + protocol->dump() + ")");
    if (protocol->get<std::int64_t>() != kProtocolVersion)
      return error("version_mismatch",
                   fmt::format("hello: this bridge speaks protocol {}, the client asked for {}", kProtocolVersion,
                               protocol->get<std::int64_t>()),
                   true);
    if (const auto client = request.find("client"); client != request.end()) {
      if (!client->is_string())
        throw EnvError("bad_request", "hello: field 'client' must be a string (got " + client->dump() + ")");
      client_name_ = client->get<std::string>();
    }
    greeted_ = true;
    return Reply{dump_json(spec_reply("hello", env_.spec())), false};
  }
  const bool known = type == "spec" || type == "reset" || type == "step" || type == "close";
  if (!known)
    throw EnvError("unknown_type",
                   "unknown request type \"" + type + "\" (expected hello, spec, reset, step or close)");
  if (!greeted_)
    throw EnvError("handshake_required", "request \"" + type + "\" before hello: send hello first");

  if (type == "spec") return Reply{dump_json(spec_reply("spec", env_.spec())), false};
  if (type == "close") return Reply{R"({"status":"ok","type":"close"})", true};
  if (type == "reset") {
    const ResetParams params = reset_params_from_request(request);
    episode_running_ = false;
    was_reset_ = true;
    StepResult result;
    try {
      result = env_.reset(params);
    } catch (const EnvError&) {
      throw;
    } catch (const std::exception& e) {
      throw EnvError("sumo_error", std::string("reset failed: ") + e.what());
    }
    episode_running_ = !(result.terminated || result.truncated);
    ego_driven_by_sumo_ = params.ego_driver == EgoDriver::kSumo;
    Reply reply;
    write_step_reply(reply.payload, result, "reset");
    return reply;
  }
  // step
  if (!episode_running_)
    throw EnvError("not_reset", was_reset_ ? "step after the episode ended (terminated, truncated or "
                                             "sumo_error): send reset to start a new one"
                                           : "step before reset: send reset first");
  const Action action = action_from_request(request, ego_driven_by_sumo_);
  StepResult result;
  try {
    result = env_.step(action);
  } catch (const EnvError& e) {
    if (e.code == "sumo_error") episode_running_ = false;
    throw;
  } catch (const std::exception& e) {
    episode_running_ = false;
    throw EnvError("sumo_error", std::string("step failed: ") + e.what());
  }
  ++steps_served_;
  if (result.terminated || result.truncated) episode_running_ = false;
  Reply reply;
  write_step_reply(reply.payload, result, "step");
  return reply;
}

}  // namespace lc
