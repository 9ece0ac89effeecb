// Acting from one thread while another trains: the acting thread owns a Policy that the training thread
// refreshes with copy_policy_to under a mutex after every update.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <thread>

#include "agent_fixture.hpp"

namespace lc::agent {
namespace {

TEST(Threading, ActOnAPolicyCopyWhileUpdating) {
  PasacAgent agent(test::tiny_agent_config(Algorithm::kPasacPidLag), test::state_low(), test::state_high());
  Rng data(3);
  test::feed(agent, 40, data);
  Policy policy = agent.make_policy();
  std::mutex policy_mutex;
  std::atomic<bool> training{true};
  std::atomic<int> actions{0};
  std::atomic<bool> bad_action{false};
  std::thread actor_thread([&] {
    Rng rng(5);
    const std::array<double, 10> s{5, 50, 5, 50, 5, 50, 5, 50, 5, 0};
    while (training.load()) {
      std::lock_guard<std::mutex> lock(policy_mutex);
      const HybridAction a = policy.act(s, true, false, rng);
      if (!std::isfinite(a.accel_mps2) || a.accel_mps2 < -9.8 || a.accel_mps2 > 5.0) bad_action = true;
      ++actions;
    }
  });
  while (actions.load() == 0) std::this_thread::yield();  // the acting thread is running
  const int actions_before = actions.load();
  // Train until both threads have done a fair amount of work interleaved.
  for (int i = 0; i < 200 || actions.load() < actions_before + 100; ++i) {
    agent.update();
    std::lock_guard<std::mutex> lock(policy_mutex);
    agent.copy_policy_to(policy);
  }
  training = false;
  actor_thread.join();
  EXPECT_FALSE(bad_action.load());
  EXPECT_GT(actions.load(), 0);
  EXPECT_TRUE(policy.actor().params() == agent.learner().actor.params());
}

}  // namespace
}  // namespace lc::agent
