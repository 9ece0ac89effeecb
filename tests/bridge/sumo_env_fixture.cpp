#include "sumo_env_fixture.hpp"

#include <unistd.h>

#include <filesystem>

namespace lc::test {

std::string scenario_sumocfg() { return std::string(LC_SUMO_NET_DIR) + "/lane_change.sumocfg"; }

void SumoEnvTest::start(bool sublane, const std::vector<std::string>& extra_sumo_args) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  work_dir = (std::filesystem::temp_directory_path() /
              ("lc_env_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
               std::to_string(::getpid())))
                 .string();
  std::filesystem::create_directories(work_dir);
  sumo = std::make_unique<SumoProcess>(scenario_sumocfg(), std::vector<std::string>{},
                                       work_dir + "/sumo.log");
  SumoEnvConfig config;
  config.sumo_port = sumo->port;
  config.sumocfg_path = scenario_sumocfg();
  config.work_dir = work_dir;
  config.sublane = sublane;
  config.connect_retries = 5;
  config.reconnect_timeout_s = 1.0;  // a reset after SUMO died waits this long for it to come back, s
  config.extra_sumo_args = extra_sumo_args;
  env = std::make_unique<SumoEnvironment>(config);
  env->connect();
}

void SumoEnvTest::TearDown() {
  if (env) env->close();
  env.reset();
  sumo.reset();
  if (!work_dir.empty() && !HasFailure()) std::filesystem::remove_all(work_dir);
}

ResetParams SumoEnvTest::params(std::uint64_t seed, double density, EgoDriver driver) {
  ResetParams p;
  p.seed = seed;
  p.density_veh_per_km = density;
  p.ego_driver = driver;
  return p;
}

}  // namespace lc::test
