// env.density_spread_veh_per_km: the per-episode training density (training_density.hpp) and its config key.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <set>

#include "run/train_config.hpp"
#include "temp_config_file.hpp"
#include "training_density.hpp"

namespace lc::app {
namespace {

TEST(TrainingDensity, NoSpreadIsTheCenterItself) {
  for (std::uint64_t seed : {0ULL, 1ULL, 1000000ULL, ~0ULL}) EXPECT_EQ(training_density_veh_per_km(15.0, 0.0, seed), 15.0);
}

TEST(TrainingDensity, DrawsAreInTheRangeRepeatableAndSpreadOverIt) {
  const double center = 15.0, spread = 10.0;
  const int n = 4000;
  double sum = 0.0;
  int below = 0, low_quarter = 0, high_quarter = 0;
  std::set<double> distinct;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t seed = 1000000000ULL + static_cast<std::uint64_t>(i);  // consecutive, as the trainer's
    const double d = training_density_veh_per_km(center, spread, seed);
    ASSERT_GE(d, center - spread);
    ASSERT_LT(d, center + spread);
    EXPECT_EQ(d, training_density_veh_per_km(center, spread, seed));  // the same on a resume
    sum += d;
    below += d < center;
    low_quarter += d < center - spread / 2;
    high_quarter += d >= center + spread / 2;
    distinct.insert(d);
  }
  // Uniform: mean 15 (sd of the mean 5.8 / sqrt(4000) = 0.09), half below, a quarter in each outer half-range.
  EXPECT_NEAR(sum / n, center, 0.4);
  EXPECT_NEAR(below, n / 2, 200);
  EXPECT_NEAR(low_quarter, n / 4, 180);
  EXPECT_NEAR(high_quarter, n / 4, 180);
  EXPECT_EQ(distinct.size(), static_cast<std::size_t>(n));
}

TEST(TrainingDensity, ConfigKeyDefaultsToThePaperAndIsRangeChecked) {
  EXPECT_EQ(default_config("pasac_pidlag").env.density_spread_veh_per_km, 0.0);
  TrainConfig c = default_config("pasac_pidlag");
  apply_overrides(c, {"env.density_spread_veh_per_km=10"});
  EXPECT_EQ(c.env.density_spread_veh_per_km, 10.0);
  const std::string text = to_toml(c);
  EXPECT_NE(text.find("\ndensity_spread_veh_per_km = 10.0\n"), std::string::npos) << text;
  EXPECT_EQ(load_config(write_temp("lc_density_spread.toml", text), {}).env.density_spread_veh_per_km, 10.0);
  // A config without the key (every run folder written before it) reads as no spread.
  EXPECT_EQ(load_config(write_temp("lc_density_spread.toml", "[env]\ndensity_veh_per_km = 15\n"), {})
                .env.density_spread_veh_per_km,
            0.0);
  for (const char* bad : {"env.density_spread_veh_per_km=-1", "env.density_spread_veh_per_km=15",
                          "env.density_spread_veh_per_km=nan", "env.density_spread_veh_per_km=140"}) {
    try {
      load_config(write_temp("lc_density_spread.toml", "[env]\ndensity_veh_per_km = 15\n"), {bad});
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("env.density_spread_veh_per_km must be a finite number >= 0"),
                std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace lc::app
