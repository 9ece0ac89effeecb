// A gradient step at a fixed batch size allocates no memory: malloc and friends are interposed (glibc
// forwards to __libc_*) and counted while updates run.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>

#include "agent_fixture.hpp"

extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);
}

namespace {
std::atomic<bool> counting{false};          // count only inside the measured window
std::atomic<long> allocations{0};           // allocations seen while counting
void count() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

extern "C" {
void* malloc(std::size_t size) {
  count();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  count();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  count();
  return __libc_realloc(p, size);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count();
  *out = __libc_memalign(alignment, size);
  return *out ? 0 : 12;  // ENOMEM
}
}

namespace lc::agent {
namespace {

TEST(NoAllocation, CountingSeesAnAllocation) {
  counting = true;
  allocations = 0;
  auto* p = new std::vector<int>(100);
  counting = false;
  delete p;
  EXPECT_GE(allocations.load(), 1);
}

TEST(NoAllocation, GradientStepsAndActingDoNotAllocate) {
  for (Algorithm algorithm : {Algorithm::kPasac, Algorithm::kPasacPidLag, Algorithm::kPasacLag, Algorithm::kPasacPenalty}) {
    PasacAgent agent(test::tiny_agent_config(algorithm), test::state_low(), test::state_high());
    Rng data(1);
    test::feed(agent, 40, data);
    agent.update();  // first step may size buffers
    Policy policy = agent.make_policy();
    const std::array<double, 10> s{5, 50, 5, 50, 5, 50, 5, 50, 5, 0};
    Rng rng(2);
    counting = true;
    allocations = 0;
    double sink = 0;
    for (int i = 0; i < 5; ++i) {
      sink += agent.update().actor.actor_loss;
      agent.copy_policy_to(policy);
      sink += policy.act(s, i % 2 == 0, false, rng).accel_mps2;
      sink += agent.act(s, true, false).accel_mps2;
    }
    counting = false;
    EXPECT_EQ(allocations.load(), 0) << algorithm_name(algorithm) << " (sink " << sink << ")";
  }
}

}  // namespace
}  // namespace lc::agent
