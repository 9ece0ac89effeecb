// libFuzzer target bridge_request: a client's byte stream, cut into frames the way the bridge reads it
// (check_frame_header, then the payload), each payload answered by the bridge's RequestHandler over a
// ScriptedEnvironment. Every request must get exactly one well-formed reply whose status and code follow
// PROTOCOL.md and the connection's state (handshake, episode), and that the client's decoders accept.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "frame.hpp"
#include "fuzz_check.hpp"
#include "json_codec.hpp"
#include "request_handler.hpp"
#include "scripted_environment.hpp"
#include "step_reply_text.hpp"
#include "step_result_compare.hpp"

namespace {

using nlohmann::json;
using namespace lc;
using lc::fuzz::require;

// What a connection's replies so far imply about its state.
struct ConnectionModel {
  bool greeted = false;  // a hello was answered ok
  bool running = false;  // an episode is running (reset ok, not ended since)
};

// The request's type as the reply must treat it: "" when the payload is not a JSON object with a
// string type (the handler's own parser decides what a payload is).
struct RequestKind {
  std::string expected_code;  // the error code the reply must carry regardless of state, or ""
  std::string type;           // the request type when it is readable
};

RequestKind classify(std::string_view payload) {
  json request;
  try {
    request = parse_payload(payload);
  } catch (const EnvError& e) {
    require(e.code == "bad_json", "parse_payload threw code " + e.code);
    return {"bad_json", ""};
  }
  const auto type = request.find("type");
  if (type == request.end() || !type->is_string()) return {"bad_request", ""};
  const std::string& t = type->get_ref<const std::string&>();
  if (t != "hello" && t != "spec" && t != "reset" && t != "step" && t != "close") return {"unknown_type", t};
  return {"", t};
}

// The frame the server would write for reply (append_frame, with the server's fallback over 1 MiB).
void check_framing(const Reply& reply) {
  std::string frame;
  try {
    append_frame(frame, reply.payload);
  } catch (const std::length_error&) {
    fuzz::fail("a reply of " + std::to_string(reply.payload.size()) + " bytes does not fit a frame");
  }
  const CheckedFrameHeader header = check_frame_header(reinterpret_cast<const std::uint8_t*>(frame.data()));
  require(!header.error_code, "reply frame header is invalid: " + header.error_code.value_or(""));
  require(header.payload_bytes + kFrameHeaderBytes == frame.size(), "reply frame length disagrees with its payload");
}

// Both client decoders accept an ok reset/step reply and agree on every field.
StepResult decode_step_reply(const Reply& reply, const json& tree) {
  StepResult fast;
  require(try_read_step_reply(reply.payload, fast), "one-pass decoder rejects the bridge's reply: " + reply.payload);
  StepResult reference;
  try {
    reference = step_result_from_json(tree);
  } catch (const EnvError& e) {
    fuzz::fail("tree decoder rejects the bridge's reply (" + std::string(e.what()) + "): " + reply.payload);
  }
  const std::string diff = fuzz::first_difference(fast, reference);
  require(diff.empty(), "decoders disagree on " + diff + ": " + reply.payload);
  return fast;
}

// Checks one reply against the request and the connection's state, and advances the state.
void check_reply(std::string_view request, const Reply& reply, ConnectionModel& model) {
  check_framing(reply);
  const json tree = json::parse(reply.payload, nullptr, false);
  require(!tree.is_discarded() && tree.is_object(), "reply is not a JSON object: " + reply.payload);
  const auto status = tree.find("status");
  require(status != tree.end() && status->is_string(), "reply has no status string: " + reply.payload);
  const bool ok = *status == "ok";
  require(ok || *status == "error", "reply status is neither ok nor error: " + reply.payload);
  require(reply.is_error == !ok, "Reply::is_error disagrees with the status: " + reply.payload);
  std::string code;
  if (!ok) {
    const auto c = tree.find("code");
    const auto m = tree.find("message");
    require(c != tree.end() && c->is_string() && fuzz::is_bridge_code(c->get<std::string>()),
            "error reply without a PROTOCOL.md code: " + reply.payload);
    require(m != tree.end() && m->is_string() && !m->get<std::string>().empty(),
            "error reply without a message: " + reply.payload);
    code = c->get<std::string>();
  } else {
    const auto type = tree.find("type");
    require(type != tree.end() && type->is_string(), "ok reply without type: " + reply.payload);
  }

  const RequestKind kind = classify(request);
  if (!kind.expected_code.empty()) {
    require(code == kind.expected_code, "expected " + kind.expected_code + ", got reply " + reply.payload);
    require(!reply.close_connection, "connection closed after " + kind.expected_code);
    return;
  }
  const std::string& type = kind.type;
  if (ok) require(tree["type"] == type, "ok reply's type is not the request's " + type + ": " + reply.payload);
  if (type != "hello" && !model.greeted) {
    require(code == "handshake_required", "request " + type + " before hello got " + reply.payload);
    return;
  }
  if (type == "hello") {
    require(ok || code == "bad_request" || code == "version_mismatch", "hello got " + reply.payload);
    require(reply.close_connection == (code == "version_mismatch"), "hello: wrong close_connection");
    if (ok) {
      try {
        env_spec_from_json(tree.at("spec"));
      } catch (const std::exception& e) {
        fuzz::fail("client rejects the hello reply's spec (" + std::string(e.what()) + "): " + reply.payload);
      }
      model.greeted = true;
    }
  } else if (type == "spec") {
    require(ok && !reply.close_connection, "spec got " + reply.payload);
    env_spec_from_json(tree.at("spec"));
  } else if (type == "close") {
    require(ok && reply.close_connection, "close got " + reply.payload);
  } else if (type == "reset") {
    require(!reply.close_connection, "reset closed the connection");
    if (ok) {
      const StepResult r = decode_step_reply(reply, tree);
      require(r.episode_step == 0 && r.reward == 0.0, "reset reply is not an episode's start: " + reply.payload);
      model.running = !(r.terminated || r.truncated);
    } else {
      require(code == "bad_request" || code == "sumo_error", "reset got " + reply.payload);
      if (code == "sumo_error") model.running = false;
    }
  } else {  // step
    require(!reply.close_connection, "step closed the connection");
    if (!model.running) {
      require(code == "not_reset", "step without a running episode got " + reply.payload);
    } else if (ok) {
      const StepResult r = decode_step_reply(reply, tree);
      require(r.episode_step > 0, "step reply with episode_step 0: " + reply.payload);
      model.running = !(r.terminated || r.truncated);
    } else {
      require(code == "bad_request" || code == "non_finite_action" || code == "sumo_error",
              "step got " + reply.payload);
      if (code == "sumo_error") model.running = false;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::ScriptedEnvironment env;
  RequestHandler handler(env);
  ConnectionModel model;
  std::size_t pos = 0;
  while (size - pos >= kFrameHeaderBytes) {  // fewer bytes left: the client left mid-header, no reply
    const CheckedFrameHeader header = check_frame_header(data + pos);
    pos += kFrameHeaderBytes;
    if (header.error_code) {  // the server replies and closes: framing is lost
      const Reply reply{error_reply_text(*header.error_code, header.error_message), true, true};
      check_framing(reply);
      const json tree = json::parse(reply.payload);
      require(tree.at("code") == *header.error_code, "frame error reply carries the wrong code");
      break;
    }
    if (size - pos < header.payload_bytes) break;  // the client left mid-frame: dropped, no reply
    const std::string_view payload(reinterpret_cast<const char*>(data + pos), header.payload_bytes);
    pos += header.payload_bytes;
    const Reply reply = handler.handle(payload);
    check_reply(payload, reply, model);
    if (reply.close_connection) break;
  }
  return 0;
}
