// agent watch's choice of policy source in a run folder, and reading each kind (real files, no SUMO).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "pasac_agent.hpp"
#include "watcher.hpp"

namespace lc::app {
namespace {

namespace fs = std::filesystem;

class WatcherSources : public ::testing::Test {
 protected:
  void SetUp() override {
    run = fs::temp_directory_path() / ("lc_watch_sources_" + std::to_string(::getpid()));
    fs::remove_all(run);
    fs::create_directories(run / "checkpoints");
    agent::PasacConfig c;
    c.actor_hidden = {8, 8};
    c.critic_hidden = {8, 8};
    c.batch_size = 4;
    c.buffer_capacity = 16;
    learner = std::make_unique<agent::PasacAgent>(c, std::vector<double>{0, 0, 0, 0, 0, 0, 0, 0, 0, -9.8},
                                                   std::vector<double>{16.67, 200, 16.67, 200, 16.67, 200, 16.67, 200,
                                                                       16.67, 5.0});
  }
  void TearDown() override { fs::remove_all(run); }
  // Sets a file's modification time to base + offset_s.
  void touch(const fs::path& p, int offset_s) {
    fs::last_write_time(p, base + std::chrono::seconds(offset_s));
  }

  fs::path run;                                   // the run folder
  std::unique_ptr<agent::PasacAgent> learner;     // writes the policy and checkpoint files
  fs::file_time_type base = fs::file_time_type::clock::now() - std::chrono::hours(1);  // mtime origin
};

TEST_F(WatcherSources, NoneWhileTheRunHoldsNoPolicy) {
  EXPECT_FALSE(newest_policy_source(run).has_value());
  std::ofstream(run / "checkpoints" / "step_000000500.ckpt.tmp") << "half written";
  EXPECT_FALSE(newest_policy_source(run).has_value()) << "a .tmp file is a write in progress";
}

TEST_F(WatcherSources, PicksTheNewestAndOnATieTheCheapest) {
  learner->save_checkpoint((run / "checkpoints" / "latest.ckpt").string(), true);
  learner->save_checkpoint((run / "checkpoints" / "step_000000500.ckpt").string(), false);
  learner->export_policy((run / "policy.lcp").string());
  touch(run / "checkpoints" / "latest.ckpt", 10);
  touch(run / "checkpoints" / "step_000000500.ckpt", 20);
  touch(run / "policy.lcp", 5);
  auto s = newest_policy_source(run);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->path.filename(), "step_000000500.ckpt");
  EXPECT_TRUE(s->checkpoint);
  std::int64_t steps = -2;
  load_policy_source(*s, steps);
  EXPECT_EQ(steps, 0);
  touch(run / "checkpoints" / "latest.ckpt", 20);
  touch(run / "policy.lcp", 20);
  s = newest_policy_source(run);
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->path.filename(), "policy.lcp") << "same time: the policy file is the cheapest to read";
  EXPECT_FALSE(s->checkpoint);
  load_policy_source(*s, steps);
  EXPECT_EQ(steps, -1);
  touch(run / "checkpoints" / "latest.ckpt", 30);
  EXPECT_EQ(newest_policy_source(run)->path.filename(), "latest.ckpt");
}

TEST_F(WatcherSources, AFileThatIsNoCheckpointIsRefusedWithItsName) {
  std::ofstream(run / "checkpoints" / "step_000000700.ckpt") << "not a checkpoint";
  const auto s = newest_policy_source(run);
  ASSERT_TRUE(s.has_value());
  std::int64_t steps = 0;
  try {
    load_policy_source(*s, steps);
    FAIL() << "a garbage checkpoint was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("step_000000700.ckpt"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lc::app
