// BridgeServer over real sockets with a scripted environment: every bad input gets its PROTOCOL.md
// error reply (or documented disconnect) and the server then serves the next client correctly.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "bridge_server.hpp"
#include "env_client.hpp"
#include "fake_environment.hpp"
#include "json_codec.hpp"
#include "raw_client.hpp"

namespace lc {
namespace {

using nlohmann::json;

class ServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    server_ = std::make_unique<BridgeServer>(env_, BridgeServerOptions{"127.0.0.1", 0, 0.0});
    thread_ = std::thread([this] { server_->run(); });
  }
  void TearDown() override {
    server_->stop();
    thread_.join();
    server_.reset();
  }
  int port() const { return server_->port(); }

  // Sends a request frame on raw and returns the parsed reply (fails the test if none comes).
  json ask(test::RawClient& raw, const std::string& payload) {
    raw.send_frame(payload);
    const auto reply = raw.read_frame();
    EXPECT_TRUE(reply.has_value()) << "no reply to " << payload;
    return reply ? json::parse(*reply) : json::object();
  }
  static std::string code(const json& reply) { return reply.value("code", std::string("(ok)")); }
  void hello(test::RawClient& raw) { ASSERT_EQ(ask(raw, R"({"type":"hello","protocol":1,"client":"raw"})")["status"], "ok"); }

  // A well-behaved client is served correctly: handshake, reset, a step, close.
  void expect_serves_next_client() {
    EnvClient client;
    client.connect("127.0.0.1", port());
    const EnvSpec spec = client.hello("next");
    EXPECT_EQ(spec.sumo_version, "fake SUMO");
    ResetParams params;
    params.seed = 3;
    const StepResult first = client.reset(params);
    EXPECT_EQ(first.state[0], 3.0);
    const StepResult r = client.step(Action{1.25, 0});
    EXPECT_EQ(r.state[kAEgo], 1.25);
    EXPECT_EQ(r.episode_step, 1);
    client.close();
  }

  test::FakeEnvironment env_;
  std::unique_ptr<BridgeServer> server_;
  std::thread thread_;
};

TEST_F(ServerTest, ServesAWholeEpisodeAndRefusesStepsAfterItsEnd) {
  EnvClient client;
  client.connect("127.0.0.1", port());
  const EnvSpec spec = client.hello("test");
  EXPECT_EQ(spec.bridge_version, "test");
  EXPECT_EQ(spec.decision_period_steps, 10);
  EXPECT_EQ(client.spec().sumo_version, "fake SUMO");
  ResetParams params;
  params.seed = 9;
  EXPECT_EQ(client.reset(params).state[0], 9.0);
  StepResult r;
  for (int i = 0; i < env_.episode_steps; ++i) {
    r = client.step(Action{-0.5 * i, 0});
    EXPECT_EQ(r.episode_step, i + 1);
    EXPECT_EQ(r.ttc_leader_s, 3.5);
    EXPECT_TRUE(std::isinf(r.ttc_follower_s));
  }
  EXPECT_TRUE(r.truncated);
  try {
    client.step(Action{0.0, 0});
    FAIL() << "step after truncation accepted";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "not_reset");
  }
  EXPECT_EQ(env_.steps.load(), env_.episode_steps);
  EXPECT_EQ(client.reset(params).episode_step, 0);
  EXPECT_EQ(client.step(Action{0.0, 0}).episode_step, 1);
  client.close();
  expect_serves_next_client();
}

TEST_F(ServerTest, TruncatedFrameDropsClientOnly) {
  {
    test::RawClient raw(port());
    hello(raw);
    std::string partial;
    const auto header = encode_frame_header(100);
    partial.append(reinterpret_cast<const char*>(header.data()), 4);
    partial += R"({"type":"re)";
    raw.send_bytes(partial);
    raw.close_now();
  }
  expect_serves_next_client();
  {
    test::RawClient raw(port());
    raw.send_bytes(std::string("\x00\x00", 2));  // half a header
  }
  expect_serves_next_client();
}

TEST_F(ServerTest, LengthOverLimitGetsFrameTooLargeAndClose) {
  test::RawClient raw(port());
  const auto header = encode_frame_header(kMaxFramePayloadBytes + 1);
  raw.send_bytes(std::string(reinterpret_cast<const char*>(header.data()), 4));
  const auto reply = raw.read_frame();
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(code(json::parse(*reply)), "frame_too_large");
  EXPECT_TRUE(raw.closed_by_peer());
  expect_serves_next_client();
}

TEST_F(ServerTest, PayloadAtTheLimitIsReadAndAnswered) {
  test::RawClient raw(port());
  hello(raw);
  std::string big = R"({"type":"spec","pad":")";
  big += std::string(kMaxFramePayloadBytes - big.size() - 2, 'x');
  big += "\"}";
  ASSERT_EQ(big.size(), kMaxFramePayloadBytes);
  EXPECT_EQ(ask(raw, big)["type"], "spec");
}

TEST_F(ServerTest, ZeroLengthGetsEmptyFrameAndClose) {
  test::RawClient raw(port());
  raw.send_bytes(std::string(4, '\0'));
  const auto reply = raw.read_frame();
  ASSERT_TRUE(reply.has_value());
  EXPECT_EQ(code(json::parse(*reply)), "empty_frame");
  EXPECT_TRUE(raw.closed_by_peer());
  expect_serves_next_client();
}

TEST_F(ServerTest, UnknownTypeKeepsConnection) {
  test::RawClient raw(port());
  hello(raw);
  EXPECT_EQ(code(ask(raw, R"({"type":"jump"})")), "unknown_type");
  EXPECT_EQ(ask(raw, R"({"type":"spec"})")["status"], "ok");
  raw.close_now();
  expect_serves_next_client();
}

TEST_F(ServerTest, NonFiniteActionNeverReachesTheEnvironment) {
  test::RawClient raw(port());
  hello(raw);
  ASSERT_EQ(ask(raw, R"({"type":"reset","seed":1})")["status"], "ok");
  for (const char* bad : {R"({"type":"step","accel":NaN,"lane_change":0})",
                          R"({"type":"step","accel":Infinity,"lane_change":0})",
                          R"({"type":"step","accel":-Infinity,"lane_change":1})",
                          R"({"type":"step","accel":1e999,"lane_change":0})",
                          R"({"type":"step","accel":"NaN","lane_change":0})"}) {
    const json reply = ask(raw, bad);
    EXPECT_EQ(code(reply), "non_finite_action") << bad;
    EXPECT_NE(reply.value("message", "").find("accel"), std::string::npos);
  }
  EXPECT_EQ(env_.steps.load(), 0);
  EXPECT_FALSE(env_.saw_non_finite.load());
  // The episode goes on after the rejected actions.
  EXPECT_EQ(ask(raw, R"({"type":"step","accel":0.5,"lane_change":0})")["info"]["episode_step"], 1);
  raw.close_now();
  expect_serves_next_client();
}

TEST_F(ServerTest, EnvClientNonFiniteStepIsRejectedByTheBridge) {
  EnvClient client;
  client.connect("127.0.0.1", port());
  client.hello("nan");
  client.reset(ResetParams{});
  try {
    client.step(Action{std::nan(""), 0});
    FAIL() << "NaN accepted";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "non_finite_action");
  }
  EXPECT_EQ(client.step(Action{1.0, 0}).episode_step, 1);
  EXPECT_FALSE(env_.saw_non_finite.load());
}

TEST_F(ServerTest, StepBeforeResetIsNotReset) {
  test::RawClient raw(port());
  hello(raw);
  const json reply = ask(raw, R"({"type":"step","accel":0,"lane_change":0})");
  EXPECT_EQ(code(reply), "not_reset");
  EXPECT_EQ(env_.steps.load(), 0);
  raw.close_now();
  expect_serves_next_client();
}

TEST_F(ServerTest, GarbageBytes) {
  {  // text where a header belongs: reads as a huge length
    test::RawClient raw(port());
    raw.send_bytes("GET / HTTP/1.1\r\nHost: x\r\n\r\n");
    const auto reply = raw.read_frame();
    ASSERT_TRUE(reply.has_value());
    EXPECT_EQ(code(json::parse(*reply)), "frame_too_large");
    EXPECT_TRUE(raw.closed_by_peer());
  }
  expect_serves_next_client();
  {  // garbage inside a well-formed frame: bad_json, connection stays
    test::RawClient raw(port());
    EXPECT_EQ(code(ask(raw, std::string("\x01\xff\xfe garbage {{{", 16))), "bad_json");
    EXPECT_EQ(code(ask(raw, "[1,2,3]")), "bad_json");
    // invalid UTF-8, which the parser's message echoes: the reply must still be valid JSON
    for (const std::string& bad : {std::string("\xff\xfe"), std::string("{\"type\":\"\xff\"}"),
                                  std::string("{\"a\":1,\xc3}"), std::string("\xc3\x28")}) {
      const json reply = ask(raw, bad);
      EXPECT_EQ(code(reply), "bad_json");
      EXPECT_FALSE(reply.value("message", "").empty());
    }
    hello(raw);
  }
  expect_serves_next_client();
}

TEST_F(ServerTest, BadFieldTypesAreBadRequest) {
  test::RawClient raw(port());
  EXPECT_EQ(code(ask(raw, R"({"type":"hello","protocol":"1"})")), "bad_request");
  EXPECT_EQ(code(ask(raw, R"({"type":5})")), "bad_request");
  EXPECT_EQ(code(ask(raw, R"({"kind":"hello"})")), "bad_request");
  hello(raw);
  EXPECT_EQ(code(ask(raw, R"({"type":"reset","seed":"seven"})")), "bad_request");
  EXPECT_EQ(code(ask(raw, R"({"type":"reset","density_veh_per_km":[15]})")), "bad_request");
  EXPECT_EQ(env_.resets.load(), 0);
  ASSERT_EQ(ask(raw, R"({"type":"reset"})")["status"], "ok");
  EXPECT_EQ(code(ask(raw, R"({"type":"step","accel":"fast","lane_change":0})")), "bad_request");
  EXPECT_EQ(code(ask(raw, R"({"type":"step","accel":1,"lane_change":"left"})")), "bad_request");
  EXPECT_EQ(code(ask(raw, R"({"type":"step","accel":1,"lane_change":3})")), "bad_request");
  EXPECT_EQ(env_.steps.load(), 0);
  raw.close_now();
  expect_serves_next_client();
}

TEST_F(ServerTest, RequestBeforeHelloNeedsHandshake) {
  test::RawClient raw(port());
  EXPECT_EQ(code(ask(raw, R"({"type":"reset"})")), "handshake_required");
  EXPECT_EQ(code(ask(raw, R"({"type":"step","accel":0,"lane_change":0})")), "handshake_required");
  EXPECT_EQ(code(ask(raw, R"({"type":"spec"})")), "handshake_required");
  EXPECT_EQ(env_.resets.load(), 0);
  hello(raw);
  EXPECT_EQ(ask(raw, R"({"type":"reset"})")["status"], "ok");
}

TEST_F(ServerTest, VersionMismatchClosesConnection) {
  test::RawClient raw(port());
  const json reply = ask(raw, R"({"type":"hello","protocol":2,"client":"future"})");
  EXPECT_EQ(code(reply), "version_mismatch");
  EXPECT_NE(reply.value("message", "").find("protocol 1"), std::string::npos);
  EXPECT_TRUE(raw.closed_by_peer());
  expect_serves_next_client();
}

TEST_F(ServerTest, SecondClientGetsBusyWhileFirstIsServed) {
  EnvClient first;
  first.connect("127.0.0.1", port());
  first.hello("first");
  first.reset(ResetParams{});
  {
    EnvClient second;
    second.connect("127.0.0.1", port());
    try {
      second.hello("second");
      FAIL() << "second client served";
    } catch (const EnvError& e) {
      EXPECT_EQ(e.code, "busy");
    }
    EXPECT_FALSE(second.connected());
  }
  {
    test::RawClient raw(port());  // a raw client is told so too, without sending anything
    const auto reply = raw.read_frame();
    ASSERT_TRUE(reply.has_value());
    EXPECT_EQ(code(json::parse(*reply)), "busy");
    EXPECT_TRUE(raw.closed_by_peer());
  }
  EXPECT_EQ(first.step(Action{0.5, 0}).episode_step, 1);
  first.close();
  expect_serves_next_client();
}

TEST_F(ServerTest, CloseRequestIsAnsweredThenConnectionCloses) {
  test::RawClient raw(port());
  hello(raw);
  EXPECT_EQ(ask(raw, R"({"type":"close"})")["status"], "ok");
  EXPECT_TRUE(raw.closed_by_peer());
  expect_serves_next_client();
}

TEST_F(ServerTest, EnvironmentFailureIsSumoErrorAndEndsEpisode) {
  EnvClient client;
  client.connect("127.0.0.1", port());
  client.hello("t");
  client.reset(ResetParams{});
  env_.fail_next_step = true;
  try {
    client.step(Action{0.0, 0});
    FAIL() << "no error";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "sumo_error");
    EXPECT_NE(std::string(e.what()).find("peer shutdown"), std::string::npos);
  }
  try {
    client.step(Action{0.0, 0});
    FAIL() << "step accepted after sumo_error";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "not_reset");
  }
  client.reset(ResetParams{});
  EXPECT_EQ(client.step(Action{0.0, 0}).episode_step, 1);
}

TEST_F(ServerTest, ClientVanishingMidEpisodeFreesTheServer) {
  {
    test::RawClient raw(port());
    hello(raw);
    ask(raw, R"({"type":"reset"})");
    raw.send_frame(R"({"type":"step","accel":1,"lane_change":0})");
    raw.close_now();  // leaves without reading the reply
  }
  expect_serves_next_client();
}

TEST(EnvClientErrors, NoBridgeIsAConnectionError) {
  // A port that was free a moment ago: nothing listens there.
  EnvClient client;
  boost::asio::io_context io;
  boost::asio::ip::tcp::acceptor probe(io, {boost::asio::ip::make_address("127.0.0.1"), 0});
  const int port = probe.local_endpoint().port();
  probe.close();
  try {
    client.connect("127.0.0.1", port);
    FAIL() << "connected to nothing";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "connection");
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(port)), std::string::npos);
  }
  EXPECT_THROW(client.step(Action{}), EnvError);
}

TEST(EnvClientErrors, BridgeStoppingIsAConnectionError) {
  test::FakeEnvironment env;
  auto server = std::make_unique<BridgeServer>(env, BridgeServerOptions{"127.0.0.1", 0, 0.0});
  std::thread thread([&] { server->run(); });
  EnvClient client;
  client.connect("127.0.0.1", server->port());
  client.hello("t");
  server->stop();
  thread.join();
  server.reset();  // closes the listening and the served sockets
  try {
    client.reset(ResetParams{});
    FAIL() << "reset on a dead bridge succeeded";
  } catch (const EnvError& e) {
    EXPECT_EQ(e.code, "connection");
  }
  EXPECT_FALSE(client.connected());
}

}  // namespace
}  // namespace lc

namespace lc {
namespace {

TEST_F(ServerTest, SumoDrivenEpisodeAcceptsStepsWithoutActions) {
  test::RawClient raw(port());
  hello(raw);
  EXPECT_EQ(ask(raw, R"({"type":"reset","ego_driver":"sumo"})")["status"], "ok");
  const json reply = ask(raw, R"({"type":"step"})");
  EXPECT_EQ(reply["status"], "ok");
  EXPECT_EQ(reply["info"]["episode_step"], 1);
  EXPECT_EQ(ask(raw, R"({"type":"reset","ego_driver":"agent"})")["status"], "ok");
  EXPECT_EQ(code(ask(raw, R"({"type":"step"})")), "bad_request");
}

TEST(ServerIdleTimeout, SilentClientIsDroppedAndTheNextServed) {
  test::FakeEnvironment env;
  BridgeServer server(env, BridgeServerOptions{"127.0.0.1", 0, 0.2});
  std::thread thread([&] { server.run(); });
  {
    test::RawClient silent(server.port());
    EXPECT_TRUE(silent.closed_by_peer(3.0));
  }
  EnvClient client;
  client.connect("127.0.0.1", server.port());
  EXPECT_EQ(client.hello("after idle").sumo_version, "fake SUMO");
  client.close();
  server.stop();
  thread.join();
}

}  // namespace
}  // namespace lc
